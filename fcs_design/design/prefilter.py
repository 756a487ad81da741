"""The pitch stick's prefilter for Gibson's dropback: a closed-form rule, refined on the measured response.

Gibson's dropback of a pitch-rate response q/δ = K (s + 1/Tθ2)/(s² + 2ζω s + ω²) is
DB/q_ss = Tθ2 − 2ζ/ω (:mod:`fcs_design.qualities.criteria.dropback`): the incidence lag
Tθ2 of the airframe, which no feedback through the elevator moves (the zero of q/δe is
the same closed or open), sets it. A prefilter on the pilot's command,

    F(s) = (T_lead s + 1)/(T_lag s + 1),   T_lag = Tθ2,

cancels that zero and puts its own in its place: q/δ = K F(s)(s + 1/Tθ2)/(…) =
K Tθ2 (T_lead s + 1)/(Tθ2 (s² + 2ζω s + ω²)), whose dropback is T_lead − 2ζ/ω. With
DB₀ = Tθ2 − 2ζ/ω the dropback of the loop without the prefilter (measured), the rule is

    T_lead = Tθ2 − DB₀ + DB_goal,

exact for the second-order response (tested), and then refined by the secant method on
the measured dropback of the whole loop (actuators, the phugoid's zeros at constant
speed, sensors), which is a ratio of two functions affine in T_lead.

The prefilter is outside the loop: it moves no closed-loop root and no stability margin,
but it is inside θ/F_s, and its lag (T_lead < T_lag) costs phase at the bandwidth
frequency, the more the smaller T_lead. So DB_goal is the upper side of Gibson's
satisfactory band less the design margin, :func:`dropback_goal_s` (0.25 (1 − margin) s:
0.225 s at the default 0.10), the least lag that keeps the dropback satisfactory; the
posed bandwidth then carries the prefilter's factor (:func:`fcs_design.design.run._with_pitch_command_path`).
"""

from __future__ import annotations

import numpy as np

__all__ = ["dropback_goal_s", "incidence_lag_s", "prefilter_for_dropback", "SECANT_STEPS"]

SECANT_STEPS = 4
_TOLERANCE_S = 1e-4


def dropback_goal_s(margin):
    """DB_goal [s]: Gibson's Level 1 dropback maximum less ``margin`` of it (the band's floor is 0).

    >>> dropback_goal_s(0.10)
    0.225
    """
    from fcs_design.qualities.criteria.dropback import DROPBACK_MAX_S

    return round(DROPBACK_MAX_S[0] * (1.0 - margin), 12)


def incidence_lag_s(path):
    """Tθ2 [s]: 1/the slowest real left-half-plane zero of q per elevator command at constant speed
    (the pilot path with u held), or None where q/δe has none."""
    from scipy.linalg import eigvals

    short = path.held(("u",))
    n = len(short.states)
    # the transmission zeros: the finite generalised eigenvalues of the Rosenbrock pencil
    # [[A, b], [c, 0]] − z [[I, 0], [0, 0]]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n], M[n, short.states.index("q")] = short.A, short.inputs["elevator"], 1.0
    E = np.zeros((n + 1, n + 1))
    E[:n, :n] = np.eye(n)
    with np.errstate(divide="ignore", invalid="ignore"):
        zeros = eigvals(M, E)
    zeros = zeros[np.isfinite(zeros)]
    real = [-z.real for z in zeros if abs(z.imag) < 1e-9 and z.real < -1e-6]
    return 1.0 / min(real) if real else None


def prefilter_for_dropback(path, goal_s):
    """(T_lead, T_lag) [s] of the rule above for one condition's pilot path (no prefilter in it), or None.

    Returns None where q/δe has no incidence zero or the loop gives no steady pitch rate.
    T_lead is kept within [0, 10] s.
    """
    from fcs_design.qualities.criteria.dropback import path_dropback
    from fcs_design.qualities.pilot_paths import with_prefilter

    lag = incidence_lag_s(path)
    base = path_dropback(path)
    if lag is None or base is None:
        return None

    def measured(lead):
        m = path_dropback(with_prefilter(path, "elevator", lead, lag))
        return None if m is None else m["dropback_over_qss_s"] - goal_s

    lead = float(np.clip(lag - base["dropback_over_qss_s"] + goal_s, 0.0, 10.0))
    err = measured(lead)
    previous = None
    for _ in range(SECANT_STEPS):
        if err is None or abs(err) < _TOLERANCE_S:
            break
        if previous is None or abs(err - previous[1]) < 1e-12:
            step = lead - err                       # DB moves one for one with T_lead (second order)
        else:
            step = lead - err * (lead - previous[0]) / (err - previous[1])
        previous = (lead, err)
        lead = float(np.clip(step, 0.0, 10.0))
        err = measured(lead)
    return (lead, float(lag))
