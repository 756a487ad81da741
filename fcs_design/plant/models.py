"""The linear models of one flight condition: from the user's matrices or from the aircraft's tables.

The physics of the models is :mod:`fcs_design.plant.linear_model`'s; this module picks
the source per axis, looks the tables up under the problem's extrapolation policy and
refuses a condition the models cannot describe (a trim beyond what a wing can lift, a
lift slope lost to extrapolation), naming the field.
"""

from __future__ import annotations

from fcs_design.errors import InputError
from fcs_design.plant.linear_model import ApproximateModes, LinearModel, lateral_model, longitudinal_model

__all__ = ["build_models", "CL_TRIM_MAX"]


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
