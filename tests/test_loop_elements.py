"""The loop-element protocol: one class per kind, one registry, every kind flowing to
the closed loop, the design, the check, the exports and the report.

The JSBSim proof of the exported components is in test_loop_elements_jsbsim.py.
"""

import dataclasses
import json
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest
import yaml

from fcs_design.commands import check, solve
from fcs_design.io.export import GainSchedule, ScheduledCondition, gains_json, jsbsim_system
from fcs_design.io.gains_input import recorded_loop
from fcs_design.io.loop_config import loop_record
from fcs_design.io.problem import load_problem
from fcs_design.laws.closed_loop import LoopElements, build
from fcs_design.laws.elements import (ELEMENT_KINDS, FirstOrderActuator, Integrator, LeadLag, MeasurementElement,
                                      Notch, PadeDelay, SecondOrderActuator, SensorLag, Washout, filter_kinds,
                                      register_element, unregister_element)
from fcs_design.laws.elements.base import sub_element, xml_number
from fcs_design.plant.linear_model import LinearModel

from conftest import ROOT
from test_cli_bad_input import run

FULL = ROOT / "problems" / "seed_fighter_full.yaml"


def response(element, s):
    """H(s) of an element's own state space."""
    A, B, C, D = element.statespace()
    n = A.shape[0]
    return complex((C @ np.linalg.solve(s * np.eye(n) - A, B) + D)[0, 0]) if n else complex(D[0, 0])


S = 1j * np.array([0.1, 1.0, 7.0, 30.0, 60.0, 300.0])

# each kind against its transfer function as written in its module's docstring
ANALYTIC = [
    (SensorLag("q", 0.05), lambda s: 1.0 / (0.05 * s + 1.0)),
    (Washout("r", 1.5), lambda s: s / (s + 1.0 / 1.5)),
    (LeadLag("r", 0.2, 0.05), lambda s: (0.2 * s + 1.0) / (0.05 * s + 1.0)),
    (Notch("q", 30.0, 20.0, 0.5), lambda s: (s * s + 2 * 0.05 * 30.0 * s + 900.0) / (s * s + 2 * 0.5 * 30.0 * s + 900.0)),
    (Integrator("q"), lambda s: 1.0 / s),
    (FirstOrderActuator("elevator", 20.0), lambda s: 20.0 / (s + 20.0)),
    (SecondOrderActuator("rudder", 40.0, 0.7), lambda s: 1600.0 / (s * s + 56.0 * s + 1600.0)),
    (PadeDelay(0.05, 1), lambda s: (1.0 - 0.025 * s) / (1.0 + 0.025 * s)),
]


@pytest.mark.parametrize("element, H", ANALYTIC, ids=[type(e).__name__ for e, _ in ANALYTIC])
def test_each_kind_is_its_transfer_function(element, H):
    for s in S:
        assert response(element, s) == pytest.approx(H(s), rel=1e-12, abs=1e-14)
    assert type(element) is ELEMENT_KINDS[element.kind]          # every kind is in the one registry
    assert len(element.state_names("x")) == element.order
    # the poles the designer reads are the element's own
    A = element.statespace()[0]
    assert sorted(element.pole_rates()) == pytest.approx(sorted(-np.linalg.eigvals(A).real), abs=1e-12)


def test_notch_depth_and_unit_gain_away_from_its_frequency():
    n = Notch("q", 30.0, 26.0, 0.4)
    assert abs(response(n, 30j)) == pytest.approx(10 ** (-26.0 / 20.0), rel=1e-12)
    assert abs(response(n, 0.01j)) == pytest.approx(1.0, abs=1e-6)
    assert abs(response(n, 1e5j)) == pytest.approx(1.0, abs=1e-3)
    assert n.pole_rates() == pytest.approx((0.4 * 30.0, 0.4 * 30.0))


def test_only_the_washout_asks_for_a_real_factor_of_its_own():
    assert [k for k, cls in ELEMENT_KINDS.items() if cls.own_real_factor] == ["washout"]


# --------------------------------------------------------------- closed loop placement

def lateral_model():
    A = np.array([[-0.2, 0.05, -0.01, -1.0], [0.0, 0.0, 1.0, 0.05], [-20.0, 0.0, -2.0, 0.5], [4.0, 0.0, -0.05, -0.3]])
    B = np.array([[0.0, 0.02], [0.0, 0.0], [-30.0, 3.0], [-1.0, -5.0]])
    return LinearModel("lateral", ("beta", "phi", "p", "r"), ("aileron", "rudder"), A, B)


def test_a_filter_on_one_law_sits_on_that_path_only():
    """A notch on K_r's path leaves K_beta's untouched; one on the signal r would not."""
    model = lateral_model()
    notch = Notch("r", 12.0, 20.0, 0.5, law="K_r")
    loop = build(model, ("K_p", "K_r", "K_beta"), LoopElements(filters=(notch,)))
    assert loop.states == ("beta", "phi", "p", "r", "notch_K_r", "notch_K_r_2")
    assert [slot.path for slot in loop.parts] == [("y", "K_r")]
    assert np.array_equal(loop.signal["K_beta"][:4], [1.0, 0.0, 0.0, 0.0]) and not loop.signal["K_beta"][4:].any()
    # the loop broken at the rudder, K_beta at zero: −K_r times the notch times r
    gains = {"K_r": 0.7, "K_beta": 0.0, "K_p": 0.0}
    A, B, C = loop.broken_loop(gains, "rudder")
    s = 12j
    L = complex((C @ np.linalg.solve(s * np.eye(len(loop.states)) - A, B))[0, 0])
    bare = build(model, ("K_p", "K_r", "K_beta"))
    A0, B0, C0 = bare.broken_loop(gains, "rudder")
    L0 = complex((C0 @ np.linalg.solve(s * np.eye(4) - A0, B0))[0, 0])
    assert L == pytest.approx(L0 * response(notch, s), rel=1e-10)
    # on the signal: both laws reading r would pass through it; here only K_r reads r
    on_signal = build(model, ("K_r",), LoopElements(filters=(dataclasses.replace(notch, law=None),)))
    assert on_signal.states[4:] == ("notch_r", "notch_r_2")


def test_path_order_and_two_of_a_kind_on_one_law():
    model = lateral_model()
    elements = LoopElements(actuators=(SecondOrderActuator("rudder", 40.0, 0.7),), washouts=(Washout("r", 1.0),),
                            filters=(Notch("r", 12.0, 20.0, 0.5, law="K_r"), Notch("r", 30.0, 10.0, 0.3, law="K_r"),
                                     LeadLag("p", 0.1, 0.05)),
                            delay_s=0.02)
    loop = build(model, ("K_p", "K_r"), elements)
    assert loop.states[4:] == ("delay_aileron_0", "delay_rudder_0", "actuator_rudder", "actuator_rudder_rate",
                               "leadlag_p", "washout_r", "notch_K_r", "notch_K_r_2", "notch_K_r@2", "notch_K_r_2@2")
    assert loop.own_factor_rates() == (1.0,)
    poles = sorted(loop.element_poles, key=lambda z: (z.real, z.imag))
    declared = sorted(np.concatenate([slot.element.poles() for slot in loop.parts if slot.element.kind != "pade_delay"]
                                     + [PadeDelay(0.02, 1).poles()] * 2), key=lambda z: (z.real, z.imag))
    assert np.allclose(poles, declared, atol=1e-9)


# --------------------------------------------------------------- problem file, records

FILTERS = [{"kind": "notch", "law": "K_q", "frequency_radps": 60.0, "depth_db": 20.0, "damping_ratio": 0.5},
           {"kind": "lead_lag", "signal": "r", "lead_s": 0.1, "lag_s": 0.05}]


def full_problem_file(tmp_path, filters=FILTERS, rudder=None):
    shutil_copy_aircraft(tmp_path)
    data = yaml.safe_load(FULL.read_text())
    data["aircraft"] = "../data/seed_fighter/aircraft.yaml"
    data["loop"]["filters"] = filters
    if rudder is not None:
        data["loop"]["actuators"]["rudder"] = rudder
    path = tmp_path / "problems" / "p.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def shutil_copy_aircraft(tmp_path):
    import shutil

    if not (tmp_path / "data" / "seed_fighter").exists():
        shutil.copytree(ROOT / "data" / "seed_fighter", tmp_path / "data" / "seed_fighter")
    (tmp_path / "problems").mkdir(exist_ok=True)


def test_filters_read_from_the_problem_file_and_the_record_reads_back(tmp_path):
    loop = load_problem(full_problem_file(tmp_path)).loop
    assert loop.filters == (Notch("q", 60.0, 20.0, 0.5, law="K_q"), LeadLag("r", 0.1, 0.05))
    assert loop.washouts == (Washout("r", 1.0),)              # the historical keys are untouched
    rec = loop_record(loop)
    assert rec["filters"] == FILTERS
    from test_loop_config import parse

    assert parse(rec) == loop
    # a loop without filters records no filters key (results.json of shipped problems unchanged)
    assert "filters" not in loop_record(load_problem(FULL).loop)


BAD_FILTERS = [
    ([{"kind": "notch", "law": "K_q", "frequency_radps": 60.0, "depth_db": -3.0, "damping_ratio": 0.5}],
     "loop.filters[0].depth_db: expected 0 < depth_db <= 80 dB, got -3"),
    ([{"kind": "notch", "law": "K_q", "frequency_radps": 0.0, "depth_db": 20.0, "damping_ratio": 0.5}],
     "loop.filters[0].frequency_radps: expected 0 < frequency_radps <= 1000 rad/s, got 0"),
    ([{"kind": "lead_lag", "signal": "r", "lead_s": 0.1, "lag_s": 0.0}],
     "loop.filters[0].lag_s: expected 0 < lag_s <= 10 s, got 0"),
    ([{"kind": "bandpass", "signal": "r"}], "loop.filters[0].kind: expected one of lag, washout, lead_lag, notch, "
                                            "integrator"),
    ([{"kind": "lag", "signal": "r", "law": "K_r", "lag_s": 0.1}],
     "loop.filters[0].law: expected exactly one of law"),
    ([{"kind": "lag", "law": "K_z", "lag_s": 0.1}], "loop.filters[0].law: expected one of K_q, K_r, K_p"),
    ([{"kind": "notch", "law": "K_q", "frequency_radps": 60.0, "depth_db": 20.0}],
     "loop.filters[0].damping_ratio: required field is missing"),
    ([{"kind": "washout", "signal": "r", "time_constant_s": 1.0, "tau": 2}], "loop.filters[0].tau: unknown key"),
    ({"kind": "notch"}, "loop.filters: expected a list, got a mapping"),
]


@pytest.mark.parametrize("filters, message", BAD_FILTERS)
def test_bad_filters_are_one_line_naming_the_field_exit_2(tmp_path, capsys, filters, message):
    path = full_problem_file(tmp_path, filters=filters)
    out = tmp_path / "out"
    code, stdout, err = run(solve, [path, "--out", out, "--no-report"], capsys)
    assert code == 2 and stdout == "" and not out.exists()
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "p.yaml" in lines[0] and message in lines[0], err


# --------------------------------------------------------------- design, check, export, report

def test_notch_lead_lag_and_second_order_actuator_are_designed_checked_exported_and_reported(tmp_path, capsys):
    """seed_fighter_full with a 60 rad/s notch on K_q, a lead-lag on r and a second-order
    rudder actuator: IPOPT solves it, the independent check (which builds its own loop
    from the problem) finds it Level 1, the exports carry every element and the report
    names them."""
    path = full_problem_file(tmp_path, rudder={"natural_frequency_radps": 40.0, "damping_ratio": 0.7,
                                               "position_limit_deg": 30.0, "rate_limit_degps": 60.0})
    out = tmp_path / "solved"
    code, stdout, err = run(solve, [path, "--out", out, "--no-report"], capsys)
    assert code == 0, stdout + err
    results = json.loads((out / "results.json").read_text())
    assert results["loop"]["filters"] == FILTERS
    assert "Solve_Succeeded" in stdout
    # gains.json records them beside each condition's gains, and reads back to the problem's loop
    problem = load_problem(path)
    assert recorded_loop(out / "gains.json") == problem.loop
    assert all(row["filters"] == FILTERS for row in json.loads((out / "gains.json").read_text())["conditions"])
    # JSBSim components: the notch on K_q's path, the lead-lag after the washout on r's
    xml = (out / "fcs_jsbsim.xml").read_text()
    assert "<second_order_filter name=\"SAS pitch K_q notch\">" in xml
    assert "<lead_lag_filter name=\"SAS yaw r lead-lag\">" in xml
    assert "<input>fcs/sas/r-washed</input>" in xml and "<input>fcs/sas/r-leadlag</input>" in xml
    # check: the same gains graded on the same loop, independently; its report names the elements
    checked = tmp_path / "checked"
    code, stdout, err = run(check, [path, out / "gains.json", "--out", checked], capsys)
    assert code == 0, stdout + err
    assert "other loop elements" not in err
    assert json.loads((checked / "results.json").read_text())["loop"]["filters"] == FILTERS
    report = (checked / "report.md").read_text()
    assert "- K_q notch at 60 rad/s, 20 dB deep, width ζ 0.5" in report
    assert "- r lead-lag (0.1 s + 1)/(0.05 s + 1)" in report
    assert "rudder actuator: second order, ωn 40 rad/s, ζ 0.7" in report


def test_the_notch_changes_what_the_check_sees():
    """Graded with and without its notch, the same K_q gives another closed loop: the
    check reads the element, it does not just carry its record."""
    import fcs_design as fd
    from fcs_design.design.grade import check_gains

    problem = fd.load_problem(FULL)
    gains = {c.name: {"K_q": 0.4, "K_p": 0.1, "K_r": 0.3} for c in problem.conditions}
    notched = dataclasses.replace(problem, loop=dataclasses.replace(
        problem.loop, filters=(Notch("q", 8.0, 30.0, 0.7, law="K_q"),)))
    plain, with_notch = (check_gains(p, gains).checks[0] for p in (problem, notched))
    assert "notch_K_q" in with_notch.closed_loop.longitudinal.states
    assert "notch_K_q" not in plain.closed_loop.longitudinal.states
    assert with_notch.closed_loop.longitudinal.A.shape[0] == plain.closed_loop.longitudinal.A.shape[0] + 2
    # a 30 dB notch at the short period's frequency takes most of the pitch damper away
    notched_zeta = with_notch.closed_loop.short_period.damping_ratio
    assert notched_zeta < plain.closed_loop.short_period.damping_ratio - 0.05


# --------------------------------------------------------------- a user's own kind

@dataclass(frozen=True)
class DoubleLag(MeasurementElement):
    """A toy kind defined outside the package: 1/(τ s + 1)², two lag_filters in JSBSim."""

    signal: str
    time_constant_s: float
    law: str | None = None

    kind: ClassVar[str] = "toy_double_lag"
    state_prefix: ClassVar[str] = "toy"
    parameters: ClassVar[tuple] = ("time_constant_s",)

    def statespace(self):
        a = 1.0 / self.time_constant_s
        return np.array([[-a, 0.0], [a, -a]]), np.array([[a], [0.0]]), np.array([[0.0, 1.0]]), np.zeros((1, 1))

    def jsbsim(self, channel, source, axis, output=None):
        for i in (1, 2):
            c = sub_element(channel, "lag_filter", name=f"SAS {axis} {self.where} toy lag {i}")
            sub_element(c, "input", source)
            sub_element(c, "c1", xml_number(1.0 / self.time_constant_s))
            source = f"fcs/sas/{self.tag}-toy-{i}"
            sub_element(c, "output", source)
        return source


@pytest.fixture
def toy_kind():
    register_element(DoubleLag)
    yield DoubleLag
    unregister_element("toy_double_lag")
    assert "toy_double_lag" not in ELEMENT_KINDS


def test_a_users_own_kind_registers_and_flows_to_closed_loop_check_and_gains_json(tmp_path, capsys, toy_kind):
    toy = [{"kind": "toy_double_lag", "law": "K_r", "time_constant_s": 0.02}]
    path = full_problem_file(tmp_path, filters=toy)
    problem = load_problem(path)
    assert problem.loop.filters == (DoubleLag("r", 0.02, law="K_r"),)
    # the closed loop places it from its own state space
    from fcs_design.qualities.analysis import analyze_problem

    model = analyze_problem(problem).conditions[0].open_loop.lateral
    loop = build(model, ("K_p", "K_r"), problem.loop)
    assert loop.states[-2:] == ("toy_K_r", "toy_K_r_2")
    # solve designs with it; gains.json records it; check grades with it
    out = tmp_path / "solved"
    code, stdout, err = run(solve, [path, "--out", out, "--no-report"], capsys)
    assert code == 0, stdout + err
    rows = json.loads((out / "gains.json").read_text())["conditions"]
    assert all(row["filters"] == toy for row in rows)
    assert recorded_loop(out / "gains.json") == problem.loop
    assert '<lag_filter name="SAS yaw K_r toy lag 2">' in (out / "fcs_jsbsim.xml").read_text()
    checked = tmp_path / "checked"
    code, stdout, err = run(check, [path, out / "gains.json", "--out", checked], capsys)
    assert code == 0, stdout + err
    record = json.loads((checked / "results.json").read_text())
    assert record["loop"]["filters"] == toy
    assert "toy double lag on K_r: time_constant_s 0.02" in (checked / "report.md").read_text()


def test_a_kind_is_registered_once_and_must_be_a_loop_element(toy_kind):
    with pytest.raises(ValueError, match="already registered"):
        register_element(dataclasses.make_dataclass("Other", [], bases=(DoubleLag,), frozen=True))
    with pytest.raises(TypeError, match="must subclass LoopElement"):
        register_element(dict)


def test_export_writes_each_kind_on_its_path():
    loop = LoopElements(filters=(Integrator("q", law="K_q"), Notch("r", 12.0, 20.0, 0.5)))
    gains = {"K_q": 0.1, "K_r": 0.3}
    conditions = (ScheduledCondition("C1", 5000.0, 0.8, 24190.0, gains),)
    schedule = GainSchedule("p", "fixed", tuple(gains), conditions, dict(gains), 24190.0, loop=loop)
    xml = jsbsim_system(schedule)
    assert '<integrator name="SAS pitch K_q integrator">' in xml and "<output>fcs/sas/k-q-integral</output>" in xml
    assert '<second_order_filter name="SAS yaw r notch">' in xml
    row = json.loads(gains_json(schedule))["conditions"][0]
    assert row["filters"] == [{"kind": "integrator", "law": "K_q"},
                              {"kind": "notch", "signal": "r", "frequency_radps": 12.0, "depth_db": 20.0,
                               "damping_ratio": 0.5}]
    assert math.isclose(loop_record(loop)["filters"][1]["depth_db"], 20.0)


def test_fly_says_which_filters_it_flew(tmp_path):
    from fcs_design.commands.fly import _flown_line, _loop_flown

    problem = load_problem(full_problem_file(tmp_path))
    flown = _loop_flown(problem, None, 1.0 / 120.0)
    assert flown["filters"] == FILTERS and flown["filters_modelled_in"] == "fcs_jsbsim.xml"
    line = _flown_line(flown)
    assert line.endswith("yaw washout 1 s, K_q notch at 60 rad/s, 20 dB deep, width ζ 0.5, "
                         "r lead-lag (0.1 s + 1)/(0.05 s + 1)"), line
    assert "filters" not in _loop_flown(load_problem(FULL), None, 1.0 / 120.0)


def test_each_kind_describes_itself_in_one_line():
    lines = [e.describe() for e, _ in ANALYTIC]
    assert all(line and "\n" not in line for line in lines)
    limited = SecondOrderActuator("rudder", 40.0, 0.7, math.radians(30.0), math.radians(60.0))
    assert limited.describe() == "rudder actuator: second order, ωn 40 rad/s, ζ 0.7; limits ±30°, ±60°/s"
    assert FirstOrderActuator("elevator", 20.0).describe() == "elevator actuator: first order, 20 rad/s"
