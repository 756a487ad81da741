"""Saturating time responses: the limits really limit, the linear part is exact, the washout lets a turn be."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.linalg import expm

from fcs_design.design.run import solve_problem
from fcs_design.io.problem import load_problem
from fcs_design.laws.closed_loop import Actuator, LoopElements, build
from fcs_design.qualities.time_response import MANOEUVRES, Manoeuvre, condition_responses, simulate

from conftest import ROOT

FULL = ROOT / "problems" / "seed_fighter_full.yaml"


@pytest.fixture(scope="module")
def full():
    problem = load_problem(FULL)
    return problem, solve_problem(problem)


def c1_loop(full, axis):
    problem, outcome = full
    model = getattr(outcome.analysis.conditions[0].open_loop, axis)
    gains = outcome.checks[0].gains
    return build(model, tuple(gains), problem.loop), gains, problem.loop


def test_a_large_elevator_step_is_held_at_the_stop_and_the_rate_limit(full):
    loop, gains, elements = c1_loop(full, "longitudinal")
    big = Manoeuvre("big", "longitudinal", "elevator", "step", math.radians(-40.0), 0.0, 3.0)
    flown = simulate([loop], [gains], big, elements)
    limited = flown.surfaces["elevator"]
    linear = simulate([loop], [gains], big, None).surfaces["elevator"]
    assert limited.peak_rad[0] == pytest.approx(math.radians(25.0), rel=1e-12)
    assert limited.peak_rate_radps[0] == pytest.approx(math.radians(60.0), rel=1e-9)
    assert limited.position_limit_reached[0] and limited.rate_limit_reached[0] and not limited.beyond_limits[0]
    # without the limits the same demand goes far past both
    assert linear.peak_rad[0] > math.radians(30.0) and linear.peak_rate_radps[0] > math.radians(500.0)
    # a ramp at 60 deg/s: 25 deg reached after 25/60 s, not before
    t = flown.time_s
    reach = t[np.argmax(np.abs(limited.deflection_rad[0]) >= math.radians(25.0) * (1 - 1e-12))]
    assert reach == pytest.approx(25.0 / 60.0, abs=0.021)


def test_a_second_order_actuator_holds_its_limits_too(full):
    problem, outcome = full
    model = outcome.analysis.conditions[0].open_loop.lateral
    act = Actuator("rudder", natural_frequency_radps=40.0, damping_ratio=0.7,
                   position_limit_rad=math.radians(10.0), rate_limit_radps=math.radians(50.0))
    elements = LoopElements(actuators=(act,))
    loop = build(model, ("K_r",), elements)
    m = Manoeuvre("d", "lateral", "rudder", "doublet", math.radians(20.0), 1.0, 4.0)
    h = simulate([loop], [{"K_r": 0.3}], m, elements).surfaces["rudder"]
    assert h.peak_rad[0] == pytest.approx(math.radians(10.0), rel=1e-9)
    assert h.peak_rate_radps[0] == pytest.approx(math.radians(50.0), rel=1e-9)
    assert not h.beyond_limits[0]


def test_within_the_limits_the_response_is_the_exact_linear_one(full):
    """Pitch step, no limit reached: RK4 against the matrix exponential of the closed loop."""
    loop, gains, elements = c1_loop(full, "longitudinal")
    m = MANOEUVRES[0]
    r = simulate([loop], [gains], m, elements)
    assert not r.surfaces["elevator"].rate_limit_reached[0] and not r.surfaces["elevator"].position_limit_reached[0]
    A, b = loop.matrix(gains), loop.command["elevator"] * m.amplitude_rad
    n = len(A)
    M = expm(np.block([[A, b[:, None]], [np.zeros((1, n + 1))]]) * 2.0)   # state and input, 2 s
    x2 = M[:n, n]
    k = int(round(2.0 / (r.time_s[1] - r.time_s[0])))
    for i, state in enumerate(loop.states[:loop.n_airframe]):
        assert r.states[state][0, k] == pytest.approx(x2[i], abs=1e-7 * (1 + abs(x2[i])))


def test_the_washout_leaves_a_steady_turns_yaw_rate_unopposed(full):
    problem, outcome = full
    gains = {c.name: c.gains for c in outcome.checks}
    turn = [m for m in MANOEUVRES if m.name == "turn_entry"]
    washed = condition_responses(outcome.analysis, gains, problem.loop, turn)["turn_entry"]["closed_loop"]
    plain = condition_responses(outcome.analysis, gains, dataclasses.replace(problem.loop, washouts=()),
                                turn)["turn_entry"]["closed_loop"]
    for k in range(3):
        r_end = washed.states["r"][k, -1]
        assert abs(r_end) > 1e-3                       # still turning 30 s on
        # with the washout the damper feeds back a few per cent of the turn's yaw rate
        assert abs(washed.signals["K_r"][k, -1] / r_end) < 0.05
        # without it the damper feeds back all of it: a rudder held against the turn
        assert plain.signals["K_r"][k, -1] / plain.states["r"][k, -1] == pytest.approx(1.0)
        rudder_plain = abs(plain.surfaces["rudder"].deflection_rad[k, -1])
        rudder_washed = abs(washed.surfaces["rudder"].deflection_rad[k, -1])
        assert rudder_washed < 0.1 * rudder_plain


def test_a_diverging_loop_gives_no_numbers_rather_than_a_crash():
    from fcs_design.plant.linear_model import LinearModel
    from fcs_design.io.results import responses_record

    model = LinearModel("longitudinal", ("q",), ("elevator",), np.array([[40.0]]), np.array([[-1.0]]))
    loop = build(model, ("K_q",))
    m = Manoeuvre("pitch_step", "longitudinal", "elevator", "step", 0.1, 0.0, 30.0)
    r = simulate([loop], [{"K_q": 0.0}], m)          # e^{40 t} over 30 s overflows
    flown = {"pitch_step": {"conditions": ("X",), "open_loop": r, "closed_loop": r}}
    rec = responses_record(flown, "X")
    assert rec["pitch_step"]["closed_loop"]["elevator"]["peak_deg"] == pytest.approx(math.degrees(0.1))
    # the surface is the pilot's step; the airframe state diverged, and the record stays finite JSON
    import json
    json.dumps(rec, allow_nan=False)


def test_response_figures_draw_open_and_closed_loop_of_each_trace(full):
    from fcs_design.plotting.responses import TRACES, response_figures

    problem, outcome = full
    figures = response_figures(outcome.responses)
    assert [name for name, _, _ in figures] == [f"response_{m.name}.png" for m in MANOEUVRES]
    for (name, caption, fig), m in zip(figures, MANOEUVRES):
        axes = fig.get_axes()
        assert len(axes) == len(TRACES[m.axis])
        for ax in axes:
            labels = [line.get_label() for line in ax.get_lines() if not line.get_label().startswith("_")]
            assert {f"C{i} {w}" for i in (1, 2, 3) for w in ("open", "closed")} <= set(labels)
        assert "limits" in caption


def test_manoeuvres_flown_together_give_the_numbers_of_flying_them_one_by_one():
    """condition_responses flies each axis's manoeuvres in one integration (simulate_many)."""

    import numpy as np

    from fcs_design.io.problem import load_problem
    from fcs_design.laws.closed_loop import build
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.qualities.time_response import MANOEUVRES, condition_responses, simulate

    from conftest import ROOT

    problem = load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    analysis = analyze_problem(problem)
    gains = {c.name: {"K_q": 0.1 + 0.05 * i, "K_p": 0.08, "K_r": 0.3} for i, c in enumerate(analysis.conditions)}
    together = condition_responses(analysis, gains, problem.loop)
    assert list(together) == [m.name for m in MANOEUVRES]
    for m in MANOEUVRES:
        names = ("K_q",) if m.axis == "longitudinal" else ("K_r", "K_p")
        loops = [build(getattr(c.open_loop, m.axis), tuple(n for n in ("K_q", "K_r", "K_p") if n in names),
                       problem.loop) for c in analysis.conditions]
        alone = simulate(loops, [gains[c.name] for c in analysis.conditions], m, problem.loop)
        closed = together[m.name]["closed_loop"]
        assert np.array_equal(closed.time_s, alone.time_s)
        for s in alone.states:
            assert np.array_equal(closed.states[s], alone.states[s]), (m.name, s)
        for s, h in alone.surfaces.items():
            assert np.array_equal(closed.surfaces[s].deflection_rad, h.deflection_rad)
