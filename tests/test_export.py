"""Tests for fcs_design.io.export: the JSON and CSV read back exactly, the JSBSim
file's tables hold the designed gains, and JSBSim itself loads the file and
computes the laws we claim."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from fcs_design.io.export import (
    CONTROL_LAWS,
    GainSchedule,
    ScheduledCondition,
    export_files,
    gains_csv,
    gains_json,
    jsbsim_system,
)

# Written out here, not imported, so that a wrong constant in the module fails.
PA_PER_PSF = 47.88025898
M_PER_FT = 0.3048
INPUT = {"K_q": "velocities/q-aero-rad_sec", "K_alpha": "aero/alpha-rad", "K_p": "velocities/p-aero-rad_sec",
         "K_r": "velocities/r-aero-rad_sec", "K_beta": "aero/beta-rad"}
OUTPUT = {"elevator": "fcs/sas/elevator-cmd-rad", "aileron": "fcs/sas/aileron-cmd-rad",
          "rudder": "fcs/sas/rudder-cmd-rad"}
CHANNEL_GAINS = {"elevator": ("K_q", "K_alpha"), "aileron": ("K_p",), "rudder": ("K_r", "K_beta")}

# Seed-fighter conditions; the gains have all their digits so that any rounding
# on the way out shows.
SEED = (("C1", 5000.0, 0.8, 24190.27),
        ("C2", 8000.0, 0.8, 15940.61),
        ("C3", 14000.0, 1.4, 19346.48))
SEED_GAINS = {
    "C1": {"K_q": 0.2137518214455721, "K_r": 0.3512903389212451, "K_p": 0.0471182935520013,
           "K_alpha": 0.1183330214477819, "K_beta": -0.0812299187315337},
    "C2": {"K_q": 0.3249807712264415, "K_r": 0.4137271098443167, "K_p": 0.0813347512904406,
           "K_alpha": 0.2071906134451977, "K_beta": -0.1322081934701122},
    "C3": {"K_q": 0.2811459301170332, "K_r": 0.5036115720938513, "K_p": 0.0604411891377255,
           "K_alpha": 0.1620391455012894, "K_beta": -0.1107782251890013},
}
THREE = ("K_q", "K_p", "K_r")
FIVE = ("K_q", "K_p", "K_r", "K_alpha", "K_beta")


def seed_schedule(gains=THREE, schedule="per_condition"):
    if schedule == "per_condition":
        conditions = tuple(ScheduledCondition(n, h, m, q, {g: SEED_GAINS[n][g] for g in gains})
                           for n, h, m, q in SEED)
        return GainSchedule("seed_fighter", "per_condition", gains, conditions, {}, 19346.48)
    if schedule == "fixed":
        k = {g: SEED_GAINS["C2"][g] for g in gains}
        conditions = tuple(ScheduledCondition(n, h, m, q, dict(k)) for n, h, m, q in SEED)
        return GainSchedule("seed_fighter", "fixed", gains, conditions, k, 19346.48)
    qref = 19346.48
    k = {g: (0.5 * SEED_GAINS["C1"][g], 0.4 * SEED_GAINS["C2"][g]) for g in gains}
    conditions = tuple(ScheduledCondition(n, h, m, q, {g: k0 + k1 * (qref / q) for g, (k0, k1) in k.items()})
                       for n, h, m, q in SEED)
    return GainSchedule("seed_fighter", "qbar", gains, conditions, k, qref)


def grid_schedule(gains=THREE):
    """2 altitudes x 2 Mach numbers, two of the points at one q̄ with different gains."""
    points = (("G1", 5000.0, 0.8, 24190.27), ("G2", 5000.0, 0.986, 36749.5),
              ("G3", 8000.0, 0.8, 15940.61), ("G4", 8000.0, 0.986, 24190.27))
    conditions = tuple(ScheduledCondition(n, h, m, q, {g: SEED_GAINS["C1"][g] * (1.0 + 0.1 * i) for g in gains})
                       for i, (n, h, m, q) in enumerate(points))
    return GainSchedule("grid_fighter", "per_condition", gains, conditions, {}, 24190.27)


def components(root):
    """(component element, its gain name) for every feedback component of the file."""
    found = []
    for component in root.iter():
        source = component.find("input")
        if component.tag in ("scheduled_gain", "pure_gain") and source is not None:
            gain = next(g for g, prop in INPUT.items() if prop == source.text.strip())
            found.append((component, gain))
    return found


def table_of(component):
    """(rows, columns, values) of a component's <table>; columns empty when 1-D."""
    table = component.find("table")
    names = [v.text.strip() for v in table.findall("independentVar")]
    numbers = [[float(x) for x in line.split()] for line in table.find("tableData").text.strip().splitlines()]
    if len(names) == 1:
        return names, np.array([r[0] for r in numbers]), np.array([]), np.array([r[1] for r in numbers])
    columns = np.array(numbers[0])
    return names, np.array([r[0] for r in numbers[1:]]), columns, np.array([r[1:] for r in numbers[1:]])


# ---------------------------------------------------------------------- JSON, CSV

@pytest.mark.parametrize("kind", ["per_condition", "fixed", "qbar"])
def test_json_agrees_with_the_schedule_exactly(kind):
    s = seed_schedule(FIVE, kind)
    d = json.loads(gains_json(s))
    assert d["problem"] == "seed_fighter" and d["schedule"] == kind
    assert d["qbar_ref_pa"] == s.qbar_ref_pa
    assert set(d["control_laws"]) == set(FIVE)
    for g, law in d["control_laws"].items():
        surface, feedback, units = CONTROL_LAWS[g].surface, CONTROL_LAWS[g].signal, CONTROL_LAWS[g].gain_unit
        assert law == {"surface": surface, "feedback": feedback, "units": units,
                       "law": f"{surface} += {g} * {feedback}"}
    assert "rad" in d["units"] and "Pa" in d["units"] and "Cm_de" in d["sign_convention"]
    expected = {g: list(v) if kind == "qbar" else v for g, v in s.coefficients.items()}
    assert d["coefficients"] == expected
    assert [c["name"] for c in d["conditions"]] == ["C1", "C2", "C3"]
    for c, row in zip(s.conditions, d["conditions"]):
        assert (row["altitude_m"], row["mach"], row["dynamic_pressure_pa"]) == \
            (c.altitude_m, c.mach, c.dynamic_pressure_pa)
        assert row["gains"] == c.gains          # exact float equality, every gain


def test_csv_columns_in_order_and_values_round_trip():
    # gain_names in a scrambled order: the CSV still puts K_q, K_r, K_p first
    s = seed_schedule(("K_beta", "K_p", "K_alpha", "K_r", "K_q"))
    rows = list(csv.reader(io.StringIO(gains_csv(s))))
    assert rows[0] == ["name", "altitude_m", "mach", "dynamic_pressure_pa", "K_q", "K_r", "K_p", "K_alpha", "K_beta"]
    assert len(rows) == 1 + len(s.conditions)
    for c, row in zip(s.conditions, rows[1:]):
        assert row[0] == c.name
        assert [float(x) for x in row[1:4]] == [c.altitude_m, c.mach, c.dynamic_pressure_pa]
        assert [float(x) for x in row[4:]] == [c.gains[g] for g in rows[0][4:]]


def test_csv_three_gains_header_and_awkward_names():
    conditions = tuple(ScheduledCondition(f'{n}, "cruise"', h, m, q, {g: SEED_GAINS[n][g] for g in THREE})
                       for n, h, m, q in SEED)
    s = GainSchedule("seed_fighter", "per_condition", THREE, conditions, {}, 19346.48)
    rows = list(csv.DictReader(io.StringIO(gains_csv(s))))
    assert list(rows[0]) == ["name", "altitude_m", "mach", "dynamic_pressure_pa", "K_q", "K_r", "K_p"]
    assert [r["name"] for r in rows] == [c.name for c in conditions]


def test_export_files_are_the_three_renderings():
    s = seed_schedule()
    files = export_files(s)
    assert files == {"gains.json": gains_json(s), "gains.csv": gains_csv(s), "fcs_jsbsim.xml": jsbsim_system(s)}


# ---------------------------------------------------------------------- JSBSim XML

def test_xml_tables_hold_the_json_gains_at_each_breakpoint():
    s = seed_schedule(FIVE)
    files = export_files(s)
    conditions = json.loads(files["gains.json"])["conditions"]
    root = ET.fromstring(files["fcs_jsbsim.xml"])
    assert root.tag == "system" and "seed_fighter" in root.get("name")
    assert [c.get("name") for c in root.findall("channel")] == ["SAS pitch", "SAS roll", "SAS yaw"]
    found = components(root)
    assert sorted(g for _, g in found) == sorted(FIVE)
    for component, gain in found:
        assert component.tag == "scheduled_gain"
        names, breakpoints, columns, values = table_of(component)
        assert names == ["aero/qbar-psf"] and columns.size == 0
        assert np.all(np.diff(breakpoints) > 0)
        assert len(breakpoints) == len(conditions)
        for q_psf, value in zip(breakpoints, values):
            match = [c for c in conditions if math.isclose(c["dynamic_pressure_pa"] / PA_PER_PSF, q_psf,
                                                           rel_tol=1e-12)]
            assert len(match) == 1
            assert value == match[0]["gains"][gain]
    # each surface's command: the single component's output, or a summer of the two
    for surface, gains in CHANNEL_GAINS.items():
        writers = [e for e in root.iter() if e.findtext("output", "").strip() == OUTPUT[surface]]
        assert len(writers) == 1
        if len(gains) == 2:
            assert writers[0].tag == "summer" and len(writers[0].findall("input")) == 2


def test_xml_says_convention_units_clamping_and_source():
    text = jsbsim_system(seed_schedule())
    for phrase in ("seed_fighter", "Cm_de", "rad/s", "clamps", "never extrapolated", "47.88025898"):
        assert phrase in text
    assert "--" not in "".join(re.findall(r"<!--(.*?)-->", text, flags=re.S))


def test_equal_qbar_with_equal_gains_is_merged():
    s = seed_schedule()
    twin = ScheduledCondition("C1bis", 5200.0, 0.815, s.conditions[0].dynamic_pressure_pa * (1 + 1e-8),
                              dict(s.conditions[0].gains))
    s2 = GainSchedule(s.problem, s.schedule, s.gain_names, s.conditions + (twin,), {}, s.qbar_ref_pa)
    root = ET.fromstring(jsbsim_system(s2))
    for component, _ in components(root):
        _, breakpoints, _, _ = table_of(component)
        assert len(breakpoints) == 3 and np.all(np.diff(breakpoints) > 0)
    assert len(list(csv.reader(io.StringIO(gains_csv(s2))))) == 5     # the CSV keeps every condition


def test_equal_qbar_with_different_gains_off_a_grid_is_scheduled_on_altitude_and_mach():
    s = seed_schedule()
    clash = ScheduledCondition("C4", 8000.0, 0.986, s.conditions[0].dynamic_pressure_pa,
                               {g: 1.2 * v for g, v in s.conditions[0].gains.items()})
    s2 = GainSchedule(s.problem, s.schedule, s.gain_names, s.conditions + (clash,), {}, s.qbar_ref_pa)
    text = jsbsim_system(s2)
    assert "C1 and C4 share one dynamic pressure" in text
    for component, gain in components(ET.fromstring(text)):
        names, rows, columns, values = table_of(component)
        assert names == ["position/h-sl-ft", "velocities/mach"]
        np.testing.assert_allclose(rows, np.array([5000.0, 8000.0, 14000.0]) / M_PER_FT, rtol=1e-12)
        assert list(columns) == [0.8, 0.986, 1.4]
        # ragged rows filled by their own interpolation: 5 km and 14 km have one point each
        assert list(values[0]) == [s.conditions[0].gains[gain]] * 3
        assert list(values[1]) == [s.conditions[1].gains[gain], clash.gains[gain], clash.gains[gain]]


def test_scattered_conditions_nearly_sharing_a_qbar_keep_their_own_qbar_breakpoints():
    # issue 24: two of ~1000 scattered conditions 1e-7 apart in q̄ sent the whole schedule to an
    # N x N altitude x Mach table; scattered, they keep their own q̄ breakpoints (a few
    # conditions sharing a q̄ still go to altitude x Mach: the tests above)
    s = seed_schedule()
    gains = s.conditions[0].gains
    scattered = [ScheduledCondition(f"S{i}", 1000.0 + 50.0 * i, 0.6 + 0.003 * i, 10000.0 + 100.0 * i,
                                    {g: v * (1.0 + 0.01 * i) for g, v in gains.items()}) for i in range(99)]
    scattered.append(ScheduledCondition("S99", 6000.0, 0.75, scattered[0].dynamic_pressure_pa * (1 + 1e-7),
                                        {g: 1.5 * v for g, v in gains.items()}))
    s2 = GainSchedule(s.problem, s.schedule, s.gain_names, tuple(scattered), {}, s.qbar_ref_pa)
    text = jsbsim_system(s2)
    assert "share one dynamic pressure" not in text and "S0 and S99 (and any others so close)" in text
    for component, gain in components(ET.fromstring(text)):
        names, breakpoints, _, values = table_of(component)
        assert names == ["aero/qbar-psf"] and len(breakpoints) == 100 and np.all(np.diff(breakpoints) > 0)
        assert list(values[:2]) == [scattered[0].gains[gain], scattered[99].gains[gain]]


def test_one_point_with_two_different_gain_sets_is_refused():
    s = seed_schedule()
    twin = ScheduledCondition("C1bis", 5000.0, 0.8, s.conditions[0].dynamic_pressure_pa,
                              {g: 1.2 * v for g, v in s.conditions[0].gains.items()})
    s2 = GainSchedule(s.problem, s.schedule, s.gain_names, s.conditions + (twin,), {}, s.qbar_ref_pa)
    with pytest.raises(ValueError, match=r"C1 and C1bis share q̄.*altitude 5000 m and Mach 0.8"):
        jsbsim_system(s2)
    with pytest.raises(ValueError):
        export_files(s2)


def test_grid_with_equal_qbar_writes_2d_tables():
    s = grid_schedule()
    root = ET.fromstring(jsbsim_system(s))
    for component, gain in components(root):
        names, rows, columns, values = table_of(component)
        assert names == ["position/h-sl-ft", "velocities/mach"]
        assert [v.get("lookup") for v in component.find("table").findall("independentVar")] == ["row", "column"]
        np.testing.assert_allclose(rows, [5000.0 / M_PER_FT, 8000.0 / M_PER_FT], rtol=1e-12)
        assert list(columns) == [0.8, 0.986]
        for c in s.conditions:
            r = [5000.0, 8000.0].index(c.altitude_m)
            k = [0.8, 0.986].index(c.mach)
            assert values[r, k] == c.gains[gain]


@pytest.mark.parametrize("kind, tag", [("fixed", "pure_gain"), ("qbar", "pure_gain")])
def test_fixed_and_qbar_schedules_write_their_laws(kind, tag):
    s = seed_schedule(THREE, kind)
    root = ET.fromstring(jsbsim_system(s))
    found = components(root)
    assert sorted(g for _, g in found) == sorted(THREE) and all(c.tag == tag for c, _ in found)
    if kind == "fixed":
        assert {g: float(c.findtext("gain")) for c, g in found} == s.coefficients
    else:
        assert len(root.findall("channel/fcs_function")) == 3


@pytest.mark.parametrize("change, message", [
    (dict(gain_names=("K_q", "K_x")), "gain_names"),
    (dict(schedule="linear"), "schedule"),
    (dict(conditions=()), "conditions"),
    (dict(coefficients={"K_q": 0.3}, schedule="fixed"), "coefficient"),
])
def test_inconsistent_schedules_are_refused(change, message):
    s = seed_schedule()
    fields = dict(problem=s.problem, schedule=s.schedule, gain_names=s.gain_names, conditions=s.conditions,
                  coefficients=s.coefficients, qbar_ref_pa=s.qbar_ref_pa)
    fields.update(change)
    with pytest.raises(ValueError, match=message):
        export_files(GainSchedule(**fields))


def test_nan_gain_and_missing_gain_are_refused():
    s = seed_schedule()
    bad = ScheduledCondition("C9", 6000.0, 0.9, 21000.0, {"K_q": float("nan"), "K_p": 0.1, "K_r": 0.2})
    with pytest.raises(ValueError, match="finite"):
        gains_json(GainSchedule(s.problem, s.schedule, s.gain_names, s.conditions + (bad,), {}, 1.0))
    short = ScheduledCondition("C9", 6000.0, 0.9, 21000.0, {"K_q": 0.1})
    with pytest.raises(ValueError, match="missing K_p"):
        gains_csv(GainSchedule(s.problem, s.schedule, s.gain_names, s.conditions + (short,), {}, 1.0))


# ---------------------------------------------------------------------- JSBSim proof

@pytest.fixture(scope="module")
def jsbsim():
    import jsbsim as module   # a test dependency: its absence fails the suite, never skips it
    return module


def load_in_jsbsim(jsbsim, tmp_path, system_xml):
    """A copy of JSBSim's stock 'ball' with the exported file as one of its systems.

    For <system file="x"/> JSBSim (FGFCS::FindFullPathName) looks in the aircraft
    folder, then its Systems/ subfolder, then the root's systems/: the file goes in
    <root>/aircraft/ball/Systems/, where a real aircraft would keep it. The ball
    has no engine, so no engine/ folder is needed.
    """
    stock = os.path.join(os.path.dirname(jsbsim.__file__), "aircraft", "ball")
    folder = tmp_path / "aircraft" / "ball"
    shutil.copytree(stock, folder)
    model = folder / "ball.xml"
    text = model.read_text()
    # the stock <output> would write BallOut.csv into the working directory
    text = re.sub(r"<output\b.*?</output>", "", text, flags=re.S)
    model.write_text(text.replace("</fdm_config>", '  <system file="fcs_jsbsim"/>\n</fdm_config>'))
    (folder / "Systems").mkdir()
    (folder / "Systems" / "fcs_jsbsim.xml").write_text(system_xml)
    jsbsim.FGJSBBase().debug_lvl = 0
    fdm = jsbsim.FGFDMExec(str(tmp_path))
    fdm.set_debug_level(0)
    assert fdm.load_model("ball")
    return fdm


# What each law reads to compute its gain, and the property it reads.
SCHEDULING = ("aero/qbar-psf", "position/h-sl-ft", "velocities/mach") + tuple(INPUT.values())


def fly(fdm, altitude_ft, mach, expected_gains, steps=5):
    """Step the model; at each step check every command against our own evaluation.

    JSBSim runs the FCS before FGAuxiliary within a frame, so the commands of
    frame n are computed from q̄, altitude, Mach and rates as they stood after
    frame n-1: those are read before each run() and the commands after it.
    """
    fdm["ic/h-sl-ft"] = altitude_ft
    fdm["ic/mach"] = mach
    fdm["ic/alpha-deg"] = 3.0
    fdm["ic/beta-deg"] = 2.0
    fdm["ic/p-rad_sec"] = 0.2
    fdm["ic/q-rad_sec"] = 0.1
    fdm["ic/r-rad_sec"] = -0.15
    assert fdm.run_ic()
    seen = []
    for _ in range(steps):
        state = {p: fdm[p] for p in SCHEDULING}
        assert fdm.run()
        for surface, gains in CHANNEL_GAINS.items():
            gains = [g for g in gains if g in expected_gains(state)]
            if not gains:
                continue
            k = expected_gains(state)
            expected = sum(k[g] * state[INPUT[g]] for g in gains)
            assert abs(expected) > 1e-4
            assert fdm[OUTPUT[surface]] == pytest.approx(expected, rel=1e-6, abs=0.0), surface
        seen.append(state)
    # the rates moved between frames, so reading the wrong frame would have failed
    assert seen[0]["velocities/q-aero-rad_sec"] != pytest.approx(seen[-1]["velocities/q-aero-rad_sec"], rel=1e-5)
    return seen[0]


def qbar_gains(schedule):
    """gain(q̄ psf): linear in q̄ between the conditions, held beyond them."""
    order = sorted(schedule.conditions, key=lambda c: c.dynamic_pressure_pa)
    q = [c.dynamic_pressure_pa / PA_PER_PSF for c in order]
    return lambda state: {g: float(np.interp(state["aero/qbar-psf"], q, [c.gains[g] for c in order]))
                          for g in schedule.gain_names}


# (altitude ft, Mach): q̄ inside the seed table (333-505 psf), above it, below it
FLIGHTS = {"inside": (20000.0, 0.8), "above_last": (5000.0, 0.8), "below_first": (45000.0, 0.8)}


@pytest.mark.parametrize("where", list(FLIGHTS))
def test_jsbsim_computes_the_qbar_tables(jsbsim, tmp_path, where):
    s = seed_schedule(FIVE)
    fdm = load_in_jsbsim(jsbsim, tmp_path, jsbsim_system(s))
    state = fly(fdm, *FLIGHTS[where], qbar_gains(s))
    breakpoints = sorted(c.dynamic_pressure_pa / PA_PER_PSF for c in s.conditions)
    lo, hi = breakpoints[0], breakpoints[-1]
    q = state["aero/qbar-psf"]
    assert {"inside": lo < q < hi, "above_last": q > hi, "below_first": q < lo}[where]


def test_jsbsim_computes_the_fixed_gains(jsbsim, tmp_path):
    s = seed_schedule(THREE, "fixed")
    fdm = load_in_jsbsim(jsbsim, tmp_path, jsbsim_system(s))
    fly(fdm, *FLIGHTS["inside"], lambda state: dict(s.coefficients))


@pytest.mark.parametrize("where", ["inside", "above_last", "below_first"])
def test_jsbsim_computes_the_qbar_law(jsbsim, tmp_path, where):
    s = seed_schedule(THREE, "qbar")
    fdm = load_in_jsbsim(jsbsim, tmp_path, jsbsim_system(s))
    q = [c.dynamic_pressure_pa for c in s.conditions]

    def law(state):
        held = min(max(state["aero/qbar-psf"] * PA_PER_PSF, min(q)), max(q))
        return {g: k0 + k1 * s.qbar_ref_pa / held for g, (k0, k1) in s.coefficients.items()}

    fly(fdm, *FLIGHTS[where], law)


@pytest.mark.parametrize("altitude_ft, mach", [(21325.0, 0.9), (9843.0, 1.1), (40000.0, 0.6)])
def test_jsbsim_computes_the_2d_tables(jsbsim, tmp_path, altitude_ft, mach):
    s = grid_schedule(FIVE)
    fdm = load_in_jsbsim(jsbsim, tmp_path, jsbsim_system(s))
    altitudes = [5000.0 / M_PER_FT, 8000.0 / M_PER_FT]
    machs = [0.8, 0.986]
    grid = {(c.altitude_m, c.mach): c.gains for c in s.conditions}

    def bilinear(state):
        gains = {}
        for g in s.gain_names:
            along_mach = [np.interp(state["velocities/mach"], machs, [grid[(h, m)][g] for m in (0.8, 0.986)])
                          for h in (5000.0, 8000.0)]
            gains[g] = float(np.interp(state["position/h-sl-ft"], altitudes, along_mach))
        return gains

    fly(fdm, altitude_ft, mach, bilinear)


def test_single_breakpoint_is_a_constant_gain_and_missing_qref_is_null():
    (n, h, m, q), = SEED[:1]
    c = ScheduledCondition(n, h, m, q, {g: SEED_GAINS[n][g] for g in THREE})
    s = GainSchedule("seed_fighter", "per_condition", THREE, (c,), {}, float("nan"))
    root = ET.fromstring(jsbsim_system(s))
    assert {g: float(e.findtext("gain")) for e, g in components(root)} == c.gains
    assert json.loads(gains_json(s))["qbar_ref_pa"] is None


# ---------------------------------------------------------------------- loop elements

from fcs_design.laws.closed_loop import Actuator, LoopElements, SensorLag, Washout  # noqa: E402

REAL_LOOP = LoopElements(
    actuators=(Actuator("elevator", 20.0, position_limit_rad=math.radians(25.0), rate_limit_radps=math.radians(60.0)),
               Actuator("rudder", natural_frequency_radps=40.0, damping_ratio=0.7,
                        position_limit_rad=math.radians(30.0))),
    washouts=(Washout("r", 1.0),), sensor_lags=(SensorLag("q", 0.05),))


def real_loop_schedule(gains=None):
    gains = gains or {"K_q": 0.0, "K_p": 0.05, "K_r": 0.5}
    conditions = tuple(ScheduledCondition(n, h, m, q, dict(gains)) for n, h, m, q in SEED)
    return GainSchedule("seed_fighter_full", "fixed", tuple(gains), conditions, dict(gains), 19346.48, loop=REAL_LOOP)


def test_json_records_the_loop_elements_beside_each_conditions_gains():
    d = json.loads(gains_json(real_loop_schedule()))
    for row in d["conditions"]:
        assert row["actuators"]["elevator"] == {"bandwidth_radps": 20.0, "position_limit_deg": 25.0,
                                                "rate_limit_degps": 60.0}
        assert row["actuators"]["rudder"] == {"natural_frequency_radps": 40.0, "damping_ratio": 0.7,
                                              "position_limit_deg": 30.0}
        assert "aileron" not in row["actuators"]
        assert row["washout_time_constant_s"] == 1.0 and row["washout"] == {"yaw": {"time_constant_s": 1.0}}
        assert row["sensors"] == {"q": {"lag_s": 0.05}} and row["delay_s"] == 0.0
    # no loop given: nothing recorded (older schedules read as before)
    assert "actuators" not in json.loads(gains_json(seed_schedule()))["conditions"][0]


def test_xml_carries_actuators_washout_and_sensor_lag_as_jsbsim_components():
    root = ET.fromstring(jsbsim_system(real_loop_schedule()))
    pitch, roll, yaw = root.findall("channel")
    lag = pitch.find("lag_filter")
    assert lag.findtext("input") == INPUT["K_q"] and float(lag.findtext("c1")) == pytest.approx(20.0)
    assert pitch.find("scheduled_gain") is None and pitch.find("pure_gain").findtext("input") == lag.findtext("output")
    act = pitch.find("actuator")
    assert float(act.findtext("lag")) == 20.0
    assert float(act.findtext("rate_limit")) == pytest.approx(math.radians(60.0))
    assert float(act.findtext("clipto/max")) == pytest.approx(math.radians(25.0)) == -float(act.findtext("clipto/min"))
    assert roll.find("actuator") is None            # no aileron actuator in this loop
    wash = yaw.find("washout_filter")
    assert wash.findtext("input") == INPUT["K_r"] and float(wash.findtext("c1")) == 1.0
    assert yaw.find("pure_gain").findtext("input") == wash.findtext("output")
    second = yaw.find("second_order_filter")
    assert [float(second.findtext(f"c{i}")) for i in range(1, 7)] == [0.0, 0.0, 1600.0, 1.0, 56.0, 1600.0]
    assert yaw.find("actuator").find("lag") is None and yaw.find("actuator").find("rate_limit") is None


def with_test_inputs(xml):
    """The exported file with its rate inputs read from properties the test sets."""
    for prop in ("velocities/q-aero-rad_sec", "velocities/p-aero-rad_sec", "velocities/r-aero-rad_sec"):
        xml = xml.replace(f"<input>{prop}</input>", f"<input>test/{prop}</input>")
        xml = xml.replace("<channel", f'<property value="0">test/{prop}</property>\n  <channel', 1)
    return xml


def test_jsbsim_washout_and_actuator_give_their_analytic_step_responses(jsbsim, tmp_path):
    """A step through the exported system: e^{-t/τ} from the washout, 1 − e^{-ωa t} from the actuator.

    JSBSim discretises its filters by Tustin's rule, whose step response is the
    continuous one delayed by half a frame: compared at t = (k − 1/2) dt.
    """
    fdm = load_in_jsbsim(jsbsim, tmp_path, with_test_inputs(jsbsim_system(real_loop_schedule())))
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = 20000.0, 0.5
    assert fdm.run_ic()
    dt = fdm.get_delta_t()
    r_step, pilot_step = 0.1, 0.05            # small enough for no rate limit: 20 * 0.05 < 60 deg/s
    fdm["test/velocities/r-aero-rad_sec"] = r_step
    fdm["fcs/sas/elevator-pilot-rad"] = pilot_step
    washed, command, position = [], [], []
    for _ in range(240):
        assert fdm.run()
        washed.append(fdm["fcs/sas/r-washed"])
        command.append(fdm["fcs/sas/rudder-cmd-rad"])
        position.append(fdm["fcs/sas/elevator-pos-rad"])
    t = dt * (np.arange(1, 241) - 0.5)
    assert np.allclose(washed, r_step * np.exp(-t / 1.0), rtol=0, atol=1e-4 * r_step)
    assert np.allclose(command, 0.5 * np.array(washed), rtol=1e-12)
    assert np.allclose(position, pilot_step * (1.0 - np.exp(-20.0 * t)), rtol=0, atol=5e-3 * pilot_step)
    assert washed[-1] < 0.15 * r_step           # a steady yaw rate is washed out after 2 s


def test_jsbsim_actuator_holds_its_rate_and_position_limits(jsbsim, tmp_path):
    fdm = load_in_jsbsim(jsbsim, tmp_path, with_test_inputs(jsbsim_system(real_loop_schedule())))
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = 20000.0, 0.5
    assert fdm.run_ic()
    dt = fdm.get_delta_t()
    fdm["fcs/sas/elevator-pilot-rad"] = 1.0   # far beyond 25 deg
    position = []
    for _ in range(120):
        assert fdm.run()
        position.append(fdm["fcs/sas/elevator-pos-rad"])
    rate = np.diff([0.0] + position) / dt
    limit, clip = math.radians(60.0), math.radians(25.0)
    assert np.max(rate) == pytest.approx(limit, rel=1e-9)
    assert np.all(rate <= limit * (1 + 1e-9))
    reach = int(np.argmax(np.array(position) >= clip - 1e-12))
    assert reach * dt == pytest.approx(clip / limit, abs=2 * dt)    # a ramp at the rate limit to the stop
    assert max(position) == pytest.approx(clip, rel=1e-12) and position[-1] == pytest.approx(clip, rel=1e-12)


def test_gains_json_is_indented_for_people_and_compact_above_results_jsons_size():
    """gains.json follows results.json's rule: indented up to INDENTED_MAX_CONDITIONS
    conditions, compact above (the same numbers either way)."""
    import json as _json

    from fcs_design.design.schedule import GainSchedule, ScheduledCondition
    from fcs_design.io.export import gains_json
    from fcs_design.io.results import INDENTED_MAX_CONDITIONS

    def schedule(n):
        conditions = tuple(ScheduledCondition(f"P{i}", 1000.0 + 10.0 * i, 0.7, 20000.0 + i, {"K_q": 0.1 + 1e-3 * i})
                           for i in range(n))
        return GainSchedule("demo", "per_condition", ("K_q",), conditions, {}, 20000.0)

    small, big = gains_json(schedule(INDENTED_MAX_CONDITIONS)), gains_json(schedule(INDENTED_MAX_CONDITIONS + 1))
    assert small.count("\n") > 8 * INDENTED_MAX_CONDITIONS and big.count("\n") == 1
    read = _json.loads(big)
    assert [c["gains"]["K_q"] for c in read["conditions"]] == [0.1 + 1e-3 * i for i in range(INDENTED_MAX_CONDITIONS + 1)]
    assert _json.loads(small)["conditions"] == read["conditions"][:-1]
