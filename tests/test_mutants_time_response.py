"""Tests written against the surviving mutants of qualities/time_response.py and
qualities/analysis.py (benchmarks/mutation.sh time_response): each on what a response
must be, against an independent computation of the same physics (the matrix exponential
of a piecewise-constant command, scipy's lsim, a ramp at the rate limit, a stop)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from fcs_design.laws.closed_loop import Actuator, LoopElements, build
from fcs_design.plant.linear_model import LinearModel
from fcs_design.qualities.time_response import (HELD_FRACTION, Manoeuvre, Response, SurfaceHistory,
                                                saturation_lines, simulate, simulate_many)

METHODS = ("composed", "plain")


def pitch_model(a=-2.0, b=-10.0):
    """q' = a q + b δe: one state, the elevator."""
    return LinearModel("longitudinal", ("q",), ("elevator",), np.array([[a]]), np.array([[b]]))


def exact(A, b, m, t):
    """x(t) of x' = A x + b u(t), x(0) = 0, u the manoeuvre's piecewise-constant command
    (its jumps at 0, d and 2d), by the matrix exponential over each constant piece."""
    n = len(A)
    breaks = sorted({0.0, m.duration_s, 2.0 * m.duration_s, float(t[-1])})
    out = np.empty((n, len(t)))
    x = np.zeros(n)
    for lo, hi in ((lo, hi) for lo, hi in zip(breaks, breaks[1:]) if hi > lo):
        M = np.block([[A, (b * m.command(lo))[:, None]], [np.zeros((1, n + 1))]])
        z = np.concatenate([x, [1.0]])
        k = np.flatnonzero((t >= lo) & (t <= hi))
        out[:, k] = (expm(M[None] * (t[k] - lo)[:, None, None]) @ z)[:, :n].T
        x = (expm(M * (hi - lo)) @ z)[:n]
    return out


# -- the manoeuvres -------------------------------------------------------------------------

def test_the_manoeuvres_are_the_step_pulse_and_doublet_they_name():
    a, d = 0.3, 1.5
    step = Manoeuvre("s", "longitudinal", "elevator", "step", a, 0.0, 5.0)
    pulse = Manoeuvre("p", "longitudinal", "elevator", "pulse", a, d, 5.0)
    doublet = Manoeuvre("d", "lateral", "rudder", "doublet", a, d, 5.0)
    assert [step.command(t) for t in (-1e-9, 0.0, 0.7, 4.0)] == [0.0, a, a, a]
    assert [pulse.command(t) for t in (-1e-9, 0.0, d - 1e-9, d, 3.0)] == [0.0, a, a, 0.0, 0.0]
    assert [doublet.command(t) for t in (-1e-9, 0.0, d - 1e-9, d, 2 * d - 1e-9, 2 * d, 4.0)] == \
        [0.0, a, a, -a, -a, 0.0, 0.0]
    with pytest.raises(ValueError, match="ramp"):
        Manoeuvre("r", "longitudinal", "elevator", "ramp", a, d, 5.0).command(0.0)


# -- linear loops: the exact solution -----------------------------------------------------

@pytest.mark.parametrize("method", METHODS)
def test_an_ideal_loop_flies_the_exact_solution_of_its_command(method):
    """q' = −2q − 10δ, δ = u + K q: q is the matrix exponential's, δ the command plus K q, for
    a step, a pulse and a doublet flown together (each to its own end) and two gains."""
    loop = build(pitch_model(), ("K_q",))
    flown = (Manoeuvre("s", "longitudinal", "elevator", "step", -0.05, 0.0, 1.3),
             Manoeuvre("p", "longitudinal", "elevator", "pulse", -0.05, 0.4, 2.0),
             Manoeuvre("d", "longitudinal", "elevator", "doublet", 0.05, 0.3, 1.5))
    gains = [{"K_q": 0.3}, {"K_q": 0.0}]
    out = simulate_many([loop, loop], gains, flown, method=method)
    for m, r in zip(flown, out):
        t = r.time_s
        assert t[1] - t[0] == pytest.approx(0.02) and t[-1] == pytest.approx(m.end_s, abs=0.02)
        assert t[-1] >= m.end_s - 1e-12 and t[-2] < m.end_s
        u = np.array([m.command(s + 1e-12) for s in t])     # the command just after each sample
        for row, g in enumerate(gains):
            k = g["K_q"]
            q = exact(np.array([[-2.0 - 10.0 * k]]), np.array([-10.0]), m, t)[0]
            scale = np.max(np.abs(q))
            assert np.max(np.abs(r.states["q"][row] - q)) < 1e-6 * scale, (m.name, row)
            assert np.array_equal(r.signals["K_q"][row], r.states["q"][row])
            assert r.final_state("q")[row] == r.states["q"][row, -1]
            assert r.final_signal("K_q")[row] == r.signals["K_q"][row, -1]
            delta = r.surfaces["elevator"].deflection_rad[row]
            jumps = np.isin(np.round(t, 9), np.round([m.duration_s, 2 * m.duration_s], 9))
            expected = u + k * r.states["q"][row]
            np.testing.assert_allclose(delta[~jumps], expected[~jumps], rtol=0, atol=1e-15)
            h = r.surfaces["elevator"]
            assert h.surface == "elevator" and h.rate_radps is None and h.peak_rate_radps is None
            assert h.peak_rad[row] == pytest.approx(np.max(np.abs(delta)))
            assert not h.position_limit_reached[row] and not h.rate_limit_reached[row]
            assert not h.beyond_limits[row]


def test_a_unit_gain_on_an_ideal_surface_is_fed_back_too():
    """Every loop with K_q = 1: δ = u + q, q' = −12 q − 10 u."""
    m = Manoeuvre("s", "longitudinal", "elevator", "step", -0.05, 0.0, 0.5)
    r = simulate([build(pitch_model(), ("K_q",))] * 2, [{"K_q": 1.0}] * 2, m, dt_s=0.005)
    q = exact(np.array([[-12.0]]), np.array([-10.0]), m, r.time_s)[0]
    np.testing.assert_allclose(r.states["q"], [q, q], rtol=0, atol=1e-6 * np.max(np.abs(q)))
    np.testing.assert_allclose(r.surfaces["elevator"].deflection_rad, m.amplitude_rad + r.states["q"], rtol=0,
                               atol=1e-15)


def test_the_step_follows_the_fastest_root_of_the_loops_flown():
    """0.02 s, or 0.4 / |fastest root|, never below 0.2 ms; a given step is kept."""
    loop = build(pitch_model(), ("K_q",))
    m = Manoeuvre("s", "longitudinal", "elevator", "step", -0.01, 0.0, 0.05)

    def step(gains, dt_s=None):
        t = simulate([loop] * len(gains), [{"K_q": k} for k in gains], m, dt_s=dt_s).time_s
        return t[1] - t[0]

    assert step([0.0]) == pytest.approx(0.02)
    assert step([0.0, 19.8]) == pytest.approx(0.4 / 200.0)          # root −2 − 198 = −200 rad/s
    assert step([-0.2 + 1e5]) == pytest.approx(2e-4)                 # 10⁶ rad/s: the floor
    assert step([0.0], dt_s=0.005) == pytest.approx(0.005)


# -- the limits -------------------------------------------------------------------------------

def _unit_step(act, sign, duration_s, method):
    """A ±1 rad elevator step through the actuator ``act`` on pitch_model(-1, -10), K_q = 0:
    (loop, manoeuvre, response)."""
    elements = LoopElements(actuators=(act,))
    loop = build(pitch_model(-1.0, -10.0), ("K_q",), elements)
    m = Manoeuvre("big", "longitudinal", "elevator", "step", sign * 1.0, 0.0, duration_s)
    return loop, m, simulate([loop], [{"K_q": 0.0}], m, elements, method=method)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_rate_limited_actuator_ramps_at_its_limit_into_its_stop(method, sign):
    """ωa = 20 rad/s, a 1 rad step: ωa(u − δ) ≥ 18 rad/s, far past 0.5 rad/s, so δ = 0.5 t
    exactly until the 0.1 rad stop, and held there; the recorded rate is the limit, then 0."""
    act = Actuator("elevator", 20.0, position_limit_rad=0.1, rate_limit_radps=0.5)
    loop, m, r = _unit_step(act, sign, 1.0, method)
    h = r.surfaces["elevator"]
    t, d, rate = r.time_s, h.deflection_rad[0], h.rate_radps[0]
    assert t[1] - t[0] == pytest.approx(0.02) and h.surface == "elevator"
    ramp = t <= 0.18 + 1e-9
    np.testing.assert_allclose(d[ramp], sign * 0.5 * t[ramp], rtol=0, atol=1e-12)
    np.testing.assert_allclose(rate[ramp], sign * 0.5, rtol=0, atol=1e-12)
    stop = t >= 0.24 - 1e-9
    assert np.all(d[stop] == sign * 0.1) and np.all(rate[stop] == 0.0)
    assert np.all(np.abs(d) <= 0.1) and np.all(np.abs(rate) <= 0.5)
    assert h.peak_rad[0] == pytest.approx(0.1, rel=1e-12) and h.peak_rate_radps[0] == pytest.approx(0.5, rel=1e-12)
    assert h.position_limit_reached[0] and h.rate_limit_reached[0] and not h.beyond_limits[0]
    # flown without the elements' limits, the same loop is the linear lag 1 − e^{−20t}
    linear = simulate([loop], [{"K_q": 0.0}], m, None, dt_s=0.005, method=method).surfaces["elevator"]
    tl = np.arange(linear.deflection_rad.shape[1]) * 0.005
    np.testing.assert_allclose(linear.deflection_rad[0], sign * (1.0 - np.exp(-20.0 * tl)), rtol=0, atol=1e-6)
    assert linear.position_limit_rad is None and not linear.position_limit_reached[0]
    on_pos, on_rate, at_end = h.held()
    assert np.count_nonzero(stop) / len(t) <= on_pos[0] <= (np.count_nonzero(stop) + 2) / len(t)
    assert np.count_nonzero(ramp) / len(t) <= on_rate[0] <= (np.count_nonzero(ramp) + 2) / len(t)
    assert at_end[0]
    # the airframe flies the limited deflection: q' = −q − 10 δ (central differences, away from the corners)
    q = r.states["q"][0]
    smooth = (t > 0.05) & (np.abs(t - 0.2) > 0.06) & (t < 0.95)
    np.testing.assert_allclose(np.gradient(q, t)[smooth], (-q - 10.0 * d)[smooth], rtol=0, atol=1e-3)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_an_actuator_without_a_rate_limit_lags_into_its_stop(method, sign):
    """ωa = 2 rad/s, no rate limit: δ = 1 − e^{−2t} (RK4, 1e-8) until the 0.1 rad stop at
    t = −ln 0.9 / 2 = 0.053 s, then held; its rate ωa(u − δ), never called a rate limit."""
    act = Actuator("elevator", 2.0, position_limit_rad=0.1)
    loop, m, r = _unit_step(act, sign, 0.5, method)
    h = r.surfaces["elevator"]
    t, d = r.time_s, h.deflection_rad[0]
    free = t <= 0.04 + 1e-9
    np.testing.assert_allclose(d[free], sign * (1.0 - np.exp(-2.0 * t[free])), rtol=0, atol=1e-8)
    np.testing.assert_allclose(h.rate_radps[0][free], sign * 2.0 * (1.0 - np.abs(d[free])), rtol=0, atol=1e-12)
    assert np.all(d[t >= 0.08 - 1e-9] == sign * 0.1)
    assert np.all(h.rate_radps[0][t >= 0.08 - 1e-9] == 0.0)
    assert h.position_limit_reached[0] and not h.rate_limit_reached[0] and not h.beyond_limits[0]
    assert h.peak_rate_radps[0] == pytest.approx(2.0)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_second_order_actuator_holds_its_rate_state_and_its_stop(method, sign):
    """ω = 40 rad/s, ζ = 0.7: its rate state rises to the 0.5 rad/s limit and stays there, so δ
    ramps at exactly 0.5 rad/s into the 0.1 rad stop, where it stays."""
    act = Actuator("elevator", natural_frequency_radps=40.0, damping_ratio=0.7, position_limit_rad=0.1,
                   rate_limit_radps=0.5)
    loop, m, r = _unit_step(act, sign, 1.0, method)
    h = r.surfaces["elevator"]
    t, d, rate = r.time_s, h.deflection_rad[0], h.rate_radps[0]
    held = np.flatnonzero(np.abs(rate) >= 0.5 * (1 - 1e-12))
    assert held.size > 5 and held[0] < 10
    # on the rate limit, each step moves δ by r·dt until the stop
    k = held[0]
    while abs(d[k + 1]) < 0.1 - 0.5 * (t[1] - t[0]):
        assert d[k + 1] - d[k] == pytest.approx(sign * 0.5 * (t[k + 1] - t[k]), rel=1e-9)
        k += 1
    assert np.all(d[-10:] == sign * 0.1) and np.all(np.abs(d) <= 0.1) and np.all(np.abs(rate) <= 0.5)
    assert np.all(rate[-10:] == 0.0)          # on its stop it does not move: not on its rate limit
    assert h.peak_rad[0] == pytest.approx(0.1, rel=1e-12) and h.peak_rate_radps[0] == pytest.approx(0.5, rel=1e-12)
    assert h.position_limit_reached[0] and h.rate_limit_reached[0] and not h.beyond_limits[0]


def test_within_its_limits_an_actuated_loop_is_the_linear_one():
    """The closed loop with its actuator (limits far away) against the matrix exponential (a 5 ms
    step: RK4's error is then below 1e-6 of the peak)."""
    act = Actuator("elevator", 20.0, position_limit_rad=1.0, rate_limit_radps=10.0)
    elements = LoopElements(actuators=(act,))
    loop = build(pitch_model(), ("K_q",), elements)
    m = Manoeuvre("d", "longitudinal", "elevator", "doublet", 0.02, 0.4, 1.5)
    for method in METHODS:
        r = simulate([loop], [{"K_q": 0.3}], m, elements, dt_s=0.005, method=method)
        x = exact(loop.matrix({"K_q": 0.3}), loop.pilot_column("elevator"), m, r.time_s)
        np.testing.assert_allclose(r.states["q"][0], x[0], rtol=0, atol=1e-6 * np.max(np.abs(x[0])))
        np.testing.assert_allclose(r.surfaces["elevator"].deflection_rad[0], x[1], rtol=0,
                                   atol=1e-6 * np.max(np.abs(x[1])))


# -- the prefilter ----------------------------------------------------------------------------

@pytest.mark.parametrize("method", METHODS)
def test_a_prefiltered_command_is_the_lead_lag_step_response_times_the_command_gain(method):
    """An ideal surface behind K_c (T_lead s + 1)/(T_lag s + 1): δ = K_c a (1 + c e^{−t/τ}), c = T_lead/T_lag − 1,
    τ = T_lag, and q' = −2q − 10δ gives q = −10 K_c a ((1 − e^{−2t})/2 + c (e^{−t/τ} − e^{−2t})/(2 − 1/τ));
    a loop without a prefilter, flown beside it, keeps the plain step; the step follows 0.4 T_lag
    (RK4's error at h/τ = 0.4: 1e-4 of the peak)."""
    # α' = −α, undriven: the airframe's second state stays 0 beside the prefilter's, appended last
    model = LinearModel("longitudinal", ("alpha", "q"), ("elevator",), np.array([[-1.0, 0.0], [0.0, -2.0]]),
                        np.array([[0.0], [-10.0]]))
    loop = build(model, ("K_q",))
    a, kc, lead, lag = -0.02, 2.0, 0.05, 0.01
    m = Manoeuvre("s", "longitudinal", "elevator", "step", a, 0.0, 0.5)
    r = simulate([loop, loop], [{"K_q": 0.0}, {"K_q": 0.0}], m, method=method,
                 pilot_gains=[{"elevator": kc}, None], pilot_prefilters=[{"elevator": (lead, lag)}, None])
    t = r.time_s
    assert t[1] - t[0] == pytest.approx(0.4 * lag)
    c = lead / lag - 1.0
    d = r.surfaces["elevator"].deflection_rad
    np.testing.assert_allclose(d[0], kc * a * (1.0 + c * np.exp(-t / lag)), rtol=0, atol=1e-4 * abs(kc * a * lead / lag))
    assert np.all(d[1] == a)
    q = -10.0 * kc * a * ((1.0 - np.exp(-2.0 * t)) / 2.0 + c * (np.exp(-t / lag) - np.exp(-2.0 * t)) / (2.0 - 1.0 / lag))
    np.testing.assert_allclose(r.states["q"][0], q, rtol=0, atol=1e-4 * np.max(np.abs(q)))
    q1 = -10.0 * a * (1.0 - np.exp(-2.0 * t)) / 2.0
    np.testing.assert_allclose(r.states["q"][1], q1, rtol=0, atol=1e-6 * np.max(np.abs(q1)))
    # every loop flown with the prefilter: the same response as beside one without
    alone = simulate([loop], [{"K_q": 0.0}], m, method=method, pilot_gains=[{"elevator": kc}],
                     pilot_prefilters=[{"elevator": (lead, lag)}])
    np.testing.assert_allclose(alone.surfaces["elevator"].deflection_rad[0], d[0], rtol=0, atol=1e-15)


# -- what a surface's history says --------------------------------------------------------------

def test_a_history_reports_its_peaks_and_its_time_on_each_limit():
    p, r = 0.1, 0.5
    deflection = np.array([[0.0, 0.05, p, p, p * (1 - 1e-10), 0.08, 0.02, 0.0],
                           [0.0, -p, -p, -p, -p, -p, -p, -p],
                           [0.0, 0.01, 0.02, 0.03, 0.02, 0.01, 0.0, p * (1 - 1e-8)]])
    rate = np.array([[r, r, 0.0, 0.0, 0.0, -r * (1 - 1e-7), -0.3, 0.0],
                     [-r, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                     [0.1, 0.1, 0.1, -0.1, -0.1, -0.1, 0.0, r * (1 - 1e-5)]])
    h = SurfaceHistory("elevator", deflection, rate, p, r)
    assert h.rows == 3
    np.testing.assert_array_equal(h.peak_rad, [p, p, p * (1 - 1e-8)])
    np.testing.assert_array_equal(h.peak_rate_radps, [r, r, r * (1 - 1e-5)])
    np.testing.assert_array_equal(h.position_limit_reached, [True, True, False])
    np.testing.assert_array_equal(h.rate_limit_reached, [True, True, False])
    on_pos, on_rate, at_end = h.held()
    np.testing.assert_array_equal(on_pos, [3 / 8, 7 / 8, 0.0])
    np.testing.assert_array_equal(on_rate, [3 / 8, 1 / 8, 0.0])
    np.testing.assert_array_equal(at_end, [False, True, False])
    assert not h.beyond_limits.any()
    over = SurfaceHistory("elevator", deflection * (1 + 1e-8), rate, p, r)
    np.testing.assert_array_equal(over.beyond_limits, [True, True, False])
    fast = SurfaceHistory("elevator", deflection, rate * (1 + 1e-5), p, r)
    np.testing.assert_array_equal(fast.beyond_limits, [True, True, False])
    # within round-off of the limits is not beyond them
    assert not SurfaceHistory("elevator", deflection * (1 + 1e-10), rate * (1 + 1e-7), p, r).beyond_limits.any()
    # no limits: nothing reached, held or beyond
    free = SurfaceHistory("elevator", deflection * 10, rate * 10, None, None)
    assert not free.position_limit_reached.any() and not free.rate_limit_reached.any()
    assert not free.beyond_limits.any() and free.position_limit_reached.shape == (3,)
    assert [list(x) for x in free.held()] == [[0.0] * 3, [0.0] * 3, [False] * 3]
    # an ideal surface (no rate history) with a position limit: its rate is never on a limit
    ideal = SurfaceHistory("elevator", deflection, None, p, r)
    assert ideal.peak_rate_radps is None and not ideal.rate_limit_reached.any()
    np.testing.assert_array_equal(ideal.held()[1], [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(ideal.beyond_limits, [False, False, False])
    # no samples: no share, and no crash
    empty = SurfaceHistory("elevator", np.zeros((2, 0)), np.zeros((2, 0)), p, r)
    assert [x.tolist() for x in empty.held()] == [[0.0, 0.0], [0.0, 0.0], [False, False]]


def test_a_surface_held_on_a_limit_is_said_to_leave_the_manoeuvre_unflown():
    p, r = math.radians(5.0), math.radians(20.0)
    n = 20
    held_pos = np.r_[np.zeros(8), np.full(12, p)]                       # 60 % on the stop, and at the end
    held_rate = np.r_[np.full(11, r), np.zeros(9)]                      # 55 % on the rate limit
    brief = np.r_[np.zeros(9), np.full(10, -p), 0.0]                    # 50 %: not more than half
    deflection = np.stack([held_pos, np.linspace(0, 0.5 * p, n), brief, np.r_[np.zeros(19), -p]])
    rate = np.stack([np.zeros(n), held_rate, np.zeros(n), np.zeros(n)])
    h = SurfaceHistory("rudder", deflection, rate, p, r)
    m = Manoeuvre("rudder_doublet", "lateral", "rudder", "doublet", 0.05, 1.0, 10.0)
    flown = {"rudder_doublet": {"conditions": ("A", "B", "C", "D"),
                                "closed_loop": Response(m, np.arange(n) * 0.5, {}, {}, {"rudder": h})}}
    assert HELD_FRACTION == 0.5
    assert saturation_lines(flown) == (
        ("A", "A: rudder_doublet: the rudder stays on its position limit 5 deg (60 % of the response, and at its "
              "end): the manoeuvre is not flown by the loop"),
        ("B", "B: rudder_doublet: the rudder stays on its rate limit 20 deg/s (55 % of the response): the "
              "manoeuvre is not flown by the loop"),
        ("D", "D: rudder_doublet: the rudder stays on its position limit 5 deg (5 % of the response, and at its "
              "end): the manoeuvre is not flown by the loop"))


@pytest.mark.parametrize("method", METHODS)
def test_a_washed_out_yaw_damper_leaves_a_steady_yaw_rate_alone(method):
    """r' = −2 r + 2 δr, δr = u + K_r y, y = r − z, z' = (r − z)/τ (s/(s + 1/τ) on r): the
    history is the matrix exponential of that hand-built loop; in the steady turn y → 0, so
    r → u and the rudder → u (without the washout r → 2u/(2 − 2K_r) against a held rudder)."""
    from fcs_design.laws.closed_loop import Washout

    model = LinearModel("lateral", ("r",), ("rudder",), np.array([[-2.0]]), np.array([[2.0]]))
    k, tau, u = -0.4, 0.5, 0.05
    m = Manoeuvre("turn", "lateral", "rudder", "step", u, 0.0, 10.0)
    washed = LoopElements(washouts=(Washout("r", tau),))
    r = simulate([build(model, ("K_r",), washed)], [{"K_r": k}], m, washed, method=method)
    A = np.array([[-2.0 + 2.0 * k, -2.0 * k], [1.0 / tau, -1.0 / tau]])
    x = exact(A, np.array([2.0, 0.0]), m, r.time_s)
    np.testing.assert_allclose(r.states["r"][0], x[0], rtol=0, atol=1e-7 * np.max(np.abs(x[0])))
    np.testing.assert_allclose(r.signals["K_r"][0], x[0] - x[1], rtol=0, atol=1e-7 * np.max(np.abs(x[0])))
    assert r.final_state("r")[0] == pytest.approx(u, rel=1e-4)
    assert r.surfaces["rudder"].deflection_rad[0, -1] == pytest.approx(u, rel=1e-4)
    plain = simulate([build(model, ("K_r",))], [{"K_r": k}], m, method=method)
    assert plain.final_state("r")[0] == pytest.approx(2.0 * u / (2.0 - 2.0 * k), rel=1e-6)
    assert plain.surfaces["rudder"].deflection_rad[0, -1] == pytest.approx(u + k * 2.0 * u / 2.8, rel=1e-6)


def test_a_surface_held_but_left_before_the_end_and_a_rate_held_exactly_half_the_time():
    p, r, n = math.radians(5.0), math.radians(20.0), 20
    deflection = np.stack([np.r_[np.zeros(4), np.full(13, p), np.zeros(3)], np.zeros(n)])   # 65 %, not at the end
    rate = np.stack([np.zeros(n), np.r_[np.full(10, r), np.zeros(10)]])                     # exactly 50 %: flown
    m = Manoeuvre("pitch_step", "longitudinal", "elevator", "step", 0.05, 0.0, 10.0)
    flown = {"pitch_step": {"conditions": ("A", "B"), "closed_loop": Response(
        m, np.arange(n) * 0.5, {}, {}, {"elevator": SurfaceHistory("elevator", deflection, rate, p, r)})}}
    assert saturation_lines(flown) == (
        ("A", "A: pitch_step: the elevator stays on its position limit 5 deg (65 % of the response): the "
              "manoeuvre is not flown by the loop"),)


# -- condition_responses: which conditions fly what, with which loop ---------------------------

def _analysis(*conditions):
    """A stand-in for ProblemAnalysis: (name, longitudinal model, lateral model) per condition."""
    from types import SimpleNamespace

    return SimpleNamespace(conditions=tuple(
        SimpleNamespace(name=name, open_loop=SimpleNamespace(longitudinal=lon, lateral=lat))
        for name, lon, lat in conditions))


def yaw_model(a=-2.0):
    return LinearModel("lateral", ("r",), ("rudder",), np.array([[a]]), np.array([[2.0]]))


PITCH = Manoeuvre("pitch_step", "longitudinal", "elevator", "step", -0.02, 0.0, 0.6)
AILERON = Manoeuvre("aileron_step", "lateral", "aileron", "step", 0.02, 0.0, 0.6)
RUDDER = Manoeuvre("rudder_step", "lateral", "rudder", "step", 0.02, 0.0, 0.6)


def test_only_the_conditions_modelling_a_manoeuvres_axis_and_surface_fly_it():
    """C1 has no lateral model, C2 no longitudinal one; neither has an aileron: the pitch step
    is C1's alone, the rudder step C2's, the aileron step nobody's (and no manoeuvre after an
    unflown one is lost)."""
    from fcs_design.qualities.time_response import condition_responses, row_of

    analysis = _analysis(("C1", pitch_model(), None), ("C2", None, yaw_model()))
    gains = {"C1": {"K_q": 0.3}, "C2": {"K_r": -0.4}}
    out = condition_responses(analysis, gains, LoopElements(), (AILERON, PITCH, RUDDER))
    assert list(out) == ["pitch_step", "rudder_step"]
    assert out["pitch_step"]["conditions"] == ("C1",) and out["rudder_step"]["conditions"] == ("C2",)
    assert row_of(out["rudder_step"], "C2") == 0 and row_of(out["rudder_step"], "C1") is None
    assert row_of({"conditions": ("C1", "C2")}, "C2") == 1 and row_of({"conditions": ("C1",)}, "C9") is None
    for name, model, k, surface in (("pitch_step", pitch_model(), 0.3, "elevator"), ("rudder_step", yaw_model(), -0.4, "rudder")):
        m = PITCH if name == "pitch_step" else RUDDER
        closed, opened = out[name]["closed_loop"], out[name]["open_loop"]
        x = exact(np.array([[model.A[0, 0] + model.B[0, 0] * k]]), model.B[:, 0], m, closed.time_s)[0]
        state = model.states[0]
        np.testing.assert_allclose(closed.states[state][0], x, rtol=0, atol=1e-6 * np.max(np.abs(x)))
        x0 = exact(model.A, model.B[:, 0], m, opened.time_s)[0]          # the open loop: every gain zero
        np.testing.assert_allclose(opened.states[state][0], x0, rtol=0, atol=1e-6 * np.max(np.abs(x0)))
        assert np.all(opened.surfaces[surface].deflection_rad[0] == m.amplitude_rad)


def test_models_of_different_states_are_not_flown_together_and_the_other_axis_still_is():
    from fcs_design.qualities.time_response import condition_responses

    two_state = LinearModel("longitudinal", ("alpha", "q"), ("elevator",), np.array([[-1.0, 1.0], [-4.0, -1.0]]),
                            np.array([[0.0], [-10.0]]))
    analysis = _analysis(("C1", pitch_model(), yaw_model()), ("C2", two_state, yaw_model(-3.0)))
    gains = {"C1": {"K_q": 0.1, "K_r": -0.4}, "C2": {"K_q": 0.1, "K_r": -0.4}}
    out = condition_responses(analysis, gains, LoopElements(), (PITCH, RUDDER))
    assert list(out) == ["rudder_step"] and out["rudder_step"]["conditions"] == ("C1", "C2")


def test_the_closed_loop_flies_each_conditions_command_gain_prefilter_and_compensator():
    """C1: K_c = 2 behind (0.05 s + 1)/(0.01 s + 1); C2: neither (K_c 1, no prefilter): the surface
    of each is its own; each condition's compensator matrices are its own (u += 0.5 q at C1, 0 at C2)."""
    from fcs_design.laws.elements import StateSpace
    from fcs_design.qualities.time_response import condition_responses

    lead, lag, kc = 0.05, 0.01, 2.0
    comp = StateSpace("longitudinal", ("K_q",), ("elevator",),
                      (("C1", ((-1.0,),), ((0.0,),), ((0.0,),), ((0.5,),)), ("C2", ((-1.0,),), ((0.0,),), ((0.0,),), ((0.0,),))))
    elements = LoopElements(compensators=(comp,))
    analysis = _analysis(("C1", pitch_model(), None), ("C2", pitch_model(), None))
    gains = {"C1": {"K_q": 0.0}, "C2": {"K_q": 0.0}}
    out = condition_responses(analysis, gains, elements, (PITCH,), command_gains={"C1": {"elevator": kc}},
                              prefilters={"C1": {"elevator": (lead, lag)}})["pitch_step"]
    closed, t = out["closed_loop"], out["closed_loop"].time_s
    assert t[1] - t[0] == pytest.approx(0.4 * lag)
    a, c = PITCH.amplitude_rad, lead / lag - 1.0
    q1 = closed.states["q"][0]
    np.testing.assert_allclose(closed.surfaces["elevator"].deflection_rad[0],
                               kc * a * (1.0 + c * np.exp(-t / lag)) + 0.5 * q1, rtol=0, atol=1e-4 * abs(kc * a * lead / lag))
    assert np.all(closed.surfaces["elevator"].deflection_rad[1] == a)
    x = exact(np.array([[-2.0]]), np.array([-10.0]), PITCH, t)[0]
    np.testing.assert_allclose(closed.states["q"][1], x, rtol=0, atol=1e-6 * np.max(np.abs(x)))
    # what the loop adds to the pilot's command, per condition (results.json's peak of the compensator's part)
    d = closed.surfaces["elevator"].deflection_rad
    np.testing.assert_array_equal(closed.surfaces["elevator"].summary["peak_less_command_rad"],
                                  np.max(np.abs(d - a), axis=1))
    assert closed.surfaces["elevator"].summary["peak_less_command_rad"][1] == 0.0
    # the open loop: the pilot's input on the bare airframe, no command gain, prefilter or compensator
    assert np.all(out["open_loop"].surfaces["elevator"].deflection_rad == a)


@pytest.mark.parametrize("with_prefilter", [False, True])
def test_conditions_flown_a_block_at_a_time_take_the_step_of_them_all(monkeypatch, with_prefilter):
    """C2's loop is fast (a root at −200 rad/s), or its prefilter's lag short (2 ms): flown one
    condition a block, C1 still takes C2's step, and its numbers are those of flying both at once."""
    import fcs_design.qualities.time_response as tr

    analysis = _analysis(("C1", pitch_model(), None), ("C2", pitch_model(), None))
    gains = {"C1": {"K_q": 0.1}, "C2": {"K_q": 0.1 if with_prefilter else 19.8}}
    prefilters = {"C2": {"elevator": (0.004, 0.002)}} if with_prefilter else None
    together = tr.condition_responses(analysis, gains, LoopElements(), (PITCH,), prefilters=prefilters)["pitch_step"]
    monkeypatch.setattr(tr, "BLOCK_CONDITIONS", 1)
    blocked = tr.condition_responses(analysis, gains, LoopElements(), (PITCH,), prefilters=prefilters)["pitch_step"]
    step = together["closed_loop"].time_s[1]
    assert step == pytest.approx(0.4 * 0.002 if with_prefilter else 0.4 / 200.0)
    for which in ("open_loop", "closed_loop"):
        assert np.array_equal(blocked[which].time_s, together[which].time_s)
        q = together[which].states["q"]          # round-off aside: C1 flown alone has no prefilter state
        np.testing.assert_allclose(blocked[which].states["q"], q, rtol=0, atol=1e-12 * np.max(np.abs(q)))


@pytest.mark.parametrize("method", METHODS)
def test_a_compensator_told_the_pilots_command_feeds_it_through_to_the_surface(method):
    """xc' = −xc + Bp δp, δ = δp + 0.5 xc + Dp δp (Bp = 1, Dp = 0.3) behind K_c = 2 on q' = −2q − 10δ:
    the hand-built loop (q, xc)' = [[−2, −5], [0, −1]] (q, xc) + K_c [−13, 1] u, δ = 1.3 K_c u + 0.5 xc."""
    from fcs_design.laws.elements import StateSpace

    comp = StateSpace("longitudinal", ("K_q",), ("elevator",),
                      (("C1", ((-1.0,),), ((0.0,),), ((0.5,),), ((0.0,),), ((1.0,),), ((0.3,),)),), pilot=("elevator",))
    elements = LoopElements(compensators=(comp,))
    loop = build(pitch_model(), ("K_q",), elements)
    m = Manoeuvre("p", "longitudinal", "elevator", "pulse", -0.02, 0.4, 1.5)
    kc = 2.0
    r = simulate([loop], [{"K_q": 0.0}], m, elements, method=method, pilot_gains=[{"elevator": kc}])
    x = exact(np.array([[-2.0, -5.0], [0.0, -1.0]]), kc * np.array([-13.0, 1.0]), m, r.time_s)
    np.testing.assert_allclose(r.states["q"][0], x[0], rtol=0, atol=1e-6 * np.max(np.abs(x[0])))
    t = r.time_s
    u = np.array([m.command(s) for s in t])
    np.testing.assert_allclose(r.surfaces["elevator"].deflection_rad[0], 1.3 * kc * u + 0.5 * x[1], rtol=0,
                               atol=1e-6 * np.max(np.abs(1.3 * kc * u)))


def test_condition_responses_keep_the_first_histories_and_every_conditions_summaries():
    """Two conditions flown in one block, the first's histories kept: each condition's peaks, shares on
    the limits, final values and the laws' peak command are those of its own flight (simulate), the
    rudder's limits (one condition on them, one not) carried over; the peak the loop adds to the
    pilot's command is K_p p on the aileron stepped, the whole deflection on the rudder; the open
    loop's laws command nothing."""
    from fcs_design.qualities.time_response import condition_responses

    model = LinearModel("lateral", ("p", "r"), ("aileron", "rudder"), np.array([[-2.0, 0.0], [0.5, -1.0]]),
                        np.array([[10.0, 0.0], [0.0, 2.0]]))
    rudder = Actuator("rudder", 20.0, position_limit_rad=0.02, rate_limit_radps=0.02)
    elements = LoopElements(actuators=(rudder,))
    gains = {"C1": {"K_p": -0.1, "K_r": -0.8}, "C2": {"K_p": -0.05, "K_r": -0.2}}
    m = Manoeuvre("aileron_step", "lateral", "aileron", "step", 0.05, 0.0, 3.0)
    out = condition_responses(_analysis(("C1", None, model), ("C2", None, model)), gains, elements, (m,),
                              histories=1)["aileron_step"]
    loop = build(model, ("K_p", "K_r"), elements)
    alone = simulate([loop, loop], [gains["C1"], gains["C2"]], m, elements)
    closed = out["closed_loop"]
    assert closed.manoeuvre is m and np.array_equal(closed.time_s, alone.time_s)
    for s in ("p", "r"):
        assert closed.states[s].shape == (1, len(alone.time_s))
        np.testing.assert_allclose(closed.states[s][0], alone.states[s][0], rtol=0, atol=1e-14)
        np.testing.assert_allclose(closed.final_state(s), alone.states[s][:, -1], rtol=0, atol=1e-14)
    h, ref = closed.surfaces["rudder"], alone.surfaces["rudder"]
    assert h.rows == 2 and h.deflection_rad.shape[0] == 1 and h.rate_radps.shape[0] == 1
    assert h.surface == "rudder" and closed.surfaces["aileron"].surface == "aileron"
    assert h.position_limit_rad == 0.02 and h.rate_limit_radps == 0.02
    np.testing.assert_allclose(h.peak_rad, ref.peak_rad, rtol=1e-12)
    np.testing.assert_allclose(h.peak_rate_radps, ref.peak_rate_radps, rtol=1e-12)
    np.testing.assert_array_equal(h.position_limit_reached, [True, False])
    np.testing.assert_array_equal(h.rate_limit_reached, [True, False])
    for mine, theirs in zip(h.held(), ref.held()):
        np.testing.assert_array_equal(mine, theirs)
    a = closed.surfaces["aileron"]
    assert a.rate_radps is None and a.peak_rate_radps is None and a.position_limit_rad is None
    k_p = np.array([[gains["C1"]["K_p"]], [gains["C2"]["K_p"]]])
    k_r = np.array([[gains["C1"]["K_r"]], [gains["C2"]["K_r"]]])
    np.testing.assert_allclose(a.summary["peak_less_command_rad"], np.max(np.abs(k_p * alone.states["p"]), axis=1),
                               rtol=1e-12)
    np.testing.assert_allclose(h.summary["peak_less_command_rad"], ref.peak_rad, rtol=1e-12)
    peaks = closed.summary["feedback_peak_rad"]
    np.testing.assert_allclose(peaks["aileron"], np.max(np.abs(k_p * alone.signals["K_p"]), axis=1), rtol=1e-12)
    np.testing.assert_allclose(peaks["rudder"], np.max(np.abs(k_r * alone.signals["K_r"]), axis=1), rtol=1e-12)
    opened = out["open_loop"]
    assert opened.manoeuvre is m
    assert all(np.all(p == 0.0) for p in opened.summary["feedback_peak_rad"].values())
    np.testing.assert_allclose(opened.surfaces["rudder"].peak_rad, [0.0, 0.0], atol=0)


def test_a_deflection_drifting_into_its_stop_below_the_rate_limit_stops_there_when_steps_are_composed():
    """q' = q − δ with δ = u − 2q through a 20 rad/s actuator (5 rad/s rate limit, 0.2 rad stop):
    the loop diverges slowly (root ≈ +3), δ drifting into the stop at about 0.5 rad/s, far below
    its rate limit: no rate limit acts, the stop holds, and the composed steps are the plain ones."""
    act = Actuator("elevator", 20.0, position_limit_rad=0.2, rate_limit_radps=5.0)
    elements = LoopElements(actuators=(act,))
    loop = build(pitch_model(1.0, -1.0), ("K_q",), elements)
    m = Manoeuvre("s", "longitudinal", "elevator", "step", 0.05, 0.0, 1.0)
    fast, plain = (simulate([loop], [{"K_q": -2.0}], m, elements, method=method) for method in METHODS)
    h = fast.surfaces["elevator"]
    assert h.peak_rad[0] == pytest.approx(0.2, rel=1e-12) and not h.beyond_limits[0]
    assert 0.2 < float(np.max(np.abs(h.rate_radps[0][fast.time_s > 0.2]))) < 1.0
    np.testing.assert_allclose(h.deflection_rad[0], plain.surfaces["elevator"].deflection_rad[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast.states["q"][0], plain.states["q"][0], rtol=0,
                               atol=1e-12 * np.max(np.abs(plain.states["q"][0])))


@pytest.mark.parametrize("method", METHODS)
def test_a_command_switching_a_hair_after_a_sample_is_flown_from_that_sample(method):
    """h = 15 ms: sample 11 is at 0.16499999999999998 s, a hair before the pulse's end at 0.165 s.
    The step from it flies the command after the switch (q is the matrix exponential's with the
    switch at 0.165 s), while the rate recorded at that sample is the actuator's rate at that
    instant, ωa (u(t) − δ), with the command still on: at every sample of both manoeuvres (flown
    together, each to its own end, one rate per sample)."""
    act = Actuator("elevator", 20.0)
    elements = LoopElements(actuators=(act,))
    loop = build(pitch_model(), ("K_q",), elements)
    pulse = Manoeuvre("p", "longitudinal", "elevator", "pulse", -0.05, 0.165, 0.6)
    longer = Manoeuvre("s", "longitudinal", "elevator", "step", -0.05, 0.0, 0.9)
    out = simulate_many([loop], [{"K_q": 0.0}], (pulse, longer), elements, dt_s=0.015, method=method)
    for m, r in zip((pulse, longer), out):
        t = r.time_s
        h = r.surfaces["elevator"]
        assert h.rate_radps.shape == h.deflection_rad.shape == (1, len(t))
        u = np.array([m.command(s) for s in t])
        np.testing.assert_allclose(h.rate_radps[0], 20.0 * (u - h.deflection_rad[0]), rtol=0, atol=1e-13)
    r = out[0]
    assert r.time_s[11] < 0.165 and pulse.command(r.time_s[11]) == -0.05
    x = exact(loop.matrix({"K_q": 0.0}), loop.pilot_column("elevator"), pulse, r.time_s)
    np.testing.assert_allclose(r.states["q"][0], x[0], rtol=0, atol=1e-4 * np.max(np.abs(x[0])))
    ideal = simulate([build(pitch_model(), ("K_q",))], [{"K_q": 0.0}], pulse, dt_s=0.015, method=method)
    q = exact(np.array([[-2.0]]), np.array([-10.0]), pulse, ideal.time_s)[0]
    np.testing.assert_allclose(ideal.states["q"][0], q, rtol=0, atol=1e-6 * np.max(np.abs(q)))


@pytest.mark.parametrize("method", METHODS)
def test_a_rate_limited_actuator_leaves_each_stop_at_its_rate_limit(method):
    """A 1 rad doublet (0.5 s each way) into a ωa = 20 rad/s actuator, 0.5 rad/s, 0.1 rad: δ is the
    trapezoid of the rate limit, up to the stop at 0.2 s, down from 0.5 s to the other stop at
    0.9 s, and back up from 1 s toward 0 (ωa (0 − δ) = 2 rad/s is still clipped to 0.5 rad/s)."""
    act = Actuator("elevator", 20.0, position_limit_rad=0.1, rate_limit_radps=0.5)
    elements = LoopElements(actuators=(act,))
    loop = build(pitch_model(-1.0, -10.0), ("K_q",), elements)
    m = Manoeuvre("d", "longitudinal", "elevator", "doublet", 1.0, 0.5, 1.14)
    r = simulate([loop], [{"K_q": 0.0}], m, elements, dt_s=0.02, method=method)
    t, d = r.time_s, r.surfaces["elevator"].deflection_rad[0]
    trapezoid = np.clip(np.where(t < 0.5, 0.5 * t, np.where(t < 1.0, 0.1 - 0.5 * (t - 0.5), -0.1 + 0.5 * (t - 1.0))),
                        -0.1, 0.1)
    corners = np.zeros(len(t), dtype=bool)
    for c in (0.2, 0.9):          # the steps into a stop: the ramp's last stage meets it
        corners |= np.abs(t - c) < 0.03
    np.testing.assert_allclose(d[~corners], trapezoid[~corners], rtol=0, atol=1e-12)
    assert d[-1] == pytest.approx(-0.1 + 0.5 * 0.14, abs=1e-12)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("order", ["first", "second", "slow_second", "second_rate_only"])
def test_with_symmetric_limits_the_response_to_the_opposite_command_is_the_opposite(method, order):
    """The loop is linear and its limits symmetric: a doublet of −a gives exactly −(the response to
    +a), through both stops and both rate limits, on the way in and on the way out (a slow second-
    order actuator, ω = 6 rad/s, spends whole steps with accelerations below 1 rad/s²)."""
    if order == "first":
        act = Actuator("elevator", 20.0, position_limit_rad=0.1, rate_limit_radps=0.5)
    else:
        act = Actuator("elevator", natural_frequency_radps=6.0 if order == "slow_second" else 40.0, damping_ratio=0.7,
                       position_limit_rad=None if order == "second_rate_only" else 0.1, rate_limit_radps=0.5)
    elements = LoopElements(actuators=(act,))
    loop = build(pitch_model(-1.0, -10.0), ("K_q",), elements)
    up, down = (Manoeuvre("d", "longitudinal", "elevator", "doublet", a, 0.5, 1.6) for a in (0.3, -0.3))
    r_up, r_down = (simulate([loop], [{"K_q": 0.05}], m, elements, method=method) for m in (up, down))
    h_up, h_down = r_up.surfaces["elevator"], r_down.surfaces["elevator"]
    assert h_up.rate_limit_reached[0] and np.min(h_up.rate_radps) == pytest.approx(-0.5)
    if order != "second_rate_only":
        assert h_up.position_limit_reached[0] and np.min(h_up.deflection_rad) == pytest.approx(-0.1)
    np.testing.assert_allclose(h_down.deflection_rad, -h_up.deflection_rad, rtol=0, atol=1e-14)
    np.testing.assert_allclose(h_down.rate_radps, -h_up.rate_radps, rtol=0, atol=1e-13)
    np.testing.assert_allclose(r_down.states["q"], -r_up.states["q"], rtol=0, atol=1e-14)


def test_a_second_order_actuators_rate_state_is_held_at_its_limit_not_only_its_deflection():
    """ω = 6 rad/s, ζ = 0.7, 0.5 rad/s, a 0.3 rad doublet: the rate state v obeys v' = ω²(u − δ) − 2ζω v
    except where it sits on ±r and would go past it, δ' = v. Against that model integrated
    independently (forward Euler, 0.1 ms steps): were only δ' clipped, v would run past r while δ
    ramps, and δ would keep on its ramp after the command turns (0.171 rad instead of 0.163 at
    0.5 s, −0.064 instead of −0.030 at 1 s)."""
    w, z, r = 6.0, 0.7, 0.5
    act = Actuator("elevator", natural_frequency_radps=w, damping_ratio=z, rate_limit_radps=r)
    elements = LoopElements(actuators=(act,))
    loop = build(pitch_model(-1.0, -10.0), ("K_q",), elements)
    m = Manoeuvre("d", "longitudinal", "elevator", "doublet", 0.3, 0.4, 1.5)
    got = simulate([loop], [{"K_q": 0.0}], m, elements, dt_s=0.005).surfaces["elevator"]
    h, d, v, ref = 1e-4, 0.0, 0.0, [0.0]
    for k in range(int(round(1.5 / h))):
        a = w * w * (m.command(k * h) - d) - 2.0 * z * w * v
        if (v >= r and a > 0.0) or (v <= -r and a < 0.0):
            a = 0.0
        d, v = d + h * v, min(max(v + h * a, -r), r)
        ref.append(d)
    ref = np.array(ref)[::50]
    np.testing.assert_allclose(got.deflection_rad[0], ref[:got.deflection_rad.shape[1]], rtol=0, atol=2e-3)
    assert got.peak_rate_radps[0] == pytest.approx(r)


def test_manoeuvres_flown_together_with_and_without_a_prefilter_are_each_their_own():
    """An aileron step through a roll prefilter and a rudder step without one, flown in one
    integration: each is what it is flown alone."""
    model = LinearModel("lateral", ("p", "r"), ("aileron", "rudder"), np.array([[-2.0, 0.0], [0.5, -1.0]]),
                        np.array([[10.0, 0.0], [0.0, 2.0]]))
    loop = build(model, ("K_p", "K_r"))
    gains, filters = [{"K_p": -0.1, "K_r": -0.4}], [{"aileron": (0.3, 0.1)}]
    flown = (Manoeuvre("a", "lateral", "aileron", "step", 0.02, 0.0, 1.0),
             Manoeuvre("r", "lateral", "rudder", "step", 0.02, 0.0, 1.0))
    together = simulate_many([loop], gains, flown, pilot_prefilters=filters)
    for m, r in zip(flown, together):
        alone = simulate([loop], gains, m, pilot_prefilters=filters)
        for s in ("p", "r"):
            np.testing.assert_allclose(r.states[s], alone.states[s], rtol=0, atol=1e-15)
        for s in ("aileron", "rudder"):
            np.testing.assert_allclose(r.surfaces[s].deflection_rad, alone.surfaces[s].deflection_rad, rtol=0,
                                       atol=1e-15)
    # the prefilter shapes the aileron: its step starts at T_lead/T_lag = 3 times the command
    assert together[0].surfaces["aileron"].deflection_rad[0, 0] == pytest.approx(3 * 0.02)


@pytest.mark.parametrize("method", METHODS)
def test_a_doublets_rate_at_each_switching_sample_takes_the_command_from_that_instant(method):
    """h = 0.02 s, d = 0.5 s: samples fall exactly on both switches (0.5 s, 1 s); there the recorded
    rate ωa (u − δ) is the one with the command after the switch, as the command says."""
    act = Actuator("elevator", 20.0)
    elements = LoopElements(actuators=(act,))
    loop = build(pitch_model(), ("K_q",), elements)
    m = Manoeuvre("d", "longitudinal", "elevator", "doublet", -0.05, 0.5, 1.2)
    r = simulate([loop], [{"K_q": 0.0}], m, elements, dt_s=0.02, method=method)
    t, h = r.time_s, r.surfaces["elevator"]
    assert t[25] == 0.5 and t[50] == 1.0
    u = np.array([m.command(s) for s in t])
    np.testing.assert_allclose(h.rate_radps[0], 20.0 * (u - h.deflection_rad[0]), rtol=0, atol=1e-13)
    assert u[25] == 0.05 and u[50] == 0.0


def test_a_compensator_feeds_the_pilots_command_through_to_its_own_surface_only():
    """A lateral compensator told the pilot's aileron, Dp = [1, 0] (aileron, rudder), nothing else:
    δa = u + 1·u, δr = 0 on an aileron step; its states and rows do nothing else."""
    from fcs_design.laws.elements import StateSpace

    model = LinearModel("lateral", ("p", "r"), ("aileron", "rudder"), np.array([[-2.0, 0.0], [0.5, -1.0]]),
                        np.array([[10.0, 0.0], [0.0, 2.0]]))
    comp = StateSpace("lateral", ("K_p",), ("aileron", "rudder"),
                      (("C1", ((-1.0,),), ((0.0,),), ((0.0,), (0.0,)), ((0.0,), (0.0,)), ((0.0,),), ((1.0,), (0.0,))),),
                      pilot=("aileron",))
    elements = LoopElements(compensators=(comp,))
    loop = build(model, ("K_p", "K_r"), elements)
    m = Manoeuvre("a", "lateral", "aileron", "step", 0.02, 0.0, 0.5)
    r = simulate([loop], [{"K_p": 0.0, "K_r": 0.0}], m, elements)
    assert np.all(r.surfaces["aileron"].deflection_rad == 0.04)
    assert np.all(r.surfaces["rudder"].deflection_rad == 0.0)


def test_condition_responses_add_each_conditions_compensator_to_the_closed_loop_only():
    """C1's compensator adds 0.5 q to the elevator, C2's nothing; the open loop flies without it."""
    from fcs_design.laws.elements import StateSpace
    from fcs_design.qualities.time_response import condition_responses

    comp = StateSpace("longitudinal", ("K_q",), ("elevator",),
                      (("C1", ((-1.0,),), ((0.0,),), ((0.0,),), ((0.5,),)), ("C2", ((-1.0,),), ((0.0,),), ((0.0,),), ((0.0,),))))
    analysis = _analysis(("C1", pitch_model(), None), ("C2", pitch_model(), None))
    out = condition_responses(analysis, {"C1": {"K_q": 0.0}, "C2": {"K_q": 0.0}}, LoopElements(compensators=(comp,)),
                              (PITCH,))["pitch_step"]
    closed, a = out["closed_loop"], PITCH.amplitude_rad
    q = exact(np.array([[-2.0 - 5.0]]), np.array([-10.0]), PITCH, closed.time_s)[0]     # δ = a + 0.5 q
    np.testing.assert_allclose(closed.states["q"][0], q, rtol=0, atol=1e-5 * np.max(np.abs(q)))
    np.testing.assert_allclose(closed.surfaces["elevator"].deflection_rad[0], a + 0.5 * closed.states["q"][0],
                               rtol=0, atol=1e-15)
    assert np.all(closed.surfaces["elevator"].deflection_rad[1] == a)
    assert np.all(out["open_loop"].surfaces["elevator"].deflection_rad == a)


def test_condition_responses_fly_each_conditions_command_gain_in_the_closed_loop_only():
    """K_c = 2 at C1, none at C2 (1): the closed loop's elevator is 2a at C1 and a at C2 (no
    feedback); the open loop flies the pilot's input on the surface itself."""
    from fcs_design.qualities.time_response import condition_responses

    analysis = _analysis(("C1", pitch_model(), None), ("C2", pitch_model(), None))
    out = condition_responses(analysis, {"C1": {"K_q": 0.0}, "C2": {"K_q": 0.0}}, LoopElements(), (PITCH,),
                              command_gains={"C1": {"elevator": 2.0}})["pitch_step"]
    a = PITCH.amplitude_rad
    np.testing.assert_array_equal(out["closed_loop"].surfaces["elevator"].peak_rad, [2 * abs(a), abs(a)])
    assert np.all(out["closed_loop"].surfaces["elevator"].deflection_rad[0] == 2 * a)
    assert np.all(out["open_loop"].surfaces["elevator"].deflection_rad == a)


def test_condition_responses_fly_each_conditions_prefilter_in_the_closed_loop_only():
    """C1's elevator behind (0.05 s + 1)/(0.01 s + 1), C2 without: the closed loop's elevator is the
    lead-lag's step response at C1, the plain step at C2; the open loop flies the pilot's input."""
    from fcs_design.qualities.time_response import condition_responses

    lead, lag = 0.05, 0.01
    analysis = _analysis(("C1", pitch_model(), None), ("C2", pitch_model(), None))
    out = condition_responses(analysis, {"C1": {"K_q": 0.0}, "C2": {"K_q": 0.0}}, LoopElements(), (PITCH,),
                              prefilters={"C1": {"elevator": (lead, lag)}})["pitch_step"]
    closed, a = out["closed_loop"], PITCH.amplitude_rad
    t = closed.time_s
    np.testing.assert_allclose(closed.surfaces["elevator"].deflection_rad[0],
                               a * (1.0 + (lead / lag - 1.0) * np.exp(-t / lag)), rtol=0, atol=1e-4 * abs(a) * lead / lag)
    assert np.all(closed.surfaces["elevator"].deflection_rad[1] == a)
    assert np.all(out["open_loop"].surfaces["elevator"].deflection_rad == a)
