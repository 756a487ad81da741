"""Short period: damping ratio (MIL-F-8785C 3.2.2.1.2 Table IV), CAP and the ωsp floors (3.2.2.1.1 Figures 1-3).

The bounds are rows of :data:`fcs_design.qualities.flying_qualities.REQUIREMENTS`; the
design expression bounds the designer's ζsp, CAP = ωsp²/(n/α) and ωsp.
"""

from __future__ import annotations

from fcs_design.qualities.criteria._reading import growth_rate, shape_note, time_to_double
from fcs_design.qualities.criteria.base import Criterion, DesignRequirement, level1
from fcs_design.qualities.flying_qualities import absent_grade, grade_values

__all__ = ["ShortPeriod", "grade_short_period"]


def grade_short_period(mode, n_alpha, spec):
    notes = shape_note(mode, "short period")
    values = {"damping_ratio": mode.damping_ratio,
              "natural_frequency_radps": mode.natural_frequency_radps}
    if n_alpha is None:
        notes.append("CAP not graded: n/alpha not given")
    else:
        omega = mode.natural_frequency_radps
        values["cap"] = None if omega is None else omega ** 2 / n_alpha
    unstable = growth_rate(mode) > 0
    if unstable:
        notes.append(f"unstable short period (time to double {time_to_double(mode):.3g} s): "
                     "worse than Level 3")
    return grade_values("short_period", values, spec, notes, unstable)


class ShortPeriod(Criterion):
    name, title, axis = "short_period", "Short period", "longitudinal"
    source = "MIL-F-8785C 3.2.2.1.2 Table IV; 3.2.2.1.1 Figures 1-3"
    report_parameters = ("natural_frequency_radps", "damping_ratio", "cap", "n_alpha_g_per_rad", "time_to_double_s")

    def evaluate(self, evidence, spec):
        modes = evidence.longitudinal_modes
        if modes is None:
            return absent_grade(self.name, "longitudinal modes not given: not graded")
        if modes.short_period is None:
            return absent_grade(self.name, "short period not identified: not graded")
        return grade_short_period(modes.short_period, evidence.n_alpha_g_per_rad, spec)

    def requirements(self):
        return (
            DesignRequirement("short_period_damping_min", "longitudinal", "short-period damping ratio ζsp, minimum",
                              "zeta_sp", +1, lambda t: t.short_period_damping[0],
                              lambda t: level1(t).short_period_damping_min),
            DesignRequirement("short_period_damping_max", "longitudinal", "short-period damping ratio ζsp, maximum",
                              "zeta_sp", -1, lambda t: t.short_period_damping[1],
                              lambda t: level1(t).short_period_damping_max),
            DesignRequirement("cap_min", "longitudinal", "CAP, minimum", "cap", +1, lambda t: t.cap[0],
                              lambda t: level1(t).cap_min),
            DesignRequirement("cap_max", "longitudinal", "CAP, maximum", "cap", -1, lambda t: t.cap[1],
                              lambda t: level1(t).cap_max),
            DesignRequirement("short_period_frequency_min", "longitudinal", "short-period frequency ωsp, minimum",
                              "omega_sp", +1, lambda t: t.short_period_frequency_min_radps,
                              lambda t: level1(t).short_period_frequency_min_radps or 1.0),
        )
