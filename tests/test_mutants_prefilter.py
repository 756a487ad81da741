"""design/prefilter.py's rule and its secant refinement on pilot paths built by hand (written
against the survivors of benchmarks/mutation.sh cockpit_design; fast, no solve).

A second-order q/δ = k (s + 1/Tθ2)/(s² + 2ζω s + ω²), slow or behind a slow actuator: the
closed-form rule is no longer exact and the secant steps on the measured dropback bring the
filtered loop's dropback to the goal (to the rule's 1e-4 s tolerance)."""

import numpy as np
import pytest

from fcs_design.design.prefilter import SECANT_STEPS, dropback_goal_s, incidence_lag_s, prefilter_for_dropback
from fcs_design.qualities.criteria.dropback import path_dropback
from fcs_design.qualities.pilot_paths import PilotPath, with_prefilter


def _path(k=3.0, a=1 / 1.2, zeta=0.6, omega=4.0, actuator_radps=None):
    """q/δ = k (s + a)/(s² + 2ζω s + ω²), θ' = q, a decoupled speed state u, and optionally an
    actuator ωa/(s + ωa) between the command and the surface (states u, x1, q, θ[, δ])."""
    n = 4 if actuator_radps is None else 5
    A = np.zeros((n, n))
    A[0, 0] = -0.05
    A[1, 1], A[1, 2] = -a, 1.0 / k
    A[2, 1], A[2, 2] = k * (2 * zeta * omega * a - a * a - omega ** 2), a - 2 * zeta * omega
    A[3, 2] = 1.0
    b = np.zeros(n)
    states = ("u", "x1", "q", "theta")
    if actuator_radps is None:
        b[2] = k
    else:
        A[2, 4], A[4, 4], b[4] = k, -actuator_radps, actuator_radps
        states += ("delta",)
    return PilotPath("longitudinal", states, A, {"elevator": b})


@pytest.mark.parametrize("shape", [dict(omega=1.0, zeta=0.3), dict(omega=0.8, zeta=0.5),
                                   dict(a=0.2, omega=2.0, zeta=0.7, actuator_radps=3.0)])
def test_where_the_rule_is_not_exact_the_secant_steps_bring_the_dropback_to_the_goal(shape):
    """Slow short-period modes (ω ≤ 1 rad/s: not settled within the dropback's hold) and a slow
    actuator: the closed-form lead misses the goal by 0.01-0.02 s; the refined one meets it."""
    path = _path(**shape)
    goal = dropback_goal_s(0.10)
    lead, lag = prefilter_for_dropback(path, goal)
    assert lag == pytest.approx(1.0 / shape.get("a", 1 / 1.2), rel=1e-9)
    filtered = path_dropback(with_prefilter(path, "elevator", lead, lag))["dropback_over_qss_s"]
    assert filtered == pytest.approx(goal, abs=1e-4)
    # the closed-form first guess alone is off by more than the tolerance here
    base = path_dropback(path)["dropback_over_qss_s"]
    first = path_dropback(with_prefilter(path, "elevator", lag - base + goal, lag))["dropback_over_qss_s"]
    assert abs(first - goal) > 1e-4


def test_the_lead_is_kept_within_zero_and_ten_seconds():
    """A goal the rule would meet only with a negative lead (a lag past the incidence lag) or a
    lead over 10 s: the lead stops at 0 s or 10 s."""
    path = _path()
    lead, lag = prefilter_for_dropback(path, -2.0)
    assert lead == 0.0 and lag == pytest.approx(1.2, abs=1e-9)
    lead, _ = prefilter_for_dropback(path, 20.0)
    assert lead == 10.0


def test_no_incidence_zero_no_prefilter():
    """q/δ = k/(s² + 2ζω s + ω²) (a = 0 removes the zero's term: no real left-half-plane zero)."""
    A = np.zeros((4, 4))
    A[0, 0] = -0.05
    A[1, 2] = 1.0 / 3.0
    A[2, 1], A[2, 2] = 3.0 * (-16.0), -4.8
    A[3, 2] = 1.0
    path = PilotPath("longitudinal", ("u", "x1", "q", "theta"), A, {"elevator": np.array([0.0, 0.0, 3.0, 0.0])})
    assert incidence_lag_s(path) is None
    assert prefilter_for_dropback(path, 0.225) is None


def test_the_incidence_lag_is_the_slowest_real_zero_and_speed_is_held():
    """q/δ with the zero at −1/1.2 and the speed state coupled into q: held, the zero stays; a
    faster real zero (from the actuator) is not the incidence lag."""
    path = _path(actuator_radps=15.0)
    assert incidence_lag_s(path) == pytest.approx(1.2, rel=1e-9)
    for a in (0.5, 2.0):
        assert incidence_lag_s(_path(a=a)) == pytest.approx(1.0 / a, rel=1e-9)


def test_the_goal_is_gibsons_maximum_less_the_margin():
    assert dropback_goal_s(0.0) == 0.25 and dropback_goal_s(0.2) == 0.2 and dropback_goal_s(0.1) == 0.225
    assert SECANT_STEPS >= 2


def test_where_the_rule_is_exact_the_lead_is_the_rule_itself():
    """On the plain second-order loop (ω = 4, ζ = 0.6) the closed-form lead Tθ2 − DB₀ + DB_goal
    already meets the goal within the tolerance: it is returned as it is, not refined."""
    path = _path()
    goal = dropback_goal_s(0.10)
    base = path_dropback(path)["dropback_over_qss_s"]
    lead, lag = prefilter_for_dropback(path, goal)
    assert lead == pytest.approx(1.2 - base + goal, abs=1e-12)
    assert abs(path_dropback(with_prefilter(path, "elevator", lead, lag))["dropback_over_qss_s"] - goal) < 1e-4
