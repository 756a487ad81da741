"""Roll mode: maximum time constant T_R, MIL-F-8785C 3.3.1.2 Table VII.

The design expression bounds the designer's roll root 1/T_R; the design's own optional
floor on T_R (``design.roll_time_constant_min_s``) is posed beside it.
"""

from __future__ import annotations

import math

from fcs_design.qualities.criteria._reading import COUPLED, growth_rate, uncoupled_lateral_mode
from fcs_design.qualities.criteria.base import Criterion, DesignRequirement, level1
from fcs_design.qualities.flying_qualities import grade_values

__all__ = ["RollMode", "grade_roll", "COUPLED"]



def grade_roll(mode, spec):
    notes = [mode.note]
    if mode.eigenvalues:
        sigma = growth_rate(mode)
        stable = sigma < 0
        tau = (mode.time_constant_s if mode.time_constant_s is not None else -1.0 / sigma) if stable else None
    else:
        # No root to read: trust a positive time constant, nothing else.
        tau = mode.time_constant_s if mode.time_constant_s is not None and mode.time_constant_s > 0 else None
        stable, sigma = tau is not None, math.nan
    if not stable:
        notes.append(f"roll root not stable (lambda = {sigma:.4g} 1/s): no time constant, "
                     "worse than Level 3")
    return grade_values("roll_subsidence", {"time_constant_s": tau}, spec, notes, not stable)


class RollMode(Criterion):
    name, title, axis, source = "roll_subsidence", "Roll subsidence", "lateral", "MIL-F-8785C 3.3.1.2 Table VII"
    report_parameters = ("time_constant_s",)

    def evaluate(self, evidence, spec):
        mode, absent = uncoupled_lateral_mode(evidence, self.name, "roll subsidence")
        return absent if mode is None else grade_roll(mode, spec)

    def requirements(self):
        return (
            DesignRequirement("roll_time_constant_max", "lateral", "roll-mode time constant T_R, maximum",
                              "roll_rate", +1, lambda t: 1.0 / t.roll_time_constant_max_s,
                              lambda t: 1.0 / level1(t).roll_time_constant_max_s),
            DesignRequirement("roll_time_constant_min", "lateral", "roll-mode time constant T_R, design minimum",
                              "roll_rate", -1,
                              lambda t: None if t.roll_time_constant_min_s is None else 1.0 / t.roll_time_constant_min_s,
                              lambda t: 1.0 / t.roll_time_constant_min_s),
        )
