"""The autopilot examples' reference responses: θ/θc, φ/φc and β in the coordinated turn.

The textbook's pitch-attitude hold and coordinated turn close an outer loop on θ or φ;
the reference enters through the outer-loop gain (``elevator += K_theta (θ − θc)``,
``aileron += K_phi (φ − φc)``; for a dynamic compensator reading θ or φ, through its
input: it reads θ − θc). Per condition, the linear closed loop's response to a unit
step of θc or φc (zero initial state, exact discretisation, step :data:`DT_S`):

* ``final``: θ/θc (φ/φc) at the end of :data:`DURATION_S`, and the steady state
  −c A⁻¹ b where the loop has one;
* ``rise_time_s``: the first time the response reaches 90 % of its end value;
* ``overshoot``: the peak over the end value, less 1;
* in the turn, ``beta_peak_per_phi``: the largest |β| per unit φc over the response
  (turn coordination drives it to zero) and ``beta_end_per_phi``.

No MIL-F-8785C requirement grades these (the specification grades the modes, which the
same check grades for these loops as for any); they are reported and compared, not
gated. Time responses of the laws' own commands and the pilot's stick are
:mod:`fcs_design.qualities.time_response`'s.
"""

from __future__ import annotations

import numpy as np

__all__ = ["OUTER_LOOPS", "DT_S", "DURATION_S", "reference_column", "step_response", "tracking"]

# outer-loop gain -> (axis, tracked state, surface)
OUTER_LOOPS = {"K_theta": ("longitudinal", "theta", "elevator"), "K_phi": ("lateral", "phi", "aileron")}
DT_S = 0.01
DURATION_S = 20.0


def reference_column(loop, gains, law, compensator=None):
    """b with ẋ = A_cl x + b r: how the reference r of ``law``'s signal enters the closed loop.

    Every path reading the law's measured signal y reads y − r instead: the law's gain
    into its surface and, for a dynamic compensator reading it, the compensator's input
    (its B column into its states, its D column into its surfaces).
    """
    from fcs_design.laws.registry import LAWS

    column = float(gains.get(law, 0.0)) * np.asarray(loop.command[LAWS[law].surface], dtype=float)
    if compensator is not None and law in compensator.inputs:
        _, Bc, _, Dc = compensator.statespace()
        k, j = compensator.inputs.index(law), Bc.shape[0]
        column = column.copy()
        column[-j:] += Bc[:, k]
        for r, surface in enumerate(compensator.outputs):
            column = column + Dc[r, k] * np.asarray(loop.command[surface], dtype=float)
    return -column


def step_response(A, b, c, duration_s=DURATION_S, dt_s=DT_S):
    """(t, y) of y = c x for ẋ = A x + b, x(0) = 0 (a unit step held), exact per step."""
    from scipy.linalg import expm

    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A, b
    E = expm(M * dt_s)
    Phi, Gamma = E[:n, :n], E[:n, n]
    steps = int(round(duration_s / dt_s))
    x, ys = np.zeros(n), np.zeros(steps + 1)
    for i in range(1, steps + 1):
        x = Phi @ x + Gamma
        ys[i] = c @ x
    return np.arange(steps + 1) * dt_s, ys


def _figures(t, y):
    end = float(y[-1])
    reached = np.flatnonzero(np.abs(y) >= 0.9 * abs(end)) if end != 0.0 else np.zeros(0, dtype=int)
    peak = float(y[np.argmax(np.abs(y))])
    return {"final": end, "rise_time_s": float(t[reached[0]]) if reached.size else None,
            "overshoot": (peak / end - 1.0) if end != 0.0 else None}


def tracking(analysis, gains_by_condition, elements):
    """{condition: {law: figures}} for every outer loop (θ, φ) a condition closes; {} where none."""
    from fcs_design.laws.closed_loop import build
    from fcs_design.laws.registry import LAWS

    out = {}
    for c in analysis.conditions:
        gains = gains_by_condition[c.name]
        here = elements.at(c.name)
        rows = {}
        for law, (axis, state, _) in OUTER_LOOPS.items():
            model = getattr(c.open_loop, axis)
            if law not in gains or model is None:
                continue
            loop = build(model, tuple(g for g in gains if LAWS[g].axis == axis), here)
            A = loop.matrix(gains)
            b = reference_column(loop, gains, law, here.compensator(axis))
            pick = lambda s: np.array([1.0 if x == s else 0.0 for x in loop.states])  # noqa: E731
            t, y = step_response(A, b, pick(state))
            figures = _figures(t, y)
            try:
                figures["steady_state"] = float(-pick(state) @ np.linalg.solve(A, b))
            except np.linalg.LinAlgError:
                figures["steady_state"] = None
            if law == "K_phi" and "beta" in loop.states:
                _, beta = step_response(A, b, pick("beta"))
                figures["beta_peak_per_phi"] = float(np.max(np.abs(beta)))
                figures["beta_end_per_phi"] = float(beta[-1])
            rows[law] = figures
        if rows:
            out[c.name] = rows
    return out
