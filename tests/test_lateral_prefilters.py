"""A roll and a yaw prefilter (pilot.roll.prefilter / pilot.yaw.prefilter, fixed {lead_s, lag_s}), issue 19:
through the same path as the pitch one: config, pilot paths, responses, gains.json/csv, fcs_jsbsim.xml."""

import json
import math

import numpy as np
import pytest
import yaml

from fcs_design.errors import InputError

from conftest import ROOT

COMBAT_FULL = ROOT / "problems" / "seed_fighter_combat_full.yaml"


def _load(edit):
    import fcs_design as fd

    data = yaml.safe_load(COMBAT_FULL.read_text())
    data["aircraft"] = str((ROOT / "problems" / data["aircraft"]).resolve())
    edit(data["pilot"])
    return fd.load_problem(data, base_dir=ROOT)


def test_fixed_roll_and_yaw_prefilters_are_read():
    def edit(p):
        p["roll"] = {"command": {"designed": False, "gain": 1.5}, "prefilter": {"lead_s": 0.2, "lag_s": 0.1}}
        p["yaw"] = {"prefilter": {"lead_s": 0.0, "lag_s": 0.3}}
    pilot = _load(edit).pilot
    assert pilot.prefilter("aileron") == (0.2, 0.1) and pilot.prefilter("rudder") == (0.0, 0.3)
    assert pilot.prefilter("elevator") == "designed"


@pytest.mark.parametrize("edit, field, words", [
    (lambda p: p.update(yaw={"prefilter": {"designed": True}}), "pilot.yaw.prefilter.designed",
     "only the pitch prefilter is designed"),
    (lambda p: p["roll"].update(prefilter={"lead_s": 0.2, "lag_s": 0.1}), "pilot.roll.prefilter",
     "no prefilter with a designed roll command gain"),
    (lambda p: p.update(yaw={"prefilter": {"lead_s": 0.2, "lag_s": 11.0}}), "pilot.yaw.prefilter.lag_s",
     "expected 0 < lag_s <= 10 s"),
    (lambda p: p.update(yaw={"prefilter": {"lead_s": -0.1, "lag_s": 0.2}}), "pilot.yaw.prefilter.lead_s",
     "expected 0 <= lead_s <= 10 s"),
])
def test_bad_lateral_prefilters_are_refused_in_one_line(edit, field, words):
    with pytest.raises(InputError) as e:
        _load(edit)
    text = str(e.value)
    assert field in text and words in text and "\n" not in text


def _schedule():
    from fcs_design.design.schedule import GainSchedule, ScheduledCondition
    from fcs_design.laws.command import PilotAxis, PilotSide

    kc = {"aileron": 1.5, "rudder": 1.0}
    pre = {"aileron": (0.2, 0.1), "rudder": (0.0, 0.3)}
    c1 = ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_p": 0.1, "K_r": 0.2}, kc, pre)
    pilot = PilotSide((PilotAxis("roll", "aileron", None, None, 1.5, False, (0.5, 4.0), (0.2, 0.1)),
                       PilotAxis("yaw", "rudder", None, None, 1.0, False, (0.5, 4.0), (0.0, 0.3))))
    return GainSchedule("lat", "fixed", ("K_p", "K_r"), (c1,), {"K_p": 0.1, "K_r": 0.2}, 24190.0, pilot=pilot)


def test_gains_json_and_csv_carry_the_roll_and_yaw_prefilters():
    from fcs_design.io.export import gains_csv, gains_json

    d = json.loads(gains_json(_schedule()))
    assert d["conditions"][0]["prefilters"] == {"aileron": {"lead_s": 0.2, "lag_s": 0.1},
                                                "rudder": {"lead_s": 0.0, "lag_s": 0.3}}
    head, row = gains_csv(_schedule()).splitlines()
    assert head.endswith("Tlead_aileron,Tlag_aileron,Tlead_rudder,Tlag_rudder") and row.endswith("0.2,0.1,0.0,0.3")


def test_jsbsim_computes_the_exported_roll_and_yaw_prefilters(tmp_path):
    """A step of the pilot's lateral stick and pedals through the exported prefilters: JSBSim's output is the
    Tustin discretisation of each (T_lead s + 1)/(T_lag s + 1), times the command gain."""
    import jsbsim
    from test_export import load_in_jsbsim
    from test_loop_elements_jsbsim import tustin_step

    from fcs_design.io.export import jsbsim_system
    from fcs_design.laws.elements import LeadLag

    fdm = load_in_jsbsim(jsbsim, tmp_path / "lat", jsbsim_system(_schedule()))
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = 16404.0, 0.8
    assert fdm.run_ic()
    fdm["fcs/sas/engage"] = 0.0
    seen = {"aileron": [], "rudder": []}
    fdm["fcs/sas/aileron-pilot-rad"] = 0.01
    fdm["fcs/sas/rudder-pilot-rad"] = 0.02
    for _ in range(60):
        assert fdm.run()
        for s in seen:
            seen[s].append(fdm[f"fcs/sas/{s}-command-rad"])
    dt = fdm.get_delta_t()
    np.testing.assert_allclose(seen["aileron"], 1.5 * tustin_step(LeadLag("pilot", 0.2, 0.1), dt, 60, 0.01),
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(seen["rudder"], tustin_step(LeadLag("pilot", 0.0, 0.3), dt, 60, 0.02),
                               rtol=0, atol=1e-9)


def test_a_rudder_prefilter_in_the_lateral_pilot_path_and_the_pedal_step():
    from fcs_design.io.problem import load_problem
    from fcs_design.laws.closed_loop import build
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.qualities.pilot_paths import pilot_paths
    from fcs_design.qualities.time_response import Manoeuvre, simulate

    problem = load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    analysis = analyze_problem(problem)
    c = analysis.conditions[0]
    gains = {"K_p": 0.1, "K_r": 0.3}
    plain = pilot_paths(c, gains, problem.loop)["lateral"]
    filtered = pilot_paths(c, gains, problem.loop, prefilters={"rudder": (0.0, 0.3)})["lateral"]
    w = np.array([0.5, 2.0, 8.0])
    ratio = filtered.response("beta", "rudder", w) / plain.response("beta", "rudder", w)
    np.testing.assert_allclose(ratio, 1.0 / (0.3j * w + 1.0), rtol=1e-9)
    np.testing.assert_allclose(filtered.response("beta", "aileron", w), plain.response("beta", "aileron", w), rtol=1e-9)
    # the pedal step flown (small: no limit) is the linear path's, prefilter and all
    loop = build(c.open_loop.lateral, tuple(gains), problem.loop.at(c.name))
    m = Manoeuvre("pedal", "lateral", "rudder", "step", math.radians(0.5), 0.0, 3.0)
    flown = simulate([loop], [gains], m, problem.loop, pilot_prefilters=[{"rudder": (0.0, 0.3)}])
    exact = filtered.step("rudder", math.radians(0.5), flown.time_s)[:, filtered.states.index("beta")]
    beta = flown.states["beta"][0]
    assert np.max(np.abs(beta - exact)) < 2e-4 * np.max(np.abs(beta))


def test_fly_fits_the_roll_prefilters_root_beside_the_roll_mode():
    """A roll-rate step response through (0.2 s + 1)/(0.1 s + 1) of a T_R = 0.37 s roll mode: the fit
    finds T_R only when the prefilter's root is fitted beside it (as fly now does)."""
    from types import SimpleNamespace

    from fcs_design.sim.campaign import _fit_history

    tau, lead, lag = 0.37, 0.2, 0.1
    t = np.arange(0.0, 3.0, 0.01)
    # p = L/(tau s + 1) * (lead s + 1)/(lag s + 1) for a unit step, by partial fractions
    a = (lead - tau) / (lag - tau)          # residue share of the roll root
    p = 1.0 - a * np.exp(-t / tau) - (1.0 - a) * np.exp(-t / lag)
    history = SimpleNamespace(time_s=t, columns={"p_radps": p})
    maneuver = SimpleNamespace(name="aileron_step", start_s=0.0)
    predicted = {"roll_subsidence": {"time_constant_s": tau}}
    with_root = _fit_history(history, maneuver, predicted, None, {"aileron": (lead, lag)})
    assert with_root["roll_subsidence"][0]["time_constant_s"] == pytest.approx(tau, rel=1e-3)
    without = _fit_history(history, maneuver, predicted, None)
    assert abs(without["roll_subsidence"][0]["time_constant_s"] / tau - 1.0) > 0.05
