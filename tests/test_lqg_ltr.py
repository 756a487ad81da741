"""LQG/LTR: the Kalman filter, the separation principle, recovery of the LQR loop at the plant input."""

import numpy as np
import pytest

from fcs_design.design import lqg_ltr, lqr

# a short period with a 20 rad/s actuator (alpha, q, deflection), q measured: q/u is minimum phase
A = np.array([[-1.08, 1.0, -0.16], [-9.5, -0.89, -22.7], [0.0, 0.0, -20.0]])
B = np.array([[0.0], [0.0], [20.0]])
C = np.array([[0.0, 1.0, 0.0]])
Q, R = np.diag([1 / 0.087 ** 2, 1 / 0.17 ** 2, 0.0]), np.array([[1 / 0.35 ** 2]])
W = np.logspace(-2, 2.5, 200)


def _recovery_error(a, b, c, q, r, recovery):
    comp = lqg_ltr.compensator(a, b, c, ("K_q",) * c.shape[0], q, r, recovery)
    target = lqg_ltr.lqr_loop(a, b, comp.regulator, W)
    got = lqg_ltr.loop_at_input(a, b, c, comp, W)
    return float(np.max(np.linalg.norm(got - target, axis=(1, 2)) / np.linalg.norm(target, axis=(1, 2)))), comp


def test_the_kalman_gain_solves_the_filter_riccati_equation():
    Wn, V = np.diag([1.0, 2.0, 0.5]), np.array([[0.01]])
    L = lqg_ltr.kalman_gain(A, C, Wn, V)
    from scipy.linalg import solve_continuous_are

    Sigma = solve_continuous_are(A.T, C.T, Wn, V)
    residual = A @ Sigma + Sigma @ A.T - Sigma @ C.T @ np.linalg.inv(V) @ C @ Sigma + Wn
    assert np.max(np.abs(residual)) < 1e-8 * np.max(np.abs(Sigma))
    np.testing.assert_allclose(L, Sigma @ C.T / 0.01, rtol=1e-12)
    assert np.all(np.linalg.eigvals(A - L @ C).real < 0)


def test_separation_the_closed_loop_poles_are_the_regulators_and_the_filters():
    comp = lqg_ltr.compensator(A, B, C, ("K_q",), Q, R, 10.0)
    A_cl, _ = lqg_ltr.closed_loop(A, B, C, comp)
    expected = np.concatenate([np.linalg.eigvals(A - B @ comp.regulator), np.linalg.eigvals(A - comp.filter @ C)])
    got = np.linalg.eigvals(A_cl)
    for lam in expected:
        assert np.min(np.abs(got - lam)) < 1e-6 * max(1.0, abs(lam))


def test_as_the_recovery_gain_grows_the_loop_at_the_plant_input_converges_to_the_lqr_loop():
    # the largest relative error |L_u - L_lqr| / |L_lqr| from 0.01 to 300 rad/s (measured:
    # 0.85, 0.27, 0.087, 0.028, 0.0087: recovered as 1/sqrt(q), slowest at high frequency)
    errors = [_recovery_error(A, B, C, Q, R, q)[0] for q in (1.0, 10.0, 100.0, 1e3, 1e4)]
    assert all(later < 0.5 * earlier for earlier, later in zip(errors, errors[1:])), errors
    assert errors[0] > 0.5 and errors[-1] < 1e-2, errors
    # and its margins approach the LQR's guaranteed ones
    _, comp = _recovery_error(A, B, C, Q, R, 1e4)
    m = lqg_ltr.recovered_margins(A, B, C, comp, ("elevator",))["elevator"]
    assert m.gain_margin_db is None or m.gain_margin_db > 20.0
    assert m.phase_margin_deg is None or m.phase_margin_deg > 59.0


def test_the_seed_fighter_compensator_loop_is_graded_by_the_criteria():
    import fcs_design as fd

    from conftest import SEED_PROBLEM

    out = lqg_ltr.design_problem(fd.load_problem(SEED_PROBLEM), recovery=100.0)
    assert [o["name"] for o in out] == ["C1", "C2", "C3"]
    for o in out:
        assert set(o["compensators"]) == {"longitudinal", "lateral"}
        assert o["compensators"]["lateral"].measured == ("K_p", "K_r")
        assert set(o["margins"]) == {"elevator", "aileron", "rudder"}
        assert o["check"].level1 == (not o["check"].failures and o["check"].closed_loop.grade.level == 1)
