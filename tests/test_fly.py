"""The generated JSBSim aircraft is our aircraft: its derivatives are our lookups,
it trims where our model trims, a short flight shows our open-loop short period,
and a stock jsbsim loads it without our package."""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from fcs_design.commands import cli, fly as fly_command
from fcs_design.io.outputs import write_all
from fcs_design.io.problem import load_problem
from fcs_design.qualities.analysis import analyze_problem
from fcs_design.sim.aircraft_xml import DERIVATIVE_TERMS, aircraft_files, flown_conditions
from fcs_design.sim.fit import fit_modes

from conftest import ROOT, SEED_PROBLEM

import jsbsim  # noqa: E402  (a test dependency: its absence fails the suite, never skips it)

SAS = """<?xml version="1.0"?>
<system name="test SAS">
  <channel name="SAS yaw">
    <pure_gain name="yaw damper">
      <input>velocities/r-aero-rad_sec</input>
      <gain>0.3</gain>
      <output>fcs/sas/rudder-cmd-rad</output>
    </pure_gain>
  </channel>
</system>
"""


@pytest.fixture(scope="module")
def seed():
    problem = load_problem(SEED_PROBLEM)
    return problem, analyze_problem(problem)


@pytest.fixture()
def aircraft_dir(tmp_path, seed):
    write_all(tmp_path / "aircraft", aircraft_files(seed[0], SAS))
    return tmp_path / "aircraft"


def _trimmed(aircraft_dir, seed, index, sas=False):
    from fcs_design.sim import flight

    problem = seed[0]
    flown = flown_conditions(problem)[index]
    fdm = flight.open_fdm(aircraft_dir, problem.aircraft.name, 1.0 / 500.0, "ab3")
    flight.set_condition(fdm, flown, problem.conditions[index].condition, sas)
    return fdm, flight.trim(fdm)


@pytest.mark.parametrize("index", [0, 2])     # C1 inside the tables, C3 extrapolated
def test_jsbsim_derivatives_are_our_lookups_and_it_trims_at_ours(aircraft_dir, seed, index):
    problem = seed[0]
    fdm, trim = _trimmed(aircraft_dir, seed, index)
    c = problem.conditions[index].condition
    # JSBSim's world at the condition is ours: Mach, q̄, speed
    assert trim.dynamic_pressure_pa == pytest.approx(c.dynamic_pressure_pa, rel=1e-6)
    assert trim.airspeed_mps == pytest.approx(c.airspeed_mps, rel=1e-6)
    # our trim: alpha 0, elevator 0 (the linear model's straight and level flight)
    assert abs(math.degrees(trim.alpha_rad)) < 0.01 and abs(math.degrees(trim.elevator_rad)) < 0.01
    h, mach = fdm["position/h-sl-meters"], fdm["velocities/mach"]
    assert h == pytest.approx(c.altitude_m, abs=0.01) and mach == pytest.approx(c.mach, abs=1e-6)
    checked = 0
    for table in (problem.aircraft.longitudinal_table, problem.aircraft.lateral_table):
        ours = table.lookup(h, mach, problem.extrapolation).values
        for name, value in ours.items():
            if name in DERIVATIVE_TERMS:
                assert fdm[f"aero/fcs-design/{name}"] == pytest.approx(value, rel=1e-9, abs=1e-12), name
                checked += 1
    assert checked >= 17
    cl = problem.aircraft.mass_kg * c.gravity_mps2 / (c.dynamic_pressure_pa * problem.aircraft.wing_area_m2)
    assert fdm["fcs-design/trim/CL"] == pytest.approx(cl, rel=1e-12)


def test_short_flight_shows_our_open_loop_short_period(aircraft_dir, seed):
    """A 1 deg elevator pulse at C1: the fitted short period is the linear model's."""
    from fcs_design.sim import flight

    fdm, _ = _trimmed(aircraft_dir, seed, 0)
    maneuver = flight.Maneuver("elevator_pulse", "elevator", 0.2, ((0.25, math.radians(1.0)),), 3.5)
    history = flight.fly(fdm, maneuver, "C1", False)
    sp = seed[1].conditions[0].open_loop.longitudinal_modes.short_period
    w = history.time_s >= maneuver.input_end_s
    ev = sp.eigenvalues[0]
    fit = fit_modes(history.time_s[w], history.columns["q_radps"][w], [(ev.real, abs(ev.imag))], polynomial_degree=2)
    assert fit.oscillatory[0].damping_ratio == pytest.approx(sp.damping_ratio, rel=0.01)
    assert fit.oscillatory[0].natural_frequency_radps == pytest.approx(sp.natural_frequency_radps, rel=0.01)
    # the pulse went through the elevator actuator at its commanded size
    assert history.columns["elevator_rad"].max() == pytest.approx(math.radians(1.0), rel=1e-9)


def test_sas_switch_drives_the_rudder(aircraft_dir, seed):
    from fcs_design.sim import flight

    for sas, expect in ((False, 0.0), (True, 0.3)):
        fdm, _ = _trimmed(aircraft_dir, seed, 0, sas=sas)
        maneuver = flight.Maneuver("rudder_doublet", "rudder", 0.0, ((0.2, math.radians(1.0)),), 0.4)
        h = flight.fly(fdm, maneuver, "C1", sas)
        # JSBSim runs the FCS before it integrates: the SAS sees the rate one step old
        np.testing.assert_allclose(h.columns["sas_rudder_rad"][1:], expect * h.columns["r_radps"][:-1], atol=1e-12)
        assert np.abs(h.columns["r_radps"]).max() > 1e-4


def test_stock_jsbsim_loads_the_aircraft_without_our_package(aircraft_dir):
    script = textwrap.dedent(f"""
        import sys, jsbsim
        jsbsim.FGJSBBase().debug_lvl = 0
        fdm = jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        fdm.set_aircraft_path({str(aircraft_dir)!r})
        assert fdm.load_model("seed_fighter")
        fdm["ic/h-sl-ft"] = 5000 / 0.3048
        fdm["ic/mach"] = 0.8
        fdm.run_ic()
        fdm["propulsion/set-running"] = -1
        fdm.do_trim(1)
        assert abs(fdm["aero/alpha-deg"]) < 0.2, fdm["aero/alpha-deg"]
        assert fdm["fcs-design/sas-engage"] == 1.0
        assert "fcs_design" not in sys.modules
        print("loaded", fdm["aero/alpha-deg"])
    """)
    out = subprocess.run([sys.executable, "-I", "-c", script], capture_output=True, text=True, cwd="/",
                         timeout=60)
    assert out.returncode == 0, out.stderr
    assert "loaded" in out.stdout


def test_fit_separates_two_modes_and_a_drift():
    t = np.linspace(0.0, 5.0, 2001)
    y = np.exp(-0.8 * t) * np.cos(3.1 * t) + 0.5 * np.exp(-4.0 * t) + 0.02 - 0.003 * t
    fit = fit_modes(t, y, [(-0.5, 2.8)], real=[-3.0], polynomial_degree=1)
    assert fit.oscillatory[0].real_1ps == pytest.approx(-0.8, rel=1e-6)
    assert fit.oscillatory[0].imag_radps == pytest.approx(3.1, rel=1e-6)
    assert fit.real[0] == pytest.approx(-4.0, rel=1e-6)


def test_fly_refuses_a_problem_without_tables(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.run(fly_command.main, [str(ROOT / "problems" / "b747_etkin.yaml"), "--out", str(tmp_path / "o")])
    assert exc.value.code == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "b747_etkin.yaml" in err[0] and "aircraft" in err[0]
    assert not (tmp_path / "o").exists()


def test_fly_command_end_to_end_on_one_condition(tmp_path, capsys):
    """The whole command: design, aircraft, trims, flights, fits, figures; the consistent model flies as designed."""
    import json

    import yaml

    from conftest import SEED_AIRCRAFT, SEED_PROBLEM
    from fcs_design.commands import fly

    data = yaml.safe_load(SEED_PROBLEM.read_text())
    data["aircraft"] = str(SEED_AIRCRAFT)
    data["name"] = "one"
    data["conditions"] = data["conditions"][:1]
    path = tmp_path / "one.yaml"
    path.write_text(yaml.safe_dump(data))
    assert fly.main([str(path), "--out", str(tmp_path / "fly")]) == 0
    record = json.loads((tmp_path / "fly" / "fly.json").read_text())
    [c1] = record["conditions"]
    assert c1["trim_ok"] and all(m["within"] for m in c1["modes"])
    dutch = {m["loop"]: m for m in c1["modes"] if m["mode"] == "dutch_roll"}
    assert set(dutch) == {"open", "closed"}
    assert (tmp_path / "fly" / "figures" / "fly_C1.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "fly" / "aircraft" / "seed_fighter" / "seed_fighter.xml").exists()   # named after the aircraft
    # the integration study (the only test flying it; about 60 % of this test's CPU): at fly's own
    # step (Adams-Bashforth 3 at 1000 Hz) every fitted mode is the 4000 Hz reference's to 0.5 %
    # (measured on 2026-12-20: 0.05 % at most), open and closed loop
    study = record["simulator"]["integration_study"]
    assert study["condition"] == "C1" and study["reference"]["rate_hz"] == 4000.0
    assert len(study["rows"]) == 2 * 3 * 2 * 2          # integrators x rates x loops x modes
    own = [r for r in study["rows"] if r["integrator"] == "ab3" and r["rate_hz"] == 1000.0]
    assert {(r["loop"], r["mode"]) for r in own} == {(loop, mode) for loop in ("open", "closed")
                                                     for mode in ("short_period", "dutch_roll")}
    assert all(abs(r["damping_error"]) < 5e-3 and abs(r["frequency_error"]) < 5e-3 for r in own)


# fly's figure per condition is made, not rasterised (conftest's unrendered_figures): its
# pixels are not read here; tests/test_fly.py's end-to-end test renders and reads one
def test_fly_flies_the_exported_washout_as_designed(tmp_path, capsys, unrendered_figures):
    """A yaw damper designed with a 1 s washout: JSBSim's Dutch roll damping is ours.

    JSBSim's filters take their coefficients from the step at load time: loaded at
    120 Hz and flown at 1 kHz the washout decays ten times too fast, and the augmented
    Dutch roll came out 41 % under-damped at C1. The step is set before the model now.
    """
    import json

    import yaml

    from conftest import SEED_AIRCRAFT, SEED_PROBLEM
    from fcs_design.commands import fly

    data = yaml.safe_load(SEED_PROBLEM.read_text())
    data["aircraft"] = str(SEED_AIRCRAFT)
    data["name"] = "washed"
    data["conditions"] = data["conditions"][:1]
    data["loop"] = {"washout": {"yaw": {"time_constant_s": 1.0}}}
    path = tmp_path / "washed.yaml"
    path.write_text(yaml.safe_dump(data))
    assert fly.main([str(path), "--out", str(tmp_path / "fly"), "--no-study"]) == 0
    [c1] = json.loads((tmp_path / "fly" / "fly.json").read_text())["conditions"]
    closed = next(m for m in c1["modes"] if m["mode"] == "dutch_roll" and m["loop"] == "closed")
    assert closed["within"]
    xml = (tmp_path / "fly" / "aircraft" / "seed_fighter" / "Systems" / "fcs_jsbsim.xml").read_text()
    assert "<washout_filter" in xml


def test_an_overdamped_short_period_is_fitted_as_its_two_real_roots():
    """A Level 1 short period may be overdamped (zeta up to 1.3, Category A): its pair is two real
    roots, fitted as such, with wn = sqrt(r1 r2) and zeta = -(r1 + r2)/(2 wn) (fly crashed on it,
    fitting an oscillation of zero frequency)."""
    from fcs_design.sim import campaign, flight

    r1, r2 = -2.0, -5.0
    wn, zeta = math.sqrt(r1 * r2), -(r1 + r2) / (2.0 * math.sqrt(r1 * r2))
    m = flight.MANEUVERS["elevator_pulse"]
    t = np.arange(0.0, m.duration_s, 0.01)
    after = np.maximum(t - m.input_end_s, 0.0)
    q = 0.02 * np.exp(r1 * after) - 0.05 * np.exp(r2 * after) + 1e-4 * after   # with a slow drift
    history = flight.TimeHistory("C1", m.name, True, 0.01, t, {"q_radps": q}, np.zeros_like(t))
    predicted = {"short_period": {"damping_ratio": zeta * 1.05, "natural_frequency_radps": wn * 0.95,
                                  "eigenvalue": complex(r1 * 0.9), "eigenvalues": (complex(r1 * 0.9), complex(r2 * 1.1))}}
    (fitted, rms), = campaign._fit_history(history, m, predicted).values()
    assert fitted["natural_frequency_radps"] == pytest.approx(wn, rel=1e-6)
    assert fitted["damping_ratio"] == pytest.approx(zeta, rel=1e-6) and zeta > 1.0
    assert rms < 1e-6
