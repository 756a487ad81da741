"""Open-loop analysis of a problem: models, modes and grades at every condition."""

from __future__ import annotations

from dataclasses import dataclass

from fcs_design.plant.linear_model import ApproximateModes, LinearModel
from fcs_design.plant.models import build_models
from fcs_design.qualities.criteria import grade_condition
from fcs_design.qualities.modes import identify_lateral, identify_longitudinal

__all__ = ["ModalAnalysis", "ConditionAnalysis", "ProblemAnalysis", "analyze_models",
           "build_models", "analyze_problem"]


@dataclass(frozen=True)
class ModalAnalysis:
    """Modes and grades of one pair of (longitudinal, lateral) models."""

    longitudinal: LinearModel | None
    lateral: LinearModel | None
    longitudinal_modes: object     # modes.LongitudinalModes or None
    lateral_modes: object          # modes.LateralModes or None
    grade: object                  # criteria.ConditionGrade: criterion -> grade, and the Level

    # each mode by its name, whichever axis holds it (None when absent or not identified)
    short_period = property(lambda self: _mode(self.longitudinal_modes, "short_period"))
    phugoid = property(lambda self: _mode(self.longitudinal_modes, "phugoid"))
    roll_subsidence = property(lambda self: _mode(self.lateral_modes, "roll_subsidence"))
    dutch_roll = property(lambda self: _mode(self.lateral_modes, "dutch_roll"))
    spiral = property(lambda self: _mode(self.lateral_modes, "spiral"))
    roll_spiral = property(lambda self: _mode(self.lateral_modes, "roll_spiral"))


def _mode(modes, name):
    return None if modes is None else getattr(modes, name, None)


@dataclass(frozen=True)
class ConditionAnalysis:
    """Everything known about one condition before any augmentation."""

    spec: object                   # problem.ConditionSpec
    extrapolation: tuple           # aero_tables.Extrapolation, one per table used
    approximations: ApproximateModes
    open_loop: ModalAnalysis
    notes: tuple = ()

    @property
    def name(self):
        return self.spec.name

    @property
    def condition(self):
        return self.spec.condition


@dataclass(frozen=True)
class ProblemAnalysis:
    problem: object                # problem.Problem
    conditions: tuple              # ConditionAnalysis

    @property
    def warnings(self):
        """One line per extrapolated condition."""
        lines = []
        for c in self.conditions:
            flagged = [e.describe() for e in c.extrapolation if e.extrapolated or e.sign_changes]
            if flagged:
                lines.append(f"warning: {c.name}: " + "; ".join(flagged))
        # a JSBSim source's own lines: augmentation found or removed, linearisation cross-check
        return lines + list(getattr(getattr(self.problem, "source", None), "notes", ()))


def analyze_models(longitudinal, lateral, spec, eigen=(None, None), open_loop=(None, None)):
    """Identify and grade the modes of a (longitudinal, lateral) pair; either may be None.

    ``eigen`` may carry each model's decomposition already computed (see
    :func:`fcs_design.qualities.modes.eigen_decompositions`). For closed loops,
    ``open_loop`` carries each model's matrix with every gain zero (same states), so
    that the modes are followed along the root locus from the open loop.
    """
    lon_modes = None if longitudinal is None else \
        identify_longitudinal(longitudinal.A, longitudinal.states, eigen[0], open_loop[0])
    lat_modes = None if lateral is None else \
        identify_lateral(lateral.A, lateral.states, eigen[1], open_loop[1])
    n_alpha = None if longitudinal is None else longitudinal.n_alpha_g_per_rad
    grade = grade_condition(lon_modes, lat_modes, n_alpha, spec, (longitudinal, lateral))
    return ModalAnalysis(longitudinal, lateral, lon_modes, lat_modes, grade)


def analyze_problem(problem):
    """Open-loop analysis of every condition of a problem.

    Examples
    --------
    >>> from fcs_design.io.problem import load_problem
    >>> result = analyze_problem(load_problem("problems/seed_fighter.yaml"))
    >>> c1 = result.conditions[0].open_loop
    >>> sp = c1.longitudinal_modes.short_period
    >>> round(sp.damping_ratio, 4), round(sp.natural_frequency_radps, 4)
    (0.3039, 3.2338)
    >>> round(c1.longitudinal.n_alpha_g_per_rad, 2), round(c1.lateral_modes.dutch_roll.damping_ratio, 4)
    (26.52, 0.071)
    """
    out = []
    for cspec in problem.conditions:
        lon, lat, approx, extrapolation, notes = build_models(problem, cspec)
        out.append(ConditionAnalysis(cspec, extrapolation, approx,
                                     analyze_models(lon, lat, problem.flying_qualities), notes))
    return ProblemAnalysis(problem, tuple(out))
