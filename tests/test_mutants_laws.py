"""The closed-loop builder, the law registry and the pilot's side against hand-built loops, written
against the survivors of the ``laws`` mutation part (benchmarks/results/mutation_survivors.md).

Fast: small hand-made airframes (no solve); every closed loop is compared with the matrix
A + B K built here from the loop's block diagram.
"""

import numpy as np
import pytest

from fcs_design.laws.closed_loop import (IDEAL, Actuator, ElementSlot, LoopElements, SensorLag, Washout, build,
                                         pade)
from fcs_design.laws.command import NO_PILOT, PilotAxis, PilotSide
from fcs_design.laws.elements import LeadLag, Notch, PadeDelay, StateSpace
from fcs_design.laws.registry import LAWS, LOOPS, in_order, laws_of_loop
from fcs_design.plant.linear_model import LinearModel

# short period [α q] with Mδe < 0 (trailing edge down pitches nose down), n_α 20 g/rad
A_LON = np.array([[-1.2, 1.0], [-8.0, -1.5]])
B_LON = np.array([[-0.1], [-15.0]])
LON = LinearModel("longitudinal", ("alpha", "q"), ("elevator",), A_LON, B_LON, 20.0)
# lateral [β φ p r], inputs aileron, rudder (Lδa > 0, Nδr < 0)
A_LAT = np.array([[-0.2, 0.04, 0.05, -1.0], [0.0, 0.0, 1.0, 0.05], [-20.0, 0.0, -2.5, 0.8],
                  [6.0, 0.0, -0.05, -0.3]])
B_LAT = np.array([[0.0, 0.03], [0.0, 0.0], [25.0, 3.0], [0.5, -4.0]])
LAT = LinearModel("lateral", ("beta", "phi", "p", "r"), ("aileron", "rudder"), A_LAT, B_LAT)


@pytest.fixture(autouse=True)
def fresh_layouts(monkeypatch):
    """Each test lays its loops out afresh: the builder keeps every layout it made (closed_loop._LAYOUTS),
    and one made earlier in the session by another test would stand in for the code under test."""
    from fcs_design.laws import closed_loop
    from fcs_design.lru import LRU

    monkeypatch.setattr(closed_loop, "_LAYOUTS", LRU(256))


def _eig(M):
    M = np.asarray(M)
    return np.sort_complex(M if M.ndim == 1 else np.linalg.eigvals(M))


# --- the registry ---------------------------------------------------------------------------

def test_each_law_drives_its_loops_surface_from_its_signal():
    assert {g: (law.axis, law.surface, law.signal) for g, law in LAWS.items()} == {
        "K_q": ("longitudinal", "elevator", "q"), "K_r": ("lateral", "rudder", "r"),
        "K_p": ("lateral", "aileron", "p"), "K_alpha": ("longitudinal", "elevator", "alpha"),
        "K_beta": ("lateral", "rudder", "beta"), "K_theta": ("longitudinal", "elevator", "theta"),
        "K_phi": ("lateral", "aileron", "phi")}
    assert LAWS["K_beta"].law == "rudder += K_beta * beta"
    assert [law.gain for law in laws_of_loop("pitch")] == ["K_q", "K_alpha", "K_theta"]
    assert [law.gain for law in laws_of_loop("roll")] == ["K_p", "K_phi"]
    assert in_order(["K_beta", "K_q", "nonsense", "K_p"]) == ("K_q", "K_p", "K_beta")
    # the dampers damp their modes; the angle feedbacks are stiffnesses; the attitudes are outer loops
    assert {g for g, law in LAWS.items() if law.damps} == {"K_q", "K_p", "K_r"}
    assert {g for g, law in LAWS.items() if law.outer} == {"K_theta", "K_phi"}
    assert LOOPS["yaw"] == ("lateral", "rudder")


# --- the pilot's side ------------------------------------------------------------------------

def test_the_pilot_side_answers_per_surface_with_its_defaults():
    roll = PilotAxis("roll", "aileron", 0.3, 4.0, 1.5, True, (0.5, 4.0), prefilter=(0.2, 0.1))
    pitch = PilotAxis("pitch", "elevator", None, None, 2.0)
    side = PilotSide((pitch, roll))
    assert side.of("aileron") is roll and side.of("rudder") is None
    assert side.command_gain("elevator") == 2.0 and side.command_gain("rudder") == 1.0
    assert side.prefilter("aileron") == (0.2, 0.1) and side.prefilter("elevator") is None
    assert side.prefilter("rudder") is None
    assert side.designed_surface == "aileron" and side.declared
    assert PilotSide((pitch,)).designed_surface is None
    assert not NO_PILOT.declared and NO_PILOT.command_gain("aileron") == 1.0


# --- the loop elements' bookkeeping ----------------------------------------------------------

def test_loop_elements_find_each_element_and_know_when_the_loop_is_ideal():
    act = Actuator("elevator", 20.0)
    wash = Washout("r", 2.0)
    zero_lag, lag = SensorLag("q", 0.0), SensorLag("p", 0.05)
    e = LoopElements(actuators=(act,), washouts=(wash,), sensor_lags=(zero_lag, lag), delay_s=0.03, pade_order=2)
    assert e.actuator("elevator") is act and e.actuator("rudder") is None
    assert e.washout("r") is wash and e.washout("q") is None
    assert e.sensor_lag("p") is lag and e.sensor_lag("q") is None         # a 0 s lag is no element
    assert e.delay == PadeDelay(0.03, 2) and LoopElements().delay is None
    assert e.command_path("elevator") == (PadeDelay(0.03, 2), act)       # the delay, then the actuator
    assert e.command_path("rudder") == (PadeDelay(0.03, 2),)
    assert IDEAL.ideal and LoopElements().at("C1") is LoopElements().at("C1") or LoopElements().at("C1").ideal
    for one in (LoopElements(actuators=(act,)), LoopElements(washouts=(wash,)), LoopElements(sensor_lags=(lag,)),
                LoopElements(filters=(Notch("q", 30.0, 20.0, 0.5),)), LoopElements(delay_s=0.01)):
        assert not one.ideal
    assert LoopElements(delay_s=0.0).ideal


def test_a_laws_measurement_path_is_its_sensor_its_washout_then_its_filters_in_order():
    lag, wash = SensorLag("r", 0.05), Washout("r", 1.0)
    lead = LeadLag("r", 0.2, 0.05)
    notch = Notch("r", 30.0, 20.0, 0.5, law="K_r")
    other = Notch("p", 30.0, 20.0, 0.5)
    e = LoopElements(washouts=(wash,), sensor_lags=(lag,), filters=(notch, other, lead))
    assert e.measurement_path("K_r") == (lag, wash, notch, lead)
    assert e.measurement_path("K_p") == (other,)
    assert e.measurement_path("K_beta") == ()


# --- the closed loop against hand-built ones -------------------------------------------------

def test_an_ideal_loop_is_the_airframe_with_the_laws_as_state_feedback():
    loop = build(LAT, ("K_p", "K_r", "K_beta", "K_q"), IDEAL)      # K_q is another axis's: ignored
    assert loop.gains == ("K_p", "K_r", "K_beta") and loop.states == LAT.states and loop.n_airframe == 4
    g = {"K_p": 0.3, "K_r": -0.8, "K_beta": 0.2}
    K = np.zeros((2, 4))
    K[0, 2], K[1, 3], K[1, 0] = 0.3, -0.8, 0.2
    assert np.allclose(loop.matrix(g), A_LAT + B_LAT @ K, atol=1e-14)
    assert np.allclose(loop.feedback(g), K) and np.allclose(loop.input_matrix(), B_LAT)
    assert not np.any(loop.feedback({})) and np.allclose(loop.feedback({"K_p": 0.3})[0], [0, 0, 0.3, 0])
    assert np.allclose(loop.matrix({}), A_LAT) and np.allclose(loop.A, A_LAT)
    # each gain's term is the rank-one matrix it multiplies
    assert np.allclose(loop.term("K_r"), np.outer(B_LAT[:, 1], [0, 0, 0, 1.0]))
    assert loop.element_poles.size == 0 and loop.surfaces == ("aileron", "rudder")
    # asked twice, the same matrix (the terms are kept, never changed)
    assert np.array_equal(loop.matrix(g), loop.matrix(g))


def test_actuators_sensor_lag_and_washout_close_as_the_block_diagram_says():
    wa, tau, lag_s = 20.0, 1.0, 0.05
    elements = LoopElements(actuators=(Actuator("aileron", wa), Actuator("rudder", wa)),
                            washouts=(Washout("r", tau),), sensor_lags=(SensorLag("p", lag_s),))
    loop = build(LAT, ("K_p", "K_r"), elements)
    assert loop.states == ("beta", "phi", "p", "r", "actuator_aileron", "actuator_rudder", "sensor_p", "washout_r")
    kp, kr = 0.3, -0.7
    # [β φ p r | δa δr | ps | z]: δ' = wa (u − δ), ps' = (p − ps)/lag, z' = (r − z)/τ, r_w = r − z
    M = np.zeros((8, 8))
    M[:4, :4], M[:4, 4:6] = A_LAT, B_LAT
    M[4, 4] = M[5, 5] = -wa
    M[4, 6] = wa * kp
    M[5, 3], M[5, 7] = wa * kr, -wa * kr
    M[6, 2], M[6, 6] = 1.0 / lag_s, -1.0 / lag_s
    M[7, 3], M[7, 7] = 1.0 / tau, -1.0 / tau
    assert np.allclose(loop.matrix({"K_p": kp, "K_r": kr}), M, atol=1e-12)
    # the pilot commands the actuators, not the airframe
    assert np.allclose(loop.input_matrix(), np.vstack([np.zeros((4, 2)), wa * np.eye(2), np.zeros((2, 2))]))
    assert np.allclose(_eig(loop.element_poles), _eig(np.array([-wa, -wa, -1.0 / lag_s, -1.0 / tau])))
    # only the washout's root wants a real factor of its own
    assert loop.own_factor_rates() == (1.0 / tau,)
    assert [(s.path, s.first, s.size) for s in loop.parts] == [
        (("u", "aileron"), 4, 1), (("u", "rudder"), 5, 1), (("y", "K_p"), 6, 1), (("y", "K_r"), 7, 1)]
    assert all(isinstance(s, ElementSlot) for s in loop.parts)


def test_a_delay_and_a_second_order_actuator_in_series_on_the_command():
    w, z, tau = 30.0, 0.6, 0.04
    elements = LoopElements(actuators=(Actuator("elevator", natural_frequency_radps=w, damping_ratio=z),),
                            delay_s=tau, pade_order=1)
    loop = build(LON, ("K_q",), elements)
    assert loop.states == ("alpha", "q", "delay_elevator_0", "actuator_elevator", "actuator_elevator_rate")
    # the command's transfer function to the deflection: e^{-sτ} (Padé) times w²/(s² + 2ζws + w²)
    Ap, Bp, Cp, Dp = pade(tau, 1)
    for s in (0.5j, 3j, 20j):
        n = len(loop.states)
        H = np.linalg.solve(s * np.eye(n) - loop.matrix({}), loop.input_matrix()[:, 0])
        # the deflection is the actuator's first state: the airframe sees B δ
        delta = H[3]
        expected = (Cp @ np.linalg.solve(s * np.eye(1) - Ap, Bp) + Dp)[0, 0] * w * w / (s * s + 2 * z * w * s + w * w)
        assert delta == pytest.approx(expected, rel=1e-9)
        assert H[:2] == pytest.approx(np.linalg.solve(s * np.eye(2) - A_LON, B_LON[:, 0]) * delta, rel=1e-9)


def test_two_of_a_kind_on_one_law_get_their_own_states():
    n1, n2 = Notch("q", 30.0, 20.0, 0.5, law="K_q"), Notch("q", 50.0, 10.0, 0.4, law="K_q")
    loop = build(LON, ("K_q",), LoopElements(filters=(n1, n2)))
    assert loop.states == ("alpha", "q", "notch_K_q", "notch_K_q_2", "notch_K_q@2", "notch_K_q_2@2")
    # the measured q is q through both notches: |H| at 30 rad/s is 0.1 times the second notch's there
    for s in (30j, 50j, 1j):
        n = len(loop.states)
        x = np.linalg.solve(s * np.eye(n) - loop.matrix({}), np.eye(n)[:, 1])    # an impulse into q' only
        measured = loop.signal["K_q"] @ x / x[1]
        expected = 1.0
        for notch in (n1, n2):
            (a, b, c), (d, e, f) = notch.coefficients()
            expected *= (a * s * s + b * s + c) / (d * s * s + e * s + f)
        assert measured == pytest.approx(expected, rel=1e-9)


def test_a_law_whose_signal_or_surface_the_model_lacks_is_refused():
    with pytest.raises(ValueError, match=r"K_beta feeds beta to rudder; the lateral model has states "
                                         r"\['phi', 'p', 'r'\] and inputs \['aileron', 'rudder'\]"):
        build(LinearModel("lateral", ("phi", "p", "r"), ("aileron", "rudder"), A_LAT[1:, 1:], B_LAT[1:]),
              ("K_beta",))
    with pytest.raises(ValueError, match="K_r feeds r to rudder"):
        build(LinearModel("lateral", LAT.states, ("aileron",), A_LAT, B_LAT[:, :1]), ("K_r",))


# --- the laws' signs and the broken loop -----------------------------------------------------

def test_a_damper_damps_with_the_sign_opposite_its_control_derivative():
    lon = build(LON, ("K_q", "K_alpha"), LoopElements(actuators=(Actuator("elevator", 20.0),)))
    assert lon.control_derivative("K_q") == -15.0          # Mδe, the airframe's own, not the actuator's
    assert lon.damping_sign("K_q") == 1 and lon.damping_sign("K_alpha") == 0
    lat = build(LAT, ("K_p", "K_r"))
    assert lat.control_derivative("K_p") == 25.0 and lat.control_derivative("K_r") == -4.0
    assert lat.damping_sign("K_p") == -1 and lat.damping_sign("K_r") == 1
    # the sign rule is the physics: a small gain of that sign moves the damped mode left
    for gain in (0.02, -0.02):
        roots = np.linalg.eigvals(lon.matrix({"K_q": gain}))
        pair = roots[np.abs(roots.imag) > 0.1]
        assert (np.max(pair.real) < np.max(np.linalg.eigvals(lon.A)[np.abs(np.linalg.eigvals(lon.A).imag) > 0.1].real)) \
            == (gain > 0)


def test_the_broken_loop_is_each_surfaces_own_laws_with_the_others_closed():
    loop = build(LAT, ("K_p", "K_r", "K_beta"), LoopElements(actuators=(Actuator("rudder", 15.0),)))
    g = {"K_p": 0.2, "K_r": -0.6, "K_beta": 0.3}
    A, B, C = loop.broken_loop(g, "rudder")
    # A closes only the aileron's law; −C is the rudder's laws' row (the return ratio's sign)
    assert np.allclose(A, loop.matrix({"K_p": 0.2}))
    assert np.allclose(C[0], -(-0.6 * loop.signal["K_r"] + 0.3 * loop.signal["K_beta"]))
    assert np.allclose(B[:, 0], loop.command["rudder"])
    # closing L with unit negative feedback is the closed loop
    assert np.allclose(A - B @ C, loop.matrix(g), atol=1e-12)
    A2, B2, C2 = loop.broken_loop(g, "aileron")
    assert np.allclose(A2 - B2 @ C2, loop.matrix(g), atol=1e-12)
    assert np.allclose(A2, loop.matrix({"K_r": -0.6, "K_beta": 0.3}))
    # a surface with no law of its own: L = 0
    roll_only = build(LAT, ("K_p",))
    C0 = roll_only.broken_loop({"K_p": 0.5}, "rudder")[2]
    assert C0.shape == (1, 4) and not np.any(C0)
    # a law of the broken surface left out of the gains is a zero gain, not a unit one
    A3, B3, C3 = loop.broken_loop({"K_p": 0.2, "K_beta": 0.3}, "rudder")
    assert np.allclose(C3[0], -0.3 * loop.signal["K_beta"]) and C3.shape == (1, len(loop.states))


@pytest.mark.slow        # python-control's import alone takes seconds
def test_the_closed_loop_as_a_statespace_is_the_same_system():
    loop = build(LAT, ("K_p", "K_r"), LoopElements(actuators=(Actuator("aileron", 20.0),)))
    g = {"K_p": 0.3, "K_r": -0.5}
    sys = loop.to_statespace(g, outputs=["p", "r"])
    assert list(sys.input_labels) == ["aileron_command", "rudder_command"]
    assert list(sys.output_labels) == ["p", "r"] and list(sys.state_labels) == list(loop.states)
    assert np.allclose(sys.A, loop.matrix(g)) and np.allclose(sys.B, loop.input_matrix())
    assert np.allclose(sys.C, np.eye(len(loop.states))[[2, 3]]) and not np.any(sys.D)
    assert list(loop.to_statespace(g).output_labels) == list(loop.states)


# --- a dynamic compensator -------------------------------------------------------------------

# xc' = −3 xc + q, u = 0.7 xc + 0.2 q, and told the pilot's elevator: Bp 0.5 into xc, Dp 0.1 to the elevator
_POINT = ("C1", ((-3.0,),), ((1.0,),), ((0.7,),), ((0.2,),), ((0.5,),), ((0.1,),))


def test_a_compensator_told_the_pilot_takes_its_command_into_its_states_and_its_surface():
    comp = StateSpace("longitudinal", ("K_q",), ("elevator",), (_POINT,), pilot=("elevator",))
    loop = build(LON, ("K_q",), LoopElements(compensators=(comp,)).at("C1"))
    assert loop.states == ("alpha", "q", "compensator_lon_1")
    # the pilot's column: the airframe's B (1 + Dp) and Bp into the compensator
    assert np.allclose(loop.pilot_column("elevator"), [-0.1 * 1.1, -15.0 * 1.1, 0.5])
    assert np.allclose(loop.command["elevator"], [-0.1, -15.0, 0.0])
    assert loop.pilot_feedthrough == (("elevator", "elevator", 0.1),)
    K = 0.1
    M = np.zeros((3, 3))
    M[:2, :2] = A_LON + np.outer(B_LON[:, 0], [0.0, K + 0.2])
    M[:2, 2] = B_LON[:, 0] * 0.7
    M[2, 1], M[2, 2] = 1.0, -3.0
    assert np.allclose(loop.matrix({"K_q": K}), M, atol=1e-12)
    assert loop.compensator_rows[0][0] == "elevator" and np.allclose(loop.compensator_rows[0][1], [0.0, 0.2, 0.7])
    with pytest.raises(ValueError, match="^a loop with a dynamic compensator is no state feedback of the loop's states$"):
        loop.feedback({"K_q": K})
    assert loop.axis == "longitudinal" and loop.n_airframe == 2 and np.array_equal(loop.airframe_B, B_LON)
    assert loop.parts[-1].element is comp
    # disengaged: the compensator's states stay, driven by nothing; the pilot flies the airframe alone
    off = loop.disengaged()
    assert off.states == loop.states and off.coupling is None and off.pilot is None and off.pilot_feedthrough == ()
    assert off.compensator_rows == ()
    assert np.allclose(off.matrix({}), loop.A) and np.allclose(off.pilot_column("elevator"), [-0.1, -15.0, 0.0])
    # broken at the elevator, the compensator's command is broken too: closing it again is the loop
    A, B, C = loop.broken_loop({"K_q": K}, "elevator")
    assert np.allclose(A - B @ C, loop.matrix({"K_q": K}), atol=1e-12)
    assert np.allclose(_eig(loop.element_poles), [-3.0])
    assert loop.parts[-1].path == ("c", "longitudinal") and loop.parts[-1].first == 2 and loop.parts[-1].size == 1


def test_a_compensator_reading_a_law_not_closed_or_a_surface_not_there_is_refused():
    comp = StateSpace("longitudinal", ("K_alpha",), ("elevator",), (_POINT[:5],))
    with pytest.raises(ValueError, match=r"reads \['K_alpha'\] and drives \['elevator'\]; the loop closes "
                                         r"\['K_q'\] on \['elevator'\]"):
        build(LON, ("K_q",), LoopElements(compensators=(comp,)))
    comp = StateSpace("longitudinal", ("K_q",), ("canard",), (_POINT[:5],))
    with pytest.raises(ValueError, match="drives"):
        build(LON, ("K_q",), LoopElements(compensators=(comp,)))
    comp = StateSpace("longitudinal", ("K_q",), ("elevator",), (_POINT,), pilot=("canard",))
    with pytest.raises(ValueError, match=r"reads the pilot's canard command; the loop's surfaces are \['elevator'\]"):
        build(LON, ("K_q",), LoopElements(compensators=(comp,)))
    # a compensator of the other axis is not placed
    lat = StateSpace("lateral", ("K_p",), ("aileron",), (_POINT[:5],))
    assert build(LON, ("K_q",), LoopElements(compensators=(lat,))).coupling is None


def test_a_lateral_compensator_told_both_pilot_commands_feeds_each_through_to_each_surface():
    # xc' = −2 xc + p, u = (0.5, −0.3) xc + D (p); Bp (0.1, 0.2), Dp [[0.1, 0.2], [0.3, 0.4]]
    point = ("C1", ((-2.0,),), ((1.0,),), ((0.5,), (-0.3,)), ((0.0,), (0.0,)), ((0.1, 0.2),),
             ((0.1, 0.2), (0.3, 0.4)))
    comp = StateSpace("lateral", ("K_p",), ("aileron", "rudder"), (point,), pilot=("aileron", "rudder"))
    loop = build(LAT, ("K_p",), LoopElements(compensators=(comp,)).at("C1"))
    assert loop.pilot_feedthrough == (("aileron", "aileron", 0.1), ("rudder", "aileron", 0.3),
                                      ("aileron", "rudder", 0.2), ("rudder", "rudder", 0.4))
    # the pilot's aileron reaches the airframe through both surfaces: B (1 + 0.1, 0.3), and xc by 0.1
    assert np.allclose(loop.pilot_column("aileron")[:4], B_LAT @ [1.1, 0.3])
    assert np.allclose(loop.pilot_column("rudder")[:4], B_LAT @ [0.2, 1.4])
    assert np.allclose(loop.input_matrix()[4], [0.1, 0.2])
    rows = dict(loop.compensator_rows)
    assert np.allclose(rows["aileron"], [0, 0, 0, 0, 0.5]) and np.allclose(rows["rudder"], [0, 0, 0, 0, -0.3])


def test_a_measurement_path_of_three_elements_measures_their_product():
    lag, wash, lead = SensorLag("r", 0.05), Washout("r", 1.0), LeadLag("r", 0.3, 0.1)
    loop = build(LAT, ("K_r",), LoopElements(washouts=(wash,), sensor_lags=(lag,), filters=(lead,)))
    assert loop.states[4:] == ("sensor_r", "washout_r", "leadlag_r")
    n = len(loop.states)
    for s in (0.3j, 2j, 25j):
        x = np.linalg.solve(s * np.eye(n) - loop.matrix({}), np.eye(n)[:, 3])    # an impulse into r' only
        measured = loop.signal["K_r"] @ x / x[3]
        expected = 1.0 / (0.05 * s + 1.0) * s / (s + 1.0) * (0.3 * s + 1.0) / (0.1 * s + 1.0)
        assert measured == pytest.approx(expected, rel=1e-9)


def test_the_actuator_factory_keeps_the_limits_of_either_order():
    first = Actuator("elevator", 20.0, position_limit_rad=0.4, rate_limit_radps=1.0)
    second = Actuator("rudder", natural_frequency_radps=40.0, damping_ratio=0.7, position_limit_rad=0.5,
                      rate_limit_radps=1.2)
    assert (first.kind, first.bandwidth_radps, first.position_limit_rad, first.rate_limit_radps) == \
        ("first_order_actuator", 20.0, 0.4, 1.0)
    assert (second.kind, second.natural_frequency_radps, second.damping_ratio, second.position_limit_rad,
            second.rate_limit_radps) == ("second_order_actuator", 40.0, 0.7, 0.5, 1.2)


def test_an_element_that_cannot_be_hashed_is_laid_out_all_the_same():
    """The builder caches layouts by their elements; one holding a list (unhashable) is built uncached."""
    from dataclasses import dataclass

    from fcs_design.laws.elements import MeasurementElement

    @dataclass(frozen=True)
    class ListLag(MeasurementElement):
        signal: str
        taus: list
        law: str | None = None
        kind = "list_lag_test"

        def statespace(self):
            a = 1.0 / self.taus[0]
            return np.array([[-a]]), np.array([[a]]), np.array([[1.0]]), np.zeros((1, 1))

    elements = LoopElements(actuators=(Actuator("elevator", 20.0),), filters=(ListLag("q", [0.05]),))
    with pytest.raises(TypeError):
        hash(elements)
    loop = build(LON, ("K_q",), elements)
    assert loop.states == ("alpha", "q", "actuator_elevator", "list_lag_test_q")
    M = np.zeros((4, 4))
    M[:2, :2], M[:2, 2] = A_LON, B_LON[:, 0]
    M[2, 2], M[2, 3] = -20.0, 20.0 * 0.3
    M[3, 1], M[3, 3] = 20.0, -20.0
    assert np.allclose(loop.matrix({"K_q": 0.3}), M, atol=1e-12)


def test_a_command_element_among_the_filters_is_refused():
    from dataclasses import dataclass

    from fcs_design.laws.elements import CommandElement

    @dataclass(frozen=True)
    class Stray(CommandElement):
        kind = "stray_test"

        def applies_to(self, gain, signal):
            return True

        def statespace(self):
            return np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.zeros((1, 1))

    with pytest.raises(ValueError, match=r"Stray\(\) is not a measurement element: it cannot sit on K_q's signal$"):
        build(LON, ("K_q",), LoopElements(filters=(Stray(),)))
