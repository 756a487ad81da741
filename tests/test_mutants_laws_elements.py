"""Each loop element's JSBSim components, records and lines, written against the survivors of
the ``laws_elements`` mutation part (benchmarks/results/mutation_survivors.md).

The components are read back as JSBSim defines them (its filter components' transfer functions in
c1, c2, ...) and compared with the element's own state space: what JSBSim computes is the element.
"""

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from fcs_design.laws.elements import (ELEMENT_KINDS, FirstOrderActuator, Integrator, LeadLag, MeasurementElement,
                                      Notch, PadeDelay, SecondOrderActuator, SensorLag, Washout, element_kind,
                                      filter_kinds, register_element)
from fcs_design.laws.elements.base import jsbsim_filter, xml_number
from fcs_design.laws.elements.second_order_actuator import TRIMMING_PROPERTY, declare_trimming

S = 1j * np.array([0.2, 2.0, 15.0, 80.0])
TOY_KINDS = ("toy_gain_kind", "toy_command_kind", "toy_compensator_kind")


@pytest.fixture(autouse=True)
def _no_toy_kinds():
    """The registry without this file's own kinds (a session in the same process, e.g. a re-check
    of mutants, may have left them when a mutant broke their removal)."""
    for kind in TOY_KINDS:
        ELEMENT_KINDS.pop(kind, None)
    yield


def _own(element, s):
    A, B, C, D = element.statespace()
    n = A.shape[0]
    return complex((C @ np.linalg.solve(s * np.eye(n) - A, B) + D)[0, 0])


def _c(component):
    """c1, c2, ... of a JSBSim filter component, as numbers."""
    return [float(component.findtext(f"c{k}")) for k in range(1, 7) if component.find(f"c{k}") is not None]


# JSBSim's filter components (its manual, "Filters"): the transfer function of each in its c's
JSBSIM_FILTERS = {
    "lag_filter": lambda c, s: c[0] / (s + c[0]),
    "washout_filter": lambda c, s: s / (s + c[0]),
    "lead_lag_filter": lambda c, s: (c[0] * s + c[1]) / (c[2] * s + c[3]),
    "second_order_filter": lambda c, s: (c[0] * s * s + c[1] * s + c[2]) / (c[3] * s * s + c[4] * s + c[5]),
    "integrator": lambda c, s: c[0] / s,
}


@pytest.mark.parametrize("element, tag, output", [
    (SensorLag("q", 0.05), "lag_filter", "fcs/sas/q-sensed"),
    (Washout("r", 1.5, law="K_r"), "washout_filter", "fcs/sas/k-r-washed"),
    (LeadLag("p", 0.2, 0.05), "lead_lag_filter", "fcs/sas/p-leadlag"),
    (Notch("q", 30.0, 20.0, 0.5, law="K_q"), "second_order_filter", "fcs/sas/k-q-notched"),
    (Integrator("beta"), "integrator", "fcs/sas/beta-integral"),
], ids=lambda x: x if isinstance(x, str) else type(x).__name__)
def test_each_filters_jsbsim_component_computes_the_element(element, tag, output):
    channel = ET.Element("channel")
    assert element.jsbsim(channel, "velocities/q-aero-rad_sec", "pitch") == output
    [component] = list(channel)
    assert component.tag == tag and component.findtext("input") == "velocities/q-aero-rad_sec"
    assert component.findtext("output") == output
    assert component.get("name").startswith(f"SAS pitch {element.where} ")
    c = _c(component)
    for s in S:
        assert JSBSIM_FILTERS[tag](c, s) == pytest.approx(_own(element, s), rel=1e-12)
    # a given output property is used as given
    assert element.jsbsim(ET.Element("channel"), "x", "pitch", "fcs/sas/mine") == "fcs/sas/mine"


def test_each_filter_names_its_component_by_axis_path_and_kind():
    names = []
    for element in (SensorLag("q", 0.05), Washout("r", 1.0), LeadLag("p", 0.2, 0.05), Notch("q", 30.0, 20.0, 0.5),
                    Integrator("q", law="K_q")):
        channel = ET.Element("channel")
        element.jsbsim(channel, "in", "yaw")
        names.append(channel[0].get("name"))
    assert names == ["SAS yaw q sensor", "SAS yaw r washout", "SAS yaw p lead-lag", "SAS yaw q notch",
                     "SAS yaw K_q integrator"]


def test_a_first_order_actuator_is_jsbsims_lag_with_its_limits():
    a = FirstOrderActuator("aileron", 25.0, math.radians(20.0), math.radians(80.0))
    component = ET.Element("actuator")
    a.jsbsim_actuator(component)
    assert float(component.findtext("lag")) == 25.0
    assert float(component.findtext("rate_limit")) == pytest.approx(math.radians(80.0))
    assert float(component.findtext("clipto/min")) == pytest.approx(-math.radians(20.0))
    assert float(component.findtext("clipto/max")) == pytest.approx(math.radians(20.0))
    unlimited = ET.Element("actuator")
    FirstOrderActuator("aileron", 25.0).jsbsim_actuator(unlimited)
    assert [c.tag for c in unlimited] == ["lag"]
    assert a.jsbsim_dynamics(ET.Element("channel"), "roll", "fcs/in") == "fcs/in"     # nothing before it
    assert a.record() == {"bandwidth_radps": 25.0, "position_limit_deg": 20.0, "rate_limit_degps": 80.0}
    assert FirstOrderActuator("aileron", 25.0).record() == {"bandwidth_radps": 25.0}


def test_a_second_order_actuator_is_a_filter_bypassed_while_trimming_before_the_limits():
    a = SecondOrderActuator("rudder", 40.0, 0.7, math.radians(30.0), math.radians(60.0))
    channel = ET.Element("channel")
    out = a.jsbsim_dynamics(channel, "yaw", "fcs/sas/rudder-cmd-rad")
    assert out == "fcs/sas/rudder-dynamics-rad"
    filt, switch = list(channel)
    assert filt.tag == "second_order_filter" and filt.get("name") == "SAS yaw rudder actuator dynamics"
    assert filt.findtext("input") == "fcs/sas/rudder-cmd-rad"
    assert filt.findtext("output") == "fcs/sas/rudder-dynamics-filtered-rad"
    for s in S:
        assert JSBSIM_FILTERS["second_order_filter"](_c(filt), s) == pytest.approx(_own(a, s), rel=1e-12)
    # while trimming the switch passes the command itself (the filter's gain at 0 is 1)
    assert switch.tag == "switch" and switch.findtext("output") == out
    assert switch.get("name") == "SAS yaw rudder actuator dynamics bypass while trimming"
    assert switch.find("default").get("value") == "fcs/sas/rudder-cmd-rad"
    test = switch.find("test")
    assert test.text == f"{TRIMMING_PROPERTY} EQ 0" and test.get("value") == "fcs/sas/rudder-dynamics-filtered-rad"
    assert test.get("logic") == "AND"
    component = ET.Element("actuator")
    a.jsbsim_actuator(component)
    assert component.find("lag") is None and float(component.findtext("clipto/max")) == pytest.approx(math.radians(30.0))
    assert a.record() == {"natural_frequency_radps": 40.0, "damping_ratio": 0.7, "position_limit_deg": 30.0,
                          "rate_limit_degps": 60.0}
    assert a.bandwidth_radps is None and FirstOrderActuator("x", 1.0).natural_frequency_radps is None


def test_the_trimming_property_is_declared_zero_once():
    system = ET.Element("system")
    ET.SubElement(system, "property").text = "fcs/other"
    ET.SubElement(system, "channel")
    declare_trimming(system)
    declare_trimming(system)
    declared = [p for p in system.findall("property") if p.text == TRIMMING_PROPERTY]
    assert len(declared) == 1 and declared[0].get("value") == "0"
    assert [c.tag for c in system] == ["property", "property", "channel"]      # with the properties, first


def test_a_kind_without_its_own_line_describes_itself_by_its_parameters():
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class ToyGain(MeasurementElement):
        signal: str
        gain: float
        rate_hz: float
        law: str | None = None
        kind = "toy_gain"

    assert ToyGain("q", 2.0, 0.5).describe() == "toy gain on q: gain 2, rate_hz 0.5"
    assert ToyGain("q", 2.0, 0.5, law="K_q").describe() == "toy gain on K_q: gain 2, rate_hz 0.5"


def test_the_delay_is_the_actuators_exact_time_delay():
    d = PadeDelay(0.035, 3)
    component = ET.Element("actuator")
    d.jsbsim_actuator(component)
    assert component.find("delay").get("type") == "time" and float(component.findtext("delay")) == 0.035
    assert d.state_names("rudder") == ("delay_rudder_0", "delay_rudder_1", "delay_rudder_2")
    assert d.order == 3 and len(d.poles()) == 3 and all(p.real < 0 for p in d.poles())
    assert d.describe() == "transport delay 0.035 s (Padé order 3 in the design, exact in the margins)"


def test_an_elements_poles_and_decay_rates_are_its_own():
    assert Washout("r", 2.0).pole_rates() == (0.5,)
    assert SensorLag("q", 0.05).pole_rates() == pytest.approx((20.0,))
    assert LeadLag("q", 0.2, 0.05).pole_rates() == pytest.approx((20.0,))
    notch = Notch("q", 30.0, 20.0, 0.5)
    assert sorted(notch.pole_rates()) == pytest.approx([15.0, 15.0])       # ζω of its poles
    assert np.sort_complex(notch.poles()) == pytest.approx(np.sort_complex(np.roots([1.0, 30.0, 900.0])))
    assert Integrator("q").pole_rates() == (0.0,) and Integrator("q").order == 1
    assert notch.zero_damping_ratio == pytest.approx(0.05)
    assert abs(_own(notch, 30j)) == pytest.approx(0.1) and abs(_own(notch, 3000j)) == pytest.approx(1.0, abs=1e-3)
    assert notch.state_names() == ("notch_q", "notch_q_2")
    assert Notch("q", 30.0, 20.0, 0.5, law="K_q").state_names("ignored") == ("notch_K_q", "notch_K_q_2")


def test_a_measurement_element_sits_on_its_signal_or_its_law_only():
    on_signal, on_law = Washout("r", 1.0), Washout("r", 1.0, law="K_r")
    assert on_signal.applies_to("K_r", "r") and on_signal.applies_to("K_x", "r") and not on_signal.applies_to("K_p", "p")
    assert on_law.applies_to("K_r", "r") and not on_law.applies_to("K_beta", "r")
    assert on_signal.where == "r" and on_law.where == "K_r" and on_law.tag == "k-r"
    assert on_law.record() == {"kind": "washout", "law": "K_r", "time_constant_s": 1.0}
    assert on_signal.record() == {"kind": "washout", "signal": "r", "time_constant_s": 1.0}
    assert Notch("q", 30.0, 20.0, 0.5).record() == {"kind": "notch", "signal": "q", "frequency_radps": 30.0,
                                                    "depth_db": 20.0, "damping_ratio": 0.5}


def test_the_registry_knows_the_shipped_kinds_and_refuses_bad_ones():
    assert filter_kinds() == ("lag", "washout", "lead_lag", "notch", "integrator")
    assert element_kind("notch") is Notch and ELEMENT_KINDS["pade_delay"] is PadeDelay
    with pytest.raises(KeyError, match="unknown loop element kind 'bessel'; known: lag, washout, lead_lag"):
        element_kind("bessel")

    class NoName(MeasurementElement):
        kind = "not an identifier"

    with pytest.raises(ValueError, match="NoName.kind: expected an identifier, got 'not an identifier'"):
        register_element(NoName)

    class Misplaced(MeasurementElement):
        kind = "misplaced_test_kind"
        placement = "sideways"

    with pytest.raises(ValueError, match="Misplaced.placement: expected 'command', 'measurement' or 'compensator', "
                                         "got 'sideways'"):
        register_element(Misplaced)
    assert "misplaced_test_kind" not in ELEMENT_KINDS


def test_numbers_are_written_to_round_trip_and_components_carry_their_coefficients_in_order():
    assert xml_number(0.1) == "0.1" and float(xml_number(1 / 3)) == 1 / 3 and xml_number(2) == "2.0"
    channel = ET.Element("channel")
    assert jsbsim_filter(channel, "lead_lag_filter", "n", "src", (1.5, 2.5, 3.5), "out") == "out"
    c = channel[0]
    assert [child.tag for child in c] == ["input", "c1", "c2", "c3", "output"]
    assert _c(c) == [1.5, 2.5, 3.5] and c.get("name") == "n"


def test_each_element_describes_its_parameters():
    assert SensorLag("q", 0.05).describe() == "q sensor lag 0.05 s"
    assert Washout("r", 1.5, law="K_r").describe() == "K_r washout s/(s + 1/τ), τ = 1.5 s"
    assert LeadLag("p", 0.2, 0.05).describe() == "p lead-lag (0.2 s + 1)/(0.05 s + 1)"
    assert Integrator("q", law="K_q").describe() == "K_q integrator 1/s"
    assert Notch("q", 60.0, 20.0, 0.5, law="K_q").describe() == "K_q notch at 60 rad/s, 20 dB deep, width ζ 0.5"
    limited = FirstOrderActuator("elevator", 20.0, math.radians(25.0))
    assert limited.describe() == "elevator actuator: first order, 20 rad/s; limits ±25°"
    assert FirstOrderActuator("elevator", 20.0, None, math.radians(60.0)).describe() == \
        "elevator actuator: first order, 20 rad/s; limits ±60°/s"


# -- the dynamic compensator: its JSBSim realisation read back as JSBSim computes it -----------

def _compensator():
    """Two states, two measured inputs, the pilot's rudder command, two surfaces, two conditions;
    some coefficients zero at both conditions (their terms are left out), one output all zero."""
    from fcs_design.laws.elements import StateSpace

    def point(name, f):
        return (name, ((-2.0 * f, 0.5), (0.0, -3.0)), ((1.0, 0.0), (0.25 * f, -1.0)), ((0.7, -0.2 * f), (0.0, 0.0)),
                ((0.1, 0.0), (0.0, 0.0)), ((0.0,), (2.0 * f,)), ((0.3,), (0.0,)))
    return StateSpace("lateral", ("K_r", "K_p"), ("rudder", "aileron"), (point("C1", 1.0), point("C2", 2.0)),
                      pilot=("rudder",))


def test_the_compensators_jsbsim_components_are_its_state_space_at_every_condition():
    """Per state a summer of gained signals into an integrator (c1 = 1: x' = the summer), per
    surface a summer of C x + D y + Dp δp: the matrices read back from the components are the
    compensator's own, condition by condition; a term zero at every condition is left out, and a
    summer left with nothing sums a zero bias."""
    k = _compensator()
    channel = ET.Element("channel")
    gained = {}

    names = {}

    def coefficient(parent, name, source, values, output):
        names[output] = name
        gain = ET.SubElement(parent, "pure_gain", name=name)
        ET.SubElement(gain, "input").text = source
        ET.SubElement(gain, "output").text = output
        gained[output] = (source, tuple(values))

    sources = {"K_r": "fcs/sas/k-r-measured", "K_p": "fcs/sas/k-p-measured"}
    outputs = {"rudder": "fcs/sas/rudder-comp", "aileron": "fcs/sas/aileron-comp"}
    pilot = {"rudder": "fcs/pilot/rudder-rad"}
    assert k.jsbsim(channel, sources, outputs, coefficient, pilot) == outputs
    integrators = {c.findtext("output"): c for c in channel.iter("integrator")}
    state = [f"fcs/sas/compensator-lat-x{i + 1}" for i in range(2)]
    assert sorted(integrators) == state
    summers = {c.findtext("output"): c for c in channel.iter("summer")}
    columns = [sources["K_r"], sources["K_p"]]

    def row(summer, names, condition):
        """The summer's coefficients on each of ``names`` (its inputs are gains of those)."""
        out = np.zeros(len(names))
        for item in summer.findall("input"):
            source, values = gained[item.text]
            if source in names:
                out[names.index(source)] += values[condition]
        return out

    for c, point in enumerate(k.points):
        A, B, C, D, Bp, Dp = k.matrices(point)
        for i in range(2):
            integrator = integrators[state[i]]
            assert float(integrator.findtext("c1")) == 1.0
            rate = summers[integrator.findtext("input")]
            np.testing.assert_array_equal(row(rate, state, c), A[i])
            np.testing.assert_array_equal(row(rate, columns, c), B[i])
            np.testing.assert_array_equal(row(rate, [pilot["rudder"]], c), Bp[i])
        for r, surface in enumerate(k.outputs):
            summer = summers[outputs[surface]]
            np.testing.assert_array_equal(row(summer, state, c), C[r])
            np.testing.assert_array_equal(row(summer, columns, c), D[r])
            np.testing.assert_array_equal(row(summer, [pilot["rudder"]], c), Dp[r])
    known = set(state) | set(columns) | {pilot["rudder"]}
    assert all(gained[i.text][0] in known for summer in summers.values() for i in summer.findall("input"))
    # A[1, 0], B[0, 1] (zero at both conditions) and the aileron's every coefficient: no gain written
    assert all(any(v != 0.0 for v in values) for _, values in gained.values())
    aileron = summers[outputs["aileron"]]
    assert aileron.findall("input") == [] and float(aileron.findtext("bias")) == 0.0
    assert summers[integrators[state[0]].findtext("input")].find("bias") is None
    assert aileron.get("name") == "SAS lateral compensator aileron output"
    assert integrators[state[1]].get("name") == "SAS lateral compensator x2"
    # each state's rate summer and each term say what they are: x2' = ... + B[1, 0] y1 + Bp[1, 0] pilot1
    rate2 = integrators[state[1]].findtext("input")
    assert rate2 == "fcs/sas/compensator-lat-x2-rate"
    assert summers[rate2].get("name") == "SAS lateral compensator x2 rate"
    assert sorted(i.text for i in summers[rate2].findall("input")) == [
        f"{rate2}-pilot1", f"{rate2}-x2", f"{rate2}-y1", f"{rate2}-y2"]
    assert names[f"{rate2}-y1"] == "SAS lateral compensator x2 rate y1"
    assert names[f"{outputs['rudder']}-x1"] == "SAS lateral compensator rudder output x1"
    assert gained[f"{rate2}-y1"] == (sources["K_r"], (0.25, 0.5))


def test_a_compensator_is_told_apart_by_condition_and_says_what_it_reads():
    from fcs_design.laws.elements import StateSpace

    k = _compensator()
    assert k.conditions == ("C1", "C2") and k.order == 2 and k.where == "lateral"
    assert k.state_names() == ("compensator_lat_1", "compensator_lat_2")
    one = k.at("C2")
    assert one.points == (k.points[1],) and one.at("C2") is one
    with pytest.raises(KeyError, match=r"the lateral compensator has no matrices for condition 'C3' \(it has C1, C2\)"):
        k.at("C3")
    with pytest.raises(ValueError, match=r"scheduled over 2 conditions: take one condition's with \.at\(name\) "
                                         r"\(LoopElements\.at\) before building a loop"):
        k.statespace()
    with pytest.raises(ValueError, match="scheduled over 2 conditions: take one condition's with .at"):
        k.pilot_matrices()
    A, B, C, D = one.statespace()
    assert A.shape == (2, 2) and B.shape == (2, 2) and C.shape == (2, 2) and D.shape == (2, 2)
    np.testing.assert_array_equal(A, [[-4.0, 0.5], [0.0, -3.0]])
    Bp, Dp = one.pilot_matrices()
    np.testing.assert_array_equal(Bp, [[0.0], [4.0]])
    np.testing.assert_array_equal(Dp, [[0.3], [0.0]])
    np.testing.assert_allclose(np.sort(one.poles().real), [-4.0, -3.0])
    assert k.describe() == ("lateral dynamic compensator of order 2: reads K_r, K_p's signals and the pilot's "
                            "rudder commands, commands rudder, aileron")
    both = StateSpace("lateral", ("K_r",), ("rudder",), k.points[:1], pilot=("aileron", "rudder"))
    assert both.describe().endswith("reads K_r's signals and the pilot's aileron, rudder commands, commands rudder")
    rec = k.record()
    assert rec["pilot_inputs"] == ["rudder"] and rec["order"] == 2 and rec["inputs"] == ["K_r", "K_p"]
    assert rec["outputs"] == ["rudder", "aileron"] and rec["axis"] == "lateral"
    assert rec["conditions"]["C2"]["B_pilot"] == [[0.0], [4.0]] and rec["conditions"]["C1"]["D_pilot"] == [[0.3], [0.0]]
    # without the pilot's commands: empty Bp, Dp and no pilot entry
    plain = StateSpace("longitudinal", ("K_q",), ("elevator",), (("C1", ((-1.0,),), ((1.0,),), ((2.0,),), ((0.0,),)),))
    Bp, Dp = plain.pilot_matrices()
    assert Bp.shape == (1, 0) and Dp.shape == (1, 0) and "pilot_inputs" not in plain.record()
    assert plain.describe() == "longitudinal dynamic compensator of order 1: reads K_q's signals, commands elevator"
    assert plain.state_names() == ("compensator_lon_1",)
    empty = StateSpace("longitudinal", ("K_q",), ("elevator",), (("C1", (), (), (), ((0.5,),)),))
    assert empty.order == 0 and empty.poles().size == 0 and empty.poles().dtype == complex


# -- each element's problem-file entry: its bounds, at and past them ------------------------------

def _filter(kind, **values):
    return {"filters": [{"kind": kind, "signal": "q", **values}]}


def _actuator(**values):
    return {"actuators": {"elevator": values}}


# (section with the field at value X, field, its bound, unit text, zero allowed)
BOUNDS = [
    (lambda x: _filter("lag", lag_s=x), "lag_s", 5.0, " s", False),
    (lambda x: _filter("washout", time_constant_s=x), "time_constant_s", 100.0, " s", False),
    (lambda x: _filter("lead_lag", lead_s=x, lag_s=0.1), "lead_s", 10.0, " s", True),
    (lambda x: _filter("lead_lag", lead_s=0.1, lag_s=x), "lag_s", 10.0, " s", False),
    (lambda x: _filter("notch", frequency_radps=x, depth_db=20.0, damping_ratio=0.5), "frequency_radps", 1000.0,
     " rad/s", False),
    (lambda x: _filter("notch", frequency_radps=60.0, depth_db=x, damping_ratio=0.5), "depth_db", 80.0, " dB", False),
    (lambda x: _filter("notch", frequency_radps=60.0, depth_db=20.0, damping_ratio=x), "damping_ratio", 5.0, "",
     False),
    (lambda x: _actuator(bandwidth_radps=x), "bandwidth_radps", 1000.0, " rad/s", False),
    (lambda x: _actuator(bandwidth_radps=20.0, position_limit_deg=x), "position_limit_deg", 90.0, " deg", False),
    (lambda x: _actuator(bandwidth_radps=20.0, rate_limit_degps=x), "rate_limit_degps", 2000.0, " deg/s", False),
    (lambda x: _actuator(natural_frequency_radps=x, damping_ratio=0.7), "natural_frequency_radps", 1000.0,
     " rad/s", False),
    (lambda x: _actuator(natural_frequency_radps=40.0, damping_ratio=x), "damping_ratio", 5.0, "", False),
]


@pytest.mark.parametrize("section, field, high, unit, zero", BOUNDS, ids=[f"{b[1]}-{i}" for i, b in enumerate(BOUNDS)])
def test_each_elements_entry_is_read_up_to_its_bound_and_refused_past_it(section, field, high, unit, zero):
    from fcs_design.errors import InputError

    from test_loop_config import parse

    parse(section(high))                                # the bound itself is accepted
    low = "0 <=" if zero else "0 <"
    with pytest.raises(InputError, match=rf"{field}: expected {low} {field} <= {high:g}{unit}, got {1.01 * high:g}"):
        parse(section(1.01 * high))
    if zero:
        parse(section(0.0))
    else:
        with pytest.raises(InputError, match=rf"{field}: expected 0 < {field} <= {high:g}{unit}, got 0"):
            parse(section(0.0))


def test_each_elements_entry_is_read_in_si_from_the_files_units():
    from test_loop_config import parse

    loop = parse({"actuators": {"elevator": {"bandwidth_radps": 20.0, "position_limit_deg": 25.0,
                                             "rate_limit_degps": 60.0},
                                "rudder": {"natural_frequency_radps": 40.0, "damping_ratio": 0.7,
                                           "position_limit_deg": 30.0}},
                  "filters": [{"kind": "lag", "law": "K_q", "lag_s": 0.05},
                              {"kind": "washout", "signal": "r", "time_constant_s": 1.5},
                              {"kind": "lead_lag", "signal": "p", "lead_s": 0.2, "lag_s": 0.05},
                              {"kind": "notch", "law": "K_q", "frequency_radps": 60.0, "depth_db": 20.0,
                               "damping_ratio": 0.5},
                              {"kind": "integrator", "signal": "q"}]})
    assert loop.actuator("elevator") == FirstOrderActuator("elevator", 20.0, math.radians(25.0), math.radians(60.0))
    assert loop.actuator("rudder") == SecondOrderActuator("rudder", 40.0, 0.7, math.radians(30.0), None)
    assert loop.filters == (SensorLag("q", 0.05, law="K_q"), Washout("r", 1.5), LeadLag("p", 0.2, 0.05),
                            Notch("q", 60.0, 20.0, 0.5, law="K_q"), Integrator("q"))


def test_a_users_kinds_of_every_placement_register_parse_and_unregister():
    """A command kind and a compensator kind are accepted as well as a measurement one; a kind
    without its own parse reads each parameter as a number > 0 on its signal or its law; unregistered,
    it is gone, and unregistering an unknown kind is no error."""
    from dataclasses import dataclass

    from fcs_design.errors import InputError
    from fcs_design.laws.elements import CommandElement, unregister_element

    from test_loop_config import parse

    @dataclass(frozen=True)
    class ToyGain(MeasurementElement):
        signal: str
        gain: float
        law: str | None = None
        kind = "toy_gain_kind"
        parameters = ("gain",)

    class ToyCommand(CommandElement):
        kind = "toy_command_kind"

    class ToyCompensator(MeasurementElement):
        kind, placement = "toy_compensator_kind", "compensator"

    try:
        for cls in (ToyGain, ToyCommand, ToyCompensator):
            assert register_element(cls) is cls and ELEMENT_KINDS[cls.kind] is cls
        assert "toy_gain_kind" in filter_kinds() and "toy_command_kind" not in filter_kinds()
        loop = parse({"filters": [{"kind": "toy_gain_kind", "law": "K_q", "gain": 2.5},
                                  {"kind": "toy_gain_kind", "signal": "r", "gain": 0.5}]})
        assert loop.filters == (ToyGain("q", 2.5, law="K_q"), ToyGain("r", 0.5))
        for bad in (0.0, -1.0):
            with pytest.raises(InputError, match=rf"filters\[0\]\.gain: expected gain > 0, got {bad:g}"):
                parse({"filters": [{"kind": "toy_gain_kind", "signal": "q", "gain": bad}]})
    finally:
        for cls in (ToyGain, ToyCommand, ToyCompensator):
            unregister_element(cls.kind)
    assert not {"toy_gain_kind", "toy_command_kind", "toy_compensator_kind"} & set(ELEMENT_KINDS)
    unregister_element("never_registered_kind")
