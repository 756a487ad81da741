"""Dutch roll: minimum ζd, ζd·ωd and ωd, MIL-F-8785C 3.3.1.1 Table VI, with the φ/β rule.

When ωd²|φ/β|d > 20 (rad/s)², Table VI raises the ζd·ωd minimum of each Level by
0.014, 0.009 and 0.005 × (ωd²|φ/β|d − 20) at Levels 1-3 (|φ/β|d read from the
Dutch-roll eigenvector). Class IV in Flight Phases CO and GA takes the table's own
Level 1 row (rows of :data:`fcs_design.qualities.flying_qualities.REQUIREMENTS`).
"""

from __future__ import annotations

from fcs_design.qualities.criteria._reading import shape_note, zeta_omega
from fcs_design.qualities.criteria.base import Criterion, DesignRequirement, level1
from fcs_design.qualities.flying_qualities import (LEVELS, PHI_BETA_THRESHOLD_RAD2PS2, ZETA_OMEGA_INCREASE_S,
                                                   absent_grade, bounds_per_level, grade_values,
                                                   increased_zeta_omega)

__all__ = ["DutchRoll", "grade_dutch_roll"]


def grade_dutch_roll(mode, spec):
    notes = shape_note(mode, "Dutch roll")
    values = {"damping_ratio": mode.damping_ratio, "zeta_omega": zeta_omega(mode),
              "natural_frequency_radps": mode.natural_frequency_radps}
    per_parameter = dict(bounds_per_level("dutch_roll", spec))
    omega, phi_beta = mode.natural_frequency_radps, getattr(mode, "phi_beta_ratio", None)
    if phi_beta is None:
        notes.append("|phi/beta|_d unknown (no Dutch-roll eigenvector): Table VI's phi/beta "
                     "increase of the zeta_omega minimum not applied")
    elif omega is not None and omega * omega * phi_beta > PHI_BETA_THRESHOLD_RAD2PS2:
        x = omega * omega * phi_beta
        per_parameter["zeta_omega"] = tuple(
            (increased_zeta_omega(lo, PHI_BETA_THRESHOLD_RAD2PS2, ZETA_OMEGA_INCREASE_S[level], omega, phi_beta), hi)
            for level, (lo, hi) in zip(LEVELS, per_parameter["zeta_omega"]))
        notes.append(f"omega_d^2 |phi/beta|_d = {x:.4g} (rad/s)^2 > {PHI_BETA_THRESHOLD_RAD2PS2:g}: "
                     f"zeta_omega minimum increased by {ZETA_OMEGA_INCREASE_S[1]:g} x "
                     f"({x:.4g} - {PHI_BETA_THRESHOLD_RAD2PS2:g}) at Level 1 (Table VI)")
    return grade_values("dutch_roll", values, spec, notes, per_parameter=per_parameter)


class DutchRoll(Criterion):
    name, title, axis, source = "dutch_roll", "Dutch roll", "lateral", "MIL-F-8785C 3.3.1.1 Table VI"
    report_parameters = ("natural_frequency_radps", "damping_ratio", "zeta_omega_radps", "phi_beta_ratio",
                         "omega2_phi_beta_rad2ps2", "zeta_omega_min_radps")

    def evaluate(self, evidence, spec):
        modes = evidence.lateral_modes
        if modes is None:
            return absent_grade(self.name, "lateral-directional modes not given: not graded")
        if modes.dutch_roll is None:
            return absent_grade(self.name, "Dutch roll not identified: not graded")
        return grade_dutch_roll(modes.dutch_roll, spec)

    def requirements(self):
        return (
            DesignRequirement("dutch_roll_damping_min", "lateral", "Dutch-roll damping ratio ζd, minimum",
                              "zeta_d", +1, lambda t: t.dutch_roll_damping_min,
                              lambda t: level1(t).dutch_roll_damping_min),
            DesignRequirement("dutch_roll_zeta_omega_min", "lateral", "Dutch-roll ζd·ωd, minimum",
                              "zeta_omega_d", +1, lambda t: t.dutch_roll_zeta_omega_min_radps,
                              lambda t: level1(t).dutch_roll_zeta_omega_min_radps),
            DesignRequirement("dutch_roll_frequency_min", "lateral", "Dutch-roll frequency ωd, minimum",
                              "omega_d", +1, lambda t: t.dutch_roll_frequency_min_radps,
                              lambda t: level1(t).dutch_roll_frequency_min_radps),
            DesignRequirement("dutch_roll_zeta_omega_phi_beta", "lateral",
                              "Dutch-roll ζd·ωd, minimum increased for ωd²|φ/β|d (Table VI)",
                              "zeta_omega_d_less_phi_beta_increase", +1,
                              lambda t: None if t.dutch_roll_zeta_omega_increase_s is None
                              else t.dutch_roll_zeta_omega_min_radps,
                              lambda t: level1(t).dutch_roll_zeta_omega_min_radps),
        )
