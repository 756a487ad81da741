"""The pilot's prefilter in the toolkit's own time responses and the full-authority pull (issue 19)."""

import math

import numpy as np
import pytest

from fcs_design.io.problem import load_problem
from fcs_design.laws.closed_loop import build
from fcs_design.qualities.analysis import analyze_problem
from fcs_design.qualities.authority import condition_authority
from fcs_design.qualities.pilot_paths import PilotPath, with_prefilter
from fcs_design.qualities.time_response import MANOEUVRES, Manoeuvre, condition_responses, simulate

from conftest import ROOT

GAINS = {"K_q": 0.4, "K_alpha": 0.5}
FILTER = (0.9, 0.45)          # (T_lead, T_lag) [s]


@pytest.fixture(scope="module")
def seed():
    problem = load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    return problem, analyze_problem(problem)


def _loop(seed):
    problem, analysis = seed
    c = analysis.conditions[0]
    return build(c.open_loop.longitudinal, tuple(GAINS), problem.loop.at(c.name)), problem.loop


def test_a_small_step_through_the_prefilter_is_the_linear_path_with_it(seed):
    loop, elements = _loop(seed)
    small = Manoeuvre("small", "longitudinal", "elevator", "step", math.radians(-0.5), 0.0, 3.0)
    flown = simulate([loop], [GAINS], small, elements, pilot_gains=[{"elevator": 1.3}],
                     pilot_prefilters=[{"elevator": FILTER}])
    assert not flown.surfaces["elevator"].rate_limit_reached[0]
    path = PilotPath("longitudinal", tuple(loop.states), loop.matrix(GAINS),
                     {"elevator": np.asarray(loop.command["elevator"], dtype=float) * 1.3})
    exact = with_prefilter(path, "elevator", *FILTER).step("elevator", math.radians(-0.5), flown.time_s)
    q = flown.states["q"][0]
    # RK4 at 0.4/|fastest root|: about 1e-4 of the response (the time-response module's own accuracy)
    assert np.max(np.abs(q - exact[:, loop.states.index("q")])) < 2e-4 * np.max(np.abs(q))
    # the prefilter's lead shows: the pitch rate rises faster than without it
    plain = simulate([loop], [GAINS], small, elements, pilot_gains=[{"elevator": 1.3}])
    k = int(np.searchsorted(flown.time_s, 0.3))
    assert abs(q[k]) > 1.2 * abs(plain.states["q"][0][k])


def test_rows_without_a_prefilter_fly_as_before(seed):
    loop, elements = _loop(seed)
    m = Manoeuvre("pull", "longitudinal", "elevator", "step", math.radians(-10.0), 0.0, 2.0)
    alone = simulate([loop], [GAINS], m, elements)
    both = simulate([loop, loop], [GAINS, GAINS], m, elements, pilot_prefilters=[{"elevator": FILTER}, {}])
    # same step (0.4 T_lag is above the loop's own): the unfiltered row is the one flown alone
    assert both.time_s.shape == alone.time_s.shape
    np.testing.assert_allclose(both.states["q"][1], alone.states["q"][0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(both.surfaces["elevator"].deflection_rad[1], alone.surfaces["elevator"].deflection_rad[0],
                               rtol=0, atol=1e-12)
    assert np.max(np.abs(both.states["q"][0] - alone.states["q"][0])) > 1e-3


def test_condition_responses_and_the_full_pull_take_the_prefilters(seed):
    problem, analysis = seed
    gains = {c.name: dict(GAINS) for c in analysis.conditions}
    pitch = tuple(m for m in MANOEUVRES if m.name == "pitch_step")
    plain = condition_responses(analysis, gains, problem.loop, pitch)
    filters = {analysis.conditions[0].name: {"elevator": FILTER}}
    filtered = condition_responses(analysis, gains, problem.loop, pitch, prefilters=filters)
    a, b = plain["pitch_step"]["closed_loop"], filtered["pitch_step"]["closed_loop"]
    # the first condition flies through its prefilter, the others as before; the open loop never does
    assert np.max(np.abs(a.states["q"][0] - b.states["q"][0][:a.states["q"].shape[1]])) > 1e-4
    np.testing.assert_allclose(a.states["q"][1:], b.states["q"][1:], rtol=0, atol=1e-12)
    np.testing.assert_allclose(plain["pitch_step"]["open_loop"].states["q"], filtered["pitch_step"]["open_loop"].states["q"],
                               rtol=0, atol=1e-12)
    pulls = [condition_authority(analysis, gains, problem.loop, prefilters=f)["full_stick_pull"]["records"]["closed_loop"]
             for f in (None, filters)]
    assert pulls[0][0]["peak_q_degps"] != pulls[1][0]["peak_q_degps"]
    assert pulls[0][1:] == pulls[1][1:]


def test_an_ideal_surface_deflects_as_the_prefiltered_command(seed):
    from fcs_design.laws.closed_loop import LoopElements

    problem, analysis = seed
    loop = build(analysis.conditions[0].open_loop.longitudinal, ("K_q",), LoopElements())
    m = Manoeuvre("s", "longitudinal", "elevator", "step", math.radians(-1.0), 0.0, 1.0)
    lead, lag = FILTER
    flown = simulate([loop], [{"K_q": 0.0}], m, None, pilot_gains=[{"elevator": 2.0}],
                     pilot_prefilters=[{"elevator": FILTER}])
    u = flown.surfaces["elevator"].deflection_rad[0]
    t = flown.time_s
    # no feedback: u = K_c δ (T_lead s + 1)/(T_lag s + 1) step = K_c δ (1 + (T_lead/T_lag − 1) e^{−t/T_lag})
    np.testing.assert_allclose(u, 2.0 * math.radians(-1.0) * (1.0 + (lead / lag - 1.0) * np.exp(-t / lag)),
                               rtol=1e-6, atol=1e-12)
