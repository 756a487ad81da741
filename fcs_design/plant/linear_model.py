"""Small-perturbation linear models from non-dimensional derivatives.

The founding report's equations (35)-(45): straight and level trim (α0 = θ0 = 0,
CL = W/(q̄S)), stability axes, with the drag polar CD = CD0 + k CL². The rudder
column of B_lat in the roll row is Clδr·I'z1 + Cnδr·I'xz1 + ξ3 b1 b12; the report's
code put Clδa there, a slip not inherited here.

Two variants (``variant=``), chosen by a problem's ``linear_model`` option:

``standard`` (default) -- the consistent model. In (41)-(42) ξ3 and ξ4 multiply
    b1 times the β̇ row, exactly as ξ2 = Cmα̇·c1/m1 does longitudinally: they carry
    the sideslip-rate derivatives, ξ3 = I'z1·Clβ̇ + I'xz1·Cnβ̇ and
    ξ4 = I'x1·Cnβ̇ + I'xz1·Clβ̇, zero unless the table gives ``Cl_betadot`` /
    ``Cn_betadot``. n/α is MIL-F-8785C's: the steady normal-load change per unit α
    for an elevator step at constant speed, (U0/g)/Tθ2 (:func:`n_alpha_constant_speed`).
``report`` -- the report's equations as printed: eq. (45) ξ3 = I'z1·Clβ,
    ξ4 = I'x1·Cnβ (fictitious β̇ derivatives equal to the static ones) and the
    textbook shortcut n/α = q̄S·CLα/W, so that every printed figure is reproduced.

States and inputs (SI, radians):

* longitudinal x = [Δu/U0, α, q, θ], u = [δe];
* lateral x = [β, φ, p, r], u = [δa, δr].

Derivatives come in per radian (:mod:`fcs_design.plant.aero_tables` converts on load).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fcs_design.states import LATERAL_STATES, LONGITUDINAL_STATES

__all__ = ["LINEAR_MODELS", "LinearModel", "ApproximateModes", "longitudinal_model", "lateral_model",
           "n_alpha_constant_speed"]

#: Model variants: the consistent one (default) and the founding report's as printed.
LINEAR_MODELS = ("standard", "report")


@dataclass(frozen=True)
class LinearModel:
    """ẋ = A x + B u for one axis at one condition.

    Attributes
    ----------
    axis : str
        ``longitudinal`` or ``lateral``.
    states, inputs : tuple of str
        Canonical state names (see :mod:`fcs_design.qualities.modes`) and input names.
    A, B : numpy.ndarray
        State and input matrices (B may have zero columns when a user model has none).
    n_alpha_g_per_rad : float or None
        Normal-load-factor sensitivity n/α [g/rad] for CAP (longitudinal only); how it
        was obtained is ``n_alpha_basis``.
    source : str
        ``tables`` or ``state_space`` (brought by the user).
    n_alpha_basis : str or None
        ``constant_speed_zero`` ((U0/g)/Tθ2, MIL-F-8785C's definition),
        ``qbar_S_CLalpha_over_W`` (the report's shortcut) or ``given`` (by the user).
    """

    axis: str
    states: tuple
    inputs: tuple
    A: np.ndarray
    B: np.ndarray
    n_alpha_g_per_rad: float | None = None
    source: str = "tables"
    n_alpha_basis: str | None = None

    def to_statespace(self):
        """The model as a :class:`control.StateSpace` (outputs: all states)."""
        import control

        n = self.A.shape[0]
        return control.ss(self.A, self.B, np.eye(n), np.zeros((n, self.B.shape[1])),
                          states=list(self.states), inputs=list(self.inputs),
                          outputs=list(self.states))


@dataclass(frozen=True)
class ApproximateModes:
    """The report's approximate mode formulas (48)-(54), for comparison with exact values."""

    short_period_frequency_radps: float | None = None   # (48)
    short_period_damping_ratio: float | None = None     # (48)
    phugoid_frequency_radps: float | None = None        # (49)
    phugoid_damping_ratio: float | None = None          # (49)
    roll_time_constant_s: float | None = None           # (51)-(52)
    dutch_roll_frequency_radps: float | None = None     # (53)
    dutch_roll_damping_ratio: float | None = None       # (53)
    spiral_eigenvalue: float | None = None              # (54)


def n_alpha_constant_speed(A, b_elevator, airspeed_mps, gravity_mps2):
    """MIL-F-8785C's n/α: (U0/g)/Tθ2 from the constant-speed (α, q) model [g/rad].

    n/α is the steady normal-load change per unit angle of attack for an elevator
    step at constant speed; MIL-F-8785C writes it (U0/g)/Tθ2, 1/Tθ2 the zero of q/δe
    of the (α, q) rows of the model: q/δe ∝ (s - a_αα) b_q + a_qα b_α, so
    1/Tθ2 = a_qα b_α / b_q - a_αα. Unlike the shortcut q̄S·CLα/W it keeps the drag
    (Czα = -CLα - CD) and the elevator's own lift (b_α).

    With b_α = 0 this is exactly the steady Δn/Δα (n = U0 q/g, q/α = -a_αα in the
    steady state); with b_α ≠ 0 the steady Δn/Δα differs slightly (26.36 against 26.52
    g/rad at the seed's C1), and (U0/g)/Tθ2 is the one for which CAP = ωsp²/(n/α)
    equals CAP's own definition, the initial pitch acceleration over the steady
    normal load. State feedback through the elevator does not move this zero, so the
    value holds for the augmented airplane too.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Longitudinal state matrix in canonical states (α at index 1, q at index 2).
    b_elevator : array_like, shape (n,)
        The elevator column of B [per rad].
    airspeed_mps, gravity_mps2 : float
        Trim airspeed U0 and gravity g.

    Returns
    -------
    float or None
        n/α [g/rad]; None when the elevator has no pitching moment (no zero) or the
        zero is not in the left half plane (n/α would not be positive).

    Examples
    --------
    The report's C1 model (its printed A_long and B_long, U0 = 256.40 m/s):

    >>> A = [[-0.0092, 0.0223, 0, -0.0382], [-0.0765, -1.0798, 1, 0],
    ...      [0.0237, -9.5021, -0.8851, 0], [0, 0, 1, 0]]
    >>> round(n_alpha_constant_speed(A, [0, -0.1565, -22.6886, 0], 256.40, 9.807), 2)
    26.52
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b_elevator, dtype=float).reshape(-1)
    a_aa, a_qa, b_a, b_q = A[1, 1], A[2, 1], b[1], b[2]
    if b_q == 0.0:
        return None
    inverse_t_theta2 = a_qa * b_a / b_q - a_aa                             # [1/s]
    value = airspeed_mps / gravity_mps2 * inverse_t_theta2
    return float(value) if math.isfinite(value) and value > 0.0 else None


def _check_variant(variant):
    if variant not in LINEAR_MODELS:
        raise ValueError(f"expected linear model one of {', '.join(LINEAR_MODELS)}, got {variant!r}")


def _common(aircraft, condition):
    qbar = condition.dynamic_pressure_pa
    speed = condition.airspeed_mps
    weight = aircraft.mass_kg * condition.gravity_mps2
    lift_coefficient = weight / (qbar * aircraft.wing_area_m2)
    mass_parameter = 2.0 * aircraft.mass_kg / (condition.density_kgpm3 * speed * aircraft.wing_area_m2)  # m1 [s]
    return qbar, speed, weight, lift_coefficient, mass_parameter


def longitudinal_model(aircraft, condition, d, variant="standard"):
    """Longitudinal model, eqs. (35)-(39).

    Parameters
    ----------
    aircraft : Aircraft
    condition : FlightCondition
    d : dict
        Derivatives per radian (``CL_alpha``, ``Cm_alpha``, ``Cm_q``, ``Cm_alphadot``,
        ``CL_de``, ``Cm_de``; optional ``CL_q``, ``CD_de``, ``CL_u``,
        ``CD_u``, ``Cm_u`` default to zero).
    variant : {"standard", "report"}, optional
        Only n/α differs: (U0/g)/Tθ2 (standard) or q̄S·CLα/W (report).

    Returns
    -------
    (LinearModel, ApproximateModes)
        The approximations fill the short-period and phugoid fields.
    """
    _check_variant(variant)
    g = lambda name: d.get(name, 0.0)  # noqa: E731  absent derivatives are zero, as in the report
    qbar, speed, weight, CL, m1 = _common(aircraft, condition)
    c1 = aircraft.mean_chord_m / (2.0 * speed)                                       # [s]
    Iy1 = aircraft.Iy_kgm2 / (qbar * aircraft.wing_area_m2 * aircraft.mean_chord_m)  # [s^2]
    CD = aircraft.drag_cd0 + aircraft.drag_k * CL**2
    CL_alpha = g("CL_alpha")
    CD_alpha = 2.0 * aircraft.drag_k * CL * CL_alpha
    theta0 = 0.0
    Cxu, Cxa, Cxq = -2.0 * CD - g("CD_u"), CL - CD_alpha, 0.0
    Cx_theta, Cz_theta = -CL * math.cos(theta0), -CL * math.sin(theta0)
    Czu, Cza, Czq = -2.0 * CL - g("CL_u"), -CL_alpha - CD, -g("CL_q")
    Cx_adot = 0.0  # CD_alphadot = 0; the report has no CL_alphadot and (36) carries none
    Cxde, Czde = -g("CD_de"), -g("CL_de")
    Cma, Cmq, Cmad, Cmu, Cmde = g("Cm_alpha"), g("Cm_q"), g("Cm_alphadot"), g("Cm_u"), g("Cm_de")
    xi1, xi2 = Cx_adot * c1 / m1, Cmad * c1 / m1
    A = np.array([
        [(Cxu + xi1 * Czu) / m1, (Cxa + xi1 * Cza) / m1, (Cxq + xi1 * (m1 + Czq * c1)) / m1, (Cx_theta + xi1 * Cz_theta) / m1],
        [Czu / m1, Cza / m1, (m1 + Czq * c1) / m1, Cz_theta / m1],
        [(Cmu + xi2 * Czu) / Iy1, (Cma + xi2 * Cza) / Iy1, (Cmq * c1 + xi2 * (m1 + Czq * c1)) / Iy1, xi2 * Cz_theta / Iy1],
        [0.0, 0.0, 1.0, 0.0],
    ])
    B = np.array([[(Cxde + xi1 * Czde) / m1], [Czde / m1], [(Cmde + xi2 * Czde) / Iy1], [0.0]])
    if variant == "report":
        n_alpha, basis = qbar * aircraft.wing_area_m2 * CL_alpha / weight, "qbar_S_CLalpha_over_W"
    else:
        n_alpha = n_alpha_constant_speed(A, B[:, 0], speed, condition.gravity_mps2)
        basis = None if n_alpha is None else "constant_speed_zero"
    sp_w2 = Cza * c1 * Cmq / (m1 * Iy1) - Cma / Iy1                        # (48)
    sp_w = math.sqrt(sp_w2) if sp_w2 > 0 else None
    sp_z = -(Cza / m1 + c1 / Iy1 * (Cmq + Cmad)) / (2.0 * sp_w) if sp_w else None
    ph_w2 = Cx_theta * Czu                                                 # (49)
    ph_w = math.sqrt(ph_w2) / m1 if ph_w2 > 0 else None
    ph_z = -Cxu / (2.0 * m1 * ph_w) if ph_w else None
    model = LinearModel("longitudinal", LONGITUDINAL_STATES, ("elevator",), A, B, n_alpha, "tables", basis)
    approx = ApproximateModes(short_period_frequency_radps=sp_w, short_period_damping_ratio=sp_z,
                              phugoid_frequency_radps=ph_w, phugoid_damping_ratio=ph_z)
    return model, approx


def lateral_model(aircraft, condition, d, variant="standard"):
    """Lateral-directional model, eqs. (40)-(44), rudder column corrected.

    Parameters
    ----------
    aircraft : Aircraft
    condition : FlightCondition
    d : dict
        Derivatives per radian (``CY_beta``, ``Cl_beta``, ``Cn_beta``, ``Cl_p``, ``Cn_p``,
        ``Cl_r``, ``Cn_r``, ``Cl_da``, ``CY_dr``, ``Cl_dr``, ``Cn_dr``; optional
        ``CY_p``, ``CY_r``, ``CY_da``, ``Cn_da``, ``Cl_betadot``, ``Cn_betadot``
        default to zero; the β̇ derivatives are per radian of β̇ b/2V).
    variant : {"standard", "report"}, optional
        ξ3, ξ4 from the β̇ derivatives (standard) or the report's eq. (45),
        ξ3 = I'z1·Clβ, ξ4 = I'x1·Cnβ (report).

    Returns
    -------
    (LinearModel, ApproximateModes)
        The approximations fill the roll, Dutch-roll and spiral fields.
    """
    _check_variant(variant)
    g = lambda name: d.get(name, 0.0)  # noqa: E731
    qbar, speed, weight, CL, m1 = _common(aircraft, condition)
    b1 = aircraft.span_m / (2.0 * speed)                                   # [s]
    qSb = qbar * aircraft.wing_area_m2 * aircraft.span_m
    Ix1, Iz1, Ixz1 = aircraft.Ix_kgm2 / qSb, aircraft.Iz_kgm2 / qSb, aircraft.Ixz_kgm2 / qSb
    det = Ix1 * Iz1 - Ixz1**2
    Ixp, Izp, Ixzp = Ix1 / det, Iz1 / det, Ixz1 / det                       # (44)
    Cyb, Clb, Cnb = g("CY_beta"), g("Cl_beta"), g("Cn_beta")
    Clp, Cnp, Clr, Cnr = g("Cl_p"), g("Cn_p"), g("Cl_r"), g("Cn_r")
    Cyp, Cyr = g("CY_p"), g("CY_r")
    Cy_phi = weight * math.cos(0.0) / (qbar * aircraft.wing_area_m2)     # (43), φ0 = 0
    if variant == "report":
        xi3, xi4 = Izp * Clb, Ixp * Cnb                                    # (45) as printed
    else:
        # The β̇ row enters through the sideslip-rate derivatives, inertia-coupled
        # like every other rolling and yawing moment.
        Clbd, Cnbd = g("Cl_betadot"), g("Cn_betadot")
        xi3, xi4 = Izp * Clbd + Ixzp * Cnbd, Ixp * Cnbd + Ixzp * Clbd
    a11, a12, a13, a14 = Cyb / m1, Cy_phi / m1, Cyp * b1 / m1, -(m1 - b1 * Cyr) / m1
    A = np.array([
        [a11, a12, a13, a14],
        [0.0, 0.0, 1.0, 0.0],
        [Clb * Izp + Cnb * Ixzp + b1 * xi3 * a11, xi3 * b1 * a12,
         b1 * (Clp * Izp + Cnp * Ixzp + xi3 * a13), b1 * (Clr * Izp + Cnr * Ixzp + xi3 * a14)],
        [Ixp * Cnb + Ixzp * Clb + b1 * xi4 * a11, xi4 * b1 * a12,
         b1 * (Cnp * Ixp + Clp * Ixzp + xi4 * a13), b1 * (Ixp * Cnr + Ixzp * Clr + xi4 * a14)],
    ])
    b11, b12 = g("CY_da") / m1, g("CY_dr") / m1
    Clda, Cnda, Cldr, Cndr = g("Cl_da"), g("Cn_da"), g("Cl_dr"), g("Cn_dr")
    B = np.array([
        [b11, b12],
        [0.0, 0.0],
        [Clda * Izp + Cnda * Ixzp + xi3 * b1 * b11, Cldr * Izp + Cndr * Ixzp + xi3 * b1 * b12],
        [Cnda * Ixp + Clda * Ixzp + xi4 * b1 * b11, Cndr * Ixp + Cldr * Ixzp + xi4 * b1 * b12],
    ])
    roll_eig = Clp * b1 / Ix1                                              # (51)
    dr_w2 = (Cyb * Cnr * b1 + Cnb * (m1 - b1 * Cyr)) / (m1 * Iz1)          # (53)
    dr_w = math.sqrt(dr_w2) if dr_w2 > 0 else None
    dr_z = -(Cyb / m1 + b1 * Cnr / Iz1) / (2.0 * dr_w) if dr_w else None
    spiral = b1 * (Cnr * Clb - Cnb * Clr) / (Iz1 * Clb) if Clb else None   # (54)
    model = LinearModel("lateral", LATERAL_STATES, ("aileron", "rudder"), A, B, None, "tables")
    approx = ApproximateModes(roll_time_constant_s=-1.0 / roll_eig if roll_eig else None,
                              dutch_roll_frequency_radps=dr_w, dutch_roll_damping_ratio=dr_z,
                              spiral_eigenvalue=spiral)
    return model, approx
