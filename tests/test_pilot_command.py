"""The pilot's command path (issue 19): the pilot: section, the pilot's input matrix of the time
responses, the command gain designed with the dampers, its export, and JSBSim flying it."""

import json
import math
import shutil

import numpy as np
import pytest
import yaml

from fcs_design.commands import cli, solve
from fcs_design.laws.closed_loop import Actuator, LoopElements, build
from fcs_design.plant.linear_model import LinearModel
from fcs_design.qualities.time_response import Manoeuvre, simulate

from conftest import ROOT

COMBAT_FULL = ROOT / "problems" / "seed_fighter_combat_full.yaml"


def problem_file(tmp_path, pilot=None, drop_pilot=False, name="p"):
    """seed_fighter_combat_full.yaml beside a copy of its aircraft, with another pilot: section."""
    if not (tmp_path / "data" / "seed_fighter").exists():
        shutil.copytree(ROOT / "data" / "seed_fighter", tmp_path / "data" / "seed_fighter")
        (tmp_path / "problems").mkdir()
    data = yaml.safe_load(COMBAT_FULL.read_text())
    if drop_pilot:
        data.pop("pilot", None)
    if pilot is not None:
        data["pilot"] = pilot
    data["name"] = name
    path = tmp_path / "problems" / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


# -- 1. the pilot: section, validated at the edge ---------------------------------------

BAD = {
    "zero full deflection": ({"roll": {"full_deflection_deg": 0.0}},
                             "pilot.roll.full_deflection_deg: expected 0 < full_deflection_deg <= 90 deg, got 0"),
    "full deflection beyond 90": ({"pitch": {"full_deflection_deg": 120.0}},
                                  "pilot.pitch.full_deflection_deg: expected 0 < full_deflection_deg <= 90 deg, got 120"),
    "full deflection text": ({"yaw": {"full_deflection_deg": "full"}},
                             "pilot.yaw.full_deflection_deg: expected a finite number"),
    "negative force gradient": ({"roll": {"stick_force_gradient_n_per_deg": -1.0}},
                                "pilot.roll.stick_force_gradient_n_per_deg: expected 0 < stick_force_gradient_n_per_deg <= 1000 N/deg, got -1"),
    "designed pitch": ({"pitch": {"command": {"designed": True}}},
                       "pilot.pitch.command.designed: expected false: only the roll command gain is designed"),
    "designed not a bool": ({"roll": {"command": {"designed": "yes"}}},
                            "pilot.roll.command.designed: expected true or false"),
    "limits reversed": ({"roll": {"command": {"gain_limits": [2.0, 1.0]}}},
                        "pilot.roll.command.gain_limits: expected [low, high] with 0 < low < high <= 20"),
    "limits not a pair": ({"roll": {"command": {"gain_limits": 3.0}}},
                          "pilot.roll.command.gain_limits: expected [low, high]"),
    "zero gain": ({"yaw": {"command": {"gain": 0.0}}}, "pilot.yaw.command.gain: expected a non-zero gain"),
    "gain outside its limits": ({"roll": {"command": {"gain": 5.0}}},
                                "pilot.roll.command.gain: expected within gain_limits [0.5, 4]"),
    "huge gain": ({"pitch": {"command": {"gain": 1e9}}},
                  "pilot.pitch.command.gain: expected -20 <= gain <= 20, got 1e+09"),
    "unknown axis": ({"sideways": {}}, "pilot.sideways: unknown key 'sideways'; expected one of pitch, roll, yaw"),
    "unknown key": ({"roll": {"deflection": 20.0}}, "pilot.roll.deflection: unknown key 'deflection'"),
    "not a mapping": ([1, 2], "pilot: expected a mapping"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_pilot_fields_are_one_line_exit_2_nothing_written(tmp_path, capsys, case):
    pilot, expected = BAD[case]
    path = problem_file(tmp_path, pilot)
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as info:
        cli.run(solve.main, [str(path), "--out", str(out)])
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert info.value.code == 2 and len(lines) == 1, err
    assert lines[0].startswith(f"error: {path}: ") and expected in lines[0], lines[0]
    assert "Traceback" not in err and not out.exists()


def test_pilot_section_reads_in_radians_with_its_defaults(tmp_path):
    import fcs_design as fd

    p = fd.load_problem(problem_file(tmp_path, {"roll": {"full_deflection_deg": 15.0,
                                                          "stick_force_gradient_n_per_deg": 2.5},
                                                 "pitch": {"command": {"gain": 0.8}}}))
    roll, pitch = p.pilot.of("aileron"), p.pilot.of("elevator")
    assert roll.full_deflection_rad == pytest.approx(math.radians(15.0), rel=1e-15)
    assert roll.stick_force_gradient_n_per_deg == 2.5
    assert roll.designed and roll.command_gain == 1.0 and roll.command_gain_limits == (0.5, 4.0)
    assert not pitch.designed and pitch.command_gain == 0.8 and pitch.full_deflection_rad is None
    assert p.pilot.of("rudder") is None and p.pilot.command_gain("rudder") == 1.0
    assert not fd.load_problem(problem_file(tmp_path, drop_pilot=True, name="q")).pilot.declared


# -- 2. the pilot's input matrix: a command gain per loop --------------------------------

def _pitch_loop(limits=False):
    m = LinearModel("longitudinal", ("q",), ("elevator",), np.array([[-1.0]]), np.array([[-10.0]]))
    act = (Actuator("elevator", 20.0, position_limit_rad=0.1, rate_limit_radps=0.5),) if limits else ()
    elements = LoopElements(actuators=act)
    return build(m, ("K_q",), elements), elements


def test_an_ideal_surface_flies_the_command_gain_times_the_stick():
    """q' = -q - 10 δ, δ = K_c a: q(t) = -10 K_c a (1 - e^{-t}), by hand."""
    loop, elements = _pitch_loop()
    step = Manoeuvre("step", "longitudinal", "elevator", "step", 0.02, 0.0, 2.0)
    r = simulate([loop, loop], [{"K_q": 0.0}, {"K_q": 0.0}], step, elements, dt_s=1e-3,
                 pilot_gains=[{"elevator": 1.0}, {"elevator": 2.5}])
    t = r.time_s
    for row, k in enumerate((1.0, 2.5)):
        assert np.allclose(r.states["q"][row], -10.0 * k * 0.02 * (1.0 - np.exp(-t)), rtol=0, atol=1e-9)
        assert np.allclose(r.surfaces["elevator"].deflection_rad[row][1:], k * 0.02, rtol=1e-12)


def test_the_command_gain_saturates_the_actuator_as_a_larger_stick_would():
    loop, elements = _pitch_loop(limits=True)
    small = Manoeuvre("step", "longitudinal", "elevator", "step", 0.05, 0.0, 1.0)
    big = Manoeuvre("step", "longitudinal", "elevator", "step", 0.25, 0.0, 1.0)
    gained = simulate([loop], [{"K_q": 0.0}], small, elements, pilot_gains=[{"elevator": 5.0}])
    larger = simulate([loop], [{"K_q": 0.0}], big, elements)
    assert np.array_equal(gained.states["q"], larger.states["q"])
    assert float(gained.surfaces["elevator"].peak_rad[0]) == pytest.approx(0.1, rel=1e-12)   # the stop


# -- 3. the designer's linear response, against scipy -------------------------------------

def test_the_designers_bank_response_is_scipys_matrix_exponential():
    import casadi  # noqa: F401
    import fcs_design as fd
    from scipy.linalg import expm

    from fcs_design.design import pole_matching as pm
    from fcs_design.design.run import build_plants, modelled_axes_only
    from fcs_design.qualities.analysis import analyze_problem

    p = fd.load_problem(COMBAT_FULL)
    analysis = analyze_problem(p)
    plants = build_plants(analysis, modelled_axes_only(p.design, analysis))
    layout = pm._layout(plants.lateral)
    f = pm._bank_function(layout)
    rng = np.random.default_rng(3)
    for loop in plants.lateral.loops:
        gains = {g: float(rng.uniform(0.0, 1.0)) for g in layout.gains}
        b = loop.command["aileron"]
        args = [np.array([loop.A[i, j] for i, j in layout.a_entries])]
        args += [loop.command[s][list(rows)] for s, rows in zip(layout.surfaces, layout.command_entries)]
        args += [gains[g] for g in layout.gains] + [b, 1.1]
        n = loop.A.shape[0]
        M = np.zeros((n + 1, n + 1))
        M[:n, :n], M[:n, n] = loop.matrix(gains), b
        expected = expm(M * 1.1)[loop.states.index("phi"), n]
        assert float(f(*args)) == pytest.approx(expected, rel=1e-8)


# -- 4. designed with the dampers: the command gain makes up what the damper costs --------

@pytest.fixture(scope="module")
def half_stick(tmp_path_factory):
    """Full stick is half the aileron's travel (10 deg): the designer must double the command gain."""
    import fcs_design as fd

    tmp = tmp_path_factory.mktemp("half")
    path = problem_file(tmp, {"roll": {"full_deflection_deg": 10.0, "command": {"designed": True}}}, name="half")
    return path, fd.solve(fd.load_problem(path))


@pytest.mark.slow
def test_a_half_travel_stick_gets_a_command_gain_that_banks_in_time(half_stick):
    from fcs_design.design.run import ROLL_TOLERANCE

    o = half_stick[1].outcome
    record = o.design.report["roll_performance"]
    goal = record["design_time_s"]
    last = record["history"][-1]
    assert goal == pytest.approx(1.3 * 0.9)
    for c in o.checks:
        k = o.command_gains[c.name]["aileron"]
        assert k > 1.1                                  # 10 deg of stick is not enough at K_c = 1
        roll = o.loop_criteria.authority["full_stick_roll"]
        t = _time_to_bank(roll, c.name)
        assert t <= goal * (1.0 + ROLL_TOLERANCE) + 1e-9 or record["rounds"] == 4
        assert t <= 1.3 and last["flown_time_s"][c.name] == pytest.approx(t, rel=1e-6)
    assert o.command_gains["C3"]["aileron"] > 1.5    # the slowest roller needs the most
    assert record["history"][0]["flown_time_s"]["C3"] > goal * (1.0 + ROLL_TOLERANCE)   # a round was needed
    assert o.ready
    levels = {c: g["roll_performance"].level for c, g in o.loop_criteria.grades.items()}
    assert set(levels.values()) == {1}


def _time_to_bank(roll, name):
    from fcs_design.qualities.authority import time_to_bank_s

    closed = roll["closed_loop"]
    k = roll["conditions"].index(name)
    return time_to_bank_s(closed.time_s, closed.states["phi"][k], 90.0)


@pytest.mark.slow
def test_a_fixed_command_gain_is_flown_and_recorded(tmp_path):
    import fcs_design as fd
    from fcs_design.io.results import solve_record

    path = problem_file(tmp_path, {"roll": {"command": {"designed": False, "gain": 1.5}}}, name="fixed")
    o = fd.solve(fd.load_problem(path)).outcome
    assert all(o.command_gains[c.name] == {"aileron": 1.5} for c in o.checks)
    assert "roll_performance" not in o.design.report
    rec = solve_record(o)
    roll = rec["conditions"][0]["authority"]["full_stick_roll"]
    assert roll["command_gain"] == 1.5 and roll["surface_command_deg"] == pytest.approx(1.5 * roll["command_deg"])
    assert rec["conditions"][0]["command_gains"] == {"aileron": 1.5}


# -- 5. the export: gains.json, gains.csv, the JSBSim system computing K_c * stick ----------

def _schedule(kc=(1.2, 1.6)):
    from fcs_design.design.schedule import GainSchedule, ScheduledCondition
    from fcs_design.laws.command import PilotAxis, PilotSide

    c1 = ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_p": 0.1}, {"aileron": kc[0]})
    c2 = ScheduledCondition("C2", 8000.0, 0.8, 15940.0, {"K_p": 0.2}, {"aileron": kc[1]})
    act = Actuator("aileron", 20.0, position_limit_rad=math.radians(20.0), rate_limit_radps=math.radians(80.0))
    return GainSchedule("demo", "per_condition", ("K_p",), (c1, c2), {}, 1.0, loop=LoopElements(actuators=(act,)),
                        pilot=PilotSide((PilotAxis("roll", "aileron", None, None, 1.0, True),)))


def test_gains_json_and_csv_carry_the_command_gains():
    from fcs_design.io.export import gains_csv, gains_json

    s = _schedule()
    d = json.loads(gains_json(s))
    assert [c["command_gains"] for c in d["conditions"]] == [{"aileron": 1.2}, {"aileron": 1.6}]
    assert d["command_path"]["jsbsim"]["aileron"] == {"input": "fcs/sas/aileron-pilot-rad",
                                                      "output": "fcs/sas/aileron-command-rad"}
    lines = gains_csv(s).splitlines()
    assert lines[0].endswith(",K_p,Kc_aileron") and lines[2].endswith(",0.2,1.6")


def test_without_a_pilot_section_the_export_has_no_command_path():
    import dataclasses

    from fcs_design.io.export import gains_csv, gains_json, jsbsim_system

    s = dataclasses.replace(_schedule(), pilot=None)
    assert "command_gains" not in gains_json(s) and "command_path" not in gains_json(s) and "Kc_" not in gains_csv(s)
    assert "command-rad" not in jsbsim_system(s) and "command gain" not in jsbsim_system(s)


@pytest.mark.parametrize("altitude_ft, kc", [(5000.0 / 0.3048, 1.2), (8000.0 / 0.3048, 1.6)])
def test_jsbsim_multiplies_the_pilots_command_by_the_scheduled_gain(tmp_path, altitude_ft, kc):
    import jsbsim
    from test_export import load_in_jsbsim

    from fcs_design.io.export import jsbsim_system

    fdm = load_in_jsbsim(jsbsim, tmp_path, jsbsim_system(_schedule()))
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = altitude_ft, 0.8
    assert fdm.run_ic()
    fdm["fcs/sas/engage"] = 0.0                  # the pilot's path alone
    fdm["fcs/sas/aileron-pilot-rad"] = 0.01
    for _ in range(3):
        assert fdm.run()
    # the table is over q̄, which the ball's own flight sets: our q̄ of each condition is the breakpoint
    qbar = fdm["aero/qbar-psf"] * 47.88025898
    expected = float(np.interp(qbar, [15940.0, 24190.0], [1.6, 1.2]))
    assert fdm["fcs/sas/aileron-command-rad"] == pytest.approx(0.01 * expected, rel=1e-6)
    assert fdm["fcs/sas/aileron-demand-rad"] == pytest.approx(0.01 * expected, rel=1e-6)
    del kc


# -- 6. JSBSim proves it: the full-stick roll through the exported command path ------------

@pytest.mark.slow
# fly's figure per condition is made, not rasterised (conftest's unrendered_figures): its
# pixels are not read here; tests/test_fly.py's end-to-end test renders and reads one
def test_jsbsim_banks_in_the_predicted_time_through_the_exported_command_path(tmp_path, capsys, unrendered_figures):
    """C3 of seed_fighter_combat_full (the slowest roller) with half-travel stick, so that the
    designed command gain (about 1.7) is what makes the roll: fly's JSBSim flight through
    fcs_jsbsim.xml banks 90 deg within 5 % of the saturating simulation, and within 1.3 s."""
    from fcs_design.commands import fly

    path = problem_file(tmp_path, {"roll": {"full_deflection_deg": 10.0}}, name="c3")
    data = yaml.safe_load(path.read_text())
    data["conditions"] = [c for c in data["conditions"] if c["name"] == "C3"]
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    out = tmp_path / "fly"
    with pytest.raises(SystemExit) as info:
        cli.run(fly.main, [str(path), "--out", str(out), "--no-study"])
    printed = capsys.readouterr().out
    assert info.value.code == 0, printed
    roll = json.loads((out / "fly.json").read_text())["full_stick_roll"]["conditions"][0]
    gains = json.loads((out / "gains.json").read_text())["conditions"][0]["command_gains"]
    assert gains["aileron"] > 1.5 and roll["stick_deg"] == pytest.approx(10.0)
    assert abs(roll["relative_error"]) <= 0.05 and roll["within"]
    assert roll["jsbsim_time_to_bank_s"] <= 1.3 and roll["level1_in_jsbsim"]
    assert "C3     full-stick roll to 90 deg: JSBSim" in printed


@pytest.mark.slow
def test_check_flies_the_command_gains_solve_wrote(tmp_path, capsys, half_stick):
    """check of solve's own gains.json: the same command gains, the same full-stick roll.

    The half-travel stick's design above (its command gain designed), written as ``solve``
    writes it (fd.write_outputs, without the report), then checked by the ``check`` command."""
    import fcs_design as fd
    from fcs_design.commands import check

    path, design = half_stick
    fd.write_outputs(design, tmp_path / "s", with_report=False)
    with pytest.raises(SystemExit) as info:
        cli.run(check.main, [str(path), str(tmp_path / "s" / "gains.json"), "--out", str(tmp_path / "c"), "--no-report"])
    assert info.value.code == 0, capsys.readouterr()
    solved = json.loads((tmp_path / "s" / "results.json").read_text())["conditions"]
    checked = json.loads((tmp_path / "c" / "results.json").read_text())["conditions"]
    for a, b in zip(solved, checked):
        assert b["command_gains"] == a["command_gains"] and a["command_gains"]["aileron"] > 1.1
        assert b["authority"]["full_stick_roll"] == a["authority"]["full_stick_roll"]
    gains = json.loads((tmp_path / "s" / "gains.json").read_text())
    gains["conditions"][0]["command_gains"]["aileron"] = "big"
    (tmp_path / "bad.json").write_text(json.dumps(gains))
    with pytest.raises(SystemExit) as info:
        cli.run(check.main, [str(path), str(tmp_path / "bad.json"), "--out", str(tmp_path / "b")])
    err = [line for line in capsys.readouterr().err.strip().splitlines() if not line.startswith("warning:")]
    assert info.value.code == 2 and len(err) == 1 and "conditions[0].command_gains.aileron: expected a non-zero" in err[0]
    assert not (tmp_path / "b").exists()


# -- 7. the roll root placed by the roll-ratchet guard, not by a cap at half the actuator ----

@pytest.mark.slow
def test_the_roll_ratchet_guard_places_the_roll_root_not_half_the_actuator():
    """seed_fighter_full (Class IV, 20 rad/s aileron actuator): before issue 19 the roll root sat
    at exactly 0.5 x 20 = 10 rad/s (the solver's cap); now the posed guard 1/T_R <= 10/(1 + 0.1)."""
    import fcs_design as fd
    from fcs_design.qualities.criteria import registered_criterion

    o = fd.solve(fd.load_problem(ROOT / "problems" / "seed_fighter_full.yaml")).outcome
    ceiling = 1.0 / (0.1 * (1.0 + o.config.margin))
    for c in o.checks:
        rate = -float(c.closed_loop.lateral_modes.roll_subsidence.eigenvalues[0].real)
        assert rate <= ceiling * (1.0 + 1e-6) and abs(rate - 10.0) > 0.5
        assert o.loop_criteria.grades[c.name]["roll_ratchet"].level == 1
    assert registered_criterion("roll_ratchet").designed == "posed" and o.ready


def test_without_the_guard_the_separation_cap_stays():
    """Classes I-III have no roll-ratchet guard: the cap that keeps the roll root off the actuator's
    factors (IPOPT's conditioning) is still posed there, and only there."""
    from fcs_design.design.targets import requirements_table
    from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec

    assert "roll_ratchet" in requirements_table(FlyingQualitiesSpec("IV", "A"))
    assert "roll_ratchet" not in requirements_table(FlyingQualitiesSpec("II-L", "A"))


def test_composed_and_plain_steps_agree_with_command_gains_on_the_limits():
    """The composed integrator takes the pilot's input matrix as the plain one does (saturating rows too)."""
    from fcs_design.qualities.time_response import simulate_many

    loop, elements = _pitch_loop(limits=True)
    step = Manoeuvre("step", "longitudinal", "elevator", "step", 0.05, 0.0, 2.0)
    gains = [{"K_q": 0.05}, {"K_q": 0.05}, {"K_q": 0.0}]
    pilot = [{"elevator": 0.5}, {"elevator": 4.0}, {}]
    plain = simulate_many([loop] * 3, gains, (step,), elements, method="plain", pilot_gains=pilot)[0]
    composed = simulate_many([loop] * 3, gains, (step,), elements, method="composed", pilot_gains=pilot)[0]
    assert np.allclose(plain.states["q"], composed.states["q"], rtol=0, atol=1e-12)
    peaks = plain.surfaces["elevator"].peak_rad
    assert peaks[1] == pytest.approx(0.1, rel=1e-12) and peaks[0] < 0.05    # 4 x 0.05 saturates, 0.5 x does not


def test_the_derivative_box_rolls_through_the_same_command_path(tmp_path):
    """full_stick_roll_on_plants (the robustness check's batch) with a command gain and a pilot side
    gives the condition's own saturating time (flown_time_to_bank) on its nominal model."""
    import fcs_design as fd
    from fcs_design.design.run import flown_time_to_bank
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.qualities.authority import full_stick_roll_on_plants

    p = fd.load_problem(problem_file(tmp_path, {"roll": {"full_deflection_deg": 10.0}}, name="box"))
    analysis = analyze_problem(p)
    gains = {"K_q": 0.2, "K_p": 0.15, "K_r": 0.9}
    c3 = next(c for c in analysis.conditions if c.name == "C3")
    roll, [t_box] = full_stick_roll_on_plants([c3.open_loop.lateral], gains, p.loop, 90.0, 1.6, p.pilot)
    own = flown_time_to_bank(p, analysis, ("C3",), {c.name: gains for c in analysis.conditions},
                             {c.name: {"aileron": 1.6} for c in analysis.conditions}, 90.0)["C3"]
    assert math.degrees(roll.amplitude_rad) == pytest.approx(10.0) and t_box == pytest.approx(own, rel=1e-9)
    _, [t_unit] = full_stick_roll_on_plants([c3.open_loop.lateral], gains, p.loop, 90.0, 1.0, p.pilot)
    assert t_unit > t_box * 1.1          # 10 deg of stick at K_c = 1 rolls slower
