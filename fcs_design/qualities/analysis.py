"""Open-loop analysis of a problem: models, modes and grades at every condition."""

from __future__ import annotations

from dataclasses import dataclass

from fcs_design.errors import InputError
from fcs_design.qualities.criteria import grade_condition
from fcs_design.plant.linear_model import ApproximateModes, LinearModel, lateral_model, longitudinal_model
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


def build_models(problem, cspec):
    """Linear models of one condition, from the user's matrices or from the tables.

    Returns
    -------
    (longitudinal, lateral, approximations, extrapolations, notes)

    Raises
    ------
    InputError
        When the extrapolation policy is ``error`` and the condition lies outside a table.
    """
    models, extrapolations, notes = {}, [], []
    approx = {}
    aircraft = problem.aircraft
    for axis, build in (("longitudinal", longitudinal_model), ("lateral", lateral_model)):
        user = cspec.state_space.get(axis)
        if user is not None:
            m = user.model
            B = m.B if m.B is not None else m.A[:, :0]
            models[axis] = LinearModel(axis, m.states, m.inputs, m.A, B, user.n_alpha_g_per_rad, "state_space",
                                       user.n_alpha_basis)
            continue
        table = None if aircraft is None else getattr(aircraft, f"{axis}_table")
        if table is None:
            models[axis] = None
            notes.append(f"no {axis} model: neither a {axis} table nor a state_space block")
            continue
        _check_trim(aircraft, cspec, problem.path)
        try:
            lookup = table.lookup(cspec.condition.altitude_m, cspec.condition.mach, problem.extrapolation)
        except ValueError as exc:
            raise InputError(str(exc), file=problem.path, field=cspec.field_path) from None
        extrapolations.append(lookup.extrapolation)
        models[axis], a = build(aircraft, cspec.condition, lookup.values,
                                getattr(problem, "linear_model", "standard"))
        if axis == "longitudinal":
            _check_lift_slope(models[axis], lookup, table, cspec, problem.path)
        approx.update({k: v for k, v in a.__dict__.items() if v is not None})
    return models["longitudinal"], models["lateral"], ApproximateModes(**approx), tuple(extrapolations), tuple(notes)


# Straight and level at α0 = 0 needs CL = W/(q̄S); no wing trims above about 3 (flaps
# and slats included), so a condition asking for more is not one the models describe.
CL_TRIM_MAX = 3.0


def _where(cspec):
    c = cspec.condition
    return f"at {c.altitude_m:g} m, Mach {c.mach:g}"


def _check_trim(aircraft, cspec, path):
    c = cspec.condition
    cl = aircraft.mass_kg * c.gravity_mps2 / (c.dynamic_pressure_pa * aircraft.wing_area_m2)
    if cl > CL_TRIM_MAX:
        raise InputError(f"{_where(cspec)} straight and level flight needs a lift coefficient W/(q̄S) = {cl:.3g}, "
                         f"expected <= {CL_TRIM_MAX:g} (what a wing can trim): fly faster or lower",
                         file=path, field=f"{cspec.field_path}.mach")


def _check_lift_slope(model, lookup, table, cspec, path):
    """The models need a positive lift-curve slope (n/α > 0 for CAP); extrapolation can lose it."""
    n_alpha = model.n_alpha_g_per_rad
    cl_alpha = lookup.values["CL_alpha"]
    if cl_alpha > 0 and (n_alpha is None or n_alpha > 0):
        return
    lo, hi = table.mach_range
    shown = "" if n_alpha is None else f" (n/alpha = {n_alpha:.4g} g/rad)"
    raise InputError(f"{_where(cspec)} the {table.kind} table gives CL_alpha = {cl_alpha:.4g} /rad{shown}, "
                     f"expected > 0; the table covers Mach {lo:g}-{hi:g} and altitude "
                     f"{table.altitudes_km[0]:g}-{table.altitudes_km[-1]:g} km "
                     f"(extrapolation: {lookup.extrapolation.policy})", file=path, field=f"{cspec.field_path}.mach")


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
