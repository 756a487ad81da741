"""The cockpit's paths and the authority manoeuvres against their closed forms (issue 23's mutation
run of qualities/pilot_paths.py and qualities/authority.py).

A pilot path's frequency response is c (jωI − A)⁻¹ b; its step response ∫₀ᵗ e^{As} b ds (then
e^{A(t − t_r)} x(t_r) after a release) and its impulse response e^{At} b, checked here with
scipy's matrix exponential of Van Loan's augmented matrix (exact for singular A too); a held
state is removed; a prefilter is (T_lead s + 1)/(T_lag s + 1) in front of the pilot's column.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.linalg import expm

from fcs_design.laws.closed_loop import Actuator, LoopElements, build
from fcs_design.laws.command import PilotAxis, PilotSide
from fcs_design.plant.linear_model import LinearModel
from fcs_design.qualities import authority, pilot_paths
from fcs_design.qualities.authority import (AUTHORITY_MANOEUVRES, manoeuvres_for, pilot_command_rad, time_on_limit_s,
                                            time_to_bank_s)
from fcs_design.qualities.pilot_paths import (FREQUENCIES_RADPS, PilotPath, eig_stack, frequency_response,
                                              prime_paths, with_prefilter)

W = np.array([0.05, 0.7, 3.0, 20.0])


def _direct(A, b, c, w, d=0.0):
    return np.array([c @ np.linalg.solve(1j * x * np.eye(len(A)) - A, b) for x in w]) + d


def _path(seed=0, n=4, axis="lateral", states=("beta", "p", "r", "phi")):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n)) - 3.0 * np.eye(n)
    return PilotPath(axis, states, A, {"aileron": rng.normal(size=n), "rudder": rng.normal(size=n)})


def _van_loan(A, b, t):
    """(∫₀ᵗ e^{As} b ds, e^{At} b) from the exponential of [[A, b], [0, 0]]."""
    n = len(A)
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A, b
    E = expm(M * t)
    return E[:n, n], E[:n, :n] @ b


# ---------------------------------------------------------------------- pilot_paths

def test_each_response_is_its_output_over_its_surface_and_is_computed_once_on_the_shared_grid():
    p = _path()
    for k, out in enumerate(p.states):
        c = np.eye(4)[k]
        for s in ("aileron", "rudder"):
            np.testing.assert_allclose(p.response(out, s, W), _direct(p.A, p.inputs[s], c, W), rtol=1e-10)
    shared = p.response("p", "aileron", FREQUENCIES_RADPS)
    assert p.response("p", "aileron", FREQUENCIES_RADPS) is shared          # the memo: one array
    np.testing.assert_allclose(shared, _direct(p.A, p.inputs["aileron"], np.eye(4)[1], FREQUENCIES_RADPS), rtol=1e-9)
    np.testing.assert_allclose(p.response("r", "aileron", FREQUENCIES_RADPS),       # another output: its own
                               _direct(p.A, p.inputs["aileron"], np.eye(4)[2], FREQUENCIES_RADPS), rtol=1e-9)
    np.testing.assert_allclose(p.response("p", "rudder", FREQUENCIES_RADPS),        # another surface: its own
                               _direct(p.A, p.inputs["rudder"], np.eye(4)[1], FREQUENCIES_RADPS), rtol=1e-9)


def test_a_defective_matrix_is_answered_by_a_solve_per_frequency_with_its_feedthrough():
    A = np.array([[-1.0, 1.0, 0.0], [0.0, -1.0, 1.0], [0.0, 0.0, -1.0]])      # one Jordan block
    lam, V, well = pilot_paths._eig(A)
    assert not well
    b, c = np.array([0.0, 0.0, 2.0]), np.array([1.0, 0.5, 0.0])
    np.testing.assert_allclose(frequency_response(A, b, c, 0.3, W), _direct(A, b, c, W, 0.3), rtol=1e-12)
    np.testing.assert_allclose(frequency_response(A, b, c, 0.0, [2.0]), [2 / (2j + 1) ** 3 + 0.5 * 2 / (2j + 1) ** 2],
                               rtol=1e-12)
    lam, V, well = pilot_paths._eig(-np.diag([1.0, 2.0, 3.0]))
    assert well
    np.testing.assert_allclose(frequency_response(-np.diag([1.0, 2.0]), np.ones(2), np.ones(2), 0.25, [0.0]),
                               [1.0 + 0.5 + 0.25])


def test_a_step_held_then_released_and_an_impulse_are_the_matrix_exponential():
    A = np.array([[-0.8, 0.0, 0.0, 0.0], [1.5, -2.0, 0.4, 0.0], [0.0, -0.6, -0.3, 0.0], [0.0, 1.0, 0.0, 0.0]])
    p = PilotPath("lateral", ("beta", "p", "r", "phi"), A, {"aileron": np.array([0.1, 3.0, -0.2, 0.0])})
    t = np.array([0.0, 0.4, 1.3, 2.0, 3.7])         # φ integrates p: a zero eigenvalue (the t branch)
    held = p.step("aileron", 0.05, t)
    released = p.step("aileron", 0.05, t, release_s=1.0)
    impulse = p.impulse("aileron", t)
    x_r, _ = _van_loan(A, 0.05 * p.inputs["aileron"], 1.0)
    for k, tk in enumerate(t):
        x, e = _van_loan(A, p.inputs["aileron"], tk)
        np.testing.assert_allclose(held[k], 0.05 * x, rtol=1e-9, atol=1e-13)
        np.testing.assert_allclose(impulse[k], e, rtol=1e-9, atol=1e-13)
        after = _van_loan(A, 0.05 * p.inputs["aileron"], tk)[0] if tk <= 1.0 else expm(A * (tk - 1.0)) @ x_r
        np.testing.assert_allclose(released[k], after, rtol=1e-9, atol=1e-13)
    assert held.shape == (5, 4) and np.isrealobj(held)


def test_a_held_state_is_removed_from_the_loop_and_its_columns():
    p = PilotPath("longitudinal", ("u", "w", "q", "theta"), _path().A, _path().inputs, LoopElements(),
                  PilotSide((PilotAxis("pitch", "elevator", 0.2, None),)))
    h = p.held(("u",))
    assert h.states == ("w", "q", "theta") and h.axis == "longitudinal"
    assert h.elements is p.elements and h.pilot is p.pilot          # the same loop's actuators and cockpit
    np.testing.assert_array_equal(h.A, p.A[1:, 1:])
    np.testing.assert_array_equal(h.inputs["aileron"], p.inputs["aileron"][1:])
    assert p.held(("u",)) is h
    two = p.held(("u", "theta"))
    assert two.states == ("w", "q") and two is not h
    np.testing.assert_array_equal(two.A, p.A[1:3, 1:3])


def test_stable_means_every_pole_strictly_in_the_left_half_plane():
    assert PilotPath("x", ("a",), np.array([[-1e-9]]), {}).stable
    assert not PilotPath("x", ("a",), np.array([[0.0]]), {}).stable
    assert not PilotPath("x", ("a", "b"), np.array([[-1.0, 0.0], [0.0, 0.5]]), {}).stable


def test_prime_paths_fills_the_responses_the_criteria_read_as_the_paths_compute_them():
    lon = [_path(k, axis="longitudinal", states=("u", "w", "q", "theta")) for k in range(3)]
    lon = [PilotPath(p.axis, p.states, p.A, {"elevator": p.inputs["aileron"]}) for p in lon]
    lat = [_path(10 + k) for k in range(2)] + [_path(20, n=3, states=("p", "r", "phi"))]
    prime_paths(lon + lat)
    for p in lon + lat:
        fresh = PilotPath(p.axis, p.states, p.A, p.inputs)
        for out, surface in pilot_paths.PRIMED_RESPONSES[p.axis]:
            assert ("response", out, surface) in p.cache
            np.testing.assert_allclose(p.cache[("response", out, surface)],
                                       fresh.response(out, surface, FREQUENCIES_RADPS), rtol=1e-12)
        lam, V, Vi = p.cache[("modal",)]
        np.testing.assert_allclose(V @ Vi, np.eye(len(p.states)), atol=1e-10)
        np.testing.assert_allclose(np.sort_complex(lam), np.sort_complex(np.linalg.eigvals(p.A)), rtol=1e-12)
    for p in lon:      # dropback's path with u held is primed too
        h = p.held(("u",))
        assert ("eig",) in h.cache and ("modal",) in h.cache
    assert ("response", "phi", "aileron") not in lon[0].cache         # each axis its own responses
    # a path already primed is left as it is
    marker = lon[0].cache[("response", "theta", "elevator")]
    prime_paths(lon)
    assert lon[0].cache[("response", "theta", "elevator")] is marker


def test_eig_stack_returns_what_numpy_returns_for_each_matrix_alone():
    real = np.array([[-1.0, 2.0], [0.0, -3.0]])
    pair = np.array([[-1.0, 2.0], [-2.0, -1.0]])
    out = eig_stack(np.stack([real, pair, real]), inverse=True)
    for (lam, V, well, Vi), A in zip(out, (real, pair, real)):
        lam1, V1 = np.linalg.eig(A)
        assert lam.dtype == lam1.dtype and V.dtype == V1.dtype
        np.testing.assert_allclose(lam, lam1, rtol=1e-14)
        np.testing.assert_allclose(Vi, np.linalg.inv(V1), rtol=1e-12)
        assert well
    assert len(eig_stack(np.stack([real]))[0]) == 3


def _roll_model(L=40.0, T_R=0.5):
    return LinearModel("lateral", ("phi", "p"), ("aileron",), np.array([[0.0, 1.0], [0.0, -1.0 / T_R]]),
                       np.array([[0.0], [L]]))


def _pitch_model():
    return LinearModel("longitudinal", ("alpha", "q"), ("elevator",), np.array([[-1.0, 1.0], [-4.0, -1.5]]),
                       np.array([[-0.1], [-8.0]]))


def test_pilot_paths_close_each_modelled_axis_scale_its_columns_and_add_its_prefilter():
    condition = SimpleNamespace(name="C1", open_loop=SimpleNamespace(longitudinal=_pitch_model(),
                                                                   lateral=_roll_model()))
    gains = {"K_q": 0.3, "K_p": 0.05}
    elements = LoopElements()
    side = PilotSide((PilotAxis("roll", "aileron", None, None),))
    paths = pilot_paths.pilot_paths(condition, gains, elements, {"aileron": 1.7}, {"elevator": (0.4, 0.2)}, side)
    lon, lat = paths["longitudinal"], paths["lateral"]
    loop = build(_roll_model(), ("K_p",), elements)
    np.testing.assert_allclose(lat.A, loop.matrix(gains))
    np.testing.assert_allclose(lat.inputs["aileron"], 1.7 * np.array(loop.pilot_column("aileron")))
    assert lat.pilot is side and lat.elements is elements
    plain = build(_pitch_model(), ("K_q",), elements)
    s = 2.0j
    G = np.array([0, 1.0]) @ np.linalg.solve(s * np.eye(2) - plain.matrix(gains), plain.pilot_column("elevator"))
    assert lon.states[-1] == "prefilter_elevator"
    assert lon.response("q", "elevator", np.array([2.0]))[0] == pytest.approx(G * (0.4 * s + 1) / (0.2 * s + 1),
                                                                               rel=1e-12)
    only_lat = pilot_paths.pilot_paths(SimpleNamespace(name="C1", open_loop=SimpleNamespace(longitudinal=None,
                                                                                          lateral=_roll_model())),
                                       {"K_p": 0.05}, elements)
    assert list(only_lat) == ["lateral"]
    np.testing.assert_allclose(only_lat["lateral"].inputs["aileron"], loop.pilot_column("aileron"))


def test_a_prefilter_leaves_the_other_inputs_out_of_its_state():
    base = _path()
    base = PilotPath(base.axis, base.states, base.A, base.inputs, LoopElements(),
                     PilotSide((PilotAxis("roll", "aileron", 0.3, None),)))
    for lead, lag in ((0.6, 0.3), (0.5, 0.2), (0.1, 0.4)):
        p = with_prefilter(base, "aileron", lead, lag)
        assert (p.axis, p.elements, p.pilot) == (base.axis, base.elements, base.pilot)
        assert p.states == base.states + ("prefilter_aileron",)
        assert p.inputs["rudder"][-1] == 0.0 and p.inputs["aileron"][-1] == pytest.approx(1 / lag)
        np.testing.assert_allclose(p.response("p", "rudder", W), base.response("p", "rudder", W), rtol=1e-10)
        np.testing.assert_allclose(p.response("p", "aileron", W),
                                   base.response("p", "aileron", W) * (lead * 1j * W + 1) / (lag * 1j * W + 1),
                                   rtol=1e-10)


# ---------------------------------------------------------------------- authority

def test_full_stick_is_the_pilot_sides_deflection_first_then_the_actuators_stop_then_20_deg():
    act = Actuator("aileron", 20.0, position_limit_rad=0.3)
    side = PilotSide((PilotAxis("roll", "aileron", 0.25, None),))
    elements = LoopElements(actuators=(act,))
    assert pilot_command_rad("aileron", elements, pilot=side) == 0.25
    assert pilot_command_rad("aileron", elements, 0.5, side, 2.0) == 0.25
    assert pilot_command_rad("aileron", elements, pilot=PilotSide((PilotAxis("roll", "aileron", None, None),))) == 0.3
    assert pilot_command_rad("rudder", elements, pilot=side) == math.radians(20.0)      # no rudder axis, no actuator
    free = LoopElements(actuators=(Actuator("aileron", 20.0),))                         # an actuator without a stop
    assert pilot_command_rad("aileron", free, command_gain=1.5) == pytest.approx(1.5 * math.radians(20.0))
    assert pilot_command_rad("aileron", None, 0.5) == pytest.approx(0.5 * math.radians(20.0))


def test_the_manoeuvres_are_full_stick_steps_from_zero_signed_and_timed():
    side = PilotSide((PilotAxis("pitch", "elevator", 0.2, None), PilotAxis("yaw", "rudder", 0.4, None)))
    roll, pull, pedal = manoeuvres_for(LoopElements(), pilot=side)
    assert [(m.name, m.axis, m.surface, m.kind, m.duration_s, m.end_s) for m in (roll, pull, pedal)] == [
        ("full_stick_roll", "lateral", "aileron", "step", 0.0, 6.0),
        ("full_stick_pull", "longitudinal", "elevator", "step", 0.0, 3.0),
        ("pedal_step", "lateral", "rudder", "step", 0.0, 3.0)]
    assert (roll.amplitude_rad, pull.amplitude_rad, pedal.amplitude_rad) == (math.radians(20.0), -0.2, 0.4)
    only = manoeuvres_for(None, AUTHORITY_MANOEUVRES[1:2])
    assert [m.name for m in only] == ["full_stick_pull"]


def test_time_to_bank_reads_the_first_crossing_of_abs_phi_and_refuses_a_diverged_history():
    t = np.array([0.5, 1.0, 2.0, 3.0])
    assert time_to_bank_s(t, np.radians([35.0, 40.0, 50.0, 60.0]), 30.0) == 0.5       # at the first sample
    assert time_to_bank_s(t, np.radians([0.0, 20.0, 40.0, 20.0]), 30.0) == pytest.approx(1.5)
    assert time_to_bank_s(t, np.radians([0.0, 30.0, 40.0, 50.0]), 30.0) == pytest.approx(1.0)   # reached exactly
    assert time_to_bank_s(t, np.radians([0.0, np.nan, 40.0, 60.0]), 30.0) is None
    assert time_to_bank_s(t, np.radians([0.0, 10.0, 40.0, np.nan]), 30.0) == pytest.approx(1.0 + 2.0 / 3.0)
    assert time_to_bank_s(t, np.radians([0.0, -10.0, -20.0, -25.0]), 30.0) is None


def test_time_on_limit_counts_each_interval_that_starts_on_the_limit_within_its_slack():
    t = np.array([0.0, 0.1, 0.3, 0.6, 1.0])
    v = np.array([1.0, 0.9999995, 0.5, -1.0, 1.0])
    assert time_on_limit_s(t, v, 1.0) == pytest.approx(0.1 + 0.2 + 0.4)
    assert time_on_limit_s(t, v, 1.0, slack=1e-9) == pytest.approx(0.1 + 0.4)
    assert time_on_limit_s(t, v, 1.0, dt=np.full(4, 2.0)) == pytest.approx(6.0)
    assert time_on_limit_s(t, v, math.inf) == 0.0 and time_on_limit_s(t, None, 1.0) == 0.0


def _flown_dict():
    from fcs_design.qualities.time_response import Manoeuvre, Response, SurfaceHistory

    t = np.linspace(0.0, 2.0, 201)
    phi = np.outer([0.9, 1.4], t)
    m = Manoeuvre("full_stick_roll", "lateral", "aileron", "step", math.radians(20.0), 0.0, 2.0)
    surfaces = {"aileron": SurfaceHistory("aileron", np.full((2, 201), 0.3), np.zeros((2, 201)), 0.3, 1.0)}
    r = Response(m, t, {"phi": phi, "p": np.gradient(phi, t, axis=1)}, {}, surfaces)
    return {"conditions": ["C1", "C2"], "open_loop": r, "closed_loop": r}


def test_the_authority_record_states_the_command_path_of_each_condition():
    flown = _flown_dict()
    rec = authority.authority_record({"full_stick_roll": dict(flown, command_gains={"C2": {"aileron": 1.5}})}, "C2")
    roll = rec["full_stick_roll"]
    assert (roll["surface"], roll["command_deg"], roll["duration_s"]) == ("aileron", 20.0, 2.0)
    assert roll["command_gain"] == 1.5 and roll["surface_command_deg"] == pytest.approx(30.0)
    assert roll["closed_loop"]["time_to_bank_s"]["30"] == pytest.approx(math.radians(30.0) / 1.4, abs=1e-6)
    assert roll["closed_loop"]["surfaces"]["aileron"]["time_on_position_limit_s"] == pytest.approx(2.0)
    other = authority.authority_record({"full_stick_roll": dict(flown, command_gains={"C2": {"aileron": 1.5}})}, "C1")
    assert other["full_stick_roll"]["command_gain"] == 1.0          # no gain of its own: 1
    plain = authority.authority_record({"full_stick_roll": flown}, "C1")["full_stick_roll"]
    assert "command_gain" not in plain and "surface_command_deg" not in plain
    assert authority.authority_record({"full_stick_roll": flown}, "C9") == {}
    assert authority.authority_record(None, "C1") == {}


def test_the_full_stick_roll_on_plants_is_each_plants_analytic_time_to_bank():
    def brentq(f, lo, hi):        # bisection (scipy.optimize's import alone takes longer than this test)
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if f(mid) < 0.0 else (lo, mid)
        return 0.5 * (lo + hi)

    elements = LoopElements()
    times = {}
    for gain in (1.0, 1.6, 2.0):
        roll, t = authority.full_stick_roll_on_plants([_roll_model(40.0, 0.5), _roll_model(25.0, 0.8)], {"K_p": 0.0},
                                                      elements, 90.0, command_gain=gain)
        assert roll.name == "full_stick_roll" and roll.amplitude_rad == math.radians(20.0)
        for (L, T_R), got in zip(((40.0, 0.5), (25.0, 0.8)), t):
            d = gain * roll.amplitude_rad
            exact = brentq(lambda s: L * d * T_R * (s - T_R * (1 - math.exp(-s / T_R))) - math.pi / 2, 1e-6, 10.0)
            assert got == pytest.approx(exact, abs=2e-3)
        times[gain] = t
    assert times[1.6][0] < times[1.0][0]
    _, never = authority.full_stick_roll_on_plants([_roll_model(0.5, 0.5)], {"K_p": 0.0}, elements, 360.0)
    assert never == [None]


def test_the_full_stick_roll_on_plants_flies_the_pilots_full_stick_through_the_loop_and_its_actuator():
    """With a roll damper K_p, a rate-limited actuator of its own stop and the pilot side's full
    deflection: the time to bank of that closed loop flown with those limits (simulate, the
    definition), and K_p and the actuator each change it."""
    from fcs_design.qualities.time_response import simulate

    act = Actuator("aileron", 15.0, position_limit_rad=math.radians(12.0), rate_limit_radps=math.radians(40.0))
    elements = LoopElements(actuators=(act,))
    side = PilotSide((PilotAxis("roll", "aileron", math.radians(9.0), None),))
    plants = [_roll_model(40.0, 0.5), _roll_model(25.0, 0.8)]
    gains = {"K_p": -0.02, "K_q": 5.0}          # K_q: not a lateral law, left out of the lateral loop
    roll, times = authority.full_stick_roll_on_plants(plants, gains, elements, 90.0, pilot=side)
    assert roll.amplitude_rad == math.radians(9.0)
    for plant, got in zip(plants, times):
        r = simulate([build(plant, ("K_p",), elements)], [{"K_p": -0.02}], roll, elements)
        assert got == pytest.approx(time_to_bank_s(r.time_s, r.states["phi"][0], 90.0), rel=1e-12)
    _, undamped = authority.full_stick_roll_on_plants(plants, {"K_p": 0.0}, elements, 90.0, pilot=side)
    _, ideal = authority.full_stick_roll_on_plants(plants, gains, LoopElements(), 90.0, pilot=side)
    stopped, stop = authority.full_stick_roll_on_plants(plants, gains, elements, 90.0)
    assert stopped.amplitude_rad == math.radians(12.0)          # no pilot side: full stick is the actuator's stop
    assert undamped[0] < times[0] and ideal[0] < times[0] and stop[0] < times[0]


def _roll_analysis():
    conditions = [SimpleNamespace(name=n, open_loop=SimpleNamespace(longitudinal=None, lateral=_roll_model(L, T)))
                  for n, L, T in (("C1", 40.0, 0.5), ("C2", 25.0, 0.8))]
    return SimpleNamespace(conditions=conditions)


def test_condition_authority_flies_each_condition_through_its_command_gain_prefilter_and_full_stick():
    side = PilotSide((PilotAxis("roll", "aileron", math.radians(15.0), None),))
    gains = {"C1": {"K_p": -0.02}, "C2": {"K_p": -0.01}}
    elements = LoopElements()

    def bank(flown, name, which="closed_loop"):
        return flown["full_stick_roll"]["records"][which][flown["full_stick_roll"]["row"][name]]["time_to_bank_s"]["90"]

    plain = authority.condition_authority(_roll_analysis(), gains, elements, pilot=side)
    assert list(plain) == ["full_stick_roll"] and "command_gains" not in plain["full_stick_roll"]
    assert plain["full_stick_roll"]["closed_loop"].manoeuvre.amplitude_rad == math.radians(15.0)
    kc = {"C2": {"aileron": 1.5}}
    shaped = authority.condition_authority(_roll_analysis(), gains, elements, command_gains=kc, pilot=side,
                                           prefilters={"C1": {"aileron": (0.05, 0.6)}})
    assert shaped["full_stick_roll"]["command_gains"] is kc
    assert bank(shaped, "C2") < bank(plain, "C2")                # 1.5 times the stick
    assert bank(shaped, "C1") > bank(plain, "C1")                # its stick through a slow lag
    assert bank(shaped, "C2", "open_loop") == bank(plain, "C2", "open_loop")   # the bare airframe: neither
    # each record is the block's own, as _flown_record makes it; a caller's per_row replaces it
    rows = []
    mine = authority.condition_authority(_roll_analysis(), gains, elements, pilot=side,
                                         per_row=lambda r, k: rows.append(k) or {"row": k})
    assert mine["full_stick_roll"]["records"]["closed_loop"] == [{"row": 0}, {"row": 1}] and rows == [0, 1, 0, 1]
    analytic = authority.condition_authority(_roll_analysis(), {"C1": {}, "C2": {}}, elements, pilot=side)
    d = math.radians(15.0)
    for name, L, T in (("C1", 40.0, 0.5), ("C2", 25.0, 0.8)):
        lo, hi = 1e-6, 10.0
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            reached = L * d * T * (mid - T * (1 - math.exp(-mid / T))) >= math.pi / 2
            lo, hi = (lo, mid) if reached else (mid, hi)
        assert bank(analytic, name) == pytest.approx(lo, abs=2e-3)


def test_the_authority_record_reads_the_records_made_while_flying_and_skips_a_manoeuvre_not_flown_there():
    flown = _flown_dict()
    made = {"open_loop": [{"made": "open C1"}, {"made": "open C2"}],
            "closed_loop": [{"made": "closed C1"}, {"made": "closed C2"}]}
    pedal = dict(flown, conditions=["C1"])
    rec = authority.authority_record({"pedal_step": pedal, "full_stick_roll": dict(flown, records=made)}, "C2")
    assert list(rec) == ["full_stick_roll"]
    assert rec["full_stick_roll"]["open_loop"] == {"made": "open C2"}
    assert rec["full_stick_roll"]["closed_loop"] == {"made": "closed C2"}


def test_the_block_records_read_the_final_sample_and_refuse_a_bank_reached_past_a_gap():
    from fcs_design.qualities.time_response import Manoeuvre, Response

    t = np.array([0.0, 1.0, 2.0, 3.0])
    phi = np.radians([[0.0, 20.0, 40.0, np.nan],          # 30 deg at 1.5 s, a NaN after it
                      [0.0, 10.0, np.nan, 40.0],          # reached past a NaN: no time
                      [0.0, 5.0, 10.0, 20.0]])
    p = np.array([[0.0, 1.0, 2.0, 3.0], [0.0, 0.5, 0.2, 0.1], [1.0, 2.0, 4.0, 8.0]])
    m = Manoeuvre("full_stick_roll", "lateral", "aileron", "step", 0.3, 0.0, 3.0)
    r = Response(m, t, {"phi": phi, "p": p}, {}, {})          # no surface histories at all
    recs = [authority._flown_record(r, k) for k in range(3)]
    assert [rec["time_to_bank_s"]["30"] for rec in recs] == [pytest.approx(1.5), None, None]
    assert [rec["final_p_degps"] for rec in recs] == [pytest.approx(math.degrees(v)) for v in (3.0, 0.1, 8.0)]
    assert [rec["peak_p_degps"] for rec in recs] == [pytest.approx(math.degrees(v)) for v in (3.0, 0.5, 8.0)]
    assert all(rec["surfaces"] == {} for rec in recs)
    assert recs[0]["final_p_degps"] == round(math.degrees(3.0), 6) == 171.887339      # results.json's six decimals


def test_pilot_paths_build_each_axis_with_its_conditions_elements():
    act = Actuator("aileron", 20.0, position_limit_rad=0.3)
    elements = LoopElements(actuators=(act,))
    condition = SimpleNamespace(name="C1", open_loop=SimpleNamespace(longitudinal=None, lateral=_roll_model()))
    (lat,) = pilot_paths.pilot_paths(condition, {"K_p": 0.05}, elements).values()
    loop = build(_roll_model(), ("K_p",), elements)
    assert lat.axis == "lateral" and lat.states == tuple(loop.states) and "actuator_aileron" in lat.states
    np.testing.assert_allclose(lat.A, loop.matrix({"K_p": 0.05}))
    # a compensator scheduled over conditions: the path closes this condition's matrices
    from fcs_design.laws.elements.state_space import StateSpace

    comp = StateSpace("lateral", ("K_p",), ("aileron",), tuple((n, ((-a,),), ((1.0,),), ((0.5,),), ((0.0,),))
                                                             for n, a in (("C0", 1.0), ("C1", 4.0))))
    with_comp = LoopElements(actuators=(act,), compensators=(comp,))
    (lat,) = pilot_paths.pilot_paths(condition, {"K_p": 0.05}, with_comp).values()
    closed = build(_roll_model(), ("K_p",), with_comp.at("C1"))
    np.testing.assert_allclose(lat.A, closed.matrix({"K_p": 0.05}))
    assert -4.0 in np.diag(lat.A)
