"""The exports read back against the design they claim (issue 23's mutation run of io/export.py).

Each test builds a small schedule whose every number is known here and reads the exported
gains.json, gains.csv and fcs_jsbsim.xml back: the numbers, units, breakpoints, channel and
property names and signs each file states, and, for the JSBSim file, what JSBSim itself
computes from it in a few frames of its stock ball (no flight of an aircraft of ours).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import re
import xml.etree.ElementTree as ET
from types import SimpleNamespace

import numpy as np
import pytest

from fcs_design.io.export import (ENGAGE_PROPERTY, ExportAircraft, GainSchedule, ScheduledCondition, export_aircraft,
                                  export_files, gains_csv, gains_json, jsbsim_system, second_order_filter)
from fcs_design.laws.closed_loop import Actuator, LoopElements, SensorLag, Washout
from fcs_design.laws.command import PilotAxis, PilotSide

from test_export import load_in_jsbsim

PA_PER_PSF = 47.88025898            # written out: a wrong constant in the module fails
M_PER_FT = 0.3048
G1 = {"K_q": 0.2, "K_alpha": 0.1, "K_p": 0.05, "K_r": 0.3, "K_beta": -0.1}
G2 = {"K_q": 0.35, "K_alpha": 0.17, "K_p": 0.08, "K_r": 0.45, "K_beta": -0.16}
KC = {"C1": 1.2, "C2": 1.6}
PREFILTERS = {"C1": (0.2, 0.1), "C2": (0.3, 0.15)}         # (T_lead, T_lag) [s] of the aileron's
QBAR_PA = {"C1": 24190.0, "C2": 15940.0}


@pytest.fixture(scope="module")
def jsbsim():
    import jsbsim as module   # a test dependency: its absence fails the suite, never skips it
    return module


def _pilot(prefilter=(0.2, 0.1)):
    return PilotSide((PilotAxis("roll", "aileron", None, None, 1.0, True, (0.5, 4.0), prefilter),))


def full_schedule(kind="per_condition", aircraft=None, pilot=True, prefilters=True, loop=True):
    """Five laws, a pilot command path with a prefilter on the aileron and an aileron actuator."""
    conditions = (ScheduledCondition("C1", 5000.0, 0.8, QBAR_PA["C1"], dict(G1), {"aileron": KC["C1"]},
                                     {"aileron": PREFILTERS["C1"]} if prefilters else None),
                  ScheduledCondition("C2", 8000.0, 0.8, QBAR_PA["C2"], dict(G2), {"aileron": KC["C2"]},
                                     {"aileron": PREFILTERS["C2"]} if prefilters else None))
    coefficients = {}
    if kind == "fixed":
        conditions = tuple(dataclasses.replace(c, gains=dict(G1), command_gains={"aileron": KC["C1"]},
                                               prefilters={"aileron": PREFILTERS["C1"]} if prefilters else None)
                           for c in conditions)
        coefficients = dict(G1)
    act = Actuator("aileron", 20.0, position_limit_rad=math.radians(20.0), rate_limit_radps=math.radians(80.0))
    return GainSchedule("demo", kind, tuple(G1), conditions, coefficients, 20000.0,
                        loop=LoopElements(actuators=(act,)) if loop else None, aircraft=aircraft,
                        pilot=_pilot() if pilot else None)


JSBSIM_SOURCE = ExportAircraft("the source's signs", "installed by fly", stability_rates=True, trim_referenced=True,
                               engage_default=0.0)


def interp_qbar(state, values):
    """A per-condition gain as the file's table over aero/qbar-psf gives it (held beyond the ends)."""
    q = [QBAR_PA["C2"] / PA_PER_PSF, QBAR_PA["C1"] / PA_PER_PSF]
    return float(np.interp(state["aero/qbar-psf"], q, [values["C2"], values["C1"]]))


READ = ("aero/qbar-psf", "aero/alpha-rad", "aero/beta-rad", "velocities/p-aero-rad_sec",
        "velocities/q-aero-rad_sec", "velocities/r-aero-rad_sec")


def _start(fdm):
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = 20000.0, 0.8
    fdm["ic/alpha-deg"], fdm["ic/beta-deg"] = 3.0, 2.0
    fdm["ic/p-rad_sec"], fdm["ic/q-rad_sec"], fdm["ic/r-rad_sec"] = 0.2, 0.1, -0.15
    assert fdm.run_ic()


# ---------------------------------------------------------------------- the JSBSim file, computed by JSBSim

def test_jsbsim_computes_stability_axis_rates_and_angles_from_their_value_at_engagement(jsbsim, tmp_path):
    """A JSBSim source's export: p and r in stability axes (p cos α + r sin α, r cos α − p sin α);
    α and β fed back as their change since the SAS was engaged (declared disengaged: 0)."""
    fdm = load_in_jsbsim(jsbsim, tmp_path, jsbsim_system(full_schedule(aircraft=JSBSIM_SOURCE)))
    assert fdm[ENGAGE_PROPERTY] == 0.0
    _start(fdm)
    frames = []
    for k in range(8):
        if k == 3:
            fdm[ENGAGE_PROPERTY] = 1.0
        state = {p: fdm[p] for p in READ}
        assert fdm.run()
        frames.append(state)
        a, p, r = state["aero/alpha-rad"], state["velocities/p-aero-rad_sec"], state["velocities/r-aero-rad_sec"]
        p_s, r_s = p * math.cos(a) + r * math.sin(a), r * math.cos(a) - p * math.sin(a)
        assert fdm["fcs/sas/p-stability-rad_sec"] == pytest.approx(p_s, rel=1e-9)
        assert fdm["fcs/sas/r-stability-rad_sec"] == pytest.approx(r_s, rel=1e-9)
        k_of = {g: interp_qbar(state, {"C1": G1[g], "C2": G2[g]}) for g in G1}
        # disengaged the references track α and β (no change since engagement); engaged they hold
        # the last tracked values, those the FCS read in the frame before engagement
        alpha_ref = a if k < 3 else frames[2]["aero/alpha-rad"]
        beta_ref = state["aero/beta-rad"] if k < 3 else frames[2]["aero/beta-rad"]
        elevator = k_of["K_q"] * state["velocities/q-aero-rad_sec"] + k_of["K_alpha"] * (a - alpha_ref)
        rudder = k_of["K_r"] * r_s + k_of["K_beta"] * (state["aero/beta-rad"] - beta_ref)
        assert fdm["fcs/sas/elevator-cmd-rad"] == pytest.approx(elevator, rel=1e-6, abs=1e-12)
        assert fdm["fcs/sas/aileron-cmd-rad"] == pytest.approx(k_of["K_p"] * p_s, rel=1e-6)
        assert fdm["fcs/sas/rudder-cmd-rad"] == pytest.approx(rudder, rel=1e-6)
    # engaged, α moved: the α law sees the change since engagement, not zero and not α itself
    moved = frames[-1]["aero/alpha-rad"] - frames[2]["aero/alpha-rad"]
    assert abs(moved) > 1e-6 and abs(moved) < 0.1 * abs(frames[-1]["aero/alpha-rad"])


def test_the_generated_aircrafts_export_is_engaged_from_the_start_and_reads_body_rates(jsbsim, tmp_path):
    """An aircraft generated from tables (trims at α = β = 0): engaged from the start, references 0,
    so α and β are fed back absolutely; rates are JSBSim's own (its body axes are the design's)."""
    tables = ExportAircraft("the tables' signs", None, stability_rates=False, trim_referenced=True, engage_default=1.0)
    xml = jsbsim_system(full_schedule(aircraft=tables))
    assert "fcs/sas/p-stability-rad_sec" not in xml
    fdm = load_in_jsbsim(jsbsim, tmp_path, xml)
    assert fdm[ENGAGE_PROPERTY] == 1.0
    _start(fdm)
    for _ in range(3):
        state = {p: fdm[p] for p in READ}
        assert fdm.run()
        k_of = {g: interp_qbar(state, {"C1": G1[g], "C2": G2[g]}) for g in G1}
        assert fdm["fcs/sas/alpha-reference-rad"] == 0.0 and fdm["fcs/sas/beta-reference-rad"] == 0.0
        elevator = k_of["K_q"] * state["velocities/q-aero-rad_sec"] + k_of["K_alpha"] * state["aero/alpha-rad"]
        rudder = k_of["K_r"] * state["velocities/r-aero-rad_sec"] + k_of["K_beta"] * state["aero/beta-rad"]
        assert fdm["fcs/sas/elevator-cmd-rad"] == pytest.approx(elevator, rel=1e-6)
        assert fdm["fcs/sas/aileron-cmd-rad"] == pytest.approx(k_of["K_p"] * state["velocities/p-aero-rad_sec"],
                                                               rel=1e-6)
        assert fdm["fcs/sas/rudder-cmd-rad"] == pytest.approx(rudder, rel=1e-6)


def test_jsbsim_schedules_the_prefilter_and_the_command_gain_and_sums_the_engaged_sas(jsbsim, tmp_path):
    """The pilot's stick through (T_lead s + 1)/(T_lag s + 1) (time constants scheduled over q̄ like
    the gains), times K_c, plus the engaged SAS command, into the actuator ωa/(s + ωa)."""
    fdm = load_in_jsbsim(jsbsim, tmp_path, jsbsim_system(full_schedule()))
    _start(fdm)
    dt = fdm.get_delta_t()
    assert fdm["fcs/sas/trimming"] == 0.0 and fdm[ENGAGE_PROPERTY] == 1.0
    fdm["fcs/sas/aileron-pilot-rad"] = u = 0.01
    state = {p: fdm[p] for p in READ}
    assert fdm.run()
    lead = interp_qbar(state, {n: PREFILTERS[n][0] for n in PREFILTERS})
    lag = interp_qbar(state, {n: PREFILTERS[n][1] for n in PREFILTERS})
    kc = interp_qbar(state, KC)
    assert fdm["fcs/sas/aileron-prefilter-lead-s"] == pytest.approx(lead, rel=1e-9)
    assert fdm["fcs/sas/aileron-prefilter-lag-s"] == pytest.approx(lag, rel=1e-9)
    # Tustin's first sample of a step from rest: (2 T_lead + dt)/(2 T_lag + dt) u
    filtered = (2.0 * lead + dt) / (2.0 * lag + dt) * u
    assert fdm["fcs/sas/aileron-prefiltered-rad"] == pytest.approx(filtered, rel=1e-6)
    assert fdm["fcs/sas/aileron-command-rad"] == pytest.approx(kc * filtered, rel=1e-6)
    sas = interp_qbar(state, {"C1": G1["K_p"], "C2": G2["K_p"]}) * state["velocities/p-aero-rad_sec"]
    assert fdm["fcs/sas/aileron-cmd-rad"] == pytest.approx(sas, rel=1e-6)
    assert fdm["fcs/sas/aileron-engaged-rad"] == pytest.approx(sas, rel=1e-9)
    assert fdm["fcs/sas/aileron-demand-rad"] == pytest.approx(kc * filtered + sas, rel=1e-6)
    # disengaged, the pilot alone; trimming, the prefilter bypassed (its gain at zero frequency is 1)
    fdm[ENGAGE_PROPERTY] = 0.0
    fdm["fcs/sas/trimming"] = 1.0
    state = {p: fdm[p] for p in READ}
    assert fdm.run()
    assert fdm["fcs/sas/aileron-prefiltered-rad"] == u
    assert fdm["fcs/sas/aileron-engaged-rad"] == 0.0
    assert fdm["fcs/sas/aileron-demand-rad"] == pytest.approx(interp_qbar(state, KC) * u, rel=1e-6)


def test_a_fixed_schedules_prefilter_and_command_gain_are_the_declared_constants(jsbsim, tmp_path):
    fdm = load_in_jsbsim(jsbsim, tmp_path, jsbsim_system(full_schedule("fixed")))
    _start(fdm)
    dt = fdm.get_delta_t()
    assert fdm["fcs/sas/aileron-prefilter-lead-s"] == PREFILTERS["C1"][0]
    assert fdm["fcs/sas/aileron-prefilter-lag-s"] == PREFILTERS["C1"][1]
    fdm[ENGAGE_PROPERTY] = 0.0
    fdm["fcs/sas/aileron-pilot-rad"] = u = 0.02
    assert fdm.run()
    filtered = (2.0 * PREFILTERS["C1"][0] + dt) / (2.0 * PREFILTERS["C1"][1] + dt) * u
    assert fdm["fcs/sas/aileron-command-rad"] == pytest.approx(KC["C1"] * filtered, rel=1e-9)
    assert fdm["fcs/sas/aileron-demand-rad"] == pytest.approx(KC["C1"] * filtered, rel=1e-9)


def test_without_a_prefilter_the_command_gain_reads_the_stick_itself(jsbsim, tmp_path):
    xml = jsbsim_system(full_schedule(prefilters=False))
    assert "prefilter" not in xml and "fcs/sas/unit" not in xml and "fcs/sas/trimming" not in xml
    fdm = load_in_jsbsim(jsbsim, tmp_path, xml)
    _start(fdm)
    fdm[ENGAGE_PROPERTY] = 0.0
    fdm["fcs/sas/aileron-pilot-rad"] = u = 0.01
    state = {p: fdm[p] for p in READ}
    assert fdm.run()
    assert fdm["fcs/sas/aileron-command-rad"] == pytest.approx(interp_qbar(state, KC) * u, rel=1e-6)


def test_a_pilot_path_without_an_actuator_declares_the_stick_and_writes_the_command(jsbsim, tmp_path):
    """No loop elements: no actuator component, but the command path is still computed from the
    declared stick property (the aircraft's FCS writes it and adds the command)."""
    xml = jsbsim_system(full_schedule("fixed", loop=False, prefilters=False))
    root = ET.fromstring(xml)
    assert root.find(".//actuator") is None
    assert [p.text for p in root.findall("property")].count("fcs/sas/aileron-pilot-rad") == 1
    fdm = load_in_jsbsim(jsbsim, tmp_path, xml)
    _start(fdm)
    fdm["fcs/sas/aileron-pilot-rad"] = 0.01
    assert fdm.run()
    assert fdm["fcs/sas/aileron-command-rad"] == pytest.approx(KC["C1"] * 0.01, rel=1e-12)


# ---------------------------------------------------------------------- what the problem's aircraft says

def _model(states, inputs, B):
    return SimpleNamespace(states=states, inputs=inputs, B=np.array(B, dtype=float))


def _analysis(lon, lat, source=None, aircraft_name="toy"):
    first = SimpleNamespace(name="C7", open_loop=SimpleNamespace(longitudinal=lon, lateral=lat))
    problem = SimpleNamespace(name="problem_name", aircraft=SimpleNamespace(name=aircraft_name), source=source)
    return SimpleNamespace(problem=problem, conditions=[first, SimpleNamespace(name="C8")])


LON = _model(("u", "w", "q", "theta"), ("elevator",), [[0.1], [-2.0], [-22.694], [0.0]])
LAT = _model(("beta", "p", "r", "phi"), ("aileron", "rudder"), [[0.0, 0.01], [-57.94, 3.1], [1.25, -3.9624], [0, 0]])


def test_the_sign_convention_states_each_surfaces_moment_from_the_first_conditions_model():
    a = export_aircraft(_analysis(LON, LAT))
    assert a.sign_convention == (
        "Surface deflections are positive in toy's own model sense (its tables', or its state-space B's). "
        "At C7 its models give pitch acceleration per rad of elevator -22.69 1/s^2, roll acceleration per rad "
        "of aileron -57.94 1/s^2, yaw acceleration per rad of rudder -3.962 1/s^2: a rate damper's gain has "
        "the sign that opposes its surface's moment. Each law's output is added to the pilot's surface command.")
    assert a.installation is None and not a.stability_rates and a.trim_referenced and a.engage_default == 1.0
    # an axis not modelled, or a surface its model does not have, is left out; a positive moment has its +
    lat = _model(("beta", "p", "r", "phi"), ("rudder",), [[0.0], [0.5], [4.5], [0]])
    text = export_aircraft(_analysis(None, lat)).sign_convention
    assert "At C7 its models give yaw acceleration per rad of rudder +4.5 1/s^2: a rate" in text
    assert "pitch" not in text and "roll" not in text
    # a problem without an aircraft file (user matrices) is named by the problem
    bare = _analysis(LON, None)
    bare.problem.aircraft = None
    assert export_aircraft(bare).sign_convention.startswith("Surface deflections are positive in problem_name's ")


def test_a_jsbsim_source_reads_stability_rates_engages_in_trim_and_names_its_surfaces():
    source = SimpleNamespace(source=SimpleNamespace(name="a4"), signs={"fcs/elevator-pos-rad": 1.0,
                                                                       "fcs/left-aileron-pos-rad": -1.0,
                                                                       "fcs/right-aileron-pos-rad": 1.0},
                             surfaces={"elevator": ["fcs/elevator-pos-rad"],
                                       "aileron": ["fcs/left-aileron-pos-rad", "fcs/right-aileron-pos-rad"]})
    a = export_aircraft(_analysis(LON, LAT, source))
    assert a.stability_rates and a.trim_referenced and a.engage_default == 0.0
    assert a.sign_convention.startswith(
        "Surface deflections are radians at the surfaces a4's aerodynamics reads, after its own gearing, positive "
        "as its pilot's positive command moves them (elevator: fcs/elevator-pos-rad (+); aileron: "
        "fcs/left-aileron-pos-rad (-), fcs/right-aileron-pos-rad (+)). At C7 its models give pitch acceleration")
    assert a.installation == (
        "fcs-design fly installs this file in a copy of a4: each command is added at the surface positions its "
        "aerodynamics reads (fcs-design/surface/...), faded in over 1 s by fcs-design/sas-engage; installed "
        "elsewhere, add them there the same way.")


# ---------------------------------------------------------------------- a dynamic compensator

from fcs_design.laws.elements.state_space import StateSpace, matrices_tuple  # noqa: E402

# lateral, order 2, reads K_p's and K_r's signals and the pilot's aileron command, commands both surfaces;
# some entries equal at both conditions (a constant), some different (a table over q̄), some zero (left out)
COMP = {
    "C1": (np.array([[-2.0, 0.5], [0.0, -3.0]]), np.array([[1.0, 0.0], [0.2, -0.4]]),
           np.array([[0.7, 0.0], [0.1, 0.3]]), np.array([[0.05, 0.0], [0.0, 0.02]]),
           np.array([[0.3], [0.0]]), np.array([[0.01], [0.0]])),
    "C2": (np.array([[-2.0, 0.8], [0.0, -4.0]]), np.array([[1.0, 0.0], [0.25, -0.4]]),
           np.array([[0.9, 0.0], [0.1, 0.35]]), np.array([[0.05, 0.0], [0.0, 0.03]]),
           np.array([[0.3], [0.0]]), np.array([[0.02], [0.0]])),
}
COMP_GAINS = {"K_p": 0.05, "K_r": 0.3}


def compensator(pilot=("aileron",), matrices=COMP, names=("C1", "C2")):
    points = tuple((n, *(matrices_tuple(M) for M in (matrices[n][:6] if pilot else matrices[n][:4])))
                   for n in names)
    return StateSpace("lateral", ("K_p", "K_r"), ("aileron", "rudder"), points, tuple(pilot))


def compensated_schedule(pilot=("aileron",), element=None, command_path=True):
    conditions = tuple(ScheduledCondition(n, h, 0.8, QBAR_PA[n], dict(COMP_GAINS), {"aileron": KC[n]})
                       for n, h in (("C1", 5000.0), ("C2", 8000.0)))
    side = PilotSide((PilotAxis("roll", "aileron", None, None, 1.0, True),)) if command_path else None
    return GainSchedule("lqg_demo", "per_condition", ("K_p", "K_r"), conditions, {}, 20000.0,
                        loop=LoopElements(compensators=(element or compensator(pilot),)), pilot=side)


def test_gains_json_holds_each_conditions_compensator_matrices_and_its_form():
    d = json.loads(gains_json(compensated_schedule()))
    for row in d["conditions"]:
        (rec,) = row["compensators"]
        A, B, C, D, Bp, Dp = COMP[row["name"]]
        assert (rec["axis"], rec["inputs"], rec["outputs"], rec["pilot_inputs"], rec["order"]) == \
            ("lateral", ["K_p", "K_r"], ["aileron", "rudder"], ["aileron"], 2)
        for key, M in (("A", A), ("B", B), ("C", C), ("D", D), ("B_pilot", Bp), ("D_pilot", Dp)):
            np.testing.assert_array_equal(np.array(rec[key]), M)
        assert rec["form"] == (
            "x' = A x + B y + B_pilot d, u = C x + D y + D_pilot d (y: the input laws' measured signals, d: the "
            "pilot's commands on pilot_inputs after their command gains, u: added to the outputs' surface "
            "commands; rad, rad/s)")
    plain = json.loads(gains_json(compensated_schedule(pilot=())))["conditions"][1]["compensators"][0]
    assert "pilot_inputs" not in plain and "B_pilot" not in plain
    np.testing.assert_array_equal(np.array(plain["A"]), COMP["C2"][0])
    assert plain["form"] == ("x' = A x + B y, u = C x + D y (y: the input laws' measured signals, u: added to "
                             "the outputs' surface commands; rad, rad/s)")


def test_gains_csv_has_one_column_per_compensator_entry_named_by_matrix_row_and_column():
    rows = list(csv.DictReader(io.StringIO(gains_csv(compensated_schedule()))))
    header = list(rows[0])
    expected = [f"compensator_lat_{letter}{i + 1}{j + 1}" for letter, (r, c) in
                (("A", (2, 2)), ("B", (2, 2)), ("C", (2, 2)), ("D", (2, 2)), ("Bp", (2, 1)), ("Dp", (2, 1)))
                for i in range(r) for j in range(c)]
    assert header == ["name", "altitude_m", "mach", "dynamic_pressure_pa", "K_r", "K_p", "Kc_aileron"] + expected
    for row in rows:
        for k, letter in enumerate(("A", "B", "C", "D", "Bp", "Dp")):
            M = COMP[row["name"]][k]
            for i in range(M.shape[0]):
                for j in range(M.shape[1]):
                    assert float(row[f"compensator_lat_{letter}{i + 1}{j + 1}"]) == M[i, j]
    # without the pilot's inputs no Bp, Dp columns; a longitudinal one is tagged lon
    plain = gains_csv(compensated_schedule(pilot=())).splitlines()[0]
    assert plain.endswith(",compensator_lat_D21,compensator_lat_D22") and "Bp" not in plain
    lon = StateSpace("longitudinal", ("K_q",), ("elevator",), (("C1", ((-1.0,),), ((2.0,),), ((3.0,),), ((0.5,),)),))
    s = GainSchedule("lon", "fixed", ("K_q",), (ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_q": 0.1}),),
                     {"K_q": 0.1}, 24190.0, loop=LoopElements(compensators=(lon,)))
    head, row = gains_csv(s).splitlines()
    assert head.endswith(",K_q,compensator_lon_A11,compensator_lon_B11,compensator_lon_C11,compensator_lon_D11")
    assert row.endswith(",0.1,-1.0,2.0,3.0,0.5")


def _law_signals(state):
    return np.array([state["velocities/p-aero-rad_sec"], state["velocities/r-aero-rad_sec"]])


COMP_READ = READ + ("fcs/sas/compensator-lat-x1", "fcs/sas/compensator-lat-x2", "fcs/sas/aileron-compensator-rad",
                    "fcs/sas/rudder-compensator-rad")


def _scheduled(state, k):
    """Matrix k of the compensator as the file schedules it over q̄ (each entry linear between the two)."""
    q = state["aero/qbar-psf"]
    lo, hi = QBAR_PA["C2"] / PA_PER_PSF, QBAR_PA["C1"] / PA_PER_PSF
    t = min(max((q - lo) / (hi - lo), 0.0), 1.0)
    return COMP["C2"][k] + t * (COMP["C1"][k] - COMP["C2"][k])


def test_jsbsim_computes_the_compensator_told_the_pilots_command(jsbsim, tmp_path):
    """ẋ = A x + B y + Bp d, u = C x + D y + Dp d, every entry scheduled over q̄ (a constant where
    equal at both conditions), d the pilot's command after its command gain; u reaches the laws'
    summers one frame later (the compensator's channel runs after theirs)."""
    fdm = load_in_jsbsim(jsbsim, tmp_path, jsbsim_system(compensated_schedule()))
    _start(fdm)
    fdm[ENGAGE_PROPERTY] = 1.0
    fdm["fcs/sas/aileron-pilot-rad"] = 0.02
    before = {p: fdm[p] for p in COMP_READ}
    for _ in range(4):
        assert fdm.run()
        after = {p: fdm[p] for p in COMP_READ}
        y = _law_signals(before)
        d = np.array([interp_qbar(before, KC) * 0.02])
        assert fdm["fcs/sas/aileron-command-rad"] == pytest.approx(d[0], rel=1e-9)
        x_old = np.array([before["fcs/sas/compensator-lat-x1"], before["fcs/sas/compensator-lat-x2"]])
        x_new = np.array([after["fcs/sas/compensator-lat-x1"], after["fcs/sas/compensator-lat-x2"]])
        A, B, C, D, Bp, Dp = (_scheduled(before, k) for k in range(6))
        rate = A @ x_old + B @ y + Bp @ d
        got_rate = [fdm["fcs/sas/compensator-lat-x1-rate"], fdm["fcs/sas/compensator-lat-x2-rate"]]
        np.testing.assert_allclose(got_rate, rate, rtol=1e-6, atol=1e-12)
        u = C @ x_new + D @ y + Dp @ d
        np.testing.assert_allclose([after["fcs/sas/aileron-compensator-rad"], after["fcs/sas/rudder-compensator-rad"]],
                                   u, rtol=1e-6, atol=1e-12)
        # the laws' summers: K y plus the compensator's output of the frame before
        k = np.array([COMP_GAINS["K_p"], COMP_GAINS["K_r"]])
        np.testing.assert_allclose([fdm["fcs/sas/aileron-cmd-rad"], fdm["fcs/sas/rudder-cmd-rad"]],
                                   k * y + [before["fcs/sas/aileron-compensator-rad"],
                                            before["fcs/sas/rudder-compensator-rad"]], rtol=1e-6, atol=1e-12)
        before = after
    assert abs(before["fcs/sas/compensator-lat-x1"]) > 1e-6      # the states moved: x was tested, not only 0


def test_a_compensator_without_a_command_path_reads_the_declared_stick(jsbsim, tmp_path):
    xml = jsbsim_system(compensated_schedule(command_path=False))
    root = ET.fromstring(xml)
    assert [p.text for p in root.findall("property")] == ["fcs/sas/aileron-pilot-rad"]
    assert ("<!-- lateral dynamic compensator of order 2: reads K_p, K_r's signals and the pilot's aileron commands, "
            "commands aileron, rudder: x' = A x + B y, u = C x + D y, realised per state by a summer of gained "
            "signals feeding an integrator (JSBSim has no state-space component). -->") in xml
    assert "The pilot's commands (aileron: fcs/sas/aileron-pilot-rad) feed its states" in xml
    fdm = load_in_jsbsim(jsbsim, tmp_path, xml)
    _start(fdm)
    fdm["fcs/sas/aileron-pilot-rad"] = 0.02          # the stick itself: no command gain on this path
    before = {p: fdm[p] for p in COMP_READ}
    assert fdm.run()
    A, B, Bp = (_scheduled(before, k) for k in (0, 1, 4))
    x = np.array([before["fcs/sas/compensator-lat-x1"], before["fcs/sas/compensator-lat-x2"]])
    rate = A @ x + B @ _law_signals(before) + Bp @ [0.02]
    np.testing.assert_allclose([fdm["fcs/sas/compensator-lat-x1-rate"], fdm["fcs/sas/compensator-lat-x2-rate"]],
                               rate, rtol=1e-6, atol=1e-12)


def test_a_compensator_entry_equal_at_every_condition_is_a_constant_and_different_ones_a_qbar_table():
    root = ET.fromstring(jsbsim_system(compensated_schedule()))
    channel = next(c for c in root.iter("channel") if c.get("name") == "SAS lateral compensator")
    by_name = {c.get("name"): c for c in channel}
    constant = by_name["SAS lateral compensator x1 rate x1"]            # A11 = -2 at both
    assert constant.tag == "pure_gain" and float(constant.findtext("gain")) == -2.0
    assert constant.findtext("input") == "fcs/sas/compensator-lat-x1"
    table = by_name["SAS lateral compensator x1 rate x2"]               # A12 = 0.5 at C1, 0.8 at C2
    assert table.tag == "scheduled_gain" and table.findtext("table/independentVar") == "aero/qbar-psf"
    data = np.array(table.findtext("table/tableData").split(), dtype=float).reshape(-1, 2)
    np.testing.assert_allclose(data, [[QBAR_PA["C2"] / PA_PER_PSF, 0.8], [QBAR_PA["C1"] / PA_PER_PSF, 0.5]],
                               rtol=1e-15)
    assert "SAS lateral compensator x2 rate x1" not in by_name             # A21 = 0 at both: left out
    assert table.findtext("output") == "fcs/sas/compensator-lat-x1-rate-x2"


def test_a_compensator_that_cannot_be_scheduled_over_qbar_is_refused():
    twin = {"C1": COMP["C1"], "C2": tuple(M + 0.01 for M in COMP["C1"])}
    s = compensated_schedule(element=compensator(matrices=twin))
    same_q = dataclasses.replace(s, conditions=tuple(dataclasses.replace(c, dynamic_pressure_pa=QBAR_PA["C1"],
                                                                         gains=dict(COMP_GAINS))
                                                     for c in s.conditions), interpolation="altitude_mach")
    with pytest.raises(ValueError, match="^a dynamic compensator is scheduled over aero/qbar-psf only: two "
                                         "conditions share a dynamic pressure with different matrices$"):
        jsbsim_system(same_q)
    other = compensated_schedule(element=compensator(names=("C1",)))
    with pytest.raises(ValueError, match=re.escape("the lateral compensator's conditions ['C1'] are not "
                                                   "the schedule's")):
        jsbsim_system(other)


# ---------------------------------------------------------------------- gains.json's command path and loop

def test_gains_json_states_the_command_path_with_its_properties_pilot_and_prefilter():
    d = json.loads(gains_json(full_schedule()))
    assert d["command_path"] == {
        "law": "surface command = K_c * pilot's command + the feedback laws' sum, into the actuator",
        "units": "K_c rad of surface command per rad of pilot's command (full stick = full_deflection_deg)",
        "jsbsim": {"aileron": {"input": "fcs/sas/aileron-pilot-rad", "output": "fcs/sas/aileron-command-rad"}},
        "pilot": {"roll": {"surface": "aileron", "full_deflection_deg": None, "stick_force_gradient_n_per_deg": None,
                           "command": {"designed": True, "gain": 1.0, "gain_limits": [0.5, 4.0]},
                           "prefilter": {"lead_s": 0.2, "lag_s": 0.1}}},
        "prefilter": "the pilot's command through (lead_s s + 1)/(lag_s s + 1) before K_c, per condition (JSBSim: "
                     "a lead_lag_filter whose coefficients are the scheduled time constants)"}
    for row, name in zip(d["conditions"], ("C1", "C2")):
        assert row["command_gains"] == {"aileron": KC[name]}
        assert row["prefilters"] == {"aileron": {"lead_s": PREFILTERS[name][0], "lag_s": PREFILTERS[name][1]}}
    # a prefilter at some conditions only is no prefilter of the path; without prefilters no such text
    s = full_schedule()
    partial = dataclasses.replace(s, conditions=(s.conditions[0], dataclasses.replace(s.conditions[1], prefilters={})))
    d = json.loads(gains_json(partial))
    assert "prefilter" not in d["command_path"] and all("prefilters" not in r for r in d["conditions"])


def test_a_condition_without_its_own_command_gain_takes_the_pilot_sides_fixed_one():
    s = full_schedule(prefilters=False)
    side = PilotSide((PilotAxis("roll", "aileron", None, None, 2.5, False),))
    s = dataclasses.replace(s, pilot=side, conditions=(dataclasses.replace(s.conditions[0], command_gains=None),
                                                       s.conditions[1]))
    assert [r["command_gains"] for r in json.loads(gains_json(s))["conditions"]] == [{"aileron": 2.5},
                                                                                     {"aileron": KC["C2"]}]
    assert [float(r["Kc_aileron"]) for r in csv.DictReader(io.StringIO(gains_csv(s)))] == [2.5, KC["C2"]]


@pytest.mark.parametrize("field, change", [
    ("C2.command_gains.aileron", dict(command_gains={"aileron": float("inf")})),
    ("C2.prefilters.aileron", dict(prefilters={"aileron": (float("nan"), 0.1)})),
    ("C2.prefilters.aileron", dict(prefilters={"aileron": (0.2, float("nan"))})),
])
def test_a_non_finite_command_gain_or_prefilter_is_refused_naming_its_condition(field, change):
    s = full_schedule()
    bad = dataclasses.replace(s, conditions=(s.conditions[0], dataclasses.replace(s.conditions[1], **change)))
    with pytest.raises(ValueError, match=f"^{re.escape(field)}: expected a finite number, got (inf|nan)$"):
        gains_json(bad)


def test_gains_json_records_the_yaw_washout_by_name_and_filters_only_where_there_are_some():
    from fcs_design.laws.elements import LeadLag

    loop = LoopElements(washouts=(Washout("r", 1.5), Washout("p", 4.0)), sensor_lags=(SensorLag("q", 0.05),),
                        delay_s=0.02, pade_order=2)
    s = dataclasses.replace(full_schedule(pilot=False, prefilters=False), loop=loop)
    row = json.loads(gains_json(s))["conditions"][0]
    assert row["washout_time_constant_s"] == 1.5
    assert row["washout"] == {"yaw": {"time_constant_s": 1.5}, "roll": {"time_constant_s": 4.0}}
    assert (row["delay_s"], row["pade_order"], row["sensors"]) == (0.02, 2, {"q": {"lag_s": 0.05}})
    assert "filters" not in row and "command_gains" not in row and "compensators" not in row
    roll_only = dataclasses.replace(s, loop=LoopElements(washouts=(Washout("p", 4.0),),
                                                         filters=(LeadLag("q", 0.3, 0.1, law="K_q"),)))
    row = json.loads(gains_json(roll_only))["conditions"][1]
    assert row["washout_time_constant_s"] is None and row["washout"] == {"roll": {"time_constant_s": 4.0}}
    assert row["filters"] == [LeadLag("q", 0.3, 0.1, law="K_q").record()]


# ---------------------------------------------------------------------- what the JSBSim file says of itself

def comments(xml):
    return [c.strip() for c in re.findall(r"<!--(.*?)-->", xml, flags=re.S)]


def _psf(pa):
    return f"{pa:.6g} Pa = {pa / PA_PER_PSF:.6g} psf"


GENERIC = [
    "Surface deflections are positive in the aircraft aerodynamic tables' own sense (a positive elevator, aileron or "
    "rudder deflection produces Cm_de*de, Cl_da*da, Cn_dr*dr with the tables' signs; for the seed fighter Cm_de, "
    "Cl_da and Cn_dr are all negative). Each law's output is added to the pilot's surface command.",
    "Units: commands written in rad to fcs/sas/elevator-cmd-rad, fcs/sas/aileron-cmd-rad, fcs/sas/rudder-cmd-rad; "
    "rates read in rad/s, angles in rad. These outputs drive no surface by themselves: add them to the aircraft's "
    "surface commands (converting to its sign convention and to normalised units if its FCS works in -1..1)."]
LAWS_THREE = ("Laws, added to the pilot's command: elevator += K_q * q [rad per rad/s]; aileron += K_p * p "
              "[rad per rad/s]; rudder += K_r * r [rad per rad/s].")
LAWS_FIVE = ("Laws, added to the pilot's command: elevator += K_q * q [rad per rad/s]; elevator += K_alpha * alpha "
             "[rad/rad]; aileron += K_p * p [rad per rad/s]; rudder += K_r * r [rad per rad/s]; rudder += K_beta * "
             "beta [rad/rad].")


def _three(kind, conditions, coefficients=None, qref=20000.0):
    return GainSchedule("toy", kind, ("K_q", "K_p", "K_r"),
                        tuple(ScheduledCondition(n, h, m, q, dict(g)) for n, h, m, q, g in conditions),
                        coefficients or {}, qref)


def test_the_qbar_tables_comments_give_each_conditions_breakpoint_in_pa_and_psf():
    g = {"K_q": 0.2, "K_p": 0.05, "K_r": 0.3}
    s = _three("per_condition", [("low", 9000.0, 0.8, 12345.6, g), ("high", 3000.0, 0.8, 30120.2,
                                                                    {k: 2 * v for k, v in g.items()})])
    assert comments(jsbsim_system(s)) == [
        "Stability augmentation exported by fcs-design from problem 'toy', per_condition gain schedule.",
        LAWS_THREE, *GENERIC,
        "Gains tabulated over aero/qbar-psf (1 psf = 47.88025898 Pa), one breakpoint per condition, interpolated "
        "linearly. JSBSim clamps tables at their ends: below the first or above the last breakpoint the end gain is "
        "held, never extrapolated.",
        f"Breakpoints, by condition: low {_psf(12345.6)}; high {_psf(30120.2)}"]


def test_the_altitude_mach_tables_comments_give_the_grid_in_m_and_ft_and_its_mach_numbers():
    g = {"K_q": 0.2, "K_p": 0.05, "K_r": 0.3}
    points = [("A", 4000.0, 0.7, 20000.0, g), ("B", 4000.0, 0.9, 30000.0, {k: 2 * v for k, v in g.items()}),
              ("C", 7500.0, 0.9, 20000.0, {k: 3 * v for k, v in g.items()})]
    text = comments(jsbsim_system(_three("per_condition", points)))
    assert text[4] == (
        "Conditions A and C share one dynamic pressure with different gains, so the gains are scheduled on altitude "
        "(position/h-sl-ft, geometric above sea level) and Mach (velocities/mach): along each design altitude linear "
        "in Mach between that altitude's own design points and held beyond them, linear in altitude between two "
        "design altitudes (fcs_design.design.schedule). A row's values at Mach numbers it has no design point at are "
        "filled by that same interpolation, so the table's bilinear interpolation computes exactly this schedule. "
        "JSBSim clamps tables at their ends: beyond the first or last breakpoint in either direction the edge gain "
        "is held, never extrapolated.")
    assert text[5] == (f"Grid: altitudes 4000 m = {4000.0 / M_PER_FT:.6g} ft, 7500 m = {7500.0 / M_PER_FT:.6g} ft; "
                       "Mach 0.7, 0.9; conditions A, B, C.")
    asked = dataclasses.replace(_three("per_condition", points[:2] + [("C", 7500.0, 0.9, 25000.0, g)]),
                                interpolation="altitude_mach")
    assert comments(jsbsim_system(asked))[4].startswith("The gains are scheduled on altitude (position/h-sl-ft, ")


def test_the_qbar_laws_comment_gives_qref_and_the_range_qbar_is_held_in():
    g = {"K_q": 0.2, "K_p": 0.05, "K_r": 0.3}
    k = {n: (0.1, 0.2) for n in g}

    def law(q):
        return {n: k0 + k1 * 17500.25 / q for n, (k0, k1) in k.items()}

    s = _three("qbar", [(n, h, m, q, law(q)) for n, h, m, q in (("a", 5000.0, 0.8, 24190.5), ("b", 9000.0, 0.8, 11111.25),
                                                                   ("c", 2000.0, 0.6, 19000.0))], k, qref=17500.25)
    assert comments(jsbsim_system(s))[4] == (
        "Gains K = k0 + k1*qref/qbar with qref = 17500.2 Pa, evaluated exactly by fcs_function (a table would only "
        "approximate the 1/qbar curve between conditions). qbar is held inside the designed range "
        f"[11111.2, 24190.5] Pa = [{11111.25 / PA_PER_PSF:.6g}, {24190.5 / PA_PER_PSF:.6g}] psf: beyond it the "
        "gains are clamped like a table's, never extrapolated (and stay finite at qbar = 0).")
    fixed = _three("fixed", [("a", 5000.0, 0.8, 24190.5, g)], dict(g))
    assert comments(jsbsim_system(fixed))[4:] == ["Constant gains: the same at every flight condition."]


def test_the_engagement_comments_say_how_alpha_beta_theta_and_phi_are_referenced():
    source = comments(jsbsim_system(full_schedule(aircraft=JSBSIM_SOURCE)))
    assert source[2:5] == [
        "the source's signs",
        "Units: commands written in rad to fcs/sas/elevator-cmd-rad, fcs/sas/aileron-cmd-rad, fcs/sas/rudder-cmd-rad; "
        "rates read in rad/s, angles in rad. installed by fly",
        "alpha and beta are fed back as their change since engagement: fcs/sas/engage from 0 to 1 in trimmed flight "
        "latches their reference (tracked while it is 0, held while it is 1). Declared 0.0 here."]
    assert not any(c.startswith("theta and phi") for c in source)
    tables = dataclasses.replace(JSBSIM_SOURCE, engage_default=1.0, installation=None)
    assert comments(jsbsim_system(full_schedule(aircraft=tables)))[4] == (
        "alpha and beta are fed back as their change since engagement: fcs/sas/engage from 0 to 1 in trimmed flight "
        "latches their reference (tracked while it is 0, held while it is 1). Declared 1.0 here: left at 1 from the "
        "start, the reference stays 0 and alpha and beta are fed back absolutely, as for an aircraft that trims at "
        "alpha = beta = 0.")
    attitude = GainSchedule("hold", "fixed", ("K_theta", "K_q"),
                            (ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_theta": 1.5, "K_q": 0.2}),),
                            {"K_theta": 1.5, "K_q": 0.2}, 24190.0, aircraft=tables)
    xml = jsbsim_system(attitude)
    assert ("theta and phi (the outer loops) likewise: the attitude held is the one at engagement (a reference "
            "attitude, theta_c or phi_c, is not exported).") in comments(xml)
    declared = {p.text: p.get("value") for p in ET.fromstring(xml).findall("property")}
    assert declared == {ENGAGE_PROPERTY: "1.0", "fcs/sas/theta-reference-rad": "0"}
    # rates only (no angle fed back): nothing to reference, no engage property declared by the laws
    rates = dataclasses.replace(full_schedule(aircraft=tables, pilot=False, loop=False, prefilters=False),
                                gain_names=("K_q", "K_p", "K_r"))
    assert ET.fromstring(jsbsim_system(rates)).findall("property") == []
    assert "engagement" not in jsbsim_system(rates)


# ---------------------------------------------------------------------- measurement paths and filters in JSBSim

def _tustin_lead_lag(x, lead, lag, dt):
    """(T_lead s + 1)/(T_lag s + 1) by Tustin's rule over the samples x (from rest)."""
    b0, b1, a = (2 * lead + dt) / (2 * lag + dt), (dt - 2 * lead) / (2 * lag + dt), (2 * lag - dt) / (2 * lag + dt)
    y, x_old, y_old = [], 0.0, 0.0
    for v in x:
        y_old = a * y_old + b0 * v + b1 * x_old
        x_old = v
        y.append(y_old)
    return np.array(y)


def test_three_filters_of_one_kind_on_one_law_are_chained_each_under_its_own_name(jsbsim, tmp_path):
    from fcs_design.laws.elements import LeadLag

    from test_export import with_test_inputs

    chain = ((0.3, 0.1), (0.2, 0.05), (0.4, 0.1))
    loop = LoopElements(filters=tuple(LeadLag("q", a, b, law="K_q") for a, b in chain) + (LeadLag("alpha", 0.3, 0.1),))
    c = ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_q": 0.2, "K_alpha": 0.1})
    xml = jsbsim_system(GainSchedule("p", "fixed", ("K_q", "K_alpha"), (c,), {"K_q": 0.2, "K_alpha": 0.1}, 24190.0,
                                     loop=loop))
    root = ET.fromstring(xml)
    outputs = [e.findtext("output") for e in root.iter() if e.find("output") is not None]
    assert len(outputs) == len(set(outputs))                  # no property written twice
    assert [c.findtext("output") for c in root.iter("lead_lag_filter")] == [
        "fcs/sas/k-q-leadlag", "fcs/sas/k-q-leadlag-2", "fcs/sas/k-q-leadlag-3", "fcs/sas/alpha-leadlag"]
    fdm = load_in_jsbsim(jsbsim, tmp_path, with_test_inputs(xml))
    _start(fdm)
    dt = fdm.get_delta_t()
    fdm["test/velocities/q-aero-rad_sec"] = 0.1
    got = []
    for _ in range(30):
        assert fdm.run()
        got.append(fdm["fcs/sas/elevator-q-rad"])
    expected = np.full(30, 0.1)
    for lead, lag in chain:
        expected = _tustin_lead_lag(expected, lead, lag, dt)
    np.testing.assert_allclose(got, 0.2 * expected, rtol=1e-9, atol=1e-12)


def test_the_second_order_filter_is_w2_over_s2_2zws_w2_and_bypassed_while_trimming(jsbsim, tmp_path):
    system = ET.Element("system", name="t")
    ET.SubElement(system, "property", value="0").text = "fcs/sas/trimming"
    ET.SubElement(system, "property", value="0").text = "test/in"
    channel = ET.SubElement(system, "channel", name="c")
    assert second_order_filter(channel, "act", "test/in", "fcs/sas/act-rad", 30.0, 0.6) == "fcs/sas/act-rad"
    f = channel.find("second_order_filter")
    assert [float(f.findtext(f"c{i}")) for i in range(1, 7)] == [0.0, 0.0, 900.0, 1.0, 36.0, 900.0]
    ET.indent(system)
    fdm = load_in_jsbsim(jsbsim, tmp_path, ET.tostring(system, encoding="unicode"))
    _start(fdm)
    fdm["test/in"] = 1.0
    out = []
    for _ in range(400):
        assert fdm.run()
        out.append(fdm["fcs/sas/act-rad"])
    assert out[0] < 0.05 and out[-1] == pytest.approx(1.0, abs=1e-3)     # a lag, unit gain at zero frequency
    assert max(out) == pytest.approx(1.0 + math.exp(-math.pi * 0.6 / math.sqrt(1 - 0.36)), abs=0.01)  # ζ's overshoot
    fdm["fcs/sas/trimming"] = 1.0
    fdm["test/in"] = 0.3
    assert fdm.run() and fdm["fcs/sas/act-rad"] == 0.3


# ---------------------------------------------------------------------- names, properties, well-formedness

def test_each_component_is_named_by_its_channel_signal_and_role():
    """JSBSim names a component's own property after it (fcs/<name>) and prints the names when it
    loads the file: each says its axis, signal and role, once."""
    root = ET.fromstring(jsbsim_system(full_schedule(aircraft=JSBSIM_SOURCE)))
    assert [(ch.get("name"), [c.get("name") for c in ch]) for ch in root.findall("channel")] == [
        ("SAS stability-axis rates", ["SAS stability-axis p", "SAS stability-axis r"]),
        ("SAS pitch", ["SAS pitch q feedback", "SAS pitch alpha reference", "SAS pitch alpha from trim",
                       "SAS pitch alpha feedback", "SAS pitch command"]),
        ("SAS roll", ["SAS roll p feedback", "SAS roll aileron prefilter T_lead", "SAS roll aileron prefilter T_lag",
                      "SAS roll aileron prefilter", "SAS roll aileron prefilter bypass while trimming",
                      "SAS roll aileron command gain", "SAS roll aileron engage", "SAS roll aileron demand",
                      "SAS roll aileron actuator"]),
        ("SAS yaw", ["SAS yaw r feedback", "SAS yaw beta reference", "SAS yaw beta from trim", "SAS yaw beta feedback",
                     "SAS yaw command"])]
    fixed = ET.fromstring(jsbsim_system(full_schedule("fixed", prefilters=False)))
    roll = next(ch for ch in fixed.findall("channel") if ch.get("name") == "SAS roll")
    assert [(c.tag, c.get("name")) for c in roll] == [
        ("pure_gain", "SAS roll p feedback"), ("pure_gain", "SAS roll aileron command gain"),
        ("pure_gain", "SAS roll aileron engage"), ("summer", "SAS roll aileron demand"),
        ("actuator", "SAS roll aileron actuator")]
    comp = ET.fromstring(jsbsim_system(compensated_schedule()))
    roll, yaw = (next(ch for ch in comp.findall("channel") if ch.get("name") == n) for n in ("SAS roll", "SAS yaw"))
    assert [c.get("name") for c in roll] == ["SAS roll p feedback", "SAS roll command", "SAS roll aileron command gain"]
    assert [c.text for c in roll.find("summer").findall("input")] == [
        "fcs/sas/aileron-compensator-rad", "fcs/sas/aileron-p-rad"]
    assert [c.get("name") for c in yaw] == ["SAS yaw r feedback", "SAS yaw command"]


def test_the_qbar_laws_gains_are_readable_at_their_own_properties(jsbsim, tmp_path):
    from test_export import seed_schedule

    s = seed_schedule(("K_q", "K_p", "K_r", "K_alpha", "K_beta"), "qbar")
    root = ET.fromstring(jsbsim_system(s))
    assert [(c.tag, c.get("name")) for c in root.find("channel")] == [
        ("fcs_function", "SAS pitch q gain"), ("pure_gain", "SAS pitch q feedback"),
        ("fcs_function", "SAS pitch alpha gain"), ("pure_gain", "SAS pitch alpha feedback"),
        ("summer", "SAS pitch command")]
    fdm = load_in_jsbsim(jsbsim, tmp_path, jsbsim_system(s))
    _start(fdm)
    state = {p: fdm[p] for p in READ}
    assert fdm.run()
    q = [c.dynamic_pressure_pa for c in s.conditions]
    held = min(max(state["aero/qbar-psf"] * PA_PER_PSF, min(q)), max(q))
    for g, (k0, k1) in s.coefficients.items():
        assert fdm[f"fcs/sas/gain-{g[2:]}"] == pytest.approx(k0 + k1 * s.qbar_ref_pa / held, rel=1e-9)


def test_the_file_holds_no_character_data_outside_its_values():
    root = ET.fromstring(jsbsim_system(full_schedule(aircraft=JSBSIM_SOURCE)))
    for e in root.iter():
        assert (e.tail or "").strip() == ""
        if len(e):                                   # a container: only elements inside it
            assert (e.text or "").strip() == ""


@pytest.mark.parametrize("gains, channel", [(("K_p",), True), (("K_r",), True), (("K_q",), False)])
def test_stability_axis_rates_are_computed_where_a_rate_law_reads_them(gains, channel):
    s = GainSchedule("rates", "fixed", gains, (ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {g: 0.1 for g in gains}),),
                     {g: 0.1 for g in gains}, 24190.0, aircraft=JSBSIM_SOURCE)
    root = ET.fromstring(jsbsim_system(s))
    assert ("SAS stability-axis rates" in [c.get("name") for c in root.findall("channel")]) == channel
    assert root.findall("property") == []          # no angle law: nothing to reference, nothing declared


def test_a_bank_hold_alone_is_referenced_from_engagement_too():
    tables = dataclasses.replace(JSBSIM_SOURCE, engage_default=1.0, installation=None, stability_rates=False)
    s = GainSchedule("bank", "fixed", ("K_phi", "K_p"),
                     (ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_phi": 2.0, "K_p": 0.2}),),
                     {"K_phi": 2.0, "K_p": 0.2}, 24190.0, aircraft=tables)
    xml = jsbsim_system(s)
    assert "theta and phi (the outer loops) likewise" in xml
    assert [(p.text, p.get("value")) for p in ET.fromstring(xml).findall("property")] == [
        (ENGAGE_PROPERTY, "1.0"), ("fcs/sas/phi-reference-rad", "0")]


def test_the_comment_on_conditions_nearly_sharing_a_qbar_names_them_and_says_why_they_keep_their_own():
    g = {"K_q": 0.2, "K_p": 0.05, "K_r": 0.3}
    points = [(f"S{i}", 1000.0 + 50.0 * i, 0.6 + 0.003 * i, 10000.0 + 100.0 * i, {k: v * (1 + 0.01 * i) for k, v in g.items()})
              for i in range(99)] + [("S99", 6000.0, 0.75, 10000.0 * (1 + 1e-7), {k: 1.5 * v for k, v in g.items()})]
    text = comments(jsbsim_system(_three("per_condition", points)))
    assert text[5] == ("Conditions S0 and S99 (and any others so close) are within 1e-6 in dynamic pressure with "
                       "different gains: each keeps its own breakpoint, as an altitude x Mach table of these "
                       "scattered conditions would need a row and a column per condition.")
    assert text[6].startswith(f"Breakpoints, by condition: S0 {_psf(10000.0)}; S99 {_psf(10000.0 * (1 + 1e-7))}; S1 ")


def test_a_double_dash_in_a_name_is_broken_so_that_the_comment_stays_xml():
    g = {"K_q": 0.2, "K_p": 0.05, "K_r": 0.3}
    s = dataclasses.replace(_three("fixed", [("a", 5000.0, 0.8, 24190.0, g)], dict(g)), problem="x--y---z")
    xml = jsbsim_system(s)
    assert comments(xml)[0] == "Stability augmentation exported by fcs-design from problem 'x- -y- - -z', fixed gain schedule."
    ET.fromstring(xml)
    assert ET.fromstring(xml).get("name") == "fcs-design SAS: x--y---z"     # an attribute may hold it


def test_gains_csv_lines_end_in_a_newline_alone():
    text = gains_csv(full_schedule())
    assert "\r" not in text and text.endswith("\n") and len(text.splitlines()) == 3


def test_every_property_is_declared_once_with_its_value():
    root = ET.fromstring(jsbsim_system(full_schedule(aircraft=JSBSIM_SOURCE)))
    declared = sorted((p.text, p.get("value")) for p in root.findall("property"))      # the order says nothing
    assert declared == sorted([(ENGAGE_PROPERTY, "0.0"), ("fcs/sas/beta-reference-rad", "0"),
                               ("fcs/sas/alpha-reference-rad", "0"), ("fcs/sas/unit", "1"), ("fcs/sas/trimming", "0"),
                               ("fcs/sas/aileron-pilot-rad", "0")])
    plain = ET.fromstring(jsbsim_system(full_schedule(prefilters=False)))
    assert sorted((p.text, p.get("value")) for p in plain.findall("property")) == [
        ("fcs/sas/aileron-pilot-rad", "0"), (ENGAGE_PROPERTY, "1")]
    # two prefiltered surfaces, each on the scheduled time constants of the one unit property
    s = full_schedule()
    side = PilotSide(s.pilot.axes + (PilotAxis("yaw", "rudder", None, None, 1.0, False, (0.5, 4.0), (0.0, 0.3)),))
    both = dataclasses.replace(s, pilot=side, conditions=tuple(
        dataclasses.replace(c, command_gains={**c.command_gains, "rudder": 1.0},
                            prefilters={**c.prefilters, "rudder": (0.0, 0.3)}) for c in s.conditions))
    props = [p.text for p in ET.fromstring(jsbsim_system(both)).findall("property")]
    assert sorted(props) == sorted(set(props)) and "fcs/sas/unit" in props and "fcs/sas/rudder-pilot-rad" in props


def test_a_delay_alone_is_an_actuator_of_no_dynamics_and_trimming_is_declared_for_a_second_order_one():
    from fcs_design.laws.elements.second_order_actuator import SecondOrderActuator

    g = {"K_q": 0.2, "K_p": 0.05, "K_r": 0.3}
    delayed = dataclasses.replace(_three("fixed", [("a", 5000.0, 0.8, 24190.0, g)], dict(g)),
                                  loop=LoopElements(delay_s=0.02))
    root = ET.fromstring(jsbsim_system(delayed))
    for surface in ("elevator", "aileron", "rudder"):
        act = next(a for a in root.iter("actuator") if surface in a.get("name"))
        assert act.findtext("input") == f"fcs/sas/{surface}-demand-rad" and act.find("lag") is None
        assert act.find("delay").get("type") == "time" and float(act.findtext("delay")) == 0.02
        assert act.findtext("output") == f"fcs/sas/{surface}-pos-rad"
    assert "fcs/sas/trimming" not in [p.text for p in root.findall("property")]
    first = dataclasses.replace(delayed, loop=LoopElements(actuators=(Actuator("rudder", 20.0),)))
    assert "fcs/sas/trimming" not in [p.text for p in ET.fromstring(jsbsim_system(first)).findall("property")]
    second = dataclasses.replace(delayed, loop=LoopElements(actuators=(SecondOrderActuator("rudder", 40.0, 0.7),)))
    root = ET.fromstring(jsbsim_system(second))
    assert "fcs/sas/trimming" in [p.text for p in root.findall("property")]
    yaw = next(ch for ch in root.findall("channel") if ch.get("name") == "SAS yaw")
    assert [c.get("name") for c in yaw] == [
        "SAS yaw r feedback", "SAS yaw rudder engage", "SAS yaw rudder demand", "SAS yaw rudder actuator dynamics",
        "SAS yaw rudder actuator dynamics bypass while trimming", "SAS yaw rudder actuator"]


def test_the_units_comment_names_the_commands_of_the_channels_written_only():
    s = GainSchedule("pitch", "fixed", ("K_q",), (ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_q": 0.2}),),
                     {"K_q": 0.2}, 24190.0)
    assert comments(jsbsim_system(s))[1:4] == [
        "Laws, added to the pilot's command: elevator += K_q * q [rad per rad/s].", GENERIC[0],
        "Units: commands written in rad to fcs/sas/elevator-cmd-rad; rates read in rad/s, angles in rad. These outputs "
        "drive no surface by themselves: add them to the aircraft's surface commands (converting to its sign "
        "convention and to normalised units if its FCS works in -1..1)."]


def test_a_compensator_reads_each_pilot_command_from_its_path_and_declares_each_stick_once():
    """Told the aileron and the rudder: the aileron's command after its command gain (a command path),
    the rudder's stick itself (none), declared once beside the rudder actuator's own declaration."""
    both = {n: tuple(M if k < 4 else np.hstack([M, 0.5 * M]) for k, M in enumerate(COMP[n])) for n in COMP}
    s = compensated_schedule(element=compensator(pilot=("aileron", "rudder"), matrices=both))
    s = dataclasses.replace(s, loop=dataclasses.replace(s.loop, actuators=(Actuator("rudder", 20.0),)))
    xml = jsbsim_system(s)
    root = ET.fromstring(xml)
    assert sorted((p.text, p.get("value")) for p in root.findall("property")) == sorted([
        (ENGAGE_PROPERTY, "1"), ("fcs/sas/aileron-pilot-rad", "0"), ("fcs/sas/rudder-pilot-rad", "0")])
    assert ("<!-- The pilot's commands (aileron: fcs/sas/aileron-command-rad, rudder: fcs/sas/rudder-pilot-rad) feed "
            "its states: the estimator's known input, so that it does not take the pilot's command for a "
            "disturbance to reject. -->") in xml
    channel = next(c for c in root.iter("channel") if c.get("name") == "SAS lateral compensator")
    by_name = {c.get("name"): c for c in channel}
    assert by_name["SAS lateral compensator x1 rate pilot1"].findtext("input") == "fcs/sas/aileron-command-rad"
    assert by_name["SAS lateral compensator x1 rate pilot2"].findtext("input") == "fcs/sas/rudder-pilot-rad"


def test_without_a_command_path_an_actuators_stick_is_declared_at_zero():
    s = dataclasses.replace(full_schedule(pilot=False, prefilters=False))
    assert sorted((p.text, p.get("value")) for p in ET.fromstring(jsbsim_system(s)).findall("property")) == [
        ("fcs/sas/aileron-pilot-rad", "0"), (ENGAGE_PROPERTY, "1")]
