"""The linear-quadratic regulator designer: Bryson's weights, the full-state gain, the laws' gain.

The textbook's chapter 3 (LQR/LQG/LTR, §3.5 "the stability margins of the LQR") as a
designer beside pole matching. Per condition and axis, on the augmented open loop
ẋ = A x + B u of :mod:`fcs_design.laws.closed_loop` (airframe, actuators, filters):

1. weights by Bryson's rule, Q_ii = 1/x_i,max², R_jj = ρ/u_j,max². The surface maxima
   u_max are the position limits of the problem's actuators (``loop.actuators``) where
   it declares them, else :data:`SURFACE_MAX_DEFAULT_DEG`; the state maxima are
   :data:`STATE_MAX_DEFAULTS` (a fighter's tolerable perturbations, chosen here, not a
   specification's numbers). Every one is a setting of ``design.lqr:``. The elements'
   own states (actuator deflection, washout, sensor) carry no weight: the deflection is
   weighted through R.
2. the full-state gain K = R⁻¹BᵀP, P from ``scipy.linalg.solve_continuous_are``
   (u = −K x). It is not exportable (it feeds back every state, the elements' included);
   it is reported, with its guaranteed margins checked (below).
3. the gain restricted to the laws the problem declares (output-feedback LQR): each law
   ``surface += K_g y_g`` is one free entry, y_g = c_gᵀ x the law's measured row.
   J(k) = tr(P X₀) with the closed loop A + B F(k), F = Σ K_g e_s c_gᵀ, and X₀ =
   diag(x_max²) (each airframe state starting at its maximum, the elements at rest) is
   minimised on the Levine–Athans conditions: with P and S (A_cl S + S A_clᵀ + X₀ = 0)
   of the current gain, ∂J/∂k_g = 2 [(Bᵀ P + R F) S]_(s_g) · c_g; Newton steps on J
   (Moerder & Calise's step where the Hessian is not positive definite), halved until
   the loop stays stable and J falls (:func:`structured_lqr`). From a stabilising start
   this converges to a stationary point; with every state measured the stationary point
   is the full-state gain.

Guaranteed margins (Safonov & Athans 1977; the textbook's §3.5): with R diagonal the
full-state loop broken at any one surface, the others closed, has |1 + L(jω)| ≥ 1 at
every frequency, so an upward gain margin of infinity, a gain reduction to 1/2 (−6 dB)
and ±60° of phase. :func:`guaranteed_margins` checks them with the toolkit's margins
routine (:func:`fcs_design.qualities.margins.loop_margins`) and on a frequency grid.
They do not carry over to the laws' gain: its margins are the independent check's.

What it poses: none of the Level 1 requirements (modes, CAP, time constants) and no
gain limits; the check grades them all, and the report lists them as not posed.
"""

from __future__ import annotations

import math
import time

import numpy as np

from fcs_design.design.designer import DesignResult
from fcs_design.laws.registry import LAWS, LOOPS

__all__ = ["STATE_MAX_DEFAULTS", "SURFACE_MAX_DEFAULT_DEG", "LQR_SETTINGS", "bryson_weights", "full_state_lqr",
           "structured_lqr", "guaranteed_margins", "law_inputs", "axis_problem", "LQR"]

# Bryson's maxima of the airframe states (canonical names; angles in deg, rates in deg/s, u in m/s)
# 0: not weighted (and not excited in X₀). Speed and pitch attitude are left out by default:
# the lightly damped phugoid then dominates J, and a pitch damper's q feedback, which can
# barely move it, is driven without bound (measured on the seed: J(K_q) falls to K_q → ∞).
STATE_MAX_DEFAULTS = {"u": 0.0, "alpha": 5.0, "q": 10.0, "theta": 0.0,
                      "beta": 3.0, "phi": 30.0, "p": 30.0, "r": 10.0}
SURFACE_MAX_DEFAULT_DEG = 20.0
_SETTING_UNIT = {"u": "mps", "alpha": "deg", "q": "degps", "theta": "deg",
                 "beta": "deg", "phi": "deg", "p": "degps", "r": "degps"}

# design.lqr: {...}: the state maxima, the surface maxima where no actuator limit is
# declared, the control weight's scale ρ, and the iteration limit of the laws' gain
LQR_SETTINGS = {**{f"{s}_max_{u}": (STATE_MAX_DEFAULTS[s], 0.0, 1e6) for s, u in _SETTING_UNIT.items()},
                "surface_max_deg": (SURFACE_MAX_DEFAULT_DEG, 1e-3, 90.0),
                "control_weight": (1.0, 1e-8, 1e8),
                "max_iter": (200, 1, 100000)}


def _state_max(state, settings):
    """x_max of an airframe state in SI (rad, rad/s, m/s); None for an element state."""
    if state not in _SETTING_UNIT:
        return None
    value = float(settings.get(f"{state}_max_{_SETTING_UNIT[state]}", STATE_MAX_DEFAULTS[state]))
    if value == 0.0:
        return None
    return value if state == "u" else math.radians(value)


def bryson_weights(states, surfaces, settings=None, surface_limits_rad=None):
    """(Q, R, X₀, maxima) by Bryson's rule for a loop's states and surfaces.

    Element states and states whose maximum is 0 carry no weight and start at rest.

    Examples
    --------
    >>> Q, R, X0, used = bryson_weights(("alpha", "q", "actuator_elevator"), ("elevator",), {}, {"elevator": 0.25})
    >>> [round(float(x), 12) for x in (Q[0, 0] * math.radians(5.0) ** 2, Q[2, 2], R[0, 0] * 0.25 ** 2)]
    [1.0, 0.0, 1.0]
    """
    settings = settings or {}
    limits = dict(surface_limits_rad or {})
    x_max = [_state_max(s, settings) for s in states]
    u_max = [limits.get(s, math.radians(float(settings.get("surface_max_deg", SURFACE_MAX_DEFAULT_DEG))))
             for s in surfaces]
    rho = float(settings.get("control_weight", 1.0))
    Q = np.diag([0.0 if m is None else 1.0 / m ** 2 for m in x_max])
    R = np.diag([rho / m ** 2 for m in u_max])
    X0 = np.diag([0.0 if m is None else m ** 2 for m in x_max])
    used = {**{s: m for s, m in zip(states, x_max) if m is not None}, **dict(zip(surfaces, u_max))}
    return Q, R, X0, used


def full_state_lqr(A, B, Q, R):
    """(K, P): the LQR gain u = −K x and the Riccati solution (``scipy.linalg.solve_continuous_are``)."""
    from scipy.linalg import solve_continuous_are

    P = solve_continuous_are(A, B, Q, R)
    return np.linalg.solve(R, B.T @ P), P


def _feedback(k, structure, m, n):
    F = np.zeros((m, n))
    for value, (s, row) in zip(k, structure):
        F[s] += value * row
    return F


def _lyapunov_pair(Acl, W, X0):
    """P (Aclᵀ P + P Acl + W = 0) and S (Acl S + S Aclᵀ + X₀ = 0), by one Kronecker LU.

    For the loops here (n ≤ 10) this is several times faster than two Schur solves;
    both use the same n² × n² operator, transposed.
    """
    from scipy.linalg import lu_factor, lu_solve

    n = Acl.shape[0]
    eye = np.eye(n)
    op = np.kron(eye, Acl) + np.kron(Acl, eye)        # vec(Acl S + S Aclᵀ) = op vec(S) (column-major)
    lu = lu_factor(op)
    S = lu_solve(lu, -X0.reshape(-1, order="F")).reshape((n, n), order="F")
    P = lu_solve(lu, -W.reshape(-1, order="F"), trans=1).reshape((n, n), order="F")
    return 0.5 * (P + P.T), 0.5 * (S + S.T)


def _cost(A, B, Q, R, X0, F):
    """(J, P, S) of u = F x, or None where the closed loop is not stable."""
    Acl = A + B @ F
    if np.max(np.linalg.eigvals(Acl).real) >= 0.0:
        return None
    P, S = _lyapunov_pair(Acl, Q + F.T @ R @ F, X0)
    return float(np.trace(P @ X0)), P, S


def structured_lqr(A, B, Q, R, X0, structure, k0, max_iter=200, tol=1e-7):
    """The output-feedback LQR gain of a law structure (the Levine–Athans conditions, by Newton steps).

    Parameters
    ----------
    A, B : numpy.ndarray
        ẋ = A x + B u.
    Q, R, X0 : numpy.ndarray
        State and control weights; the initial-state covariance of J = tr(P X₀).
    structure : sequence of (surface index, row)
        Each free gain k_g adds k_g row·x to that surface's command (u = +F(k) x).
    k0 : array-like
        A stabilising start.

    The gradient is the Levine–Athans one, ∂J/∂k_g = 2 [(Bᵀ P + R F) S]_(s_g) · c_g; its
    zero for P and S frozen (the Moerder–Calise step) overshoots into instability on the
    seed's loops and then crawls (measured: 200 iterations, not converged, on C1's
    lateral loop), so the step taken is Newton's on J, the Hessian by differences of the
    exact gradient, falling back to the Moerder–Calise step where that Hessian is not
    positive definite; either is halved until the loop stays stable and J falls (Armijo).
    Converged when the largest |∂J/∂k| is below ``tol`` (1 + |J|) / (1 + |k|).

    Returns
    -------
    dict with ``gains`` (array), ``cost``, ``iterations``, ``converged``, ``gradient``
    (the largest |∂J/∂k| at the end) and ``stable``.
    """
    n, m = B.shape
    k = np.asarray(k0, dtype=float).copy()
    now = _gradient(A, B, Q, R, X0, structure, k)
    if now is None:
        return {"gains": k, "cost": math.inf, "iterations": 0, "converged": False, "gradient": math.inf,
                "stable": False}
    J, grad, mc = now
    for it in range(max_iter + 1):
        if np.max(np.abs(grad), initial=0.0) <= tol * (1.0 + abs(J)) / (1.0 + np.max(np.abs(k), initial=0.0)):
            return {"gains": k, "cost": J, "iterations": it, "converged": True,
                    "gradient": float(np.max(np.abs(grad), initial=0.0)), "stable": True}
        if it == max_iter:
            break
        step = _newton_step(A, B, Q, R, X0, structure, k, grad)
        if step is None or grad @ step >= 0.0:
            step = mc
        alpha, accepted = 1.0, None
        while alpha > 1e-12:
            trial = _gradient(A, B, Q, R, X0, structure, k + alpha * step)
            if trial is not None and trial[0] <= J + 1e-4 * alpha * (grad @ step):
                accepted = trial
                break
            alpha *= 0.5
        if accepted is None:
            break
        k = k + alpha * step
        J, grad, mc = accepted
    return {"gains": k, "cost": J, "iterations": it, "converged": False,
            "gradient": float(np.max(np.abs(grad), initial=0.0)), "stable": True}


def _gradient(A, B, Q, R, X0, structure, k):
    """(J, ∂J/∂k, the Moerder–Calise step) at gains k, or None where the loop is unstable."""
    n, m = B.shape
    F = _feedback(k, structure, m, n)
    now = _cost(A, B, Q, R, X0, F)
    if now is None:
        return None
    J, P, S = now
    G = (B.T @ P + R @ F) @ S                     # ½ ∂J/∂F
    grad = 2.0 * np.array([G[s] @ row for s, row in structure])
    PBS = B.T @ P @ S
    b = np.array([PBS[s] @ row for s, row in structure])
    M = np.array([[R[sg, sh] * (rh @ S @ rg) for sh, rh in structure] for sg, rg in structure])
    mc = np.linalg.lstsq(M, -b, rcond=None)[0] - k if len(k) else k
    return J, grad, mc


def _newton_step(A, B, Q, R, X0, structure, k, grad):
    """−H⁻¹ ∇J with H by central differences of the exact gradient; None if H is not positive definite."""
    p = len(k)
    if p == 0:
        return None
    H = np.zeros((p, p))
    for i in range(p):
        h = 1e-6 * (1.0 + abs(k[i]))
        up = _gradient(A, B, Q, R, X0, structure, k + h * np.eye(p)[i])
        down = _gradient(A, B, Q, R, X0, structure, k - h * np.eye(p)[i])
        if up is None or down is None:
            return None
        H[:, i] = (up[1] - down[1]) / (2.0 * h)
    H = 0.5 * (H + H.T)
    try:
        np.linalg.cholesky(H)
    except np.linalg.LinAlgError:
        return None
    return -np.linalg.solve(H, grad)


def _project(F, structure, m):
    """The law gains closest (least squares, surface by surface) to a full-state feedback F."""
    k = np.zeros(len(structure))
    for s in range(m):
        idx = [i for i, (si, _) in enumerate(structure) if si == s]
        if idx:
            rows = np.array([structure[i][1] for i in idx])
            k[idx] = np.linalg.lstsq(rows.T, F[s], rcond=None)[0]
    return k


def guaranteed_margins(A, B, F, surfaces, tolerance=1e-6):
    """The full-state loop's margins at each surface, the others closed, against the LQR's guarantees.

    ``F`` is the feedback u = F x (F = −K). Returns {surface: {...}} with the margins
    routine's gain margins (python-control's, the upward one: None is infinite, and the
    reduction one), phase margin, the least |1 + L(jω)| on a grid
    (10⁻³ to 10^3.5 rad/s) and ``guaranteed``: infinite upward gain margin, a reduction
    to 1/2 or below tolerated, ≥ 60° of phase, |1 + L| ≥ 1.
    """
    from fcs_design.qualities.margins import loop_margins

    loop_of = {surface: loop for loop, (_, surface) in LOOPS.items()}
    out = {}
    w = np.logspace(-3, 3.5, 600)
    n = A.shape[0]
    for j, surface in enumerate(surfaces):
        others = A + sum((np.outer(B[:, i], F[i]) for i in range(len(surfaces)) if i != j), np.zeros_like(A))
        b, c = B[:, [j]], -F[[j]]
        lm = loop_margins(others, b, c, loop_of.get(surface, surface), surface, 0.0, min_frequency_radps=0.0)
        L = np.array([(c @ np.linalg.solve(1j * x * np.eye(n) - others, b))[0, 0] for x in w])
        least = float(np.min(np.abs(1.0 + L)))
        pm = lm.phase_margin_deg
        # the margins routine's fields (qualities.margins): the upward margin is gain_increase_margin_db,
        # gain_margin_db python-control's (the crossover nearest 0 dB, which may be a reduction),
        # the phase margin signed as python-control gives it
        ok = (lm.gain_increase_margin_db is None and (lm.gain_reduction_margin_db is None
                                                       or lm.gain_reduction_margin_db <= -20 * math.log10(2) + tolerance)
              and (pm is None or abs(pm) >= 60.0 - tolerance) and least >= 1.0 - tolerance)
        out[surface] = {"gain_margin_db": lm.gain_margin_db, "gain_increase_margin_db": lm.gain_increase_margin_db,
                        "gain_reduction_margin_db": lm.gain_reduction_margin_db,
                        "phase_margin_deg": pm, "least_return_difference": least, "guaranteed": bool(ok)}
    return out


def law_inputs(loop):
    """(surfaces, B): the surfaces the loop's laws drive, in the model's order, and their columns.

    A surface no law drives (the aileron of a yaw-damper-only problem) is no input of the
    design: the full-state gain may not use it either.
    """
    driven = {LAWS[g].surface for g in loop.gains}
    surfaces = tuple(s for s in loop.surfaces if s in driven)
    return surfaces, np.column_stack([loop.command[s] for s in surfaces])


def axis_problem(loop, settings, surface_limits_rad):
    """(A, B, Q, R, X₀, structure, maxima, surfaces) of one condition's loop of one axis."""
    surfaces, B = law_inputs(loop)
    Q, R, X0, used = bryson_weights(loop.states, surfaces, settings, surface_limits_rad)
    structure = [(surfaces.index(LAWS[g].surface), np.asarray(loop.signal[g], dtype=float)) for g in loop.gains]
    return loop.A, B, Q, R, X0, structure, used, surfaces


def _stabilising_start(A, B, Q, R, X0, structure, F_full):
    """The first of: the full-state gain projected on the laws, scaled, or no feedback, that is stable."""
    n, m = B.shape
    projected = _project(F_full, structure, m)
    for k in (projected, 0.5 * projected, 2.0 * projected, np.zeros(len(structure))):
        if _cost(A, B, Q, R, X0, _feedback(k, structure, m, n)) is not None:
            return k
    return None


def _not_posed(targets):
    return [name for name, r in targets.requirements.items() if r.target(targets) is not None]


class LQR:
    """The LQR designer: per condition and axis, Bryson's weights, the full-state gain and the laws' gain."""

    name = "lqr"

    def __init__(self):
        self._last = None       # (plants, config, result): the relaxed call of the same problem reuses it

    def design(self, plants, targets, config, relaxed=False, fallback=False):
        import dataclasses

        # nothing to relax (no bound is posed): the pipeline's relaxed call gets the same gains
        if self._last is not None and self._last[0] is plants and self._last[1] == config.structure_key():
            return dataclasses.replace(self._last[2], relaxed=relaxed)
        result = self._design(plants, targets, config, relaxed)
        self._last = (plants, config.structure_key(), result)
        return result

    def _design(self, plants, targets, config, relaxed):
        t0 = time.perf_counter()
        settings = dict(config.designer_settings)
        limits = dict(plants.surface_limits_rad)
        gains = {g: np.zeros(plants.size) for g in config.gains}
        conditions, success, iterations = [], True, 0
        for i, name in enumerate(plants.names):
            record = {"condition": name}
            for axis in ("longitudinal", "lateral"):
                ap = plants.axis(axis)
                if ap is None:
                    continue
                loop = ap.loops[i]
                A, B, Q, R, X0, structure, used, surfaces = axis_problem(loop, settings, limits)
                K, _ = full_state_lqr(A, B, Q, R)
                start = _stabilising_start(A, B, Q, R, X0, structure, -K)
                if start is None:
                    success = False
                    result = {"gains": np.zeros(len(structure)), "converged": False, "iterations": 0,
                              "cost": math.inf, "gradient": math.inf, "stable": False}
                else:
                    result = structured_lqr(A, B, Q, R, X0, structure, start, int(settings.get("max_iter", 200)))
                success = success and result["converged"]
                iterations += result["iterations"]
                for g, value in zip(loop.gains, result["gains"]):
                    gains[g][i] = value
                full_cost = float(np.trace(_cost(A, B, Q, R, X0, -K)[1] @ X0))
                record[axis] = {
                    "maxima_si": {k: float(v) for k, v in used.items()},
                    "full_state_gain": {"states": list(loop.states), "surfaces": list(surfaces),
                                        "K": (-K).tolist(), "norm": float(np.linalg.norm(K))},
                    "guaranteed_margins": guaranteed_margins(A, B, -K, surfaces),
                    "laws": {"converged": result["converged"], "iterations": result["iterations"],
                             "gradient": result["gradient"], "cost": result["cost"], "full_state_cost": full_cost}}
            conditions.append(record)
        solve = time.perf_counter() - t0
        summary = (f"LQR: Riccati and the laws' output-feedback iteration converged at {plants.size} conditions "
                   f"({iterations} iterations)" if success else
                   "LQR: the laws' output-feedback iteration did not converge (or found no stabilising start) "
                   "at some condition")
        report = {"name": "scipy solve_continuous_are + Levine-Athans/Moerder-Calise",
                  "status": "converged" if success else "not converged", "iterations": iterations,
                  "poses": ["an LQR cost (Bryson's weights) on the laws the problem declares"],
                  "not_posed": _not_posed(targets), "conditions": conditions}
        return DesignResult(self.name, config.schedule, config.objective, relaxed,
                            {g: v for g, v in gains.items()}, {}, 1.0, success, summary, 0.0, solve, (), report)
