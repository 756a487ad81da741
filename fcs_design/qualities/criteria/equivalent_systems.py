"""Equivalent systems: the MIL-STD-1797A LOES of the pitch and roll responses, their delay and MUAD.

The fits are made by :mod:`fcs_design.qualities.equivalent_systems` for real loops (an
ideal loop is of the airframe's order: its modes are its equivalent system); each
equivalent's parameters are graded against the same MIL-F-8785C rows as the modes (the
one bounds implementation), its delay against MIL-STD-1797A 4.2.1.2 (τe ≤ 0.10 / 0.20 /
0.25 s at Levels 1-3). The criterion's Level is the worse of the pitch and roll
equivalents'; it is reported beside the modal Level and does not gate the verdict.

Option (``flying_qualities: {criteria: {equivalent_systems: {max_conditions: N}}}``):
equivalent systems are fitted for the first N conditions (default 20; each fit costs
about 50-90 ms); results.json records how many were fitted.
"""

from __future__ import annotations

from fcs_design.qualities.criteria.base import Criterion
from fcs_design.qualities.flying_qualities import Check, mode_grade

__all__ = ["EquivalentSystems", "MAX_CONDITIONS"]

MAX_CONDITIONS = 20


class EquivalentSystems(Criterion):
    name, title, axis = "equivalent_systems", "Equivalent systems", None
    source = "MIL-STD-1797A 4.2.1.2 (LOES, equivalent delay); MUAD envelopes (Wood and Hodgkinson, unverified)"
    needs = frozenset({"equivalent_systems"})
    gating = False
    option_ranges = {"max_conditions": (0, 100_000)}

    def max_conditions(self, spec):
        """How many conditions (the first ones) get equivalent systems."""
        return int(dict(spec.options_of(self.name)).get("max_conditions", MAX_CONDITIONS))

    def evaluate(self, evidence, spec):
        if not evidence.equivalents:
            return None
        checks, notes = [], []
        for axis, e in evidence.equivalents.items():
            checks.append(Check(f"{axis}.level", e.level, e.level, "equivalent Level 1",
                                1.0 if e.level == 1 else -1.0))
            checks.append(Check(f"{axis}.delay_s", e.delay_s, e.delay_level, "delay_s <= 0.10",
                                (0.10 - e.delay_s) / 0.10, None, 0.10))
            if e.mismatch_noticeable:
                notes.append(f"{axis}: the mismatch leaves the MUAD envelopes")
        return mode_grade(self.name, checks, notes)
