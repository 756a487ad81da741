"""The pitch cockpit criteria read the closed loop's own responses (issue 23's mutation run, part
criteria_pitch): the attitude bandwidth and phase delay against the analytic phase and gain of a
delayed lag-integrator, Gibson's dropback of a short-period pitch loop held at constant speed,
the phase rate against the slope of the analytic phase, and Duda's onset point of a rate-limited
actuator inside a pilot's attitude loop against the hand-closed loop."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from fcs_design.qualities.criteria import Evidence, registered_criterion
from fcs_design.qualities.criteria.bandwidth import BANDWIDTH_BOUNDS, attitude_bandwidth, grade_bandwidth
from fcs_design.qualities.criteria.dropback import (DROPBACK_MAX_S, HOLD_S, OVERSHOOT_MAX, PHASE_RATE_MAX_DEGPHZ,
                                                    dropback, grade_dropback, phase_rate_degphz)
from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec
from fcs_design.qualities.pilot_paths import FREQUENCIES_RADPS, PilotPath

SPEC_A, SPEC_C = FlyingQualitiesSpec("IV", "A"), FlyingQualitiesSpec("IV", "C")
W = np.logspace(-1, 3, 20000)


# --- bandwidth: G = K e^{-τs} / (s (T s + 1)) ----------------------------------------------------

def _lag_integrator(K, T, tau, w=W):
    s = 1j * w
    return K * np.exp(-s * tau) / (s * (T * s + 1.0))


def _analytic_bandwidth(K, T, tau):
    phase = lambda w: -math.pi / 2 - math.atan(w * T) - w * tau                 # rad
    gain_db = lambda w: 20 * math.log10(K / (w * math.hypot(1.0, w * T)))
    w180 = brentq(lambda w: phase(w) + math.pi, 0.3, 1e3)
    w135 = brentq(lambda w: phase(w) + 0.75 * math.pi, 0.3, 1e3)
    wgain = brentq(lambda w: gain_db(w) - gain_db(w180) - 6.0, 0.3, w180)
    tau_p = -(phase(2 * w180) + math.pi) / (2 * w180)
    return w180, w135, wgain, tau_p


@pytest.mark.parametrize("T, tau", [(0.5, 0.05), (0.05, 0.1)])
def test_the_bandwidth_of_a_delayed_lag_integrator_is_read_at_its_analytic_crossings(T, tau):
    K = 4.0
    w180, w135, wgain, tau_p = _analytic_bandwidth(K, T, tau)
    bw = attitude_bandwidth(W, _lag_integrator(K, T, tau))
    assert bw["omega_180_radps"] == pytest.approx(w180, rel=1e-4)
    assert bw["omega_bw_phase_radps"] == pytest.approx(w135, rel=1e-4)
    assert bw["omega_bw_gain_radps"] == pytest.approx(wgain, rel=1e-4)
    assert bw["omega_bw_radps"] == pytest.approx(min(w135, wgain), rel=1e-4)
    assert bw["phase_delay_s"] == pytest.approx(tau_p, rel=1e-3)
    assert set(bw) == {"omega_180_radps", "omega_bw_phase_radps", "omega_bw_gain_radps", "omega_bw_radps",
                       "phase_delay_s"}


def test_the_lesser_bandwidth_is_the_gain_one_where_the_gain_falls_first():
    """G = K / (s (s²/ωn² + 2ζ s/ωn + 1)), ζ = 0.1: the phase falls through −135 and −180 deg at the
    resonance, where the gain peaks, so the gain is 6 dB above |G(ω180)| well below the −135 deg crossing."""
    K, wn, z = 4.0, 5.0, 0.1
    G = lambda w: K / (1j * w * ((1j * w / wn) ** 2 + 2 * z * 1j * w / wn + 1.0))
    phase = lambda w: -90.0 - math.degrees(math.atan2(2 * z * w / wn, 1.0 - (w / wn) ** 2))
    gain_db = lambda w: 20 * math.log10(abs(G(w)))
    w180 = brentq(lambda w: phase(w) + 180.0, 0.3, 100.0)
    w135 = brentq(lambda w: phase(w) + 135.0, 0.3, w180)
    wgain = brentq(lambda w: gain_db(w) - gain_db(w180) - 6.0, 0.3, w135)
    assert wgain < w135
    bw = attitude_bandwidth(W, G(W))
    assert bw["omega_bw_phase_radps"] == pytest.approx(w135, rel=1e-4)
    assert bw["omega_bw_radps"] == bw["omega_bw_gain_radps"] == pytest.approx(wgain, rel=1e-4)


def test_the_rate_response_orients_the_attitude_and_the_phase_is_anchored_at_the_search_start():
    G = _lag_integrator(4.0, 0.5, 0.05)
    ref = attitude_bandwidth(W, G)
    # the attitude of a negative control derivative, oriented by its rate response
    flipped = attitude_bandwidth(W, -G, rate=-(1j * W) * G)
    assert flipped["omega_bw_radps"] == pytest.approx(ref["omega_bw_radps"])
    # a rate response of the other sign says the input is the other way round: then nothing crosses
    wrong = attitude_bandwidth(W, G, rate=-(1j * W) * G)
    assert wrong["omega_180_radps"] != pytest.approx(ref["omega_180_radps"])
    # whole turns of phase are taken off: the same numbers from a response that starts 360 deg lower
    from fcs_design.qualities.criteria.bandwidth import _phase_deg

    phase = _phase_deg(W, G)
    k = int(np.searchsorted(W, 0.3))
    assert -360.0 < phase[k] <= 0.0 and phase[k] == pytest.approx(-90.0 - math.degrees(math.atan(0.3 * 0.5) + 0.3 * 0.05),
                                                                  abs=0.1)


def test_a_response_without_a_180_deg_crossing_has_no_phase_delay_and_a_pure_integrator_no_bandwidth():
    K, T = 4.0, 0.5
    bw = attitude_bandwidth(W, _lag_integrator(K, T, 0.0))        # tends to -180 deg, never crosses
    assert bw["omega_180_radps"] is None and bw["omega_bw_gain_radps"] is None and bw["phase_delay_s"] is None
    assert bw["omega_bw_radps"] == bw["omega_bw_phase_radps"] == pytest.approx(1.0 / T, rel=1e-4)  # -135 at 1/T
    g = grade_bandwidth("pitch_bandwidth", bw, BANDWIDTH_BOUNDS["A"])
    assert "phase delay taken as 0" in g.note and "lesser of the phase and gain bandwidths" in g.note
    assert [c.parameter for c in g.checks] == ["omega_bw_radps", "phase_delay_s"] and g.checks[1].value == 0.0
    bare = attitude_bandwidth(W, K / (1j * W))
    assert bare["omega_bw_radps"] is None
    assert grade_bandwidth("pitch_bandwidth", bare, BANDWIDTH_BOUNDS["A"]).level == 4
    # 2 w180 beyond the frequencies computed: no phase delay
    w180 = _analytic_bandwidth(K, T, 0.05)[0]
    short = W[W <= 1.5 * w180]
    assert attitude_bandwidth(short, _lag_integrator(K, T, 0.05, short))["phase_delay_s"] is None
    assert attitude_bandwidth(short, _lag_integrator(K, T, 0.05, short))["omega_180_radps"] == pytest.approx(w180, rel=1e-3)


def test_the_category_c_box_and_its_level_2_limits():
    assert BANDWIDTH_BOUNDS == {"A": ((6.5, 4.0, None), (0.12, 0.20, None)), "C": ((2.5, 1.5, None), (0.12, 0.20, None))}
    g = grade_bandwidth("pitch_bandwidth", {"omega_bw_radps": 2.0, "phase_delay_s": 0.1}, BANDWIDTH_BOUNDS["C"])
    assert g.level == 2 and g.limiting == "omega_bw_radps"
    assert g.checks[0].level1_bound == "omega_bw_radps >= 2.5 rad/s" and g.checks[1].level1_bound == "phase_delay_s <= 0.12 s"


# --- the criteria on a pilot path --------------------------------------------------------------

def _pitch_path(K=4.0, T=0.5, wa=30.0):
    """θ' = q, q' = (K δ − q)/T, δ' = ωa (u − δ): θ/u = K ωa / (s (T s + 1)(s + ωa))."""
    A = np.array([[0.0, 1.0, 0.0], [0.0, -1.0 / T, K / T], [0.0, 0.0, -wa]])
    return PilotPath("longitudinal", ("theta", "q", "actuator_elevator"), A, {"elevator": np.array([0.0, 0.0, wa])})


def test_the_pitch_bandwidth_is_graded_on_theta_per_elevator_of_the_pitch_path():
    path = _pitch_path()
    crit = registered_criterion("pitch_bandwidth")
    g = crit.evaluate(Evidence(pilot_paths={"longitudinal": path}), SPEC_A)
    w = FREQUENCIES_RADPS
    expected = attitude_bandwidth(w, path.response("theta", "elevator", w), path.response("q", "elevator", w))
    assert crit.values(Evidence(pilot_paths={"longitudinal": path}), g) == expected
    assert g.checks[0].value == expected["omega_bw_radps"] and g.checks[1].value == expected["phase_delay_s"]
    assert g.mode == "pitch_bandwidth" and g.level == grade_bandwidth("x", expected, BANDWIDTH_BOUNDS["A"]).level
    # Category C grades the same response against its own box
    gc = crit.evaluate(Evidence(pilot_paths={"longitudinal": _pitch_path()}), SPEC_C)
    assert gc.checks[0].level1_bound == "omega_bw_radps >= 2.5 rad/s"
    # nothing to read: no path, no elevator, no theta
    for paths in ({}, {"lateral": path}, {"longitudinal": PilotPath("longitudinal", path.states, path.A,
                                                                    {"aileron": path.inputs["elevator"]})},
                  {"longitudinal": PilotPath("longitudinal", ("x", "q", "actuator_elevator"), path.A, path.inputs)}):
        assert crit.evaluate(Evidence(pilot_paths=paths), SPEC_A) is None
        assert crit.values(Evidence(pilot_paths=paths), None) == {}
    assert crit.evaluate(Evidence(), SPEC_A) is None
    assert crit.applies(SPEC_C) and not crit.applies(FlyingQualitiesSpec("IV", "B"))
    assert "pitch_bandwidth" in crit.remedy and not crit.gating


def test_the_roll_bandwidth_is_reported_with_its_numbers_and_no_level():
    K, T, wa = 4.0, 0.5, 30.0
    A = np.array([[0.0, 1.0, 0.0], [0.0, -1.0 / T, K / T], [0.0, 0.0, -wa]])
    path = PilotPath("lateral", ("phi", "p", "actuator_aileron"), A, {"aileron": np.array([0.0, 0.0, wa])})
    crit = registered_criterion("roll_bandwidth")
    g = crit.evaluate(Evidence(pilot_paths={"lateral": path}), SPEC_A)
    v = crit.values(Evidence(pilot_paths={"lateral": path}), g)
    assert g.level is None and g.checks == ()
    assert g.note == (f"omega_BW = {v['omega_bw_radps']:.4g} rad/s, tau_p = {v['phase_delay_s']:.4g} s; "
                      "no boundary found: not graded")
    bare = PilotPath("lateral", ("phi", "p"), A[:2, :2], {"aileron": np.array([0.0, 1.0])})   # no -180 crossing
    note = crit.evaluate(Evidence(pilot_paths={"lateral": bare}), SPEC_A).note
    assert "tau_p = n/a s" in note
    assert crit.evaluate(Evidence(pilot_paths={"longitudinal": path}), SPEC_A) is None
    assert crit.values(Evidence(pilot_paths={}), None) == {}


# --- dropback ----------------------------------------------------------------------------------

# a short-period pitch loop with a phugoid's speed state coupled in: α' = Zα α + q + Xu·u,
# q' = Mα α + Mq q + Mδ δ + Mu·u, θ' = q, u' = -0.02 u - 9.8 θ; flown at constant speed (u held)
Z_A, M_A, M_Q, M_D = -1.2, -9.0, -2.0, -12.0


def _dropback_path(actuator=False):
    states = ("u", "alpha", "q", "theta") + (("actuator_elevator",) if actuator else ())
    n = len(states)
    A = np.zeros((n, n))
    A[0, 0], A[0, 3] = -0.02, -9.8
    A[1, 0], A[1, 1], A[1, 2] = 0.002, Z_A, 1.0
    A[2, 0], A[2, 1], A[2, 2] = 0.01, M_A, M_Q
    A[3, 2] = 1.0
    b = np.zeros(n)
    if actuator:
        A[2, 4], A[4, 4], b[4] = M_D, -40.0, 40.0
    else:
        b[2] = M_D
    return PilotPath("longitudinal", states, A, {"elevator": b})


def test_the_dropback_of_the_pitch_path_is_gibsons_formula_at_constant_speed():
    """q/δ = Mδ (s − Zα)/(s² − (Zα + Mq) s + Zα Mq − Mα): Tθ2 = −1/Zα, DB/q_ss = Tθ2 − 2ζ/ω."""
    omega = math.sqrt(Z_A * M_Q - M_A)
    two_zeta_over_omega = -(Z_A + M_Q) / omega ** 2
    crit = registered_criterion("pitch_dropback")
    evidence = Evidence(pilot_paths={"longitudinal": _dropback_path()})
    g = crit.evaluate(evidence, SPEC_A)
    v = crit.values(evidence, g)
    assert v["dropback_over_qss_s"] == pytest.approx(-1.0 / Z_A - two_zeta_over_omega, abs=2e-3)
    assert v["q_ss_radps"] == pytest.approx(M_D * -Z_A / omega ** 2, rel=1e-3)     # negative: nose up is -δ
    assert v["hold_s"] == HOLD_S == 6.0
    assert v["phase_rate_degphz"] is None                                          # θ/δ never crosses -180
    assert "no -180 deg crossing of theta/delta_e: phase rate not graded" in g.note
    checks = {c.parameter: c for c in g.checks}
    assert checks["dropback_over_qss_s"].value == v["dropback_over_qss_s"]
    assert checks["qm_over_qss"].value == v["qm_over_qss"] and v["qm_over_qss"] >= 1.0
    assert crit.evaluate(Evidence(pilot_paths={"lateral": _dropback_path()}), SPEC_A) is None
    assert crit.values(Evidence(pilot_paths={}), None) == {}


def test_a_path_without_a_steady_pitch_rate_is_said_not_graded():
    path = _dropback_path()
    still = PilotPath("longitudinal", path.states, path.A, {"elevator": np.zeros(4)})
    g = registered_criterion("pitch_dropback").evaluate(Evidence(pilot_paths={"longitudinal": still}), SPEC_A)
    assert g.level is None and g.note == "no steady pitch rate at release: not graded"
    no_theta = PilotPath("longitudinal", ("u", "alpha", "q", "x"), path.A, path.inputs)
    g = registered_criterion("pitch_dropback").evaluate(Evidence(pilot_paths={"longitudinal": no_theta}), SPEC_A)
    assert g.note == "no steady pitch rate at release: not graded"


def test_the_phase_rate_is_the_slope_of_the_analytic_phase_at_w180():
    path = _dropback_path(actuator=True)
    crit = registered_criterion("pitch_dropback")
    evidence = Evidence(pilot_paths={"longitudinal": path})
    v = crit.values(evidence, crit.evaluate(evidence, SPEC_A))
    held = path.held(("u",))

    def phase_deg(w):                             # θ/δ at constant speed, nose up positive, anchored as read
        ws = np.linspace(0.3, w, 4000)
        s = 1j * ws
        G = -M_D * 40.0 * (s - Z_A) / (s * (s * s - (Z_A + M_Q) * s + Z_A * M_Q - M_A) * (s + 40.0))
        return math.degrees(np.unwrap(np.angle(G))[-1]) - 360.0 * math.ceil(math.degrees(np.angle(G[0])) / 360.0)

    w180 = brentq(lambda w: phase_deg(w) + 180.0, 1.0, 100.0)
    h = 1e-3 * w180
    slope = (phase_deg(w180 + h) - phase_deg(w180 - h)) / (2 * h / (2 * math.pi))
    assert v["phase_rate_degphz"] == pytest.approx(-slope, rel=2e-3)
    assert held.states == ("alpha", "q", "theta", "actuator_elevator")
    g = crit.evaluate(evidence, SPEC_A)
    assert {c.parameter for c in g.checks} >= {"phase_rate_degphz"}
    assert phase_rate_degphz(FREQUENCIES_RADPS, np.ones(len(FREQUENCIES_RADPS)), None) is None
    # a delayed integrator: phase −90 − 360 f τ deg, so 360 τ deg/Hz everywhere
    tau = 0.1
    assert phase_rate_degphz(W, np.exp(-1j * W * tau) / (1j * W), math.pi / (2 * tau)) == pytest.approx(360 * tau,
                                                                                                        rel=1e-4)


def test_dropback_reads_the_release_instant_and_either_sign_of_the_rate():
    t = np.arange(0.0, 4.0 + 1e-9, 0.5)
    q = np.array([0.0, 2.0, 1.5, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0])          # released at 2 s, q_ss = 1
    theta = np.array([0.0, 0.5, 1.4, 2.0, 2.5, 2.6, 2.2, 2.1, 2.1])
    m = dropback(t, q, theta, 2.0)
    assert m == {"qm_over_qss": pytest.approx(2.0), "dropback_over_qss_s": pytest.approx(0.4),
                 "peak_dropback_over_qss_s": pytest.approx(0.5), "q_ss_radps": 1.0}
    n = dropback(t, -2.0 * q, -2.0 * theta, 2.0)
    assert n["qm_over_qss"] == pytest.approx(2.0) and n["dropback_over_qss_s"] == pytest.approx(0.4)
    assert n["q_ss_radps"] == -2.0
    assert dropback(t, q, theta, 4.0) is None and dropback(t, q, theta, 3.6) is None   # released at the end
    assert dropback(t, 0 * q, theta, 2.0) is None and dropback(t, q * np.nan, theta, 2.0) is None


def test_the_dropback_grade_has_gibsons_satisfactory_region_and_says_a_sluggish_response():
    assert (DROPBACK_MAX_S, OVERSHOOT_MAX, PHASE_RATE_MAX_DEGPHZ) == ((0.25, 0.5, None), (3.0, 4.0, None),
                                                                     (100.0, 200.0, None))
    g = grade_dropback("pitch_dropback", {"dropback_over_qss_s": -0.1, "qm_over_qss": 1.2, "phase_rate_degphz": 150.0})
    checks = {c.parameter: c for c in g.checks}
    floor = checks["dropback_floor_s"]
    assert (floor.value, floor.level, floor.level1_bound, floor.level1_min) == (-0.1, 2, "dropback_over_qss_s >= 0 s", 0.0)
    assert floor.margin == pytest.approx(-0.4)
    assert checks["phase_rate_degphz"].level == 2 and checks["phase_rate_degphz"].level1_bound == \
        "phase_rate_degphz <= 100 deg/Hz"
    assert checks["qm_over_qss"].level1_bound == "qm_over_qss <= 3" and g.level == 2 and g.note is None
    g = grade_dropback("pitch_dropback", {"dropback_over_qss_s": 0.0, "qm_over_qss": 1.0, "phase_rate_degphz": 50.0})
    assert "dropback_floor_s" not in {c.parameter for c in g.checks} and g.level == 1
    assert grade_dropback("x", {"dropback_over_qss_s": 0.1, "qm_over_qss": 1.0, "phase_rate_degphz": 201.0}).level == 3


# --- OLOP ------------------------------------------------------------------------------------------

class _Actuator:
    def __init__(self, rate=1.0, second_order=None, limit=0.35):
        self.rate_limit_radps, self.natural_frequency_radps, self.position_limit_rad = rate, second_order, limit


class _Elements:
    def __init__(self, **actuators):
        self.actuators = actuators

    def actuator(self, surface):
        return self.actuators.get(surface)


K_TH, WA = 3.0, 20.0


def _olop_path(elements=None, sign=1.0):
    """θ' = K δ (an attitude integrator), δ' = ωa (u − δ)."""
    A = np.array([[0.0, sign * K_TH], [0.0, -WA]])
    return PilotPath("longitudinal", ("theta", "actuator_elevator"), A, {"elevator": np.array([0.0, WA])}, elements)


def test_the_onset_point_inside_the_pilots_attitude_loop_is_the_hand_closed_loops():
    """The stick u enters the actuator beside the pilot's −g θ: δ' = ωa (u − g θ − δ), so the limiter's
    input e = δ' = ωa s² u / (s² + ωa s + ωa g K); broken at the limiter, L = ωa/s + ωa g K/s²."""
    from fcs_design.qualities.criteria.olop import olop

    g, R, full = 2.0, 1.5, 0.35
    e = lambda w: abs(WA * (1j * w) ** 2 / ((1j * w) ** 2 + WA * 1j * w + WA * g * K_TH))
    w = np.logspace(-2, math.log10(300.0), 8000)
    w_on, gain_db, phase = olop(_olop_path(), "elevator", R, full, g, "theta", w)
    assert w_on == pytest.approx(brentq(lambda x: e(x) * full - R, 0.01, 300.0), rel=1e-4)
    L = WA / (1j * w_on) + WA * g * K_TH / (1j * w_on) ** 2
    assert gain_db == pytest.approx(20 * math.log10(abs(L)), abs=1e-6)
    assert phase == pytest.approx(math.degrees(np.angle(L)) % 360.0 - 360.0, abs=1e-6)
    assert -360.0 < phase <= 0.0
    # without the pilot (gain 0) the loop is the bare actuator's: e = ωa s/(s + ωa)
    w0 = olop(_olop_path(), "elevator", R, full, 0.0, "theta", w)[0]
    assert w0 == pytest.approx(R * WA / math.sqrt((WA * full) ** 2 - R ** 2), rel=1e-4)
    # the rate limit met at the first frequency computed: that frequency
    assert olop(_olop_path(), "elevator", 1e-6, full, g, "theta", w)[0] == w[0]


def test_the_olop_criterion_closes_the_pilot_at_the_attitude_bandwidth_with_its_sign():
    from fcs_design.qualities.authority import pilot_command_rad
    from fcs_design.qualities.criteria.bandwidth import attitude_bandwidth as bw_of
    from fcs_design.qualities.criteria.olop import olop

    crit = registered_criterion("olop")
    w = FREQUENCIES_RADPS
    for sign in (1.0, -1.0):
        elements = _Elements(elevator=_Actuator(rate=1.0))
        path = _pitch_path(K=sign * 4.0)
        path = PilotPath(path.axis, path.states, path.A, path.inputs, elements)
        values = crit.values(Evidence(pilot_paths={"longitudinal": path}), None)
        G = path.response("theta", "elevator", w)
        wbw = bw_of(w, G, path.response("theta", "elevator", w) * 1j * w)["omega_bw_radps"]
        at = complex(np.interp(math.log(wbw), np.log(w), G.real), np.interp(math.log(wbw), np.log(w), G.imag))
        gain = sign / abs(at)
        assert values["elevator.pilot_gain"] == pytest.approx(gain)
        full = pilot_command_rad("elevator", elements)
        expected = olop(path, "elevator", 1.0, full, gain, "theta", w)
        assert (values["elevator.onset_frequency_radps"], values["elevator.olop_gain_db"],
                values["elevator.olop_phase_deg"]) == pytest.approx(expected)
        g = crit.evaluate(Evidence(pilot_paths={"longitudinal": path}), SPEC_A)
        on = values["elevator.onset_frequency_radps"]
        assert g.level is None and g.note == (f"elevator: onset {on:.3g} rad/s, OLOP {values['elevator.olop_gain_db']:.3g}"
                                              f" dB at {values['elevator.olop_phase_deg']:.4g} deg; Duda's boundary "
                                              "not found: reported, not graded")


def test_the_olop_criterion_skips_what_has_no_onset_point_and_says_so():
    from fcs_design.qualities.criteria.olop import grade_olop

    crit = registered_criterion("olop")
    for elements in (None, _Elements(), _Elements(elevator=_Actuator(rate=None)),
                     _Elements(elevator=_Actuator(rate=1.0, second_order=50.0))):
        assert crit.values(Evidence(pilot_paths={"longitudinal": _olop_path(elements)}), None) == {}
    g = crit.evaluate(Evidence(pilot_paths={"longitudinal": _olop_path(None)}), SPEC_A)
    assert g.note == "no first-order actuator with a rate limit in the loop: no onset point" and g.level is None
    # a limit no full-stick sinusoid reaches below 300 rad/s
    far = _Elements(elevator=_Actuator(rate=1e4))
    base = _pitch_path()
    values = crit.values(Evidence(pilot_paths={"longitudinal": PilotPath(base.axis, base.states, base.A, base.inputs,
                                                                         far)}), None)
    assert values["elevator.onset_frequency_radps"] is None and values["elevator.olop_gain_db"] is None
    assert grade_olop(values).note.startswith("elevator: the rate limit is not reached by a full-stick sinusoid "
                                              "below 300 rad/s: no onset; Duda")
    assert crit.evaluate(Evidence(), SPEC_A) is None and crit.values(Evidence(), None) == {}
    # the rudder has no attitude loop: the pilot's gain is 0
    A = np.array([[-WA]])
    rudder = PilotPath("lateral", ("actuator_rudder",), A, {"rudder": np.array([WA])},
                       _Elements(rudder=_Actuator(rate=1.0)))
    values = crit.values(Evidence(pilot_paths={"lateral": rudder}), None)
    assert values["rudder.pilot_gain"] == 0.0 and values["rudder.onset_frequency_radps"] is not None


# --- the run's survivors ---------------------------------------------------------------------------

def test_the_grades_say_their_names_units_and_what_they_assumed():
    g = grade_bandwidth("pitch_bandwidth", {"omega_bw_radps": 7.0, "phase_delay_s": None}, BANDWIDTH_BOUNDS["A"])
    assert g.note == ("omega_BW is the lesser of the phase and gain bandwidths; no -180 deg crossing (or 2 omega_180 "
                      "beyond the frequencies computed): phase delay taken as 0")
    g = grade_dropback("pitch_dropback", {"dropback_over_qss_s": 0.1, "qm_over_qss": 1.0, "phase_rate_degphz": None})
    assert g.mode == "pitch_dropback" and g.checks[0].level1_bound == "dropback_over_qss_s <= 0.25 s"
    assert g.note == "no -180 deg crossing of theta/delta_e: phase rate not graded"
    K, T, wa = 4.0, 0.5, 30.0
    A = np.array([[0.0, 1.0, 0.0], [0.0, -1.0 / T, K / T], [0.0, 0.0, -wa]])
    path = PilotPath("lateral", ("phi", "p", "actuator_aileron"), A, {"aileron": np.array([0.0, 0.0, wa])})
    assert registered_criterion("roll_bandwidth").evaluate(Evidence(pilot_paths={"lateral": path}), SPEC_A).mode == \
        "roll_bandwidth"


def test_the_pitch_rate_overshoot_is_the_peak_of_the_held_step_sampled_finely():
    path = _dropback_path()
    v = registered_criterion("pitch_dropback").values(Evidence(pilot_paths={"longitudinal": path}), None)
    held = path.held(("u",))
    t = np.arange(0.0, HOLD_S + 1e-9, 0.001)
    q = held.step("elevator", 1.0, t)[:, held.states.index("q")]
    assert v["qm_over_qss"] == pytest.approx(np.max(q / q[-1]), rel=1e-4)
    assert v["qm_over_qss"] > 1.05                       # this short period overshoots


def test_a_crossing_is_where_the_curve_falls_through_the_level_not_where_it_rises():
    from fcs_design.qualities.criteria.bandwidth import _crossing

    w = np.array([1.0, 2.0, 4.0, 8.0])
    # starts below -135, rises above it, then falls through it between 2 and 4 rad/s
    y = np.array([-150.0, -120.0, -140.0, -160.0])
    assert _crossing(w, y, -135.0) == pytest.approx(math.exp(math.log(2.0) + math.log(2.0) * 15.0 / 20.0))
    assert _crossing(w, np.array([-150.0, -140.0, -130.0, -120.0]), -135.0) is None


def test_the_phase_is_read_in_whole_turns_from_the_search_start():
    """θ/δ = e^{-τs}/s with τ = 20 s: at the search start (0.3 rad/s) the phase has fallen 344 deg past
    -90 deg; anchored into (-360, 0] there, -180 deg is crossed where ωτ = 450 deg, -135 where ωτ = 405 deg."""
    tau = 20.0
    w = np.logspace(-2, 1, 40000)
    bw = attitude_bandwidth(w, np.exp(-1j * w * tau) / (1j * w))
    assert bw["omega_180_radps"] == pytest.approx(math.radians(450.0) / tau, rel=1e-4)
    assert bw["omega_bw_phase_radps"] == pytest.approx(math.radians(405.0) / tau, rel=1e-4)


def test_a_small_attitude_gain_is_not_mistaken_for_a_reversed_input():
    K, T, tau = 0.2, 0.5, 0.05                     # jωG at 0.3 rad/s has a real part well below 1
    w180, w135, wgain, tau_p = _analytic_bandwidth(K, T, tau)
    bw = attitude_bandwidth(W, _lag_integrator(K, T, tau))
    assert bw["omega_180_radps"] == pytest.approx(w180, rel=1e-4)
    assert bw["phase_delay_s"] == pytest.approx(tau_p, rel=1e-3)


def test_the_phase_delay_needs_the_frequencies_to_reach_twice_w180_and_no_further():
    K, T, tau = 4.0, 0.5, 0.05
    w180, _, _, tau_p = _analytic_bandwidth(K, T, tau)
    w = W[W <= 2.5 * w180]
    assert attitude_bandwidth(w, _lag_integrator(K, T, tau, w))["phase_delay_s"] == pytest.approx(tau_p, rel=1e-3)
    # a coarse grid whose last frequency lies just beyond 2 w180
    coarse = np.concatenate([np.logspace(-1, math.log10(1.9 * w180), 3000), [2.0005 * w180]])
    assert attitude_bandwidth(coarse, _lag_integrator(K, T, tau, coarse))["phase_delay_s"] is not None


def test_a_paths_bandwidths_are_kept_per_output():
    from fcs_design.qualities.criteria.bandwidth import path_bandwidth

    path = _pitch_path()
    theta = path_bandwidth(path, "theta", "q", "elevator")
    q = path_bandwidth(path, "q", "q", "elevator")
    assert theta != q and path_bandwidth(path, "theta", "q", "elevator") is theta


def test_dropback_reads_the_held_samples_and_the_last_one():
    t = np.arange(0.0, 4.0 + 1e-9, 0.5)
    q = np.array([0.0, 0.4, 0.7, 0.9, 1.0, 0.3, 0.1, 0.05, 0.02])     # rising to release at 2 s: no overshoot
    theta = np.array([0.0, 0.1, 0.4, 0.8, 1.3, 1.5, 1.45, 1.42, 1.40])
    m = dropback(t, q, theta, 2.0)
    assert m["qm_over_qss"] == 1.0                                   # the peak is at release
    assert m["dropback_over_qss_s"] == pytest.approx(1.3 - 1.40)     # the final value is the last sample
    assert dropback(t, q, theta, 4.0) is None                        # released at the last sample: nothing after
    assert dropback(t, q, theta, 3.5) == {"qm_over_qss": pytest.approx(1.0 / 0.05), "dropback_over_qss_s":
                                          pytest.approx((1.42 - 1.40) / 0.05), "peak_dropback_over_qss_s":
                                          pytest.approx((1.42 - 1.40) / 0.05), "q_ss_radps": 0.05}
    q2 = q.copy()
    q2[5] = 5.0                                                      # after the release: not the hold's peak
    assert dropback(t, q2, theta, 2.0)["qm_over_qss"] == 1.0


def test_a_pitch_path_of_just_q_and_theta_has_its_dropback():
    """q' = −q/T + K δ, θ' = q: q/δ = K T/(T s + 1), no incidence lag: DB/q_ss = −T (it goes on rising)."""
    T, K = 0.4, 3.0
    path = PilotPath("longitudinal", ("q", "theta"), np.array([[-1.0 / T, 0.0], [1.0, 0.0]]),
                     {"elevator": np.array([K, 0.0])})
    crit = registered_criterion("pitch_dropback")
    g = crit.evaluate(Evidence(pilot_paths={"longitudinal": path}), SPEC_A)
    v = crit.values(Evidence(pilot_paths={"longitudinal": path}), g)
    assert v["dropback_over_qss_s"] == pytest.approx(-T, abs=1e-3) and g.mode == "pitch_dropback"
    assert {c.parameter for c in g.checks} >= {"dropback_floor_s"}
    still = PilotPath("longitudinal", ("q", "theta"), path.A, {"elevator": np.zeros(2)})
    assert crit.evaluate(Evidence(pilot_paths={"longitudinal": still}), SPEC_A).mode == "pitch_dropback"


def test_a_loop_with_a_defective_matrix_takes_the_per_loop_olop_in_a_batch():
    """δ' = ωa (u − δ), x' = −ωa x + ωa δ: a double root at −ωa with one eigenvector (ill-conditioned),
    batched beside a well-conditioned loop of another size and one of its own size."""
    from fcs_design.qualities.criteria.olop import olop, olop_many

    wa = 20.0
    defective = PilotPath("lateral", ("x", "actuator_rudder"), np.array([[-wa, wa], [0.0, -wa]]),
                          {"rudder": np.array([0.0, wa])})
    plain = PilotPath("lateral", ("x", "actuator_rudder"), np.array([[-3.0, wa], [0.0, -wa]]),
                      {"rudder": np.array([0.0, wa])})
    three = _pitch_path()
    w = FREQUENCIES_RADPS
    for order in ([(defective, "rudder", None, 0.0), (three, "elevator", "theta", 0.5)],
                  [(defective, "rudder", None, 0.0), (plain, "rudder", None, 0.0), (three, "elevator", "theta", 0.5)],
                  [(plain, "rudder", None, 0.0), (defective, "rudder", None, 0.0)]):
        jobs = [(p, s, 1.0, 0.35, g, att) for p, s, att, g in order]
        alone = [olop(*job, w) for job in jobs]
        assert olop_many(jobs, w) == alone
        assert all(a[0] is not None for a in alone)


def test_the_olop_criterion_skips_a_surface_without_a_bandwidth_and_reads_the_next():
    crit = registered_criterion("olop")
    elements = _Elements(elevator=_Actuator(rate=1.0), rudder=_Actuator(rate=1.0))
    # θ/δ of an integrator behind two fast lags: its phase reaches -135 deg only beyond 300 rad/s
    pitch = PilotPath("longitudinal", ("theta", "q", "actuator_elevator"),
                      np.array([[0.0, 1.0, 0.0], [0.0, -1e3, 1e3], [0.0, 0.0, -1e3]]),
                      {"elevator": np.array([0.0, 0.0, 1e3])}, elements)
    rudder = PilotPath("lateral", ("actuator_rudder",), np.array([[-WA]]), {"rudder": np.array([WA])}, elements)
    from fcs_design.qualities.criteria.bandwidth import path_bandwidth

    assert path_bandwidth(pitch, "theta", "q", "elevator")["omega_bw_radps"] is None
    values = crit.values(Evidence(pilot_paths={"longitudinal": pitch, "lateral": rudder}), None)
    assert set(values) == {"rudder.onset_frequency_radps", "rudder.olop_gain_db", "rudder.olop_phase_deg",
                           "rudder.pilot_gain"}
    g = crit.evaluate(Evidence(pilot_paths={"longitudinal": pitch, "lateral": rudder}), SPEC_A)
    assert g.mode == "olop"
    crit.measure_many([{}])                            # a condition without pilot paths: nothing to measure
    from fcs_design.qualities.criteria.olop import grade_olop

    assert grade_olop({}).mode == "olop"
