"""LQG/LTR with the pilot's command told to the estimator (issue 21's physics fix).

x̂' = A x̂ + B u_total + L (y − C x̂): the estimation error e = x − x̂ obeys e' = (A − L C) e
whatever the pilot does, so the closed loop from the pilot to the plant's states is the
LQR state-feedback loop's (sI − A + B K)⁻¹ B exactly, at any recovery gain. Without it
(``pilot_to_estimator: false``) the pilot's command is an input disturbance to the
estimator and the two differ (less as the recovery gain grows).
"""

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import fcs_design as fd
from fcs_design.design import lqg_ltr, lqr
from fcs_design.laws.closed_loop import _with_compensator
from fcs_design.laws.elements.state_space import StateSpace, matrices_tuple
from jsbsim_xml import gain_at

ROOT = Path(__file__).resolve().parents[1]
LQG_PROBLEM = ROOT / "problems" / "seed_fighter_lqg.yaml"
FREQUENCIES_RADPS = np.array([0.1, 0.5, 2.0, 8.0, 30.0])


@pytest.fixture(scope="module")
def lateral_c1():
    """seed_fighter_lqg's lateral loop at C1 and its designer settings (no solve)."""
    from fcs_design.design.run import build_plants, modelled_axes_only
    from fcs_design.qualities.analysis import analyze_problem

    problem = fd.load_problem(LQG_PROBLEM)
    analysis = analyze_problem(problem)
    config = modelled_axes_only(problem.design, analysis)
    plants = build_plants(analysis, config)
    return plants.axis("lateral").loops[0], dict(config.designer_settings), dict(plants.surface_limits_rad)


def _frf(A, b, w):
    return np.array([np.linalg.solve(1j * x * np.eye(A.shape[0]) - A, b) for x in w])


def _full_order_element(loop, comp, pilot):
    """The full-order compensator as the loop element (no residualisation), told ``pilot``'s commands."""
    columns = [loop.surfaces.index(s) for s in pilot]
    zeros = np.zeros((comp.C.shape[0], comp.B.shape[1]))
    point = ("C1", matrices_tuple(comp.A), matrices_tuple(comp.B), matrices_tuple(comp.C), matrices_tuple(zeros))
    if pilot:
        point += (matrices_tuple(comp.B_pilot[:, columns]), matrices_tuple(np.zeros((comp.C.shape[0], len(pilot)))))
    return StateSpace("lateral", tuple(loop.gains), lqr.law_inputs(loop)[0], (point,), tuple(pilot))


def _pilot_to_states(loop, element, surface):
    closed = _with_compensator(loop, element)
    return _frf(closed.matrix({}), closed.pilot_column(surface), FREQUENCIES_RADPS)[:, :len(loop.states)]


@pytest.mark.parametrize("recovery", [1.0, 100.0])
def test_told_the_pilot_the_loop_from_the_pilot_is_the_lqr_loop_exactly(lateral_c1, recovery):
    loop, settings, limits = lateral_c1
    comp = lqg_ltr.design_compensator(loop, recovery, settings, limits)
    _, B = lqr.law_inputs(loop)
    for surface in ("aileron", "rudder"):
        lqr_loop = _frf(loop.A - B @ comp.regulator, loop.command[surface], FREQUENCIES_RADPS)
        told = _pilot_to_states(loop, _full_order_element(loop, comp, loop.surfaces), surface)
        untold = _pilot_to_states(loop, _full_order_element(loop, comp, ()), surface)
        scale = np.max(np.abs(lqr_loop))
        assert np.max(np.abs(told - lqr_loop)) / scale < 1e-9
        # the old element (measured signals only) is not the LQR loop (measured 1.7e-3 at q = 1, 1.7e-5 at q = 100)
        assert np.max(np.abs(untold - lqr_loop)) / scale > 1e-7


def _residualised_error(loop, settings, limits, comp):
    """The largest relative distance, over both pilot inputs, of the designed (residualised) element's
    loop from the pilot to the states from the LQR loop's."""
    inputs, outputs, pilot, matrices, record = lqg_ltr._points_axis(loop, settings, limits)
    assert record["full_order"] > record["order"]            # its fast modes were residualised
    element = StateSpace("lateral", inputs, outputs, (("C1",) + tuple(matrices_tuple(M) for M in matrices),), pilot)
    _, B = lqr.law_inputs(loop)
    errors = []
    for surface in ("aileron", "rudder"):
        lqr_loop = _frf(loop.A - B @ comp.regulator, loop.command[surface], FREQUENCIES_RADPS)
        got = _pilot_to_states(loop, element, surface)
        errors.append(np.max(np.abs(got - lqr_loop)) / np.max(np.abs(lqr_loop)))
    return max(errors), element


def test_the_residualised_element_with_its_pilot_feedthrough_keeps_the_lqr_loop(lateral_c1):
    loop, settings, limits = lateral_c1
    comp = lqg_ltr.design_compensator(loop, float(settings.get("recovery", 100.0)), settings, limits)
    told, element = _residualised_error(loop, settings, limits, comp)
    untold, old = _residualised_error(loop, {**settings, "pilot_to_estimator": False}, limits, comp)
    assert element.pilot == ("aileron", "rudder") and old.pilot == ()
    Bp, Dp = element.pilot_matrices()
    assert Bp.shape == (element.order, 2) and Dp.shape == (2, 2) and np.all(Dp != 0.0)
    # measured: 4.1e-6 told (the fast modes' own response lost), 5.2e-5 untold (q = 100 recovers
    # most of the LQR loop either way: the pilot's command is an input disturbance it rejects as the
    # LQR loop does)
    assert told < 1e-5 and told < 0.2 * untold


def test_pilot_to_estimator_false_keeps_the_old_element(lateral_c1):
    loop, settings, limits = lateral_c1
    inputs, outputs, pilot, matrices, _ = lqg_ltr._points_axis(loop, {**settings, "pilot_to_estimator": False},
                                                               limits)
    assert pilot == () and len(matrices) == 4
    told = lqg_ltr._points_axis(loop, settings, limits)[3]
    for old, new in zip(matrices, told[:4]):            # the same compensator on the measured signals
        np.testing.assert_allclose(old, new, rtol=1e-9, atol=1e-12)


def test_the_setting_is_a_switch(tmp_path, capsys):
    from fcs_design.commands import cli, solve

    text = LQG_PROBLEM.read_text().replace("aircraft: ../data", f"aircraft: {ROOT / 'data'}")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("p_max_degps: 100.0}", "p_max_degps: 100.0, pilot_to_estimator: 2}"))
    with pytest.raises(SystemExit) as stop:
        cli.run(solve.main, [str(bad), "--out", str(tmp_path / "out"), "--no-report"])
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pilot_to_estimator" in err[0] and "true or false" in err[0]
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def solved():
    # solved once for this file and tests/test_lqg_ltr_solve.py (tests/solved_runs.py)
    from solved_runs import lqg

    return lqg()


def test_the_full_stick_roll_banks_90_deg(solved):
    # measured: 1.24 / 1.29 / 1.25 s at C1-C3 (Class IV Category A, Level 1 <= 1.3 s)
    from fcs_design.io.results import solve_record

    record = solve_record(solved)
    for c in record["conditions"]:
        t90 = c["authority"]["full_stick_roll"]["closed_loop"]["time_to_bank_s"]["90"]
        assert t90 is not None and 1.0 < t90 <= 1.3
        assert c["criteria"]["roll_performance"]["level"] == 1


def test_the_closed_loop_per_pilot_input_holds_the_compensators_rows(solved):
    from fcs_design.qualities.pilot_paths import pilot_paths

    lat = {c.axis: c for c in solved.design.compensators}["lateral"]
    assert lat.pilot == ("aileron", "rudder")
    condition = solved.analysis.conditions[0]
    path = pilot_paths(condition, solved.checks[0].gains, solved.analysis.problem.loop)["lateral"]
    Bp, _ = lat.at(condition.name).pilot_matrices()
    np.testing.assert_allclose(path.inputs["aileron"][-lat.order:], Bp[:, 0], rtol=1e-12)


def test_the_exports_feed_the_pilots_command_to_the_compensator(solved):
    from fcs_design.io.export import export_files
    from fcs_design.io.results import solve_record
    from fcs_design.report.render import gain_schedule

    files = export_files(gain_schedule(solved, solve_record(solved)))
    lat = {c.axis: c for c in solved.design.compensators}["lateral"]
    doc = json.loads(files["gains.json"])
    for cond in doc["conditions"]:
        rec = next(r for r in cond["compensators"] if r["axis"] == "lateral")
        Bp, Dp = lat.at(cond["name"]).pilot_matrices()
        assert rec["pilot_inputs"] == ["aileron", "rudder"]
        np.testing.assert_array_equal(np.array(rec["B_pilot"]), Bp)
        np.testing.assert_array_equal(np.array(rec["D_pilot"]), Dp)
    header, *rows = [line.split(",") for line in files["gains.csv"].splitlines()]
    col = header.index("compensator_lat_Bp11")
    assert [float(r[col]) for r in rows] == [lat.at(n).pilot_matrices()[0][0, 0] for n in ("C1", "C2", "C3")]
    # JSBSim: each state's summer reads the pilot's command property (declared: the aircraft writes it)
    root = ET.fromstring(files["fcs_jsbsim.xml"])
    assert "fcs/sas/aileron-pilot-rad" in [p.text for p in root.findall("property")]
    channel = next(ch for ch in root.iter("channel") if ch.get("name") == "SAS lateral compensator")
    qbar_psf = {c.name: c.condition.dynamic_pressure_pa / 47.88025898 for c in solved.analysis.conditions}

    def coefficient(name, condition):
        comp, gain = gain_at(channel, name, qbar_psf[condition])
        assert comp is None or comp.findtext("input") == "fcs/sas/aileron-pilot-rad"
        return gain

    for name in ("C1", "C2", "C3"):
        Bp, Dp = lat.at(name).pilot_matrices()
        rebuilt = [coefficient(f"SAS lateral compensator x{i + 1} rate pilot1", name) for i in range(lat.order)]
        np.testing.assert_allclose(rebuilt, Bp[:, 0], rtol=1e-12, atol=1e-15)
        through = coefficient("SAS lateral compensator aileron output pilot1", name)
        assert through == pytest.approx(Dp[0, 0], rel=1e-12, abs=1e-15)


def test_the_generated_aircraft_writes_the_pilots_command_the_compensator_reads(solved):
    from fcs_design.io.export import export_files
    from fcs_design.io.results import solve_record
    from fcs_design.report.render import gain_schedule
    from fcs_design.sim.aircraft_xml import aircraft_files

    sas = export_files(gain_schedule(solved, solve_record(solved)))["fcs_jsbsim.xml"]
    files = aircraft_files(solved.analysis.problem, sas)
    text = next(v for k, v in files.items() if k.endswith(".xml") and "fdm_config" in v)
    root = ET.fromstring(text)
    written = [e.findtext("output") for e in root.iter("summer")]
    assert {f"fcs/sas/{s}-pilot-rad" for s in ("elevator", "aileron", "rudder")} <= set(written)
