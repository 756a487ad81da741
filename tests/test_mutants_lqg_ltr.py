"""design/lqg_ltr.py: the compensator from its definition, residualisation, and the designer's points.

Each part is recomputed here from what the module says it is: the regulator is Bryson's LQR
(scipy's Riccati solver on the actuators' limits), the filter the Kalman gain for the noise
W = 10⁻⁸ I + q² B Bᵀ, V = σ² I (scipy on the dual), the compensator x̂' = (A − BK − LC) x̂ +
L y, u = −K x̂; the residualised compensator keeps the slow poles and the DC gain; the
recovered margins are read back from the loop's own frequency response at the crossover.
Run on seed_fighter_full's loops directly (no solve).
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.linalg import solve_continuous_are

from fcs_design.design import lqg_ltr, lqr

from conftest import ROOT

# a short period with a 20 rad/s actuator (alpha, q, deflection), q measured
A = np.array([[-1.08, 1.0, -0.16], [-9.5, -0.89, -22.7], [0.0, 0.0, -20.0]])
B = np.array([[0.0], [0.0], [20.0]])
C = np.array([[0.0, 1.0, 0.0]])
Q, R = np.diag([1 / 0.087 ** 2, 1 / 0.17 ** 2, 0.0]), np.array([[1 / 0.35 ** 2]])


def _kalman(a, b, c, q, noise):
    W = 1e-8 * np.eye(a.shape[0]) + q ** 2 * b @ b.T
    V = noise ** 2 * np.eye(c.shape[0])
    S = solve_continuous_are(a.T, c.T, W, V)
    return S @ c.T / noise ** 2


def test_the_compensator_is_the_lqr_regulator_and_the_ltr_kalman_filter():
    comp = lqg_ltr.compensator(A, B, C, ["K_q"], Q, R, 30.0)
    K = np.linalg.solve(R, B.T @ solve_continuous_are(A, B, Q, R))
    L = _kalman(A, B, C, 30.0, math.radians(0.1))
    np.testing.assert_allclose(comp.regulator, K, rtol=1e-9)
    np.testing.assert_allclose(comp.filter, L, rtol=1e-7)
    np.testing.assert_allclose(comp.A, A - B @ K - L @ C, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(comp.B, L, rtol=1e-7)
    np.testing.assert_allclose(comp.C, -K, rtol=1e-9)
    np.testing.assert_array_equal(comp.B_pilot, B)                     # the pilot on the surfaces it drives
    assert comp.measured == ("K_q",) and comp.recovery == 30.0 and isinstance(comp.recovery, float)
    assert comp.order == 3
    # another noise, another filter; a pilot on other columns is kept as given
    noisy = lqg_ltr.compensator(A, B, C, ("K_q",), Q, R, 30.0, pilot=np.array([[1.0], [0.0], [0.0]]), noise=0.01)
    np.testing.assert_allclose(noisy.filter, _kalman(A, B, C, 30.0, 0.01), rtol=1e-7)
    assert noisy.B_pilot.tolist() == [[1.0], [0.0], [0.0]]
    # q = 0: the filter of the nominal process noise alone (10⁻⁸ I), not singular
    quiet = lqg_ltr.compensator(A, B, C, ("K_q",), Q, R, 0.0)
    np.testing.assert_allclose(quiet.filter, _kalman(A, B, C, 0.0, math.radians(0.1)), rtol=1e-6, atol=1e-12)


def test_the_closed_loop_feeds_the_pilot_to_plant_and_observer_alike():
    comp = lqg_ltr.compensator(A, B, C, ("K_q",), Q, R, 10.0)
    A_cl, B_cl = lqg_ltr.closed_loop(A, B, C, comp)
    np.testing.assert_allclose(A_cl, np.block([[A, -B @ comp.regulator], [comp.filter @ C, comp.A]]), atol=1e-12)
    np.testing.assert_array_equal(B_cl, np.vstack([B, B]))
    # told the pilot's command, the estimation error x - x̂ is not excited: the pilot's response is the LQR's
    s = 2.0j
    x = np.linalg.solve(s * np.eye(6) - A_cl, B_cl)
    lqr_response = np.linalg.solve(s * np.eye(3) - (A - B @ comp.regulator), B)
    np.testing.assert_allclose(x[:3], lqr_response, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(x[3:], lqr_response, rtol=1e-9, atol=1e-12)


def test_the_loop_at_the_input_is_compensator_times_plant():
    comp = lqg_ltr.compensator(A, B, C, ("K_q",), Q, R, 10.0)
    w = np.array([0.3, 3.0, 30.0])
    got = lqg_ltr.loop_at_input(A, B, C, comp, w)
    for x, g in zip(w, got):
        G = C @ np.linalg.solve(1j * x * np.eye(3) - A, B)
        Kc = comp.C @ np.linalg.solve(1j * x * np.eye(3) - comp.A, comp.B)
        np.testing.assert_allclose(g, -Kc @ G, rtol=1e-12)
        np.testing.assert_allclose(lqg_ltr.lqr_loop(A, B, comp.regulator, [x])[0],
                                   comp.regulator @ np.linalg.solve(1j * x * np.eye(3) - A, B), rtol=1e-12)


def test_the_recovered_margins_are_the_input_loops_at_its_crossover():
    comp = lqg_ltr.compensator(A, B, C, ("K_q",), Q, R, 3.0)
    m = lqg_ltr.recovered_margins(A, B, C, comp, ("elevator",))["elevator"]
    assert m.loop == "pitch" and m.surface == "elevator"
    wc = m.crossover_radps
    L = lqg_ltr.loop_at_input(A, B, C, comp, [wc])[0, 0, 0]
    assert abs(L) == pytest.approx(1.0, abs=1e-5)
    phase = (180.0 + math.degrees(np.angle(L)) + 180.0) % 360.0 - 180.0
    assert abs(m.phase_margin_deg) == pytest.approx(abs(phase), abs=1e-3)
    # a surface no loop is named for keeps its own name
    assert lqg_ltr.recovered_margins(A, B, C, comp, ("canard",))["canard"].loop == "canard"


def test_residualising_keeps_the_slow_poles_and_the_dc_gain():
    rng = np.random.default_rng(4)
    T = rng.normal(size=(4, 4))
    Af = T @ np.diag([-1.0, -3.0, -500.0, -2000.0]) @ np.linalg.inv(T)
    Bf, Cf, Df = rng.normal(size=(4, 2)), rng.normal(size=(3, 4)), rng.normal(size=(3, 2))
    Ar, Br, Cr, Dr, removed = lqg_ltr.residualise(Af, Bf, Cf, Df, 100.0)
    assert Ar.shape == (2, 2) and Br.shape == (2, 2) and Cr.shape == (3, 2) and Dr.shape == (3, 2)
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(Ar).real), [-3.0, -1.0], rtol=1e-9)
    np.testing.assert_allclose(np.sort(removed.real), [-2000.0, -500.0], rtol=1e-9)
    dc = Df - Cf @ np.linalg.solve(Af, Bf)
    np.testing.assert_allclose(Dr - Cr @ np.linalg.solve(Ar, Br), dc, rtol=1e-8, atol=1e-10)
    # at 0.5 rad/s (far below the fast poles) the response is nearly the full one
    s = 0.5j
    full = Cf @ np.linalg.solve(s * np.eye(4) - Af, Bf) + Df
    red = Cr @ np.linalg.solve(s * np.eye(2) - Ar, Br) + Dr
    assert np.max(np.abs(red - full)) < 0.01 * np.max(np.abs(full))
    # nothing faster than the limit: unchanged
    same = lqg_ltr.residualise(Af, Bf, Cf, Df, 5000.0)
    for M, N in zip(same[:4], (Af, Bf, Cf, Df)):
        np.testing.assert_array_equal(M, N)
    assert same[4].size == 0
    # everything faster: a pure feedthrough, the DC gain
    Ar, Br, Cr, Dr, removed = lqg_ltr.residualise(Af, Bf, Cf, Df, 0.5)
    assert Ar.shape == (0, 0) and len(removed) == 4
    np.testing.assert_allclose(Dr, dc, rtol=1e-8, atol=1e-10)


# -- on seed_fighter_full's loops ------------------------------------------------------------------

@pytest.fixture(scope="module")
def seed():
    import fcs_design as fd
    from fcs_design.design.run import build_plants, modelled_axes_only
    from fcs_design.qualities.analysis import analyze_problem

    problem = fd.load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    analysis = analyze_problem(problem)
    config = modelled_axes_only(problem.design, analysis)
    return problem, analysis, config, build_plants(analysis, config)


def _bryson_K(loop, limits):
    surfaces, Bs = lqr.law_inputs(loop)
    x_max = {"alpha": 5.0, "q": 10.0, "beta": 3.0, "phi": 30.0, "p": 30.0, "r": 10.0}
    q = np.diag([1.0 / math.radians(x_max[s]) ** 2 if s in x_max else 0.0 for s in loop.states])
    r = np.diag([1.0 / limits[s] ** 2 for s in surfaces])
    return np.linalg.solve(r, Bs.T @ solve_continuous_are(loop.A, Bs, q, r)), Bs


def test_a_loops_compensator_reads_the_laws_signals_and_regulates_by_brysons_lqr(seed):
    _, _, _, plants = seed
    limits = dict(plants.surface_limits_rad)
    loop = plants.axis("lateral").loops[1]
    comp = lqg_ltr.design_compensator(loop, 50.0, {}, limits)
    K, Bs = _bryson_K(loop, limits)
    Cm = np.array([loop.signal["K_p"], loop.signal["K_r"]], dtype=float)
    assert lqg_ltr.measurements(loop)[1] == ("K_p", "K_r") == comp.measured
    np.testing.assert_array_equal(lqg_ltr.measurements(loop)[0], Cm)
    np.testing.assert_allclose(comp.regulator, K, rtol=1e-7, atol=1e-10)
    np.testing.assert_allclose(comp.filter, _kalman(loop.A, Bs, Cm, 50.0, math.radians(0.1)), rtol=1e-6, atol=1e-9)
    np.testing.assert_array_equal(comp.B_pilot, loop.input_matrix())
    # a setting of the LQR's weights reaches the regulator
    heavier = lqg_ltr.design_compensator(loop, 50.0, {"control_weight": 4.0}, limits)
    assert np.linalg.norm(heavier.regulator) < np.linalg.norm(comp.regulator)


def test_grade_closes_the_compensator_around_the_loop_with_its_own_poles_as_the_open_loop(seed):
    problem, analysis, _, plants = seed
    loop = plants.axis("longitudinal").loops[0]
    comp = lqg_ltr.design_compensator(loop, 20.0, {}, dict(plants.surface_limits_rad))
    model = analysis.conditions[0].open_loop.longitudinal
    closed, A0 = lqg_ltr.grade(model, loop, comp, problem.flying_qualities)
    n, k = loop.A.shape[0], comp.order
    A_cl, B_cl = lqg_ltr.closed_loop(loop.A, lqr.law_inputs(loop)[1], lqg_ltr.measurements(loop)[0], comp)
    np.testing.assert_array_equal(closed.A, A_cl)
    np.testing.assert_array_equal(closed.B, B_cl)
    assert closed.states == tuple(loop.states) + tuple(f"lqg_{i}" for i in range(k))
    np.testing.assert_array_equal(A0[:n, :n], loop.A)
    np.testing.assert_array_equal(A0[n:, n:], comp.A)
    assert not A0[:n, n:].any() and not A0[n:, :n].any()


def test_design_problem_and_its_robustness_are_the_compensators_checked_plant_by_plant(seed):
    from fcs_design.plant.models import build_models
    from fcs_design.plant.perturbation import PerturbationSpec, perturbation_factors, perturbed_problem

    problem, analysis, _, plants = seed
    one = dataclasses.replace(problem, conditions=problem.conditions[:1])
    designed = lqg_ltr.design_problem(one, recovery=20.0)
    [d] = designed
    loop = plants.axis("lateral").loops[0]
    comp = lqg_ltr.design_compensator(loop, 20.0, {}, dict(plants.surface_limits_rad))
    np.testing.assert_allclose(d["compensators"]["lateral"].A, comp.A, rtol=1e-9, atol=1e-9)
    assert set(d["margins"]) == {"elevator", "aileron", "rudder"}
    spec = PerturbationSpec(("Cl_p", "Cn_r"), 0.3, max_vertices=1, samples=2, seed=5)
    fraction, failures = lqg_ltr.robustness(one, designed, spec)["C1"]
    checks = []
    for row in perturbation_factors(spec):
        lon, lat, *_ = build_models(perturbed_problem(one, dict(zip(spec.derivatives, map(float, row)))),
                                    one.conditions[0])
        checks.append(lqg_ltr.check_compensators("C1", (lon, lat), d["compensators"], one.design.gains,
                                                 one.flying_qualities, one.loop))
    assert fraction == pytest.approx(np.mean([c.level1 for c in checks]))
    first_failing = next((c for c in checks if not c.level1), None)
    assert failures == (() if first_failing is None else first_failing.failures)


def test_an_axis_without_a_compensator_is_graded_as_its_airframe(seed):
    from fcs_design.qualities.analysis import analyze_models

    problem, analysis, _, plants = seed
    c = analysis.conditions[0]
    loop = plants.axis("longitudinal").loops[0]
    comps = {"longitudinal": lqg_ltr.design_compensator(loop, 20.0, {}, dict(plants.surface_limits_rad))}
    models = (c.open_loop.longitudinal, c.open_loop.lateral)
    check = lqg_ltr.check_compensators("C1", models, comps, ("K_q", "K_p", "K_r"), problem.flying_qualities,
                                       problem.loop)
    alone = analyze_models(None, c.open_loop.lateral, problem.flying_qualities)
    assert check.closed_loop.lateral_modes.dutch_roll.eigenvalues == alone.lateral_modes.dutch_roll.eigenvalues
    # no law of the axis among the gains: graded as its airframe too
    both = {**comps, "lateral": lqg_ltr.design_compensator(plants.axis("lateral").loops[0], 20.0, {},
                                                           dict(plants.surface_limits_rad))}
    check = lqg_ltr.check_compensators("C1", models, both, ("K_q",), problem.flying_qualities, problem.loop)
    assert check.closed_loop.lateral_modes.dutch_roll.eigenvalues == alone.lateral_modes.dutch_roll.eigenvalues


@pytest.mark.parametrize("settings", [{}, {"recovery": 20.0, "measurement_noise_deg": 0.5, "max_pole_radps": 30.0,
                                            "pilot_to_estimator": False}])
def test_a_points_reduced_compensator_is_the_full_one_residualised(seed, settings):
    _, _, _, plants = seed
    limits = dict(plants.surface_limits_rad)
    loop = plants.axis("lateral").loops[2]
    inputs, outputs, pilot, matrices, record = lqg_ltr._points_axis(loop, settings, limits)
    q = settings.get("recovery", 100.0)
    noise = math.radians(settings.get("measurement_noise_deg", 0.1))
    fastest = settings.get("max_pole_radps", 100.0)
    comp = lqg_ltr.design_compensator(loop, q, {}, limits, noise)
    assert inputs == ("K_p", "K_r") and outputs == ("aileron", "rudder")
    told = settings.get("pilot_to_estimator", True)
    assert pilot == (tuple(loop.surfaces) if told else ())
    assert len(matrices) == (6 if told else 4)
    Ar, Br, Cr, Dr = matrices[:4]
    poles = np.linalg.eigvals(Ar)
    assert np.all(np.abs(poles) <= fastest + 1e-9) and record["order"] == Ar.shape[0] < comp.order
    kept = sorted(abs(p) for p in np.linalg.eigvals(comp.A) if abs(p) <= fastest)
    np.testing.assert_allclose(sorted(np.abs(poles)), kept, rtol=1e-6, atol=1e-9)
    # the DC gain from the measured signals kept (to the conditioning of a pole at 1e-5 rad/s)
    np.testing.assert_allclose(Dr - Cr @ np.linalg.solve(Ar, Br), -comp.C @ np.linalg.solve(comp.A, comp.B),
                               rtol=1e-5, atol=1e-9)
    if told:
        Bp, Dp = matrices[4:]
        np.testing.assert_allclose(Dp - Cr @ np.linalg.solve(Ar, Bp), -comp.C @ np.linalg.solve(comp.A, comp.B_pilot),
                                   rtol=1e-4, atol=1e-9)
    assert record["full_order"] == comp.order
    assert record["regulator_norm"] == pytest.approx(np.linalg.norm(comp.regulator))
    assert record["kalman_gain_norm"] == pytest.approx(np.linalg.norm(comp.filter))
    removed = sorted(abs(p) for p in np.linalg.eigvals(comp.A) if abs(p) > fastest)
    assert record["residualised_poles_radps"] == pytest.approx(removed, rel=1e-6)
    assert record["fastest_pole_kept_radps"] == pytest.approx(max(kept), rel=1e-6)


def test_the_designer_schedules_one_compensator_per_axis_with_zero_static_gains(seed):
    from fcs_design.design.targets import design_targets
    from fcs_design.qualities.flying_qualities import level_bounds

    problem, _, config, plants = seed
    spec = problem.flying_qualities
    targets = design_targets(level_bounds(spec, 1), config.margin, config.roll_time_constant_min_s, spec)
    config = dataclasses.replace(config, designer_settings={"recovery": 20.0})
    result = lqg_ltr.LQGLTR().design(plants, targets, config)
    assert result.designer == "lqg_ltr" and result.success and not result.relaxed
    assert all(not np.any(v) and len(v) == 3 for v in result.gains.values()) and set(result.gains) == set(config.gains)
    comps = {c.axis: c for c in result.compensators}
    assert list(comps) == ["longitudinal", "lateral"]
    for axis, c in comps.items():
        assert c.conditions == ("C1", "C2", "C3")
        for i, name in enumerate(c.conditions):
            inputs, outputs, pilot, matrices, record = lqg_ltr._points_axis(plants.axis(axis).loops[i],
                                                                            {"recovery": 20.0},
                                                                            dict(plants.surface_limits_rad))
            assert (c.inputs, c.outputs, c.pilot) == (inputs, outputs, pilot)
            point = c.points[i]
            assert point[0] == name and len(point) == 7
            for got, want in zip(point[1:], matrices):
                np.testing.assert_allclose(np.array(got, dtype=float).reshape(want.shape), want, rtol=1e-9, atol=1e-12)
            assert result.report["conditions"][i][axis] == record
    orders = ", ".join(f"{c.axis} order {len(c.points[0][1])}" for c in result.compensators)
    assert result.summary == (f"LQG/LTR: q = 20, a compensator per condition ({orders} after residualising its "
                              "fast modes)")
    assert result.report["recovery"] == 20.0 and result.report["status"] == "designed"
    assert result.report["not_posed"] == [n for n, r in targets.requirements.items() if r.target(targets) is not None]
    assert [c["condition"] for c in result.report["conditions"]] == ["C1", "C2", "C3"]


def test_a_pole_is_fast_by_its_modulus_not_its_real_part():
    # a lightly damped pair -50 ± 200j (|p| = 206) beside a slow pole: residualised at 100 rad/s
    A = np.array([[-50.0, 200.0, 0.0], [-200.0, -50.0, 0.0], [0.0, 0.0, -1.0]])
    B, C, D = np.array([[1.0], [1.0], [1.0]]), np.array([[1.0, 0.0, 1.0]]), np.zeros((1, 1))
    Ar, Br, Cr, Dr, removed = lqg_ltr.residualise(A, B, C, D, 100.0)
    assert Ar.shape == (1, 1) and Ar[0, 0] == pytest.approx(-1.0) and len(removed) == 2
    np.testing.assert_allclose(Dr - Cr @ np.linalg.solve(Ar, Br), -C @ np.linalg.solve(A, B), rtol=1e-9)


def test_every_pole_residualised_leaves_a_feedthrough_of_order_zero(seed):
    _, _, _, plants = seed
    loop = plants.axis("longitudinal").loops[0]
    inputs, outputs, pilot, matrices, record = lqg_ltr._points_axis(loop, {"max_pole_radps": 1e-9},
                                                                    dict(plants.surface_limits_rad))
    assert record["order"] == 0 and record["fastest_pole_kept_radps"] == 0.0 and matrices[0].shape == (0, 0)
    comp = lqg_ltr.design_compensator(loop, 100.0, {}, dict(plants.surface_limits_rad))
    np.testing.assert_allclose(matrices[3], -comp.C @ np.linalg.solve(comp.A, comp.B), rtol=1e-4, atol=1e-9)


def test_the_settings_reach_the_regulator_the_poles_kept_and_the_pilots_path(seed):
    from fcs_design.design.targets import design_targets
    from fcs_design.qualities.flying_qualities import level_bounds

    problem, _, config, plants = seed
    limits = dict(plants.surface_limits_rad)
    loop = plants.axis("lateral").loops[2]
    settings = {"control_weight": 4.0, "max_pole_radps": 0.05}
    _, _, _, matrices, record = lqg_ltr._points_axis(loop, settings, limits)
    comp = lqg_ltr.design_compensator(loop, 100.0, {"control_weight": 4.0}, limits)
    assert record["regulator_norm"] == pytest.approx(np.linalg.norm(comp.regulator))
    kept = [abs(p) for p in np.linalg.eigvals(comp.A) if abs(p) <= 0.05]
    assert record["order"] == len(kept) == matrices[0].shape[0] and 0 < len(kept) < 3
    # the designer without the pilot's path, its settings' defaults: outputs are still the surfaces
    spec = problem.flying_qualities
    targets = design_targets(level_bounds(spec, 1), config.margin, config.roll_time_constant_min_s, spec)
    import time

    t0 = time.perf_counter()
    result = lqg_ltr.LQGLTR().design(plants, targets, dataclasses.replace(config, designer_settings={
        "pilot_to_estimator": False}), relaxed=True)
    wall = time.perf_counter() - t0
    comps = {c.axis: c for c in result.compensators}
    assert comps["lateral"].outputs == ("aileron", "rudder") and comps["lateral"].pilot == ()
    assert all(len(p) == 5 for p in comps["lateral"].points)
    assert result.report["recovery"] == 100.0 and result.summary.startswith("LQG/LTR: q = 100, ")
    assert result.relaxed is True and result.schedule == config.schedule and result.objective == config.objective
    assert result.coefficients == {} and result.qbar_ref_pa == 1.0 and result.violations == ()
    assert result.build_time_s == 0.0 and 0.0 < result.solve_time_s <= wall
    assert result.report["name"] == ("LQG/LTR (scipy solve_continuous_are: regulator and Kalman filter), fast modes "
                                     "residualised")
    assert result.report["poses"] == ["an LQR cost (Bryson's weights), recovered at the plant input by a Kalman "
                                      "filter on the laws' measured signals"]


def test_a_lateral_only_design_has_one_compensator(seed):
    from fcs_design.design.run import build_plants
    from fcs_design.design.targets import design_targets
    from fcs_design.qualities.flying_qualities import level_bounds

    problem, analysis, config, _ = seed
    lateral = dataclasses.replace(config, gains=("K_p", "K_r"))
    plants = build_plants(analysis, lateral)
    spec = problem.flying_qualities
    targets = design_targets(level_bounds(spec, 1), config.margin, config.roll_time_constant_min_s, spec)
    result = lqg_ltr.LQGLTR().design(plants, targets, lateral)
    assert [c.axis for c in result.compensators] == ["lateral"]
    assert all("longitudinal" not in rec and "lateral" in rec for rec in result.report["conditions"])
