"""Phugoid: ζp ≥ 0.04 (Level 1), ζp ≥ 0 (Level 2), time to double ≥ 55 s (Level 3); MIL-F-8785C 3.2.1.2."""

from __future__ import annotations

from fcs_design.qualities.criteria._reading import growth_rate, shape_note, time_to_double
from fcs_design.qualities.criteria.base import Criterion, DesignRequirement, level1
from fcs_design.qualities.flying_qualities import absent_grade, grade_values

__all__ = ["Phugoid", "grade_phugoid"]


def grade_phugoid(mode, spec):
    notes = shape_note(mode, "phugoid")
    values = {"damping_ratio": mode.damping_ratio}
    if growth_rate(mode) > 0:
        # ζp decides Levels 1-2; an unstable phugoid is Level 3 on its T2 alone.
        values["time_to_double_s"] = time_to_double(mode)
    return grade_values("phugoid", values, spec, notes)


class Phugoid(Criterion):
    name, title, axis, source = "phugoid", "Phugoid", "longitudinal", "MIL-F-8785C 3.2.1.2"
    report_parameters = ("natural_frequency_radps", "damping_ratio", "time_to_double_s")

    def evaluate(self, evidence, spec):
        modes = evidence.longitudinal_modes
        if modes is None:
            return absent_grade(self.name, "longitudinal modes not given: not graded")
        if modes.phugoid is None:
            return absent_grade(self.name, "phugoid not identified: not graded")
        return grade_phugoid(modes.phugoid, spec)

    def requirements(self):
        return (DesignRequirement("phugoid_damping_min", "longitudinal", "phugoid damping ratio ζp, minimum",
                                  "zeta_p", +1, lambda t: t.phugoid_damping_min,
                                  lambda t: level1(t).phugoid_damping_min),)
