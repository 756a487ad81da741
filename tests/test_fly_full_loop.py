"""Flying the real loops (seed_fighter_full: 20 rad/s actuators with limits, 1 s yaw washout).

The actuator is modelled once, in the exported fcs_jsbsim.xml, and the pilot's input
goes through it with the SAS off as on; the fits separate the loop's own roots from
the modes (fitting the short period alone mixed the actuator root into it: our own
linear loop's response fitted that way is 13 % under-damped at C1).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import yaml

from fcs_design.commands import fly
from fcs_design.io.outputs import write_all
from fcs_design.io.problem import load_problem
from fcs_design.sim import campaign, flight
from fcs_design.sim.aircraft_xml import aircraft_files, flown_conditions

from conftest import ROOT, SEED_AIRCRAFT

import jsbsim  # noqa: F401,E402  (a test dependency)

FULL = ROOT / "problems" / "seed_fighter_full.yaml"


@pytest.fixture(scope="module")
def solved():
    from fcs_design.design.run import solve_problem
    from fcs_design.io.export import export_files
    from fcs_design.io.results import solve_record
    from fcs_design.report.render import gain_schedule

    problem = load_problem(FULL)
    outcome = solve_problem(problem)
    sas = export_files(gain_schedule(outcome, solve_record(outcome)))["fcs_jsbsim.xml"]
    return problem, outcome, sas


def _actuators(xml):
    return [a for a in ET.fromstring(xml).iter("actuator")]


def test_each_actuator_is_modelled_once_in_the_exported_system(solved):
    problem, _, sas = solved
    files = aircraft_files(problem, sas)
    aircraft = files["seed_fighter/seed_fighter.xml"]
    assert _actuators(aircraft) == []            # the aircraft's surfaces are the export's actuator outputs
    exported = {a.findtext("output"): a for a in _actuators(files["seed_fighter/Systems/fcs_jsbsim.xml"])}
    assert set(exported) == {f"fcs/sas/{s}-pos-rad" for s in ("elevator", "aileron", "rudder")}
    assert {float(a.findtext("lag")) for a in exported.values()} == {20.0}
    # the export's engage switch sits between the SAS command and the actuator's demand
    system = ET.fromstring(files["seed_fighter/Systems/fcs_jsbsim.xml"])
    switches = {g.findtext("input"): g for g in system.iter("pure_gain") if g.findtext("gain") == "fcs/sas/engage"}
    assert set(switches) == {f"fcs/sas/{s}-cmd-rad" for s in ("elevator", "aileron", "rudder")}
    demand = {su.findtext("output"): [i.text for i in su.findall("input")] for su in system.iter("summer")}
    assert demand["fcs/sas/elevator-demand-rad"] == ["fcs/sas/elevator-pilot-rad",
                                                     switches["fcs/sas/elevator-cmd-rad"].findtext("output")]
    root = ET.fromstring(aircraft)
    wired = {g.findtext("input"): g.findtext("output") for g in root.iter("pure_gain")}
    for s in ("elevator", "aileron", "rudder"):
        assert wired[f"fcs/sas/{s}-pos-rad"] == f"fcs/{s}-pos-rad"
    # the pilot's command (and the test input) is the export's pilot input
    summers = {su.findtext("output"): [i.text for i in su.findall("input")] for su in root.iter("summer")}
    assert summers["fcs/sas/elevator-pilot-rad"] == ["fcs/elevator-pilot-rad", "fcs-design/elevator-input-rad"]


def test_pilot_flies_through_the_exported_actuator_with_the_sas_off(solved, tmp_path):
    """Open loop: the elevator follows 1 - e^{-20 t} (Tustin, one frame late: flight_control runs after the
    systems); closed loop the SAS adds its command through the same actuator."""
    problem, _, sas = solved
    write_all(tmp_path / "aircraft", aircraft_files(problem, sas))
    c = problem.conditions[0].condition
    maneuver = flight.Maneuver("elevator_step", "elevator", 0.0, ((1.0e9, math.radians(0.5)),), 0.3)
    dt = 1.0 / 1000.0
    positions = {}
    for engaged in (False, True):
        fdm = flight.open_fdm(tmp_path / "aircraft", "seed_fighter", dt, "ab3")
        flight.set_condition(fdm, flown_conditions(problem)[0], c, engaged)
        flight.trim(fdm)
        assert fdm["fcs/sas/engage"] == (1.0 if engaged else 0.0)
        h = flight.fly(fdm, maneuver, "C1", engaged)
        positions[engaged] = h.columns["elevator_rad"]
    t = dt * (np.arange(len(positions[False])) - 1.5)       # one frame late, half a frame of Tustin
    expect = math.radians(0.5) * np.where(t > 0.0, 1.0 - np.exp(-20.0 * np.clip(t, 0.0, None)), 0.0)
    np.testing.assert_allclose(positions[False][2:], expect[2:], atol=2e-3 * math.radians(0.5))
    assert np.max(np.abs(positions[True] - positions[False])) > 0.05 * math.radians(0.5)   # the pitch damper acts


def test_fits_separate_the_loop_roots_from_the_modes(solved):
    """Our own linear loop (actuators, washout), flown as JSBSim flies it and fitted as fly fits:
    the fitted modes are the predicted ones; fitting the short period alone is 13 % off."""
    from scipy.signal import lsim

    problem, outcome, _ = solved
    analysed, check = outcome.analysis.conditions[0], outcome.checks[0]
    closed = check.closed_loop
    predicted = campaign._predicted(closed)
    for name, signal in (("elevator_pulse", "q"), ("rudder_doublet", "beta")):
        maneuver = flight.MANEUVERS[name]
        model = closed.longitudinal if maneuver.surface == "elevator" else closed.lateral
        t = np.arange(0.0, maneuver.duration_s + 5e-4, 1e-3)
        u = np.zeros((len(t), len(model.inputs)))
        u[:, model.inputs.index(maneuver.surface)] = [maneuver.value(x) for x in t]
        _, y, _ = lsim((model.A, model.B, np.eye(len(model.states)), np.zeros((len(model.states), len(model.inputs)))),
                       u, t)
        key = "q_radps" if signal == "q" else "beta_rad"
        history = flight.TimeHistory("C1", name, True, 1e-3, t, {key: y[:, model.states.index(signal)]}, u[:, 0])
        mode = "short_period" if signal == "q" else "dutch_roll"
        fitted, _ = campaign._fit_history(history, maneuver, predicted, closed)[mode]
        assert fitted["damping_ratio"] == pytest.approx(predicted[mode]["damping_ratio"], rel=5e-3)
        assert fitted["natural_frequency_radps"] == pytest.approx(predicted[mode]["natural_frequency_radps"], rel=5e-3)
        if mode == "short_period":
            alone, _ = campaign._fit_history(history, maneuver, predicted)[mode]
            assert alone["damping_ratio"] < 0.9 * predicted[mode]["damping_ratio"]
    # the open loop as flown: the aileron actuator is seen in p, the (unused) washout nowhere
    open_flown = campaign.flown_loop(analysed, {g: 0.0 for g in check.gains}, problem.loop, problem.flying_qualities)
    roots = [r for r, _ in campaign.loop_roots(open_flown, "lateral", "aileron", "p")]
    assert roots == [pytest.approx(-20.0)]


# fly's figure per condition is made, not rasterised (conftest's unrendered_figures): its
# pixels are not read here; tests/test_fly.py's end-to-end test renders and reads one
def test_fly_full_loop_on_one_condition(tmp_path, capsys, unrendered_figures):
    """The command on seed_fighter_full's C1: the real loop flies as designed, and fly.json says what was flown."""
    data = yaml.safe_load(FULL.read_text())
    data["aircraft"] = str(SEED_AIRCRAFT)
    data["name"] = "full_one"
    data["conditions"] = data["conditions"][:1]
    path = tmp_path / "full_one.yaml"
    path.write_text(yaml.safe_dump(data))
    assert fly.main([str(path), "--out", str(tmp_path / "fly"), "--no-study"]) == 0
    record = json.loads((tmp_path / "fly" / "fly.json").read_text())
    loop = record["loop_flown"]
    assert not loop["ideal"] and loop["washout"] == {"yaw": {"time_constant_s": 1.0}}
    for s, limits in (("elevator", (25.0, 60.0)), ("aileron", (20.0, 80.0)), ("rudder", (30.0, 60.0))):
        r = loop["surfaces"][s]
        assert r["modelled_in"] == "fcs_jsbsim.xml" and r["bandwidth_radps"] == pytest.approx(20.0)
        assert (r["position_limit_deg"], r["rate_limit_degps"]) == pytest.approx(limits)
    [c1] = record["conditions"]
    graded = {(m["mode"], m["loop"]): m for m in c1["modes"] if m["tolerance"]}
    assert {("short_period", "open"), ("short_period", "closed"), ("dutch_roll", "open"), ("dutch_roll", "closed"),
            ("roll_subsidence", "open")} <= set(graded)
    assert c1["trim_ok"] and all(m["within"] for m in graded.values())
    # a stock jsbsim loads the full-loop aircraft, its SAS file and all
    script = textwrap.dedent(f"""
        import sys, jsbsim
        jsbsim.FGJSBBase().debug_lvl = 0
        fdm = jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        fdm.set_aircraft_path({str(tmp_path / "fly" / "aircraft")!r})
        assert fdm.load_model("seed_fighter")
        assert fdm["fcs/sas/engage"] == 0.0 or fdm["fcs/sas/engage"] == 1.0
        assert "fcs_design" not in sys.modules
        print("loaded")
    """)
    out = subprocess.run([sys.executable, "-I", "-c", script], capture_output=True, text=True, cwd="/", timeout=60)
    assert out.returncode == 0, out.stderr
    assert "loaded" in out.stdout and "already defined" not in out.stdout + out.stderr


def test_an_actuator_the_export_does_not_hold_is_the_aircrafts_own(solved, tmp_path):
    """No SAS file (or no gain on that axis): the aircraft's surfaces take the loop's actuators themselves."""
    import dataclasses

    from fcs_design.laws.closed_loop import Actuator
    from fcs_design.sim.aircraft_xml import surfaces_record

    problem = solved[0]
    root = ET.fromstring(aircraft_files(problem)["seed_fighter/seed_fighter.xml"])
    acts = {a.findtext("output"): a for a in root.iter("actuator")}
    assert set(acts) == {f"fcs/{s}-pos-rad" for s in ("elevator", "aileron", "rudder")}
    assert float(acts["fcs/aileron-pos-rad"].findtext("lag")) == pytest.approx(20.0)
    assert float(acts["fcs/aileron-pos-rad"].findtext("rate_limit")) == pytest.approx(math.radians(80.0))
    assert float(acts["fcs/aileron-pos-rad"].findtext("clipto/max")) == pytest.approx(math.radians(20.0))
    assert surfaces_record(problem)["aileron"]["modelled_in"] == "aircraft"
    # a second-order rudder actuator: a second_order_filter before the limits
    loop = dataclasses.replace(problem.loop, actuators=(Actuator("rudder", natural_frequency_radps=40.0,
                                                                damping_ratio=0.7),))
    second_order = dataclasses.replace(problem, loop=loop)
    files = aircraft_files(second_order)
    root = ET.fromstring(files["seed_fighter/seed_fighter.xml"])
    [second] = list(root.iter("second_order_filter"))
    assert [float(second.findtext(f"c{i}")) for i in range(1, 7)] == pytest.approx([0, 0, 1600, 1, 56, 1600])
    rudder = next(a for a in root.iter("actuator") if a.findtext("output") == "fcs/rudder-pos-rad")
    # the filter is bypassed while JSBSim trims (its steady gain is 1), then feeds the actuator
    bypass = next(s for s in root.iter("switch") if s.findtext("output") == rudder.findtext("input"))
    assert bypass.find("default").get("value") == second.findtext("input")
    assert bypass.find("test").get("value") == second.findtext("output")
    assert bypass.findtext("test").strip() == "fcs/sas/trimming EQ 0"
    assert [p.get("value") for p in root.iter("property") if p.text == "fcs/sas/trimming"] == ["0"]
    assert rudder.find("lag") is None
    # without the bypass JSBSim's full trim failed at C2 and C3 (the trim's rudder gradients saw the
    # filter's lag), and fly ended in a traceback
    write_all(tmp_path / "set", {f"aircraft/{k}": v for k, v in files.items()})
    flown, condition = flown_conditions(second_order)[1], second_order.conditions[1].condition
    fdm = flight.open_fdm(tmp_path / "set" / "aircraft", second_order.aircraft.name, campaign.DEFAULT_DT_S,
                          campaign.DEFAULT_INTEGRATOR)
    flight.set_condition(fdm, flown, condition, False)
    trimmed = flight.trim(fdm)
    assert abs(trimmed.alpha_rad) < campaign.TRIM_TOLERANCE_RAD and fdm["fcs/sas/trimming"] == 0.0
