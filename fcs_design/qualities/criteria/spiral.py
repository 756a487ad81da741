"""Spiral stability: minimum time to double, MIL-F-8785C 3.3.1.3 Table VIII (a stable spiral meets every Level)."""

from __future__ import annotations

import math

from fcs_design.qualities.criteria._reading import time_to_double
from fcs_design.qualities.criteria.base import Criterion, DesignRequirement, level1
from fcs_design.qualities.criteria.roll_mode import COUPLED
from fcs_design.qualities.flying_qualities import absent_grade, grade_values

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
        modes = evidence.lateral_modes
        if modes is None:
            return absent_grade(self.name, "lateral-directional modes not given: not graded")
        if modes.roll_spiral is not None:
            return absent_grade(self.name, COUPLED)
        if modes.spiral is None:
            return absent_grade(self.name, "spiral not identified: not graded")
        return grade_spiral(modes.spiral, spec)

    def requirements(self):
        return (DesignRequirement("spiral_time_to_double_min", "lateral", "spiral time to double, minimum",
                                  "spiral", -1, lambda t: t.spiral_eigenvalue_max,
                                  lambda t: math.log(2.0) / level1(t).spiral_time_to_double_min_s),)
