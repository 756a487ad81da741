"""LQG/LTR as a solve designer: its compensator closed by the check, exported, and flown in JSBSim."""

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import fcs_design as fd
from fcs_design.design.designers import designer_entry
from fcs_design.design.run import solve_problem
from fcs_design.laws.closed_loop import build
from fcs_design.laws.registry import LAWS
from jsbsim_xml import gain_at

ROOT = Path(__file__).resolve().parents[1]
LQG_PROBLEM = ROOT / "problems" / "seed_fighter_lqg.yaml"


@pytest.fixture(scope="module")
def lqg():
    # solved once for this file and tests/test_lqg_pilot_command.py (tests/solved_runs.py)
    from solved_runs import lqg as solved_lqg

    return solved_lqg()


def test_it_is_registered_and_says_it_poses_nothing_it_cannot():
    entry = designer_entry("lqg_ltr")
    assert entry.capabilities == frozenset()            # per condition only: no robust, margins, envelope
    assert {"recovery", "measurement_noise_deg", "max_pole_radps", "q_max_degps"} <= set(entry.settings)


def test_the_check_closes_the_compensator_assembled_by_hand(lqg):
    problem = fd.load_problem(LQG_PROBLEM)      # its own loop: no compensator
    comps = {c.axis: c for c in lqg.design.compensators}
    assert set(comps) == {"longitudinal", "lateral"} and comps["lateral"].inputs == ("K_p", "K_r")
    for c, check in zip(lqg.analysis.conditions, lqg.checks):
        assert all(v == 0.0 for v in check.gains.values())        # the compensator does the work
        for axis in ("longitudinal", "lateral"):
            model = getattr(c.open_loop, axis)
            plain = build(model, tuple(g for g in problem.design.gains if LAWS[g].axis == axis), problem.loop)
            Ac, Bc, Cc, Dc = comps[axis].at(c.name).statespace()
            Y = np.array([plain.signal[g] for g in comps[axis].inputs])
            Bu = np.column_stack([plain.command[s] for s in comps[axis].outputs])
            A_cl = np.block([[plain.A + Bu @ Dc @ Y, Bu @ Cc], [Bc @ Y, Ac]])
            got = getattr(check.closed_loop, axis).A
            assert got.shape == A_cl.shape
            expected = np.sort_complex(np.linalg.eigvals(A_cl))
            np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(got)), expected, rtol=1e-9, atol=1e-9)


def test_seed_fighter_lqg_is_level1_and_ready_by_the_check_with_its_recovered_margins(lqg):
    assert lqg.all_level1 and lqg.ready
    for loops in lqg.margins.values():
        assert set(loops) == {"pitch", "roll", "yaw"}
        assert all(abs(m.phase_margin_deg) > 45.0 for m in loops.values())
    # what it leaves to the check is said, requirement by requirement
    assert any("lqg_ltr designer cannot pose CAP" in w for w in lqg.warnings)
    # the Kalman filter's own poles (10^5-10^6 rad/s) were residualised: what is checked is realisable
    for record in lqg.design.report["conditions"]:
        for axis in ("longitudinal", "lateral"):
            assert record[axis]["fastest_pole_kept_radps"] <= 100.0
            assert min(record[axis]["residualised_poles_radps"]) > 100.0


def test_the_exports_hold_the_compensator_the_check_closed(lqg):
    from fcs_design.io.export import export_files
    from fcs_design.io.results import solve_record
    from fcs_design.report.render import gain_schedule

    files = export_files(gain_schedule(lqg, solve_record(lqg)))
    doc = json.loads(files["gains.json"])
    lon = {c.axis: c for c in lqg.design.compensators}["longitudinal"]
    for cond in doc["conditions"]:
        A, B, C, D = lon.at(cond["name"]).statespace()
        rec = next(r for r in cond["compensators"] if r["axis"] == "longitudinal")
        np.testing.assert_array_equal(np.array(rec["A"]), A)
        np.testing.assert_array_equal(np.array(rec["D"]), D)
    header, *rows = [line.split(",") for line in files["gains.csv"].splitlines()]
    col = header.index("compensator_lon_A11")
    assert [float(r[col]) for r in rows] == [lon.at(n).statespace()[0][0, 0] for n in ("C1", "C2", "C3")]
    # the JSBSim realisation: per state a summer of gained signals into an integrator; rebuilt from the XML
    # tables at each condition's qbar it is the checked compensator
    root = ET.fromstring(files["fcs_jsbsim.xml"])
    channel = next(ch for ch in root.iter("channel") if ch.get("name") == "SAS longitudinal compensator")
    qbar_psf = {c.name: c.condition.dynamic_pressure_pa / 47.88025898 for c in lqg.analysis.conditions}

    def coefficient(name, condition):
        return gain_at(channel, name, qbar_psf[condition])[1]

    n = lon.order
    assert [e.tag for e in channel].count("integrator") == n
    for name in ("C1", "C2", "C3"):
        A, B, C, D = lon.at(name).statespace()
        rebuilt = np.array([[coefficient(f"SAS longitudinal compensator x{i + 1} rate x{j + 1}", name)
                             for j in range(n)] for i in range(n)])
        np.testing.assert_allclose(rebuilt, A, rtol=1e-12, atol=1e-15)
        Bx = [coefficient(f"SAS longitudinal compensator x{i + 1} rate y1", name) for i in range(n)]
        np.testing.assert_allclose(Bx, B[:, 0], rtol=1e-12, atol=1e-15)
        Cx = [coefficient(f"SAS longitudinal compensator elevator output x{j + 1}", name) for j in range(n)]
        np.testing.assert_allclose(Cx, C[0], rtol=1e-12, atol=1e-15)
    # its output joins the elevator's SAS command
    summer = next(e for e in root.iter("summer") if e.get("name") == "SAS pitch command")
    assert "fcs/sas/elevator-compensator-rad" in [i.text for i in summer.findall("input")]


def test_the_surface_history_includes_the_compensators_command(lqg):
    # ideal surfaces: the deflection is the pilot's command plus the compensator's (the laws' gains are 0)
    flown = lqg.responses["pitch_pulse"]
    closed, opened = flown["closed_loop"].surfaces["elevator"], flown["open_loop"].surfaces["elevator"]
    pilot = np.where((flown["closed_loop"].time_s >= 0.0) & (flown["closed_loop"].time_s < 1.0), math.radians(-2.0), 0.0)
    np.testing.assert_allclose(opened.deflection_rad[0], pilot, atol=1e-15)       # SAS off: the pilot alone
    assert np.max(np.abs(closed.deflection_rad[0] - pilot)) > math.radians(0.1)


@pytest.mark.slow
# fly's figure per condition is made, not rasterised (conftest's unrendered_figures): its
# pixels are not read here; tests/test_fly.py's end-to-end test renders and reads one
def test_fly_flies_the_compensator_as_the_linear_model_predicts(tmp_path, capsys, unrendered_figures):
    import yaml

    from fcs_design.commands import fly

    # C1 and C3 (the subsonic and the supersonic end; the design is per condition, so theirs
    # are the three-condition problem's compensators, exported as q-bar tables all the same):
    # each condition flown costs about 4 s of CPU in JSBSim and the fits
    data = yaml.safe_load(LQG_PROBLEM.read_text())
    data["aircraft"] = str((LQG_PROBLEM.parent / data["aircraft"]).resolve())
    data["conditions"] = [c for c in data["conditions"] if c["name"] in ("C1", "C3")]
    path = tmp_path / "seed_fighter_lqg.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    rc = fly.main([str(path), "--out", str(tmp_path / "fly"), "--no-study"])
    assert rc == 0, capsys.readouterr()
    record = json.loads((tmp_path / "fly" / "fly.json").read_text())
    assert [c["name"] for c in record["conditions"]] == ["C1", "C3"]
    closed = [m for c in record["conditions"] for m in c["modes"]
              if m["loop"] == "closed" and m["mode"] in ("short_period", "dutch_roll")]
    assert len(closed) == 4
    # measured on 2026-12-19: damping within 2.1 %, frequency within 1 % at every condition
    assert all(abs(m["relative_error"]["damping_ratio"]) < 0.05 for m in closed)
    assert all(abs(m["relative_error"]["natural_frequency_radps"]) < 0.03 for m in closed)
    xml = (tmp_path / "fly" / "fcs_jsbsim.xml").read_text()
    assert "SAS lateral compensator" in xml


def test_check_refuses_a_compensators_gains_file_rather_than_grading_its_zero_gains(lqg, tmp_path, capsys):
    from fcs_design.commands import check, cli
    from fcs_design.io.export import export_files
    from fcs_design.io.results import solve_record
    from fcs_design.report.render import gain_schedule, loop_markdown

    gains = tmp_path / "gains.json"
    gains.write_text(export_files(gain_schedule(lqg, solve_record(lqg)))["gains.json"])
    with pytest.raises(SystemExit) as exit_info:
        cli.run(check.main, [str(LQG_PROBLEM), str(gains), "--out", str(tmp_path / "out")])
    assert exit_info.value.code == 2
    assert "dynamic compensator" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
    # the report's loop section says what the compensators are
    text = loop_markdown(solve_record(lqg)["loop"])
    assert "lateral dynamic compensator" in text and "order 2" in text
