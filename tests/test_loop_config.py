"""The ``loop:`` section of problem files: names, units at the edge, bad input."""

import math

import pytest
import yaml

from fcs_design.commands import solve
from fcs_design.errors import InputError
from fcs_design.fields import Fields
from fcs_design.io.loop_config import LOOP_KEYS, loop_record, parse_loop
from fcs_design.io.problem import load_problem
from fcs_design.laws.closed_loop import IDEAL

from conftest import ROOT, SEED_PROBLEM
from test_cli_bad_input import problem_file, run

FULL = ROOT / "problems" / "seed_fighter_full.yaml"


def parse(section):
    return parse_loop(Fields({"loop": section}, "p.yaml", "", ("loop",)).mapping("loop", LOOP_KEYS))


def test_the_full_seed_problem_reads_the_issue_names_in_si():
    loop = load_problem(FULL).loop
    by = {a.surface: a for a in loop.actuators}
    assert set(by) == {"elevator", "aileron", "rudder"}
    assert by["elevator"].bandwidth_radps == 20.0 and by["elevator"].natural_frequency_radps is None
    assert by["elevator"].position_limit_rad == pytest.approx(math.radians(25.0))
    assert by["aileron"].rate_limit_radps == pytest.approx(math.radians(80.0))
    assert by["rudder"].position_limit_rad == pytest.approx(math.radians(30.0))
    assert [(w.signal, w.time_constant_s) for w in loop.washouts] == [("r", 1.0)]
    assert loop.sensor_lags == ()          # lag_s 0 is a perfect sensor: no element
    assert loop.delay_s == 0.0
    assert load_problem(SEED_PROBLEM).loop is IDEAL


def test_second_order_actuators_washouts_on_each_loop_lags_and_delay():
    e = parse({"actuators": {"rudder": {"natural_frequency_radps": 40.0, "damping_ratio": 0.7}},
               "washout": {"roll": {"time_constant_s": 2.0}, "pitch": {"time_constant_s": 3.0}},
               "sensors": {"q": {"lag_s": 0.02}, "beta": {"lag_s": 0.1}}, "delay_s": 0.05, "pade_order": 3})
    a = e.actuators[0]
    assert (a.surface, a.natural_frequency_radps, a.damping_ratio, a.bandwidth_radps) == ("rudder", 40.0, 0.7, None)
    assert {(w.signal, w.time_constant_s) for w in e.washouts} == {("p", 2.0), ("q", 3.0)}
    assert {(s.signal, s.lag_s) for s in e.sensor_lags} == {("q", 0.02), ("beta", 0.1)}
    assert (e.delay_s, e.pade_order) == (0.05, 3)


def test_the_record_parses_back_to_the_same_elements():
    loop = load_problem(FULL).loop
    again = parse(loop_record(loop))
    assert again == loop
    rec = loop_record(loop)
    assert rec["actuators"]["elevator"] == {"bandwidth_radps": 20.0, "position_limit_deg": 25.0,
                                            "rate_limit_degps": 60.0}
    assert rec["washout"] == {"yaw": {"time_constant_s": 1.0}}


BAD = {
    "unknown surface": ({"actuators": {"canard": {"bandwidth_radps": 20.0}}},
                        "loop.actuators.canard: unknown key 'canard'; expected one of elevator, aileron, rudder"),
    "no bandwidth": ({"actuators": {"elevator": {"position_limit_deg": 25.0}}},
                     "loop.actuators.elevator.bandwidth_radps: required field is missing"),
    "zero bandwidth": ({"actuators": {"elevator": {"bandwidth_radps": 0.0}}},
                       "loop.actuators.elevator.bandwidth_radps: expected 0 < bandwidth_radps <= 1000 rad/s, got 0"),
    "both orders": ({"actuators": {"elevator": {"bandwidth_radps": 20.0, "natural_frequency_radps": 40.0,
                                                "damping_ratio": 0.7}}},
                    "loop.actuators.elevator.bandwidth_radps: expected either bandwidth_radps"),
    "second order without damping": ({"actuators": {"rudder": {"natural_frequency_radps": 40.0}}},
                                     "loop.actuators.rudder.damping_ratio: required field is missing"),
    "limit in radians": ({"actuators": {"aileron": {"bandwidth_radps": 20.0, "position_limit_deg": 120.0}}},
                         "loop.actuators.aileron.position_limit_deg: expected 0 < position_limit_deg <= 90 deg, got 120"),
    "negative rate limit": ({"actuators": {"aileron": {"bandwidth_radps": 20.0, "rate_limit_degps": -5.0}}},
                            "loop.actuators.aileron.rate_limit_degps: expected 0 < rate_limit_degps <= 2000 deg/s"),
    "washout on a state": ({"washout": {"r": {"time_constant_s": 1.0}}},
                           "loop.washout.r: unknown key 'r'; expected one of yaw, roll, pitch"),
    "zero washout": ({"washout": {"yaw": {"time_constant_s": 0.0}}},
                     "loop.washout.yaw.time_constant_s: expected 0 < time_constant_s <= 100 s, got 0"),
    "washout typo": ({"washout": {"yaw": {"tau_s": 1.0}}},
                     "loop.washout.yaw.tau_s: unknown key 'tau_s'; expected one of time_constant_s"),
    "sensor of nothing": ({"sensors": {"u": {"lag_s": 0.1}}}, "loop.sensors.u: unknown key 'u'"),
    "negative lag": ({"sensors": {"q": {"lag_s": -0.1}}}, "loop.sensors.q.lag_s: expected 0 <= lag_s <= 5 s, got -0.1"),
    "delay in ms": ({"delay_s": 40.0}, "loop.delay_s: expected 0 <= delay_s <= 1 s, got 40"),
    "fractional pade": ({"pade_order": 1.5}, "loop.pade_order: expected a whole number 1 <= pade_order <= 6, got 1.5"),
    "not a mapping": ({"actuators": [20.0]}, "loop.actuators: expected a mapping, got a list"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_loop_input_is_one_line_naming_the_field(case):
    section, expected = BAD[case]
    with pytest.raises(InputError) as info:
        parse(section)
    assert expected in str(info.value)
    assert str(info.value).startswith("p.yaml: loop.")


def test_bad_loop_in_a_problem_file_exits_2_and_writes_nothing(tmp_path, capsys):
    def mutate(d):
        d["loop"] = {"actuators": {"elevator": {"bandwidth_radps": -20.0}}}
    path = problem_file(tmp_path, mutate)
    out = tmp_path / "out"
    code, _, err = run(solve, [path, "--out", out], capsys)
    assert code == 2
    assert err.strip().count("\n") == 0
    assert "p.yaml: loop.actuators.elevator.bandwidth_radps: expected 0 < bandwidth_radps <= 1000 rad/s" in err
    assert not out.exists()


def test_a_transport_delay_is_designed_for_and_checked():
    """30 ms on every command: the first-order Padé design is Level 1 and meets the margins,
    which are taken with the exact delay."""
    import dataclasses

    import fcs_design as fd
    from fcs_design.design.run import solve_problem

    problem = fd.load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    delayed = dataclasses.replace(problem, loop=dataclasses.replace(problem.loop, delay_s=0.03))
    assert delayed.loop.pade_order == 1
    outcome = solve_problem(delayed)
    assert outcome.all_level1 and outcome.ready, outcome.diagnosis
    lateral = outcome.checks[0].closed_loop.lateral
    assert sum(s.startswith("delay_") for s in lateral.states) == 2      # one Padé state per surface
    for loops in outcome.margins.values():
        for m in loops.values():
            assert m.delay_margin_s is None or m.delay_margin_s > 0.0


@pytest.mark.parametrize("delay_s, order", [(0.01, 1), (0.03, 2), (0.03, 3)])
def test_higher_order_pade_delays_are_designed_and_ready(delay_s, order):
    """The design model carries the Padé approximant of the order asked (one state per
    order and surface); IPOPT solves it (it stopped at its iteration limit at 10 ms with
    order 1 and at every delay with order 2 while the characteristic polynomial was a
    symbolic determinant) and the independent check, with the exact delay in the
    margins, finds it Level 1 and ready."""
    import dataclasses

    import fcs_design as fd
    from fcs_design.design.run import solve_problem

    problem = fd.load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    delayed = dataclasses.replace(problem, loop=dataclasses.replace(problem.loop, delay_s=delay_s, pade_order=order))
    outcome = solve_problem(delayed)
    assert outcome.design.success and "Solve_Succeeded" in outcome.design.summary, outcome.design.summary
    assert outcome.first_attempt is None
    assert outcome.all_level1 and outcome.ready, outcome.diagnosis
    lateral = outcome.checks[0].closed_loop.lateral
    assert sum(s.startswith("delay_") for s in lateral.states) == 2 * order
