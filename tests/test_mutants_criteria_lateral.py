"""The lateral cockpit criteria read the closed loop's own responses (issue 23's mutation run, part
criteria_lateral): the roll-rate and bank oscillations, ψβ and Δβ/k of a lateral loop against its
responses integrated here with the matrix exponential; the roll-performance grade per class and
flight phase; the roll-ratchet guard's ceiling posed and graded."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from fcs_design.qualities.criteria import Evidence, registered_criterion
from fcs_design.qualities.criteria.lateral_response import (P_OSC_CURVES, PHI_OSC_CURVES, lateral_measures,
                                                            oscillation_bound, oscillation_ratio, psi_beta_deg)
from fcs_design.qualities.criteria.roll_performance import (ROLL_PERFORMANCE, UNVERIFIED, grade_roll_performance,
                                                            roll_requirement)
from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec
from fcs_design.qualities.modes import LateralModes, Mode
from fcs_design.qualities.pilot_paths import PilotPath

from test_flying_qualities import lat, oscillatory, real

SPEC = FlyingQualitiesSpec("IV", "A")
STATES = ("beta", "p", "r", "phi")
# a fighter-like lateral loop: β' = Yβ β − r + g/U φ, p' = Lβ β + Lp p + Lr r + Lδ δ, r' = Nβ β + Np p + Nr r + Nδ δ
A_LAT = np.array([[-0.2, 0.0, -1.0, 0.05],
                  [-12.0, -2.5, 0.6, 0.0],
                  [4.0, -0.05, -0.3, 0.0],
                  [0.0, 1.0, 0.0, 0.0]])
B_AIL = np.array([0.0, 15.0, -1.0, 0.0])


def _dutch_roll(A):
    lam = np.linalg.eigvals(A)
    root = max((l for l in lam if l.imag > 1e-6), key=lambda l: l.imag)
    wn = abs(root)
    zeta = -root.real / wn
    return Mode(name="dutch_roll", shape="oscillatory", eigenvalues=(root, root.conjugate()), natural_frequency_radps=wn,
                damping_ratio=zeta, time_constant_s=1 / (zeta * wn), time_to_double_s=None,
                time_to_half_s=math.log(2) / (zeta * wn))


def _modes(A=A_LAT, dutch=True):
    return LateralModes(roll_subsidence=None, spiral=None, dutch_roll=_dutch_roll(A) if dutch else None,
                        roll_spiral=None, eigenvalues=())


def _path(A=A_LAT, b=B_AIL, states=STATES):
    return PilotPath("lateral", states, A, {"aileron": b})


def _responses(A, b, t):
    """(step, impulse) state histories by the exact discretisation e^{A dt} (ZOH for the step)."""
    dt = t[1] - t[0]
    n = len(b)
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A, b
    E = expm(M * dt)
    Phi, Gam = E[:n, :n], E[:n, n]
    step, imp = np.zeros((len(t), n)), np.zeros((len(t), n))
    imp[0] = b
    for k in range(1, len(t)):
        step[k] = Phi @ step[k - 1] + Gam
        imp[k] = Phi @ imp[k - 1]
    return step, imp


def test_the_oscillation_ratios_psi_beta_and_sideslip_are_the_loops_own():
    modes = _modes()
    dr = modes.dutch_roll
    root = dr.eigenvalues[0]
    period = 2 * math.pi / root.imag
    t = np.arange(0.0, max(3 * period, 6.0) + 0.005, 0.01)
    step, imp = _responses(A_LAT, B_AIL, t)
    sign = 1.0 if step[-1, 1] >= 0 else -1.0
    m = lateral_measures(Evidence(lateral_modes=modes, pilot_paths={"lateral": _path()}), SPEC)
    assert m["p_osc_over_p_av"] == pytest.approx(oscillation_ratio(t, sign * step[:, 1], dr.damping_ratio), abs=1e-6)
    assert m["phi_osc_over_phi_av"] == pytest.approx(oscillation_ratio(t, sign * imp[:, 3], dr.damping_ratio), abs=1e-6)
    assert m["p_osc_over_p_av"] > 0.01                     # a visible oscillation, not the no-extremum 0
    # ψβ: the lag of the Dutch-roll cycle at which β of a roll to the right peaks: c e^{λt} + conj., c = β's residue
    lam, V = np.linalg.eig(A_LAT)
    i = int(np.argmin(abs(lam - root)))
    c = sign * V[0, i] * np.linalg.solve(V, B_AIL.astype(complex))[i] / lam[i]
    assert m["psi_beta_deg"] == pytest.approx(-((-math.degrees(np.angle(c))) % 360.0), abs=1e-6)
    assert -360.0 < m["psi_beta_deg"] <= 0.0
    # Δβ/k: the largest |β| within max(2 s, half a period) over k = φ(t1)/bank of Class IV A's 90 deg in 1.3 s
    phi_t1 = abs(np.interp(1.3, t, step[:, 3]))
    window = t <= max(2.0, 0.5 * period)
    k = math.degrees(phi_t1) / 90.0
    assert m["delta_beta_over_k_deg"] == pytest.approx(math.degrees(np.max(np.abs(step[window, 0]))) / k, rel=1e-6)
    # Class III has no roll requirement: no Δβ/k
    m3 = lateral_measures(Evidence(lateral_modes=modes, pilot_paths={"lateral": _path()}), FlyingQualitiesSpec("III", "A"))
    assert "delta_beta_over_k_deg" not in m3 and m3["psi_beta_deg"] == m["psi_beta_deg"]


def test_a_left_rolling_input_is_oriented_to_the_right():
    modes = _modes()
    right = lateral_measures(Evidence(lateral_modes=modes, pilot_paths={"lateral": _path()}), SPEC)
    left = lateral_measures(Evidence(lateral_modes=modes, pilot_paths={"lateral": _path(b=-B_AIL)}), SPEC)
    assert left == pytest.approx(right)


def test_the_oscillation_criteria_grade_at_their_psi_beta_and_the_sideslip_is_reported():
    modes = _modes()
    evidence = Evidence(lateral_modes=modes, pilot_paths={"lateral": _path()})
    m = lateral_measures(evidence, SPEC)
    for name, key, curves in (("roll_rate_oscillation", "p_osc_over_p_av", P_OSC_CURVES),
                              ("bank_oscillation", "phi_osc_over_phi_av", PHI_OSC_CURVES)):
        crit = registered_criterion(name)
        g = crit.evaluate(evidence, SPEC)
        bounds = oscillation_bound(curves, "A", m["psi_beta_deg"])
        (check,) = g.checks
        assert (check.parameter, check.value, check.level1_max) == (key, m[key], bounds[0])
        assert g.level == (1 if m[key] <= bounds[0] else 2 if m[key] <= bounds[1] else 3)
        assert g.note == (f"psi_beta = {m['psi_beta_deg']:.4g} deg; boundary vertices read off the figure by a "
                          "third party (+-10 deg in psi_beta): unverified")
        assert crit.graded_values(evidence, g, SPEC) == m
        assert crit.applies(SPEC) and crit.applies(FlyingQualitiesSpec("IV", "B"))
        assert not crit.gating and crit.needs == {"modes", "pilot_paths"}
    g = registered_criterion("sideslip_excursion").evaluate(evidence, SPEC)
    assert g.level is None and g.note == (f"delta_beta/k = {m['delta_beta_over_k_deg']:.4g} deg at psi_beta = "
                                          f"{m['psi_beta_deg']:.4g} deg; the 3.3.2.4 figure was not found: not graded")
    assert registered_criterion("sideslip_excursion").graded_values(evidence, g, SPEC) == m


def test_the_lateral_criteria_say_what_they_lack():
    unstable = A_LAT.copy()
    unstable[2, 2] = 3.0
    cases = [Evidence(lateral_modes=_modes(dutch=False), pilot_paths={"lateral": _path()}),
             Evidence(lateral_modes=None, pilot_paths={"lateral": _path()}),
             Evidence(lateral_modes=_modes(), pilot_paths={"lateral": _path(states=("beta", "p", "r", "x"))}),
             Evidence(lateral_modes=_modes(), pilot_paths={"lateral": PilotPath("lateral", STATES, A_LAT,
                                                                                {"rudder": B_AIL})}),
             Evidence(lateral_modes=_modes(), pilot_paths={"lateral": _path(A=unstable)})]
    for evidence in cases:
        assert lateral_measures(evidence, SPEC) is None
        g = registered_criterion("roll_rate_oscillation").evaluate(evidence, SPEC)
        assert g.level is None and g.note == "no stable closed loop with an identified Dutch roll: not graded"
        assert registered_criterion("bank_oscillation").graded_values(evidence, g, SPEC) == {}
        g = registered_criterion("sideslip_excursion").evaluate(evidence, SPEC)
        assert g.note == "no delta_beta/k (no closed loop, Dutch roll or roll requirement)"
        assert registered_criterion("sideslip_excursion").graded_values(evidence, g, SPEC) == {}
    # a Dutch roll whose roots are real (split): no cycle to phase
    from dataclasses import replace

    split = replace(_modes(), dutch_roll=replace(_modes().dutch_roll, eigenvalues=(-1.0 + 0j, -3.0 + 0j)))
    assert lateral_measures(Evidence(lateral_modes=split, pilot_paths={"lateral": _path()}), SPEC) is None
    for name in ("roll_rate_oscillation", "bank_oscillation", "sideslip_excursion"):
        for paths in (None, {}, {"longitudinal": _path()}):
            assert registered_criterion(name).evaluate(Evidence(lateral_modes=_modes(), pilot_paths=paths), SPEC) is None
    assert lateral_measures(Evidence(lateral_modes=_modes()), SPEC) is None


def test_the_lateral_measures_are_kept_once_per_path_and_spec_and_handed_out_as_copies():
    path = _path()
    evidence = Evidence(lateral_modes=_modes(), pilot_paths={"lateral": path})
    first = lateral_measures(evidence, SPEC)
    first["p_osc_over_p_av"] = -1.0
    assert lateral_measures(evidence, SPEC)["p_osc_over_p_av"] != -1.0
    c = lateral_measures(evidence, FlyingQualitiesSpec("IV", "C"))            # 30 deg in 1.0 s
    assert c["delta_beta_over_k_deg"] != pytest.approx(first["delta_beta_over_k_deg"])
    assert ("lateral_response", "IV", "C", None) in path.cache


def test_the_oscillation_bounds_take_each_categorys_curves():
    assert oscillation_bound(P_OSC_CURVES, "A", -270.0) == (0.25, 0.60, None)
    assert oscillation_bound(P_OSC_CURVES, "B", -320.0) == (pytest.approx(0.1 + 40 / 90 * 0.5),
                                                           pytest.approx(0.2 + 40 / 70 * 0.8), None)
    assert oscillation_bound(P_OSC_CURVES, "C", 0.0) == (0.05, 0.10, None)
    assert oscillation_bound(PHI_OSC_CURVES, "A", -150.0) == (0.25, 0.60, None)
    assert oscillation_bound(PHI_OSC_CURVES, "B", -360.0) == (0.10, 0.20, None)
    with pytest.raises(KeyError):
        oscillation_bound(P_OSC_CURVES, "D", 0.0)


def test_the_ratio_reads_three_extrema_for_a_light_damping_and_two_otherwise():
    from fcs_design.qualities.criteria.lateral_response import _extrema

    t = np.arange(0.0, 6.0, 0.5)
    y = np.array([0.0, 3.0, 1.0, 2.0, 1.4, 1.6, 1.5, 1.5, 1.5, 1.5, 1.5, 1.5])   # exact samples at the extrema
    ext = _extrema(t, y)
    # the parabola through the three samples about each: y1 − (y2 − y0)²/(8 (y0 − 2 y1 + y2))
    assert ext[:3] == pytest.approx([3.0 + 0.125 / 5.0, 1.0 - 0.125 / 3.0, 2.0 + 0.125 * 0.16 / 1.6], abs=1e-12)
    p1, p2, p3 = ext[:3]
    assert oscillation_ratio(t, y, 0.2) == pytest.approx((p1 + p3 - 2 * p2) / (p1 + p3 + 2 * p2))
    assert oscillation_ratio(t, y, 0.21) == pytest.approx((p1 - p2) / (p1 + p2))
    assert oscillation_ratio(t, y, None) == pytest.approx((p1 - p2) / (p1 + p2))
    assert oscillation_ratio(t[:4], y[:4], 0.1) == pytest.approx((p1 - p2) / (p1 + p2))   # two extrema only
    assert oscillation_ratio(t, np.where(t < 1, y, 3.0), 0.1) == 0.0             # one extremum: no oscillation
    # a flat top (three equal samples) is read as the sample itself
    assert _extrema(np.arange(5.0), np.array([0.0, 1.0, 0.0, 1.0, 0.0])) == [1.0, 0.0, 1.0]


def test_psi_beta_takes_the_upper_root_and_the_sign_of_the_input():
    w = 2.0
    path = PilotPath("lateral", ("beta", "x"), np.array([[0.0, w], [-w, 0.0]]), {"aileron": np.array([1.0, 0.3])})
    up = psi_beta_deg(path, "aileron", 1j * w)
    assert psi_beta_deg(path, "aileron", -1j * w) == pytest.approx(up)          # the conjugate names the same mode
    flipped = psi_beta_deg(path, "aileron", 1j * w, sign=-1.0)
    assert flipped == pytest.approx(-((-(up - 180.0)) % 360.0))


# --- roll performance ----------------------------------------------------------------------------

def _roll(times, command=20.0, duration=6.0, surface="aileron"):
    return {"surface": surface, "command_deg": command, "duration_s": duration,
            "closed_loop": {"time_to_bank_s": times}}


def test_the_roll_requirement_per_class_and_flight_phase():
    assert roll_requirement(FlyingQualitiesSpec("I", "C")) == (30.0, (1.3, 1.8, 2.6), None)
    assert roll_requirement(FlyingQualitiesSpec("II-L", "B")) == (45.0, (1.9, 2.8, 3.8), None)
    assert roll_requirement(FlyingQualitiesSpec("IV", "B")) == (90.0, (1.7, 2.5, 3.4), UNVERIFIED)
    assert roll_requirement(FlyingQualitiesSpec("III", "A")) is None
    for phase in ("CO", "GA"):
        bank, times, note = roll_requirement(FlyingQualitiesSpec("IV", "A", phase))
        assert (bank, times) == (90.0, (1.3, 1.7, 2.6))
        assert note == (f"{UNVERIFIED}; Flight Phase {phase}'s own table (3.3.4.1) not found: graded on the "
                        "Category A row")
    assert roll_requirement(FlyingQualitiesSpec("IV", "A", "AR"))[2] == UNVERIFIED
    assert len(ROLL_PERFORMANCE) == 12 and all(ROLL_PERFORMANCE[c, k][2] == (c != "IV") for c, k in ROLL_PERFORMANCE)


def test_the_roll_performance_grade_says_the_stick_and_what_was_not_reached():
    g = grade_roll_performance(_roll({"60": 1.5, "90": None}), FlyingQualitiesSpec("I", "A"))
    (check,) = g.checks
    assert (check.parameter, check.value, check.level, check.level1_bound) == (
        "time_to_bank_60deg_s", 1.5, 2, "time_to_bank_60deg_s <= 1.3 s")
    assert g.note == "full stick = 20.0 deg of aileron" and g.mode == "roll_performance"
    g = grade_roll_performance(_roll({"90": None}, command=15.0, duration=5.0, surface="spoiler"), SPEC, name="mine")
    assert g.mode == "mine" and g.level == 4
    assert g.note == f"{UNVERIFIED}; full stick = 15.0 deg of spoiler; 90 deg not reached within the 5.0 s manoeuvre"
    g = grade_roll_performance({"closed_loop": {}}, FlyingQualitiesSpec("II-C", "C"))
    assert g.level == 4 and "25 deg not reached within the None s manoeuvre" in g.note
    assert "full stick = None deg of aileron" in g.note
    assert grade_roll_performance({}, FlyingQualitiesSpec("II-C", "C")).level == 4
    g = grade_roll_performance(_roll({}), FlyingQualitiesSpec("III", "B"))
    assert g.note == "no roll-performance table for Class III Category B was found: not graded"


def test_the_roll_performance_criterion_reads_the_full_stick_roll_and_gates_where_verified():
    crit = registered_criterion("roll_performance")
    authority = {"full_stick_roll": _roll({"30": 0.6, "60": 1.0, "90": 1.2})}
    g = crit.evaluate(Evidence(authority=authority), SPEC)
    assert g.level == 1 and g.checks[0].value == 1.2
    assert crit.values(Evidence(authority=authority), g) == {"time_to_bank_30deg_s": 0.6, "time_to_bank_60deg_s": 1.0,
                                                             "time_to_bank_90deg_s": 1.2}
    assert crit.evaluate(Evidence(authority={"full_stick_pull": {}}), SPEC) is None
    assert crit.values(Evidence(), None) == {} and crit.values(Evidence(authority={"full_stick_roll": {}}), None) == {}
    assert crit.gates(FlyingQualitiesSpec("I", "A")) and crit.gates(FlyingQualitiesSpec("II-C", "C"))
    assert not crit.gates(SPEC) and not crit.gates(FlyingQualitiesSpec("III", "A"))


# --- roll-ratchet guard --------------------------------------------------------------------------

def test_the_roll_ratchet_ceiling_is_posed_at_10_rads_less_the_margin():
    from types import SimpleNamespace

    from fcs_design.qualities.criteria.roll_sensitivity import ROLL_TIME_CONSTANT_MIN_S

    assert ROLL_TIME_CONSTANT_MIN_S == (0.1, 0.0625, None)
    (row,) = registered_criterion("roll_ratchet").requirements()
    assert (row.name, row.axis, row.quantity, row.sense) == ("roll_ratchet", "lateral", "roll_rate", -1)
    t = SimpleNamespace(margin=0.25)
    assert row.target(t) == pytest.approx(8.0) and row.normaliser(t) == pytest.approx(10.0)


def test_the_roll_ratchet_guard_grades_the_closed_loop_roll_mode_of_class_iv():
    from dataclasses import replace

    crit = registered_criterion("roll_ratchet")
    paths = {"lateral": _path()}
    g = crit.evaluate(Evidence(lateral_modes=lat(roll=real("roll_subsidence", -8.0)), pilot_paths=paths), SPEC)
    (check,) = g.checks
    assert (check.parameter, check.value, check.level1_bound) == ("time_constant_s", 0.125, "time_constant_s >= 0.1 s")
    assert g.level == 1 and g.note == "1/T_R = 8 rad/s" and check.margin == pytest.approx(0.25)
    for modes in (lat(), lat(roll=replace(real("roll_subsidence", -8.0), time_constant_s=None)),
                  lat(roll=real("roll_subsidence", -8.0), roll_spiral=oscillatory("roll_spiral", 0.5, 1.0))):
        g = crit.evaluate(Evidence(lateral_modes=modes, pilot_paths=paths), SPEC)
        assert g.level is None and g.note == "no roll subsidence with a time constant: not graded"
    modes = lat(roll=real("roll_subsidence", -8.0))
    for evidence in (Evidence(lateral_modes=modes), Evidence(lateral_modes=modes, pilot_paths={"longitudinal": 1}),
                     Evidence(pilot_paths=paths)):
        assert crit.evaluate(evidence, SPEC) is None
    assert crit.applies(SPEC) and not crit.applies(FlyingQualitiesSpec("I", "A")) and not crit.gating


# --- the run's survivors ---------------------------------------------------------------------------

def test_the_lateral_measures_do_not_depend_on_the_size_of_the_input():
    """Linear responses: a hundredth of the aileron column (a roll rate well below 1 rad/s, a bank well
    below 1 rad at the requirement's time) gives the same ratios, ψβ and Δβ/k."""
    modes = _modes()
    big = lateral_measures(Evidence(lateral_modes=modes, pilot_paths={"lateral": _path()}), SPEC)
    small = lateral_measures(Evidence(lateral_modes=modes, pilot_paths={"lateral": _path(b=0.01 * B_AIL)}), SPEC)
    assert small == pytest.approx(big) and set(small) == set(big)


def _slow_sideslip_loop(sigma, omega, slow=-0.05):
    """A Dutch-roll pair (z1, r) and a slow real mode x, with β = z1 + x (so β keeps growing on the
    slow mode after its oscillation has died), a roll p' = −2 p + 10 r + 0.05 δ (r drives p: p oscillates at
    the Dutch roll's frequency; p does not act on β or r, so the roots stay σ ± jω, −0.05, −2, −0.01) and
    φ' = p − 0.01 φ (a stable spiral)."""
    states = ("beta", "r", "x", "p", "phi")
    A = np.zeros((5, 5))
    # z1' = σ z1 + ω r + 0.1 δ, r' = −ω z1 + σ r, x' = slow x + 0.05 δ, with z1 = β − x
    A[0, 0], A[0, 1], A[0, 2] = sigma, omega, -sigma + slow
    A[1, 0], A[1, 1], A[1, 2] = -omega, sigma, omega
    A[2, 2] = slow
    A[3, 1], A[3, 3], A[4, 3], A[4, 4] = 10.0, -2.0, 1.0, -0.01
    b = np.array([0.1 + 0.05, 0.0, 0.05, 0.05, 0.0])
    return A, b, states


@pytest.mark.parametrize("sigma, omega", [(-0.3, 0.8), (-1.0, 3.0), (-0.2, 0.5)])
def test_the_sideslip_excursion_window_is_two_seconds_or_half_a_dutch_roll_period(sigma, omega):
    A, b, states = _slow_sideslip_loop(sigma, omega)
    path = PilotPath("lateral", states, A, {"aileron": b})
    modes = _modes(A)
    assert modes.dutch_roll.eigenvalues[0] == pytest.approx(complex(sigma, omega))
    m = lateral_measures(Evidence(lateral_modes=modes, pilot_paths={"lateral": path}), SPEC)
    period = 2 * math.pi / omega
    t = np.arange(0.0, max(3 * period, 6.0) + 0.005, 0.01)
    step, imp = _responses(A, b, t)
    window = t <= max(2.0, 0.5 * period)
    beta = np.abs(step[window, 0])
    assert np.argmax(beta) == window.sum() - 1                   # |β| still growing at the window's end
    k = math.degrees(abs(np.interp(1.3, t, step[:, 4]))) / 90.0
    assert m["delta_beta_over_k_deg"] == pytest.approx(math.degrees(beta.max()) / k, rel=1e-9)
    # the oscillation ratios over three Dutch-roll periods (at least 6 s): p has its extrema there
    assert len([1 for k in range(1, len(t) - 1) if (step[k, 3] - step[k - 1, 3]) * (step[k + 1, 3] - step[k, 3]) < 0]) >= 2
    sign = 1.0 if step[-1, 3] >= 0 else -1.0
    assert m["p_osc_over_p_av"] == pytest.approx(oscillation_ratio(t, sign * step[:, 3],
                                                                   modes.dutch_roll.damping_ratio), abs=1e-9)
    lam, V = np.linalg.eig(A)
    i = int(np.argmin(abs(lam - complex(sigma, omega))))
    c = sign * V[0, i] * np.linalg.solve(V, b.astype(complex))[i] / lam[i]        # of a roll to the right
    assert m["psi_beta_deg"] == pytest.approx(-((-math.degrees(np.angle(c))) % 360.0), abs=1e-6)


def test_psi_beta_reads_the_dutch_roll_root_not_one_nearer_its_mirror():
    """A heavily damped Dutch roll (ζ = 0.7) beside a slow real root: −λ lies nearer that root than λ̄."""
    A, b, states = _slow_sideslip_loop(-1.4, 1.43, slow=-0.01)
    path = PilotPath("lateral", states, A, {"aileron": b})
    root = complex(-1.4, 1.43)
    lam, V = np.linalg.eig(A)
    assert min(abs(lam + root)) < abs(root - root.conjugate())      # the mirror's nearest is not λ̄
    i = int(np.argmin(abs(lam - root)))
    c = V[0, i] * np.linalg.solve(V, b.astype(complex))[i] / lam[i]
    assert psi_beta_deg(path, "aileron", root) == pytest.approx(-((-math.degrees(np.angle(c))) % 360.0), abs=1e-6)


def test_a_loop_of_just_beta_p_and_phi_has_its_measures():
    A = np.array([[-0.3, 0.8, 0.0], [-0.8, -0.3, 0.0], [0.0, 0.0, 0.0]])   # (β, p) a damped pair, φ' = p
    A[2, 1] = 1.0
    path = PilotPath("lateral", ("beta", "p", "phi"), A - np.diag([0.0, 0.0, 0.01]),
                     {"aileron": np.array([0.1, 1.0, 0.0])})
    m = lateral_measures(Evidence(lateral_modes=_modes(path.A), pilot_paths={"lateral": path}), SPEC)
    assert m is not None and set(m) >= {"p_osc_over_p_av", "psi_beta_deg"}


def test_the_ratio_of_exactly_three_extrema_for_a_light_damping():
    from fcs_design.qualities.criteria.lateral_response import _extrema

    t = np.arange(5.0)
    y = np.array([0.0, 3.0, 1.0, 2.0, 1.4])
    p1, p2, p3 = _extrema(t, y)
    assert oscillation_ratio(t, y, 0.1) == pytest.approx((p1 + p3 - 2 * p2) / (p1 + p3 + 2 * p2))


def test_each_lateral_grade_carries_its_criterions_name():
    evidence = Evidence(lateral_modes=_modes(), pilot_paths={"lateral": _path()})
    missing = Evidence(lateral_modes=None, pilot_paths={"lateral": _path()})
    for name in ("roll_rate_oscillation", "bank_oscillation", "sideslip_excursion"):
        for e in (evidence, missing):
            assert registered_criterion(name).evaluate(e, SPEC).mode == name
    crit = registered_criterion("roll_performance")
    assert crit.evaluate(Evidence(authority={"full_stick_roll": _roll({"90": 1.0})}), SPEC).mode == "roll_performance"
    assert grade_roll_performance(_roll({}), FlyingQualitiesSpec("III", "B"), name="mine").mode == "mine"
    ratchet = registered_criterion("roll_ratchet")
    paths = {"lateral": _path()}
    for modes in (lat(roll=real("roll_subsidence", -8.0)), lat()):
        assert ratchet.evaluate(Evidence(lateral_modes=modes, pilot_paths=paths), SPEC).mode == "roll_ratchet"
    (row,) = ratchet.requirements()
    assert row.label == "roll-mode root 1/T_R, roll-ratchet ceiling"
