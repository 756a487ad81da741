"""Stability margins: 6 dB of gain and 45 deg of phase on every loop broken at its surface.

MIL-F-9490D 3.1.3.6 (Table I, the margins of a flight-control mode at the frequencies
from 0.06 Hz up) sets one boundary, not three Levels: the criterion grades a loop that
keeps it Level 1 and one that does not "worse than Level 3" (4), and decides ``ready``
(not the condition's modal Level). The margins themselves are computed by
:mod:`fcs_design.qualities.margins`; each loop's gain, gain-reduction and phase margins
are the checks, normalised by their requirement.
"""

from __future__ import annotations

import math

from fcs_design.qualities.criteria.base import Criterion
from fcs_design.qualities.flying_qualities import WORSE_THAN_LEVEL_3, Check, mode_grade

__all__ = ["StabilityMargins", "GAIN_MARGIN_DB", "PHASE_MARGIN_DEG"]

GAIN_MARGIN_DB, PHASE_MARGIN_DEG = 6.0, 45.0


def _check(parameter, value, bound, met):
    margin = math.inf if value is None else (value - bound) / bound
    level = 1 if met else WORSE_THAN_LEVEL_3
    return Check(parameter, value, level, f"{parameter} >= {bound:g}", margin, bound, None)


class StabilityMargins(Criterion):
    name, title, axis = "stability_margins", "Stability margins", None
    source = "MIL-F-9490D 3.1.3.6 Table I (6 dB, 45 deg from 0.06 Hz up)"
    needs = frozenset({"margins"})
    # its design expression is not a modal row: the pole-matching designer keeps each broken
    # loop out of a return-difference disk (fcs_design.design.margin_constraints)
    designed = "posed (return-difference disks, design.stability_margins.designed)"

    def evaluate(self, evidence, spec):
        if not evidence.margins:
            return None
        checks, notes = [], []
        for loop, m in evidence.margins.items():
            failed = {kind: any(f"{kind} margin" in f for f in m.failures)
                      for kind in ("gain", "gain-reduction", "phase")}
            checks.append(_check(f"{loop}.gain_margin_db", m.gain_margin_db, GAIN_MARGIN_DB, not failed["gain"]))
            if m.gain_reduction_margin_db is not None:     # graded as a positive reduction [dB]
                checks.append(_check(f"{loop}.gain_reduction_margin_db", -m.gain_reduction_margin_db,
                                     GAIN_MARGIN_DB, not failed["gain-reduction"]))
            checks.append(_check(f"{loop}.phase_margin_deg", m.phase_margin_deg, PHASE_MARGIN_DEG,
                                 not failed["phase"]))
            notes.extend(f"{loop}: {f}" for f in m.failures)
        level = 1 if all(m.ok for m in evidence.margins.values()) else WORSE_THAN_LEVEL_3
        return mode_grade(self.name, checks, notes, level if level > 1 else None)
