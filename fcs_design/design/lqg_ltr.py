"""LQG/LTR: a Kalman filter on the laws' measured signals, loop-transfer recovery at the plant input.

The textbook's chapter 3 (§3.3 the Kalman filter, §3.4 the separation principle, §3.6
loop-transfer recovery; Doyle & Stein 1981). Per condition and axis, on the augmented
open loop ẋ = A x + B u of :mod:`fcs_design.laws.closed_loop`:

* the regulator: the LQR full-state gain K of :mod:`fcs_design.design.lqr` (Bryson's
  weights, the problem's actuator limits);
* the measurements: y = C x, one row per law the problem declares (q; p, r washed out
  where the loop says so), the signals the exported laws read;
* the Kalman filter for process noise W = W₀ + q² B Bᵀ (the fictitious noise at the plant
  input that recovers the loop there) and measurement noise V = σ² I
  (:data:`MEASUREMENT_NOISE`, :data:`NOMINAL_PROCESS_NOISE`): Σ from the filter Riccati
  equation (``scipy.linalg.solve_continuous_are`` on the dual), L = Σ Cᵀ V⁻¹;
* the compensator (a dynamic law, y to u): x̂' = (A − B K − L C) x̂ + L y + B u_pilot,
  u = u_pilot − K x̂;
* the loop broken at the plant input, L_u(s) = K (sI − A + BK + LC)⁻¹ L · C (sI − A)⁻¹ B,
  which tends to the LQR loop K (sI − A)⁻¹ B as q → ∞ where C (sI − A)⁻¹ B is minimum
  phase with as many outputs as inputs (Doyle & Stein).

As a ``solve`` designer (:class:`LQGLTR`, ``design.designer: lqg_ltr``) the compensator
of each condition and axis is the loop-element protocol's dynamic compensator
(:class:`~fcs_design.laws.elements.state_space.StateSpace`, scheduled over the
conditions): the laws' static gains are zero, the compensator reads their measured
signals and adds its command to their surfaces; the independent check, the margins
(the recovered loop broken at each surface), the responses and the exports close it.
What is exported is realisable: the Kalman filter of a loop-transfer recovery has poles
far beyond any simulation's frame rate (10⁶ rad/s on the seed at q = 100), so the
compensator's modes faster than ``max_pole_radps`` (default 100 rad/s, a tenth of the
1 kHz at which ``fly`` flies JSBSim) are residualised (their states held at their quasi-
steady value: a feedthrough D instead, the DC gain kept; :func:`residualise`). The
reduced compensator is the one checked and exported; the full-order one's LTR
convergence is tested separately (:func:`loop_at_input`).

The estimator is told the pilot's surface commands (its known input: x̂' = A x̂ +
B u_total + L (y − C x̂), u_total = u_pilot − K x̂; Stevens & Lewis, the LQG tracker;
Skogestad & Postlethwaite on observer-based compensators): the exported element reads
them (``StateSpace.pilot``, its Bp rows and, after residualisation, a feedthrough Dp),
the estimation error is not excited by the pilot and the response to the pilot is the
LQR loop's at any recovery gain. ``design.lqg_ltr: {pilot_to_estimator: false}`` keeps
the element on the measured signals alone (the design before this fix): the pilot's
command is then an input disturbance, which the recovered loop rejects as the LQR loop
does (the two agree as q grows; measured on the seed at q = 100 within 2e-5).

:func:`design_problem` and :func:`check_compensators` build the full-order compensator's
closed loop themselves (the separation principle's check, the recovery study).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from fcs_design.design import lqr
from fcs_design.laws.registry import LAWS, LOOPS

__all__ = ["MEASUREMENT_NOISE", "NOMINAL_PROCESS_NOISE", "Compensator", "kalman_gain", "design_compensator",
           "loop_at_input", "lqr_loop", "closed_loop", "recovered_margins", "grade", "check_compensators",
           "design_problem", "robustness", "residualise", "LQG_SETTINGS", "LQGLTR"]

MEASUREMENT_NOISE = np.radians(0.1)     # σ of every measured signal [rad or rad/s]
NOMINAL_PROCESS_NOISE = 1e-8            # W₀ = this × I: keeps the filter Riccati equation well posed at q = 0


@dataclass(frozen=True)
class Compensator:
    """x̂' = A x̂ + B y + B_pilot u_pilot, u = C x̂ + u_pilot (inputs: the laws' measured signals)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    B_pilot: np.ndarray
    regulator: np.ndarray        # K (u = −K x)
    filter: np.ndarray           # L
    measured: tuple              # the laws' gains whose signals it reads
    recovery: float              # q

    @property
    def order(self):
        return self.A.shape[0]


def kalman_gain(A, C, W, V):
    """L = Σ Cᵀ V⁻¹ with Σ the filter Riccati solution (A Σ + Σ Aᵀ − Σ Cᵀ V⁻¹ C Σ + W = 0)."""
    from scipy.linalg import solve_continuous_are

    S = solve_continuous_are(A.T, C.T, W, V)
    return S @ C.T @ np.linalg.inv(V)


def measurements(loop):
    """(C, gains): the rows of the signals the laws of ``loop`` read."""
    return np.array([loop.signal[g] for g in loop.gains], dtype=float), tuple(loop.gains)


def design_compensator(loop, recovery, settings=None, surface_limits_rad=None, noise=MEASUREMENT_NOISE):
    """The LQG/LTR compensator of one condition's loop of one axis, recovery gain q."""
    A, B, Q, R, _, _, _, _ = lqr.axis_problem(loop, settings or {}, surface_limits_rad or {})
    return compensator(A, B, *measurements(loop), Q, R, recovery, loop.input_matrix(), noise)


def compensator(A, B, C, measured, Q, R, recovery, pilot=None, noise=MEASUREMENT_NOISE):
    """The compensator of ẋ = A x + B u (u: the surfaces the laws drive), y = C x.

    ``pilot`` (default B): the columns of every surface the pilot commands; the observer
    is told those commands.
    """
    K, _ = lqr.full_state_lqr(A, B, Q, R)
    n = A.shape[0]
    W = NOMINAL_PROCESS_NOISE * np.eye(n) + recovery ** 2 * B @ B.T
    V = noise ** 2 * np.eye(C.shape[0])
    L = kalman_gain(A, C, W, V)
    pilot = B if pilot is None else pilot
    return Compensator(A - B @ K - L @ C, L, -K, np.array(pilot, dtype=float), K, L, tuple(measured),
                       float(recovery))


def _frf(A, B, C, w):
    n = A.shape[0]
    return np.array([C @ np.linalg.solve(1j * x * np.eye(n) - A, B) for x in w])


def loop_at_input(A, B, C, comp, w):
    """L_u(jω) (frequencies, inputs, inputs): the compensator times the plant, broken at the plant input."""
    G = _frf(A, B, C, w)
    Kc = _frf(comp.A, comp.B, comp.C, w)        # y → u (u = C x̂): the loop is −Kc G
    return -np.einsum("fij,fjk->fik", Kc, G)


def lqr_loop(A, B, K, w):
    """K (jωI − A)⁻¹ B: the full-state LQR loop at the plant input."""
    return _frf(A, B, K, w)


def closed_loop(A, B, C, comp):
    """(A_cl, B_cl): plant and compensator, states [x, x̂], inputs the pilot's surface commands.

    ``B``: the columns of the surfaces the compensator drives; the pilot's inputs are
    ``comp.B_pilot`` (the plant's and the observer's alike).
    """
    A_cl = np.block([[A, B @ comp.C], [comp.B @ C, comp.A]])
    B_cl = np.vstack([comp.B_pilot, comp.B_pilot])
    return A_cl, B_cl


def recovered_margins(A, B, C, comp, surfaces):
    """Loop-at-a-time margins at the plant input of the recovered loop (the others closed)."""
    from fcs_design.qualities.margins import loop_margins

    n, k, m = A.shape[0], comp.order, B.shape[1]
    A_cl, _ = closed_loop(A, B, C, comp)
    loop_of = {surface: loop for loop, (_, surface) in LOOPS.items()}
    out = {}
    for j, surface in enumerate(surfaces):
        # break surface j: the plant sees the compensator's u_j no more; the loop's output is −u_j
        A_open = A_cl.copy()
        A_open[:n, n:] -= np.outer(B[:, j], comp.C[j])
        b = np.concatenate([B[:, j], np.zeros(k)]).reshape(-1, 1)
        c = -np.concatenate([np.zeros(n), comp.C[j]]).reshape(1, -1)
        out[surface] = loop_margins(A_open, b, c, loop_of.get(surface, surface), surface, 0.0)
    return out


def grade(model, loop, comp, spec):
    """The compensator loop graded as the independent check grades the laws' loops.

    The closed loop's modes are identified along the root locus from the open loop
    (the airframe, its elements and the compensator's own poles) by participation in the
    airframe states, and graded by the same criteria and verdict
    (:func:`fcs_design.design.verify._verdict`).
    """
    from fcs_design.qualities.analysis import analyze_models

    A_cl, B_cl = closed_loop(loop.A, lqr.law_inputs(loop)[1], measurements(loop)[0], comp)
    k = comp.order
    A0 = np.zeros_like(A_cl)
    A0[:loop.A.shape[0], :loop.A.shape[0]] = loop.A
    A0[loop.A.shape[0]:, loop.A.shape[0]:] = comp.A
    states = tuple(loop.states) + tuple(f"lqg_{i}" for i in range(k))
    closed = dataclasses.replace(model, states=states, A=A_cl, B=B_cl)
    return closed, A0


def check_compensators(name, models, comps, gains, spec, elements):
    """The criteria's verdict (a ConditionCheck) on airframe ``models`` (lon, lat) flying ``comps``.

    The loops are built from the models as the laws' check builds them (the same
    elements, the laws' measured rows), the compensators closed around them.
    """
    from fcs_design.design.verify import _verdict
    from fcs_design.laws.closed_loop import build
    from fcs_design.qualities.analysis import analyze_models

    closed, opened = {}, {}
    for axis, model in zip(("longitudinal", "lateral"), models):
        own = tuple(g for g in gains if LAWS[g].axis == axis)
        if model is None or axis not in comps or not own:
            closed[axis], opened[axis] = model, None
            continue
        loop = build(model, own, elements)
        closed[axis], opened[axis] = grade(model, loop, comps[axis], spec)
    modal = analyze_models(closed["longitudinal"], closed["lateral"], spec,
                           open_loop=(opened["longitudinal"], opened["lateral"]))
    return _verdict(name, modal, {}, spec)


def design_problem(problem, recovery=100.0, analysis=None):
    """LQG/LTR for every condition of a problem: compensators, recovered margins, the criteria's verdict.

    Returns a list of dicts, one per condition: ``name``, ``compensators`` {axis:
    Compensator}, ``margins`` {surface: LoopMargins}, ``check`` (a ConditionCheck).
    """
    from fcs_design.design.run import build_plants, modelled_axes_only
    from fcs_design.qualities.analysis import analyze_problem

    analysis = analysis or analyze_problem(problem)
    config = modelled_axes_only(problem.design, analysis)
    plants = build_plants(analysis, config)
    limits = dict(plants.surface_limits_rad)
    settings = dict(config.designer_settings) if config.designer == "lqr" else {}
    out = []
    for i, c in enumerate(analysis.conditions):
        comps, margins = {}, {}
        for axis in ("longitudinal", "lateral"):
            ap = plants.axis(axis)
            if ap is None:
                continue
            loop = ap.loops[i]
            comps[axis] = comp = design_compensator(loop, recovery, settings, limits)
            surfaces, B = lqr.law_inputs(loop)
            margins.update(recovered_margins(loop.A, B, measurements(loop)[0], comp, surfaces))
        models = (c.open_loop.longitudinal, c.open_loop.lateral)
        out.append({"name": c.name, "compensators": comps, "margins": margins,
                    "check": check_compensators(c.name, models, comps, config.gains, problem.flying_qualities,
                                                problem.loop)})
    return out


def robustness(problem, designed, spec):
    """Fraction of perturbed plants (:mod:`fcs_design.plant.perturbation`) on which the nominal
    compensators stay Level 1, per condition: {name: (fraction, worst failures)}."""
    from fcs_design.plant.models import build_models
    from fcs_design.plant.perturbation import _require_tables, perturbation_factors, perturbed_problem

    for cspec in problem.conditions:
        _require_tables(problem, cspec)        # InputError for a condition's own state space
    factors = perturbation_factors(spec)
    problems = [perturbed_problem(problem, dict(zip(spec.derivatives, map(float, row)))) for row in factors]
    gains = problem.design.gains
    out = {}
    for cspec, d in zip(problem.conditions, designed):
        checks = []
        for p in problems:
            lon, lat, *_ = build_models(p, cspec)
            checks.append(check_compensators(cspec.name, (lon, lat), d["compensators"], gains,
                                             problem.flying_qualities, problem.loop))
        worst = next((c for c in checks if not c.level1), None)
        out[cspec.name] = (sum(c.level1 for c in checks) / len(checks), () if worst is None else worst.failures)
    return out


# design.lqg_ltr: {...}: the LQR's weights (Bryson's maxima, control weight), the recovery
# gain q, the measurement noise σ and the fastest compensator pole kept
LQG_SETTINGS = {**{k: v for k, v in lqr.LQR_SETTINGS.items() if k != "max_iter"},
                "recovery": (100.0, 0.0, 1e8),
                "measurement_noise_deg": (float(np.degrees(MEASUREMENT_NOISE)), 1e-6, 100.0),
                "max_pole_radps": (100.0, 1.0, 1e6),
                # the estimator told the pilot's commands (true), or not (false: the design before
                # issue 21's fix, in which the recovered loop fights the pilot)
                "pilot_to_estimator": (True, False, True)}


def residualise(A, B, C, D, max_pole_radps):
    """(A, B, C, D, removed poles): the modes with |p| > ``max_pole_radps`` residualised.

    Real Schur form ordered slow first, the blocks decoupled by a Sylvester equation
    (T11 X − X T22 = −T12), then the fast states set to their quasi-steady value
    x_f = −T22⁻¹ B_f y: a feedthrough −(C1 X + C2) T22⁻¹ B2. The slow modes and the DC gain
    are exact; the fast modes' own response (their time constants below 1/max_pole) is lost.

    Examples
    --------
    >>> A = np.diag([-1.0, -1e4]); B = np.array([[1.0], [1e4]]); C = np.array([[1.0, 1.0]])
    >>> Ar, Br, Cr, Dr, removed = residualise(A, B, C, np.zeros((1, 1)), 100.0)
    >>> Ar.round(9).tolist(), Dr.round(9).tolist(), [round(float(p.real)) for p in removed]
    ([[-1.0]], [[1.0]], [-10000])
    """
    from scipy.linalg import schur, solve_sylvester

    A, B, C, D = (np.asarray(M, dtype=float) for M in (A, B, C, D))
    T, Z, k = schur(A, output="real", sort=lambda re, im: math.hypot(re, im) <= max_pole_radps)
    if k == A.shape[0]:
        return A, B, C, D, np.zeros(0, dtype=complex)
    Bz, Cz = Z.T @ B, C @ Z
    T11, T12, T22 = T[:k, :k], T[:k, k:], T[k:, k:]
    X = solve_sylvester(T11, -T22, -T12) if k else np.zeros((0, A.shape[0]))
    B1, B2, C1, C2 = Bz[:k], Bz[k:], Cz[:, :k], Cz[:, k:]
    fast = np.linalg.solve(T22, B2)
    return T11, B1 - X @ B2, C1, D - (C1 @ X + C2) @ fast, np.linalg.eigvals(T22)


def _points_axis(loop, settings, limits):
    """(inputs, outputs, (A, B, C, D), record) of one condition's reduced compensator on one axis."""
    q = float(settings.get("recovery", 100.0))
    noise = math.radians(float(settings.get("measurement_noise_deg", np.degrees(MEASUREMENT_NOISE))))
    comp = design_compensator(loop, q, settings, limits, noise)
    surfaces, B = lqr.law_inputs(loop)
    # the estimator is told the pilot's commands on the surfaces the pilot flies (its known
    # input, x̂' = A x̂ + B u_total + L (y − C x̂)) unless the problem says not to: then the
    # pilot's command is a disturbance the recovered loop rejects (the pilot is fought)
    pilot = tuple(loop.surfaces) if settings.get("pilot_to_estimator", True) else ()
    columns = [loop.surfaces.index(s) for s in pilot]
    Bin = np.hstack([comp.B, comp.B_pilot[:, columns]])
    Ar, Bi, Cr, Di, removed = residualise(comp.A, Bin, comp.C, np.zeros((comp.C.shape[0], Bin.shape[1])),
                                          float(settings.get("max_pole_radps", 100.0)))
    m = comp.B.shape[1]
    Br, Dr, Bp, Dp = Bi[:, :m], Di[:, :m], Bi[:, m:], Di[:, m:]
    record = {"full_order": comp.order, "order": int(Ar.shape[0]),
              "regulator_norm": float(np.linalg.norm(comp.regulator)),
              "kalman_gain_norm": float(np.linalg.norm(comp.filter)),
              "residualised_poles_radps": sorted(float(abs(p)) for p in removed),
              "fastest_pole_kept_radps": float(np.max(np.abs(np.linalg.eigvals(Ar)), initial=0.0))}
    return tuple(loop.gains), surfaces, pilot, (Ar, Br, Cr, Dr) + ((Bp, Dp) if pilot else ()), record


class LQGLTR:
    """The LQG/LTR designer: per condition and axis, a dynamic compensator on the laws' measured signals."""

    name = "lqg_ltr"

    def design(self, plants, targets, config, relaxed=False, fallback=False):
        import time

        from fcs_design.design.designer import DesignResult
        from fcs_design.design.lqr import _not_posed
        from fcs_design.laws.elements.state_space import StateSpace, matrices_tuple

        t0 = time.perf_counter()
        settings = dict(config.designer_settings)
        limits = dict(plants.surface_limits_rad)
        compensators, conditions = [], [{"condition": name} for name in plants.names]
        for axis in ("longitudinal", "lateral"):
            ap = plants.axis(axis)
            if ap is None:
                continue
            points, io = [], None
            for i, name in enumerate(plants.names):
                inputs, outputs, pilot, matrices, record = _points_axis(ap.loops[i], settings, limits)
                if io not in (None, (inputs, outputs, pilot)):
                    raise ValueError(f"the {axis} loops differ between conditions")
                io = (inputs, outputs, pilot)
                points.append((name,) + tuple(matrices_tuple(M) if M.size else () for M in matrices))
                conditions[i][axis] = record
            compensators.append(StateSpace(axis, io[0], io[1], tuple(points), io[2]))
        solve = time.perf_counter() - t0
        orders = ", ".join(f"{c.axis} order {c.order}" for c in compensators)
        report = {"name": "LQG/LTR (scipy solve_continuous_are: regulator and Kalman filter), fast modes residualised",
                  "status": "designed", "recovery": float(settings.get("recovery", 100.0)),
                  "poses": ["an LQR cost (Bryson's weights), recovered at the plant input by a Kalman filter on "
                            "the laws' measured signals"],
                  "not_posed": _not_posed(targets), "conditions": conditions}
        gains = {g: np.zeros(plants.size) for g in config.gains}
        return DesignResult(self.name, config.schedule, config.objective, relaxed, gains, {}, 1.0, True,
                            f"LQG/LTR: q = {report['recovery']:g}, a compensator per condition ({orders} "
                            "after residualising its fast modes)", 0.0, solve, (), report,
                            compensators=tuple(compensators))
