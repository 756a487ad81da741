"""The LQR designer: the Riccati gain, the laws' output-feedback gain, the guaranteed margins, solve."""

import math

import numpy as np
import pytest

import fcs_design as fd
from fcs_design.design import lqr
from fcs_design.errors import InputError

from conftest import SEED_PROBLEM

# a short-period-like airframe with a first-order actuator (states alpha, q, actuator)
A = np.array([[-1.08, 1.0, -0.16], [-9.5, -0.89, -22.7], [0.0, 0.0, -20.0]])
B = np.array([[0.0], [0.0], [20.0]])


def _two_input():
    rng = np.random.default_rng(3)
    A2 = rng.normal(size=(4, 4)) - 0.5 * np.eye(4)
    B2 = rng.normal(size=(4, 2))
    return A2, B2, np.diag([1.0, 2.0, 0.5, 0.0]) + 0.1 * np.eye(4), np.diag([0.3, 2.0])


def test_the_full_state_gain_is_python_controls_lqr():
    import control

    for a, b, q, r in ((A, B, np.diag([1 / 0.087 ** 2, 1 / 0.17 ** 2, 0.0]), np.array([[1 / 0.35 ** 2]])),
                       _two_input()):
        K, P = lqr.full_state_lqr(a, b, q, r)
        Kc, Pc, _ = control.lqr(a, b, q, r)
        assert np.max(np.abs(K - Kc)) <= 1e-8 * max(1.0, np.max(np.abs(Kc)))
        assert np.max(np.abs(P - Pc)) <= 1e-8 * max(1.0, np.max(np.abs(Pc)))


def test_brysons_rule_reads_the_actuator_limit_and_the_settings():
    Q, R, X0, used = lqr.bryson_weights(("u", "alpha", "q", "theta", "actuator_elevator"), ("elevator",),
                                        {"alpha_max_deg": 2.0}, {"elevator": math.radians(25.0)})
    assert Q[1, 1] == pytest.approx(1 / math.radians(2.0) ** 2) and Q[2, 2] == pytest.approx(1 / math.radians(10) ** 2)
    assert Q[0, 0] == Q[3, 3] == Q[4, 4] == 0.0            # u, theta unweighted by default; the element never
    assert R[0, 0] == pytest.approx(1 / math.radians(25.0) ** 2)
    assert used["elevator"] == pytest.approx(math.radians(25.0))
    _, R, _, _ = lqr.bryson_weights(("alpha",), ("elevator",), {"surface_max_deg": 10.0, "control_weight": 4.0})
    assert R[0, 0] == pytest.approx(4.0 / math.radians(10.0) ** 2)


def test_the_output_feedback_iteration_with_every_state_measured_ends_at_the_riccati_gain():
    # the known answer: u = F x with every entry free is the full-state LQR, whatever X0
    a, b, q, r = _two_input()
    K, _ = lqr.full_state_lqr(a, b, q, r)
    structure = [(s, np.eye(4)[i]) for s in range(2) for i in range(4)]
    start = lqr._project(-K, structure, 2) * 0.7                # a stabilising start away from the answer
    assert lqr._cost(a, b, q, r, np.eye(4), lqr._feedback(start, structure, 2, 4)) is not None
    out = lqr.structured_lqr(a, b, q, r, np.diag([1.0, 0.5, 2.0, 1.0]), structure, start)
    assert out["converged"] and out["iterations"] > 1
    np.testing.assert_allclose(lqr._feedback(out["gains"], structure, 2, 4), -K, atol=1e-6)


def test_the_output_feedback_gain_of_one_law_is_the_minimum_of_its_cost():
    # one law (q to the elevator): the answer found independently by a scalar search of J(k)
    from scipy.optimize import minimize_scalar

    Q, R, X0, _ = lqr.bryson_weights(("alpha", "q", "actuator_elevator"), ("elevator",), {}, {})
    structure = [(0, np.array([0.0, 1.0, 0.0]))]
    out = lqr.structured_lqr(A, B, Q, R, X0, structure, [0.0])
    def J(k):
        now = lqr._cost(A, B, Q, R, X0, lqr._feedback([k], structure, 1, 3))
        return math.inf if now is None else now[0]

    best = minimize_scalar(J, bounds=(0.0, 2.0), method="bounded", options={"xatol": 1e-10})
    assert 0.0 < best.x < 2.0
    assert out["converged"] and out["gains"][0] == pytest.approx(best.x, abs=1e-6)
    assert out["cost"] == pytest.approx(best.fun, rel=1e-10)


def test_the_full_state_loop_has_the_lqr_guaranteed_margins():
    a, b, q, r = _two_input()
    K, _ = lqr.full_state_lqr(a, b, q, r)
    margins = lqr.guaranteed_margins(a, b, -K, ("aileron", "rudder"))
    for m in margins.values():
        assert m["guaranteed"] and m["least_return_difference"] >= 1.0 - 1e-9
        # the LQR's guarantees: no upward gain margin (infinite), a reduction to 1/2 (-6.02 dB) or
        # beyond tolerated, at least 60 deg of phase
        assert m["gain_increase_margin_db"] is None
        assert m["gain_reduction_margin_db"] is None or m["gain_reduction_margin_db"] <= -6.02
        assert m["phase_margin_deg"] is None or abs(m["phase_margin_deg"]) >= 60.0
    # a gain that is not an LQR's loses the guarantee: the check can fail. The double
    # integrator with u = -x1 - 0.2 x2: s² + 0.2 s + 1, a phase margin of about 11 deg
    a, b = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])
    poor = lqr.guaranteed_margins(a, b, np.array([[-1.0, -0.2]]), ("elevator",))["elevator"]
    assert not poor["guaranteed"] and poor["phase_margin_deg"] < 15.0 and poor["least_return_difference"] < 0.5
    K, _ = lqr.full_state_lqr(a, b, np.eye(2), np.eye(1))
    assert lqr.guaranteed_margins(a, b, -K, ("elevator",))["elevator"]["guaranteed"]


@pytest.mark.slow
def test_solve_with_lqr_is_graded_by_the_independent_check_and_says_what_it_misses():
    design = fd.solve(fd.load_problem(SEED_PROBLEM), designer="lqr")
    d = design.outcome.design
    assert d.designer == "lqr" and d.success
    assert design.all_level1 == all(c.level1 for c in design.outcome.checks)
    assert not design.all_level1                      # Bryson's weights do not aim at the bounds
    assert any("short_period damping_ratio" in line for line in design.outcome.diagnosis)
    assert any("the lqr designer cannot pose CAP" in w for w in design.outcome.warnings)
    for rec in d.report["conditions"]:
        for axis in ("longitudinal", "lateral"):
            assert all(m["guaranteed"] for m in rec[axis]["guaranteed_margins"].values())
            assert rec[axis]["laws"]["converged"]


def test_user_weights_come_from_the_designers_own_section():
    p = fd.load_problem({"name": "x", "aircraft": "data/seed_fighter/aircraft.yaml",
                         "flying_qualities": {"class": "IV", "category": "A"},
                         "conditions": [{"name": "C1", "altitude_m": 5000.0, "mach": 0.8}],
                         "design": {"designer": "lqr", "lqr": {"alpha_max_deg": 2.5, "max_iter": 50}}})
    assert p.design.designer_settings == {"alpha_max_deg": 2.5, "max_iter": 50}
    with pytest.raises(InputError, match="design.lqr.alpha_max_deg"):
        fd.load_problem({"name": "x", "aircraft": "data/seed_fighter/aircraft.yaml",
                         "flying_qualities": {"class": "IV", "category": "A"},
                         "conditions": [{"name": "C1", "altitude_m": 5000.0, "mach": 0.8}],
                         "design": {"designer": "lqr", "lqr": {"alpha_max_deg": -1.0}}})
