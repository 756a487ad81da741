"""design/lqr.py: Bryson's weights, the Lyapunov pair, the laws' gain as the minimum of its cost.

Each number is recomputed here from its definition: the weights from the actuators' limits
and the state maxima, J = tr(P X₀) from scipy's Lyapunov solver, the gradient by central
differences of that J, the full-state gain from scipy's Riccati solver; the designer is run
directly on seed_fighter_full's loops (actuators and a washout; no solve, no check).
"""

import math

import numpy as np
import pytest
from scipy.linalg import solve_continuous_are, solve_continuous_lyapunov

from fcs_design.design import lqr

from conftest import ROOT

# a short period with a 20 rad/s actuator (alpha, q, actuator) and a two-input plant: test_lqr's
from test_lqr import A, B, _two_input


def _J(a, b, q, r, x0, F):
    """tr(P X₀), P from Aclᵀ P + P Acl + Q + Fᵀ R F = 0 (scipy); inf where A + B F is unstable."""
    acl = a + b @ F
    if np.max(np.linalg.eigvals(acl).real) >= 0.0:
        return math.inf
    P = solve_continuous_lyapunov(acl.T, -(q + F.T @ r @ F))
    return float(np.trace(P @ x0))


# -- weights ---------------------------------------------------------------------------------------

def test_brysons_weights_are_one_over_each_maximum_squared_in_si():
    states = ("u", "alpha", "q", "theta", "beta", "phi", "p", "r", "washout_r")
    settings = {"u_max_mps": 10.0, "alpha_max_deg": 4.0, "q_max_degps": 8.0, "theta_max_deg": 6.0,
                "beta_max_deg": 2.0, "phi_max_deg": 20.0, "p_max_degps": 40.0, "r_max_degps": 5.0,
                "control_weight": 3.0}
    Q, R, X0, used = lqr.bryson_weights(states, ("aileron", "rudder"), settings, {"aileron": 0.3})
    si = [10.0] + [math.radians(x) for x in (4.0, 8.0, 6.0, 2.0, 20.0, 40.0, 5.0)]   # u in m/s, not converted
    np.testing.assert_allclose(np.diag(Q)[:-1], [1.0 / x ** 2 for x in si], rtol=1e-12)
    np.testing.assert_allclose(np.diag(X0)[:-1], [x ** 2 for x in si], rtol=1e-12)
    assert Q[-1, -1] == X0[-1, -1] == 0.0 and np.count_nonzero(Q - np.diag(np.diag(Q))) == 0
    # the aileron's limit as given, the rudder's the default surface maximum; ρ scales both
    np.testing.assert_allclose(np.diag(R), [3.0 / 0.3 ** 2, 3.0 / math.radians(20.0) ** 2], rtol=1e-12)
    assert used == pytest.approx({**dict(zip(states[:-1], si)), "aileron": 0.3, "rudder": math.radians(20.0)})


def test_the_defaults_weigh_incidence_rates_and_sideslip_but_not_speed_or_attitude():
    states = ("u", "alpha", "q", "theta", "beta", "phi", "p", "r")
    Q, R, X0, used = lqr.bryson_weights(states, ("elevator",))
    expected = {"alpha": 5.0, "q": 10.0, "beta": 3.0, "phi": 30.0, "p": 30.0, "r": 10.0}
    for i, s in enumerate(states):
        m = math.radians(expected[s]) if s in expected else None
        assert Q[i, i] == (0.0 if m is None else pytest.approx(1.0 / m ** 2, rel=1e-12)), s
        assert X0[i, i] == (0.0 if m is None else pytest.approx(m ** 2, rel=1e-12)), s
    assert set(used) == set(expected) | {"elevator"}
    assert R[0, 0] == pytest.approx(1.0 / math.radians(20.0) ** 2)
    # a maximum set to 0 takes the state out
    Q, _, X0, used = lqr.bryson_weights(("alpha", "q"), ("elevator",), {"q_max_degps": 0.0})
    assert Q[1, 1] == X0[1, 1] == 0.0 and "q" not in used


# -- the Lyapunov pair, the cost and its gradient ------------------------------------------------------

def test_the_lyapunov_pair_is_scipys():
    a, b, q, r = _two_input()
    F = -lqr.full_state_lqr(a, b, q, r)[0]
    acl = a + b @ F
    W, X0 = q + F.T @ r @ F, np.diag([1.0, 0.5, 2.0, 1.0])
    P, S = lqr._lyapunov_pair(acl, W, X0)
    np.testing.assert_allclose(P, solve_continuous_lyapunov(acl.T, -W), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(S, solve_continuous_lyapunov(acl, -X0), rtol=1e-9, atol=1e-12)
    J, P2, S2 = lqr._cost(a, b, q, r, X0, F)
    assert J == pytest.approx(_J(a, b, q, r, X0, F), rel=1e-10)
    # an unstable loop (no feedback on an unstable plant) has no cost
    assert lqr._cost(np.array([[0.1]]), np.ones((1, 1)), np.eye(1), np.eye(1), np.eye(1), np.zeros((1, 1))) is None
    assert lqr._cost(np.array([[0.0]]), np.ones((1, 1)), np.eye(1), np.eye(1), np.eye(1), np.zeros((1, 1))) is None


def test_the_gradient_is_the_derivative_of_the_cost_and_the_step_is_moerder_calises():
    a, b, q, r = _two_input()
    a = a - 3.0 * np.eye(4)                                   # stable, so that small gains are too
    x0 = np.diag([1.0, 0.5, 2.0, 1.0])
    structure = [(0, np.array([1.0, 0.0, 0.5, 0.0])), (1, np.array([0.0, 1.0, 0.0, 0.0])), (1, np.eye(4)[3])]
    k = np.array([0.3, -0.2, 0.4])
    J, grad, mc = lqr._gradient(a, b, q, r, x0, structure, k)
    assert J == pytest.approx(_J(a, b, q, r, x0, lqr._feedback(k, structure, 2, 4)), rel=1e-10)
    for i in range(3):
        h = 1e-6 * np.eye(3)[i]
        fd = (_J(a, b, q, r, x0, lqr._feedback(k + h, structure, 2, 4))
              - _J(a, b, q, r, x0, lqr._feedback(k - h, structure, 2, 4))) / 2e-6
        assert grad[i] == pytest.approx(fd, rel=1e-5, abs=1e-9)
    # Moerder–Calise: with P and S frozen, the gains zeroing the gradient, less the current ones
    _, P, S = lqr._cost(a, b, q, r, x0, lqr._feedback(k, structure, 2, 4))
    M = np.array([[r[sg, sh] * (rh @ S @ rg) for sh, rh in structure] for sg, rg in structure])
    rhs = -np.array([(b.T @ P @ S)[s] @ row for s, row in structure])
    np.testing.assert_allclose(mc, np.linalg.solve(M, rhs) - k, rtol=1e-9, atol=1e-12)


def test_newtons_step_is_the_inverse_hessian_of_the_cost_times_its_gradient():
    Q, R, X0, _ = lqr.bryson_weights(("alpha", "q", "actuator_elevator"), ("elevator",), {}, {})
    structure = [(0, np.array([1.0, 0.0, 0.0])), (0, np.array([0.0, 1.0, 0.0]))]
    k = np.array([0.1, 0.2])
    _, grad, _ = lqr._gradient(A, B, Q, R, X0, structure, k)
    step = lqr._newton_step(A, B, Q, R, X0, structure, k, grad)
    H = np.zeros((2, 2))
    for i in range(2):
        h = 1e-4 * np.eye(2)[i]
        H[:, i] = (lqr._gradient(A, B, Q, R, X0, structure, k + h)[1]
                   - lqr._gradient(A, B, Q, R, X0, structure, k - h)[1]) / 2e-4
    np.testing.assert_allclose(step, -np.linalg.solve(0.5 * (H + H.T), grad), rtol=1e-4)
    assert lqr._newton_step(A, B, Q, R, X0, [], np.zeros(0), np.zeros(0)) is None
    # where the cost is concave along a gain (far beyond the minimum on an unstable side) no Newton step
    assert lqr._newton_step(A, B, Q, R, X0, structure, np.array([0.1, -50.0]), grad) is None


def test_an_unstable_start_is_refused_and_a_short_budget_is_not_converged():
    Q, R, X0, _ = lqr.bryson_weights(("alpha", "q", "actuator_elevator"), ("elevator",), {}, {})
    structure = [(0, np.array([0.0, 1.0, 0.0]))]
    bad = lqr.structured_lqr(A, B, Q, R, X0, structure, [-5.0])            # q fed back the wrong way
    assert bad["stable"] is False and bad["converged"] is False and bad["iterations"] == 0
    assert bad["cost"] == math.inf and bad["gradient"] == math.inf and bad["gains"].tolist() == [-5.0]
    full = lqr.structured_lqr(A, B, Q, R, X0, structure, [0.0])
    short = lqr.structured_lqr(A, B, Q, R, X0, structure, [0.0], max_iter=1)
    assert full["converged"] and full["iterations"] > 1 and full["stable"]
    assert not short["converged"] and short["iterations"] == 1 and short["stable"]
    assert full["cost"] < short["cost"] < _J(A, B, Q, R, X0, np.zeros((1, 3)))
    assert short["gradient"] > full["gradient"]
    assert full["gradient"] == pytest.approx(float(np.max(np.abs(lqr._gradient(A, B, Q, R, X0, structure,
                                                                                full["gains"])[1]))))
    # at the minimum already: converged in no step
    again = lqr.structured_lqr(A, B, Q, R, X0, structure, full["gains"])
    assert again["converged"] and again["iterations"] == 0 and again["cost"] == pytest.approx(full["cost"])


def test_the_projection_is_the_least_squares_fit_surface_by_surface():
    F = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    structure = [(0, np.array([1.0, 0.0, 0.0])), (1, np.array([0.0, 1.0, 1.0])), (0, np.array([0.0, 1.0, 0.0]))]
    k = lqr._project(F, structure, 2)
    # surface 0 reads x1 and x2: exactly 1 and 2; surface 1 reads x2 + x3: the best fit of [5, 6] is 5.5
    np.testing.assert_allclose(k, [1.0, 5.5, 2.0], atol=1e-12)
    np.testing.assert_allclose(lqr._feedback(k, structure, 2, 3), [[1.0, 2.0, 0.0], [0.0, 5.5, 5.5]], atol=1e-12)
    assert lqr._project(F, [(1, np.array([1.0, 0.0, 0.0]))], 2).tolist() == [4.0]


def test_the_stabilising_start_is_the_first_stable_of_the_projection_scaled_or_none():
    a = np.array([[0.5]])
    b = np.ones((1, 1))
    q, r, x0 = np.eye(1), np.eye(1), np.eye(1)
    structure = [(0, np.array([1.0]))]
    # u = F x with F = -2: stable as it is
    assert lqr._stabilising_start(a, b, q, r, x0, structure, np.array([[-2.0]])).tolist() == [-2.0]
    # F = -0.4: 0.5 - 0.4 > 0 unstable, half of it too; twice it (-0.8) is stable
    assert lqr._stabilising_start(a, b, q, r, x0, structure, np.array([[-0.4]])).tolist() == [-0.8]
    # a stable plant with a destabilising projection: no feedback
    assert lqr._stabilising_start(-a, b, q, r, x0, structure, np.array([[3.0]])).tolist() == [0.0]
    # F = -0.2: -0.3 unstable at 1, 1/2 and 2 (0.5 - 0.4 > 0), and without feedback: none
    assert lqr._stabilising_start(a, b, q, r, x0, structure, np.array([[-0.2]])) is None


def test_guaranteed_margins_break_each_surface_with_the_others_closed():
    a, b, q, r = _two_input()
    K, _ = lqr.full_state_lqr(a, b, q, r)
    margins = lqr.guaranteed_margins(a, b, -K, ("aileron", "rudder"))
    w = np.logspace(-3, 3.5, 600)
    for j, surface in enumerate(("aileron", "rudder")):
        other = 1 - j
        closed = a - np.outer(b[:, other], K[other])
        L = (K[[j]] @ np.linalg.solve(1j * w[:, None, None] * np.eye(4) - closed, b[:, [j]]))[:, 0, 0]
        assert margins[surface]["least_return_difference"] == pytest.approx(float(np.min(np.abs(1.0 + L))), rel=1e-9)
        assert margins[surface]["least_return_difference"] >= 1.0 - 1e-9 and margins[surface]["guaranteed"]
    # a loop of exactly 60 deg of phase and a return difference of 1 is still guaranteed, within tolerance;
    # a gain reduction margin of -5 dB (less than the 1/2 the LQR tolerates) is not
    a1, b1 = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])
    poor = lqr.guaranteed_margins(a1, b1, np.array([[-1.0, -0.2]]), ("elevator",))["elevator"]
    assert poor["gain_increase_margin_db"] is None and not poor["guaranteed"]


def test_an_unstable_airframe_loses_the_guarantee_through_its_gain_reduction_margin():
    # x' = x + u, u = -k x: stable for k > 1; k = 1.5 tolerates a reduction to 1/1.5 only (-3.5 dB)
    m = lqr.guaranteed_margins(np.array([[1.0]]), np.array([[1.0]]), np.array([[-1.5]]), ("rudder",))["rudder"]
    assert m["gain_reduction_margin_db"] == pytest.approx(-20 * math.log10(1.5), abs=1e-3)
    assert m["gain_increase_margin_db"] is None and not m["guaranteed"]
    # k = 2.5: a reduction to 1/2.5 (-8 dB) tolerated and |1 + L| >= 1: the LQR's guarantees hold
    m = lqr.guaranteed_margins(np.array([[1.0]]), np.array([[1.0]]), np.array([[-2.5]]), ("rudder",))["rudder"]
    assert m["gain_reduction_margin_db"] == pytest.approx(-20 * math.log10(2.5), abs=1e-3) and m["guaranteed"]


# -- the designer on seed_fighter_full's loops ------------------------------------------------------

@pytest.fixture(scope="module")
def lqr_designed():
    import fcs_design as fd
    from fcs_design.design.run import build_plants, modelled_axes_only
    from fcs_design.design.targets import design_targets
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.qualities.flying_qualities import level_bounds

    problem = fd.load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    analysis = analyze_problem(problem)
    config = modelled_axes_only(problem.design, analysis)
    spec = problem.flying_qualities
    targets = design_targets(level_bounds(spec, 1), config.margin, config.roll_time_constant_min_s, spec)
    plants = build_plants(analysis, config)
    designer = lqr.LQR()
    return problem, plants, targets, config, designer, designer.design(plants, targets, config)


def _axis(plants, axis, i):
    loop = plants.axis(axis).loops[i]
    surfaces, Bs = lqr.law_inputs(loop)
    return loop, surfaces, Bs


def test_the_law_inputs_are_the_driven_surfaces_in_the_models_order(lqr_designed):
    _, plants, *_ = lqr_designed
    loop, surfaces, Bs = _axis(plants, "lateral", 0)
    assert surfaces == ("aileron", "rudder")
    np.testing.assert_array_equal(Bs, np.column_stack([loop.command["aileron"], loop.command["rudder"]]))


def test_the_laws_gains_minimise_the_bryson_cost_of_each_loop(lqr_designed):
    """Per condition and axis the designed gains are a minimum of J = tr(P X₀) over the law gains,
    the weights Bryson's from the actuators' position limits (25, 20, 30 deg) and the state maxima."""
    _, plants, _, _, _, result = lqr_designed
    limits = {"elevator": 25.0, "aileron": 20.0, "rudder": 30.0}
    for axis in ("longitudinal", "lateral"):
        for i, name in enumerate(plants.names):
            loop, surfaces, Bs = _axis(plants, axis, i)
            x_max = {"alpha": 5.0, "q": 10.0, "beta": 3.0, "phi": 30.0, "p": 30.0, "r": 10.0}
            q = np.diag([1.0 / math.radians(x_max[s]) ** 2 if s in x_max else 0.0 for s in loop.states])
            x0 = np.diag([math.radians(x_max[s]) ** 2 if s in x_max else 0.0 for s in loop.states])
            r = np.diag([1.0 / math.radians(limits[s]) ** 2 for s in surfaces])
            k = np.array([result.gains[g][i] for g in loop.gains])

            def F(gains):
                out = np.zeros((len(surfaces), len(loop.states)))
                for g, value in zip(loop.gains, gains):
                    out[surfaces.index({"K_q": "elevator", "K_p": "aileron", "K_r": "rudder"}[g])] += \
                        value * np.asarray(loop.signal[g], dtype=float)
                return out

            J0 = _J(loop.A, Bs, q, r, x0, F(k))
            record = result.report["conditions"][i][axis]
            assert record["laws"]["converged"] and record["laws"]["cost"] == pytest.approx(J0, rel=1e-9)
            for j in range(len(k)):
                for h in (1e-3, -1e-3):
                    assert _J(loop.A, Bs, q, r, x0, F(k + h * (1 + abs(k[j])) * np.eye(len(k))[j])) > J0
            # the full-state gain is scipy's Riccati gain, and its cost the least any feedback reaches
            P = solve_continuous_are(loop.A, Bs, q, r)
            K = np.linalg.solve(r, Bs.T @ P)
            np.testing.assert_allclose(record["full_state_gain"]["K"], -K, rtol=1e-7, atol=1e-9)
            assert record["full_state_gain"]["norm"] == pytest.approx(np.linalg.norm(K), rel=1e-9)
            assert record["full_state_gain"]["states"] == list(loop.states)
            assert record["full_state_gain"]["surfaces"] == list(surfaces)
            assert record["laws"]["full_state_cost"] == pytest.approx(np.trace(P @ x0), rel=1e-7)
            assert record["laws"]["full_state_cost"] <= J0
            assert record["maxima_si"] == pytest.approx(
                {**{s: math.radians(x_max[s]) for s in loop.states if s in x_max},
                 **{s: math.radians(limits[s]) for s in surfaces}})
            assert all(m["guaranteed"] for m in record["guaranteed_margins"].values())
            assert set(record["guaranteed_margins"]) == set(surfaces)


def test_the_design_result_says_what_it_converged_and_what_it_left_to_the_check(lqr_designed):
    _, plants, targets, config, _, result = lqr_designed
    iterations = sum(rec[a]["laws"]["iterations"] for rec in result.report["conditions"] for a in ("longitudinal", "lateral"))
    assert result.designer == "lqr" and result.success and not result.relaxed
    assert result.summary == (f"LQR: Riccati and the laws' output-feedback iteration converged at 3 conditions "
                              f"({iterations} iterations)")
    assert result.report["status"] == "converged" and result.report["iterations"] == iterations > 0
    assert result.report["not_posed"] == [n for n, r in targets.requirements.items() if r.target(targets) is not None]
    assert result.report["not_posed"] and [c["condition"] for c in result.report["conditions"]] == ["C1", "C2", "C3"]
    assert set(result.gains) == set(config.gains) and all(len(v) == 3 for v in result.gains.values())


def test_the_relaxed_call_of_the_same_problem_is_the_same_design(lqr_designed):
    import dataclasses

    _, plants, targets, config, designer, result = lqr_designed
    relaxed = designer.design(plants, targets, config, relaxed=True)
    assert relaxed.relaxed and relaxed.gains is result.gains
    short = dataclasses.replace(config, designer_settings={"max_iter": 1})
    other = designer.design(plants, targets, short)
    assert not other.success and other.report["status"] == "not converged"
    assert other.summary.startswith("LQR: the laws' output-feedback iteration did not converge")
    assert all(not rec[a]["laws"]["converged"] for rec in other.report["conditions"] for a in ("longitudinal", "lateral"))
