"""Coupled roll-spiral oscillation: minimum ζRS·ωRS, permitted in Categories B and C only (MIL-F-8785C 3.3.1.4).

Graded only where the roll and spiral roots have coupled into one oscillation; then
it carries both, and the roll-mode and spiral criteria say so.
"""

from __future__ import annotations

import math

from fcs_design.qualities.criteria._reading import zeta_omega
from fcs_design.qualities.criteria.base import Criterion
from fcs_design.qualities.flying_qualities import WORSE_THAN_LEVEL_3, Check, grade_values, mode_grade, not_permitted

__all__ = ["RollSpiral", "grade_roll_spiral"]


def grade_roll_spiral(mode, spec):
    notes = [mode.note]
    zo = zeta_omega(mode)
    if zo is None and mode.eigenvalues:
        zo = -complex(mode.eigenvalues[0]).real
    why = not_permitted("roll_spiral", spec)
    if why:
        check = Check("zeta_omega", zo, WORSE_THAN_LEVEL_3,
                      f"not permitted in Category {spec.category} (3.3.1.4)", -math.inf)
        return mode_grade("roll_spiral", [check], notes + [why + ": worse than Level 3"])
    return grade_values("roll_spiral", {"zeta_omega": zo}, spec, notes)


class RollSpiral(Criterion):
    name, title, axis, source = "roll_spiral", "Roll-spiral", "lateral", "MIL-F-8785C 3.3.1.4"
    report_parameters = ("natural_frequency_radps", "damping_ratio")

    def evaluate(self, evidence, spec):
        modes = evidence.lateral_modes
        if modes is None or modes.roll_spiral is None:
            return None                      # no coupled oscillation: nothing to grade
        return grade_roll_spiral(modes.roll_spiral, spec)
