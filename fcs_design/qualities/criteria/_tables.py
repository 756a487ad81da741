"""Grading a value against one bound per Level (shared by the criteria for augmented aircraft)."""

from __future__ import annotations

import math

from fcs_design.qualities.flying_qualities import WORSE_THAN_LEVEL_3, Check

__all__ = ["level_of_max", "level_of_min", "check_max", "check_min"]


def level_of_max(value, bounds):
    """The first Level (1-3) whose maximum ``value`` meets (None: no bound at that Level), else 4."""
    if value is None or not math.isfinite(value):
        return WORSE_THAN_LEVEL_3
    for level, bound in enumerate(bounds, start=1):
        if bound is None or value <= bound:
            return level
    return WORSE_THAN_LEVEL_3


def level_of_min(value, bounds):
    """The first Level (1-3) whose minimum ``value`` meets, else 4."""
    if value is None or not math.isfinite(value):
        return WORSE_THAN_LEVEL_3
    for level, bound in enumerate(bounds, start=1):
        if bound is None or value >= bound:
            return level
    return WORSE_THAN_LEVEL_3


def check_max(parameter, value, bounds, unit=""):
    """A :class:`Check` of ``value <= bounds[0]`` at Level 1, margin (bound − value)/bound."""
    b1 = bounds[0]
    margin = -math.inf if value is None or not math.isfinite(value) else (b1 - value) / abs(b1)
    return Check(parameter, value, level_of_max(value, bounds), f"{parameter} <= {b1:g}{unit}", margin, None, b1)


def check_min(parameter, value, bounds, unit=""):
    """A :class:`Check` of ``value >= bounds[0]`` at Level 1, margin (value − bound)/bound."""
    b1 = bounds[0]
    margin = -math.inf if value is None or not math.isfinite(value) else (value - b1) / abs(b1)
    return Check(parameter, value, level_of_min(value, bounds), f"{parameter} >= {b1:g}{unit}", margin, b1, None)
