"""Spiral stability: minimum time to double, MIL-F-8785C 3.3.1.3 Table VIII (a stable spiral meets every Level)."""

from __future__ import annotations

import math

from fcs_design.qualities.criteria._reading import time_to_double, uncoupled_lateral_mode
from fcs_design.qualities.criteria.base import Criterion, DesignRequirement, level1
from fcs_design.qualities.flying_qualities import grade_values

__all__ = ["Spiral", "grade_spiral"]


def grade_spiral(mode, spec):
    notes = [mode.note]
    t2 = time_to_double(mode)
    if math.isinf(t2):
        notes.append("stable spiral: meets every Level")
    return grade_values("spiral", {"time_to_double_s": t2}, spec, notes)


class Spiral(Criterion):
    name, title, axis, source = "spiral", "Spiral", "lateral", "MIL-F-8785C 3.3.1.3 Table VIII"
    report_parameters = ("eigenvalue", "time_to_double_s")

    def evaluate(self, evidence, spec):
        mode, absent = uncoupled_lateral_mode(evidence, self.name, "spiral")
        return absent if mode is None else grade_spiral(mode, spec)

    def requirements(self):
        return (DesignRequirement("spiral_time_to_double_min", "lateral", "spiral time to double, minimum",
                                  "spiral", -1, lambda t: t.spiral_eigenvalue_max,
                                  lambda t: math.log(2.0) / level1(t).spiral_time_to_double_min_s),)
