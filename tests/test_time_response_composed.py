"""The composed RK4 (the default) takes the plain RK4's steps: the same responses to round-off.

``simulate_many(method="composed")`` takes runs of steps clear of every limit as
precomposed matrices and the rest stage by stage; ``method="plain"`` takes every step
stage by stage. Stated tolerance: every trace (airframe states, measured signals,
surface deflections and rates) within 1e-10 of the trace's largest magnitude (seen:
about 1e-14), and the same limits reached, on loops that stay linear and on loops
driven into their rate limits and stops (first- and second-order actuators, a rate
limit alone, a stop alone).
"""

import math

import numpy as np
import pytest

from fcs_design.io.problem import load_problem
from fcs_design.laws.closed_loop import Actuator, LoopElements, build
from fcs_design.qualities.analysis import analyze_problem
from fcs_design.qualities.time_response import MANOEUVRES, Manoeuvre, condition_responses, simulate_many

from conftest import ROOT

RTOL = 1e-10


@pytest.fixture(scope="module")
def seed():
    problem = load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    return problem, analyze_problem(problem)


def gains_of(analysis):
    return {c.name: {"K_q": 0.1 + 0.05 * i, "K_p": 0.08, "K_r": 0.3} for i, c in enumerate(analysis.conditions)}


def assert_same(a, b):
    """Two Responses of the same manoeuvre agree to RTOL of each trace's largest magnitude."""
    assert np.array_equal(a.time_s, b.time_s)
    pairs = [(a.states[s], b.states[s], s) for s in b.states] + [(a.signals[s], b.signals[s], s) for s in b.signals]
    for s, h in b.surfaces.items():
        g = a.surfaces[s]
        pairs.append((g.deflection_rad, h.deflection_rad, s))
        if h.rate_radps is not None:
            pairs.append((g.rate_radps, h.rate_radps, s + " rate"))
        assert np.array_equal(g.position_limit_reached, h.position_limit_reached), s
        assert np.array_equal(g.rate_limit_reached, h.rate_limit_reached), s
        assert not np.any(g.beyond_limits), s
    for x, y, name in pairs:
        assert x.shape == y.shape, name
        scale = max(1e-300, float(np.max(np.abs(y))))
        assert float(np.max(np.abs(x - y))) <= RTOL * scale, (a.manoeuvre.name, name)


def both(loops, gains, manoeuvres, elements, dt_s=None):
    fast = simulate_many(loops, gains, manoeuvres, elements, dt_s)
    plain = simulate_many(loops, gains, manoeuvres, elements, dt_s, method="plain")
    for f, p in zip(fast, plain):
        assert_same(f, p)
    return plain


def test_the_standard_manoeuvres_of_the_full_loops_match_the_plain_rk4(seed):
    problem, analysis = seed
    gains = gains_of(analysis)
    fast = condition_responses(analysis, gains, problem.loop)
    plain = condition_responses(analysis, gains, problem.loop, method="plain")
    assert list(fast) == [m.name for m in MANOEUVRES]
    for name in fast:
        for which in ("open_loop", "closed_loop"):
            assert_same(fast[name][which], plain[name][which])


def sweep(axis, surface, end_s=4.0):
    """Steps, pulses and doublets from well inside to far past the limits."""
    out = []
    for deg in (0.5, 2.0, 4.0, 7.0, 12.0, 20.0, 35.0):
        a = math.radians(deg)
        out += [Manoeuvre(f"step{deg}", axis, surface, "step", -a, 0.0, end_s),
                Manoeuvre(f"pulse{deg}", axis, surface, "pulse", a, 0.37, end_s),
                Manoeuvre(f"doublet{deg}", axis, surface, "doublet", a, 0.5, end_s)]
    return tuple(out)


def limits_hit(responses, surface):
    pos = np.concatenate([r.surfaces[surface].position_limit_reached for r in responses])
    rate = np.concatenate([r.surfaces[surface].rate_limit_reached for r in responses])
    return pos, rate


# coarser steps than the default (0.4/|fastest root|) move the stages of a step further
# apart, so that a limit reached only inside a step is met too
@pytest.mark.parametrize("dt_s", [None, 0.035, 0.06], ids=["default_step", "step_35ms", "step_60ms"])
@pytest.mark.parametrize("limits", [(25.0, 60.0), (None, 60.0), (8.0, None)],
                         ids=["stop_and_rate", "rate_only", "stop_only"])
def test_first_order_actuators_driven_into_their_limits_match_the_plain_rk4(seed, limits, dt_s):
    problem, analysis = seed
    pos, rate = limits
    act = Actuator("elevator", 20.0, position_limit_rad=None if pos is None else math.radians(pos),
                   rate_limit_radps=None if rate is None else math.radians(rate))
    elements = LoopElements(actuators=(act,))
    loops = [build(c.open_loop.longitudinal, ("K_q",), elements) for c in analysis.conditions]
    gains = [{"K_q": 0.4 + 0.3 * i} for i in range(len(loops))]     # a stiff feedback: the loop drives the rate too
    plain = both(loops, gains, sweep("longitudinal", "elevator"), elements, dt_s)
    hit_pos, hit_rate = limits_hit(plain, "elevator")
    # the sweep covers both regimes: some rows stay linear, some saturate
    if pos is not None:
        assert hit_pos.any() and not hit_pos.all()
    if rate is not None:
        assert hit_rate.any() and not hit_rate.all()


@pytest.mark.parametrize("dt_s", [None, 0.02, 0.03], ids=["default_step", "step_20ms", "step_30ms"])
def test_a_second_order_actuator_driven_into_its_limits_matches_the_plain_rk4(seed, dt_s):
    problem, analysis = seed
    act = Actuator("rudder", natural_frequency_radps=40.0, damping_ratio=0.7,
                   position_limit_rad=math.radians(10.0), rate_limit_radps=math.radians(50.0))
    elements = LoopElements(actuators=(act,))
    loops = [build(c.open_loop.lateral, ("K_r",), elements) for c in analysis.conditions]
    gains = [{"K_r": 0.3 + 0.2 * i} for i in range(len(loops))]
    plain = both(loops, gains, sweep("lateral", "rudder", 3.0), elements, dt_s)
    hit_pos, hit_rate = limits_hit(plain, "rudder")
    assert hit_pos.any() and not hit_pos.all() and hit_rate.any() and not hit_rate.all()


def test_lateral_loops_with_two_actuators_and_the_washout_match_the_plain_rk4(seed):
    """The full lateral loop (aileron and rudder, washout) with large aileron and rudder inputs."""
    problem, analysis = seed
    loops = [build(c.open_loop.lateral, ("K_r", "K_p"), problem.loop) for c in analysis.conditions]
    gains = [{"K_r": 0.5, "K_p": 0.2 + 0.1 * i} for i in range(len(loops))]
    flown = sweep("lateral", "aileron", 3.0) + sweep("lateral", "rudder", 3.0)
    plain = both(loops + loops, [{}] * len(loops) + gains, flown, problem.loop)
    assert limits_hit(plain, "rudder")[1].any() and limits_hit(plain, "aileron")[1].any()


def test_a_manoeuvre_longer_than_one_block_with_a_switch_between_blocks(seed):
    """Switches on, inside and between composed blocks, and a response ending mid-block."""
    problem, analysis = seed
    loops = [build(c.open_loop.longitudinal, ("K_q",), problem.loop) for c in analysis.conditions]
    gains = [{"K_q": 0.1}] * len(loops)
    from fcs_design.qualities.time_response import _BLOCK_STEPS as B

    dt = 0.016       # pulses ending on a block's edge, inside one, and on a step
    flown = (Manoeuvre("p1", "longitudinal", "elevator", "pulse", -0.03, 2 * B * dt, 2.0),
             Manoeuvre("p2", "longitudinal", "elevator", "pulse", -0.03, (2.5 * B + 1.5) * dt, 1.3),
             Manoeuvre("d", "longitudinal", "elevator", "doublet", 0.2, 0.3, 2.0),
             # ends (sample 63) in the block its pulse ends in (step 57): its last rate sees no command
             Manoeuvre("p3", "longitudinal", "elevator", "pulse", -0.03, 0.9, 1.0))
    fast = simulate_many(loops, gains, flown, problem.loop, dt_s=dt)
    plain = simulate_many(loops, gains, flown, problem.loop, dt_s=dt, method="plain")
    for f, p in zip(fast, plain):
        assert_same(f, p)
    assert fast[1].time_s[-1] == pytest.approx(1.3, abs=dt) and len(fast[3].time_s) == 64


def test_an_unknown_method_is_refused(seed):
    problem, analysis = seed
    loops = [build(analysis.conditions[0].open_loop.longitudinal, ("K_q",), problem.loop)]
    with pytest.raises(ValueError, match="method"):
        simulate_many(loops, [{"K_q": 0.1}], MANOEUVRES[:1], problem.loop, method="euler")


def test_peaks_are_computed_once_per_response(seed):
    """results.json reads the peaks condition by condition: recomputing them each time was O(N^2)."""
    problem, analysis = seed
    r = condition_responses(analysis, gains_of(analysis), problem.loop, MANOEUVRES[:1])["pitch_step"]["closed_loop"]
    h = r.surfaces["elevator"]
    assert h.peak_rad is h.peak_rad and h.peak_rate_radps is h.peak_rate_radps
    assert h.rate_limit_reached is h.rate_limit_reached and h.position_limit_reached is h.position_limit_reached
    assert np.array_equal(h.peak_rad, np.max(np.abs(h.deflection_rad), axis=1))


# --- one composed block against the plain steps, from states anywhere up to the limits

def _rk4_of(loops, gains, manoeuvres, elements, dt_s=None):
    from fcs_design.qualities.time_response import _setup

    return _setup(loops, gains, manoeuvres, elements, dt_s)[0]


def _random_states(rk4, rng, near):
    """Airframe and filter states of ~0.1, actuators anywhere within their limits, many near them."""
    lim = rk4.limits
    x = 0.1 * rng.standard_normal(rk4.b.shape)
    for idx, stop in ((lim.i1, lim.p1), (lim.i2, lim.p2), (lim.j2, lim.r2)):
        for i, p in zip(idx, stop):
            if np.isfinite(p):
                edge = rng.random(x.shape[0]) < near        # these rows start within 10 % of the limit
                frac = np.where(edge, rng.uniform(0.9, 1.0, x.shape[0]), rng.uniform(0.0, 0.9, x.shape[0]))
                x[:, i] = p * frac * rng.choice((-1.0, 1.0), x.shape[0])
    return x


@pytest.mark.parametrize("case", ["first_order", "second_order", "stop_only", "second_order_stop_only"])
def test_a_block_from_any_state_within_the_limits_equals_the_plain_steps(seed, case):
    from fcs_design.qualities.time_response import _BLOCK_STEPS, _Composer

    problem, analysis = seed
    if case == "first_order":
        elements, axis, names, surface = problem.loop, "lateral", ("K_r", "K_p"), "rudder"
    elif case.startswith("second_order"):
        rate = None if case.endswith("stop_only") else math.radians(50.0)
        elements = LoopElements(actuators=(Actuator("rudder", natural_frequency_radps=40.0, damping_ratio=0.7,
                                                    position_limit_rad=math.radians(10.0), rate_limit_radps=rate),))
        axis, names, surface = "lateral", ("K_r",), "rudder"
    else:
        elements = LoopElements(actuators=(Actuator("elevator", 20.0, position_limit_rad=math.radians(8.0)),))
        axis, names, surface = "longitudinal", ("K_q",), "elevator"
    rng = np.random.default_rng(7)
    loops = [build(getattr(c.open_loop, axis), names, elements) for c in analysis.conditions] * 100
    gains = [{g: rng.uniform(0.0, 0.8) for g in names} for _ in loops]
    flown = (Manoeuvre("s", axis, surface, "step", math.radians(3.0), 0.0, 1.0),)
    for dt in (None, 0.03):
        rk4 = _rk4_of(loops, gains, flown, elements, dt)
        comp = _Composer(rk4)
        x = _random_states(rk4, rng, near=0.5)
        m = _BLOCK_STEPS
        states, rates = comp.block(x, 0, m, comp.operator(m))
        xp = x.copy()
        for j in range(m):
            d, xp = rk4.step(xp, j)
            scale = 1.0 + np.max(np.abs(xp), axis=1)
            assert np.all(np.abs(states[:, :, j] - xp) <= 1e-12 * scale[:, None]), (case, dt, j)
            assert np.all(np.abs(rates[:, :, j] - d[:, rk4.limits.positions]) <= 1e-12 * scale[:, None]), (case, j)
        # some rows met a limit in the block and some did not: both paths were exercised
        assert 0 < comp.replayed < x.shape[0] * m


def test_rows_clear_of_every_limit_are_composed_not_stepped_one_by_one(seed):
    """The pitch step of the full loops stays inside the limits: no step is taken stage by stage."""
    from fcs_design.qualities.time_response import _Composer, _integrate_composed

    problem, analysis = seed
    loops = [build(c.open_loop.longitudinal, ("K_q",), problem.loop) for c in analysis.conditions]
    rk4 = _rk4_of(loops, [{"K_q": 0.1}] * len(loops), MANOEUVRES[:1], problem.loop)
    comp = _Composer(rk4)
    H, _ = _integrate_composed(rk4, rk4.u.steady.shape[0], comp)
    assert comp.replayed == 0 and np.all(np.isfinite(H))
    # a stop without a rate limit still leaves the small-signal rows composed
    elements = LoopElements(actuators=(Actuator("elevator", 20.0, position_limit_rad=math.radians(8.0)),))
    loops = [build(c.open_loop.longitudinal, ("K_q",), elements) for c in analysis.conditions]
    rk4 = _rk4_of(loops, [{"K_q": 0.1}] * len(loops), MANOEUVRES[:1], elements)
    comp = _Composer(rk4)
    _integrate_composed(rk4, rk4.u.steady.shape[0], comp)
    assert comp.replayed == 0
    # and no limit at all: nothing is watched
    loops = [build(c.open_loop.longitudinal, ("K_q",)) for c in analysis.conditions]
    rk4 = _rk4_of(loops, [{"K_q": 0.1}] * len(loops), (Manoeuvre("big", "longitudinal", "elevator", "step", 1.0, 0.0, 1.0),), None)
    comp = _Composer(rk4)
    _integrate_composed(rk4, rk4.u.steady.shape[0], comp)
    assert comp.replayed == 0 and comp.watch.size == 0


def test_the_watched_bounds_keep_every_stage_of_a_step_clear_of_the_limits(seed):
    """A rate-limited actuator is watched h r short of its stop; one without a rate limit at the stop itself."""
    from fcs_design.qualities.time_response import _SLACK, _Composer

    problem, analysis = seed
    model = analysis.conditions[0].open_loop.longitudinal
    for pos, rate, expected in ((0.4, 1.0, 0.4 - 1.0 * 0.02), (0.4, None, 0.4), (None, 1.0, None)):
        elements = LoopElements(actuators=(Actuator("elevator", 20.0, position_limit_rad=pos, rate_limit_radps=rate),))
        loop = build(model, ("K_q",), elements)
        comp = _Composer(_rk4_of([loop], [{"K_q": 0.1}], MANOEUVRES[:1], elements, 0.02))
        i = loop.states.index("actuator_elevator")
        watched = dict(zip(comp.watch_x.tolist(), comp.bound_x.tolist()))
        if expected is None:
            assert i not in watched
        else:
            assert watched[i] == pytest.approx(expected * (1.0 - _SLACK), rel=1e-15)


# --- issue 24: flown in blocks of conditions, summaries for all, histories for the first few

def test_blocks_and_summaries_give_the_numbers_of_one_flight(seed, monkeypatch):
    """Flown a condition at a time (the step of all), the kept histories are the whole flight's
    exactly, and every condition's summaries (peaks, shares on the limits, final values, the
    laws' peak command) are those of its whole history."""
    import fcs_design.qualities.time_response as tr

    problem, analysis = seed
    gains = gains_of(analysis)
    whole = condition_responses(analysis, gains, problem.loop, histories=None)
    monkeypatch.setattr(tr, "BLOCK_CONDITIONS", 1)
    blocked = condition_responses(analysis, gains, problem.loop, histories=2)
    assert list(blocked) == list(whole)
    for name, flown in whole.items():
        assert blocked[name]["row"] == {c: k for k, c in enumerate(flown["conditions"])}
        for which in ("open_loop", "closed_loop"):
            a, b = flown[which], blocked[name][which]
            assert np.array_equal(a.time_s, b.time_s)
            for s in a.states:
                assert np.array_equal(a.states[s][:2], b.states[s]) and b.states[s].shape[0] == 2
                assert np.array_equal(a.states[s][:, -1], b.final_state(s))
            for g in a.signals:
                assert np.array_equal(a.signals[g][:, -1], b.final_signal(g))
            for s, h in a.surfaces.items():
                k = b.surfaces[s]
                assert np.array_equal(h.deflection_rad[:2], k.deflection_rad) and k.rows == h.rows
                assert np.array_equal(h.peak_rad, k.peak_rad)
                assert (h.peak_rate_radps is None) == (k.peak_rate_radps is None)
                if h.peak_rate_radps is not None:
                    assert np.array_equal(h.peak_rate_radps, k.peak_rate_radps)
                for x, y in zip(h.held(), k.held()):
                    assert np.array_equal(x, y)
                assert np.array_equal(h.position_limit_reached, k.position_limit_reached)
                assert np.array_equal(h.rate_limit_reached, k.rate_limit_reached)
            if which == "closed_loop":
                for surface, peak in b.summary["feedback_peak_rad"].items():
                    u = sum(np.array([gains[c].get(g, 0.0) for c in flown["conditions"]])[:, None] * a.signals[g]
                            for g in a.signals if tr.LAWS[g].surface == surface)
                    assert np.array_equal(np.max(np.abs(u), axis=1), peak)


def test_per_row_records_are_made_for_every_condition_in_order(seed, monkeypatch):
    import fcs_design.qualities.time_response as tr

    problem, analysis = seed
    monkeypatch.setattr(tr, "BLOCK_CONDITIONS", 2)
    flown = condition_responses(analysis, gains_of(analysis), problem.loop, MANOEUVRES[:1], histories=0,
                                per_row=lambda r, k: float(r.states["q"][k, -1]))["pitch_step"]
    assert flown["closed_loop"].states["q"].shape[0] == 0
    assert flown["records"]["closed_loop"] == [float(v) for v in flown["closed_loop"].final_state("q")]
