"""``python -m fcs_design.solve``: exit codes, files written, exports agreeing with gains.json."""

import csv
import json
import xml.etree.ElementTree as ET

import pytest

from fcs_design.commands import cli, solve

from conftest import SEED_PROBLEM
from test_cli_bad_input import problem_file

PSF = 47.88025898


def run_solve(args, capsys):
    with pytest.raises(SystemExit) as info:
        cli.run(solve.main, [str(a) for a in args])
    captured = capsys.readouterr()
    return info.value.code, captured.out, captured.err


# The seed's report rasterises one figure of each kind it draws: the four design figures
# (read below), the three pilot figures, one static derivative and a longitudinal and a
# lateral response; the other five static derivatives and three responses, the same
# drawing code on other columns and manoeuvres, are made but not rasterised (about 2.5 s of
# CPU; tests/test_report_worker.py renders a static and a response figure too).
RASTERISED = {"poles.png", "cap_zeta.png", "dutch_roll.png", "gains_qbar.png", "bandwidth.png", "dropback.png",
              "roll_performance.png", "static_Cm_alpha.png", "response_pitch_step.png", "response_aileron_step.png"}


@pytest.fixture(scope="module")
def seed_solved(tmp_path_factory):
    from conftest import _unrendered_png
    from fcs_design.report import render

    def some_rendered(figures):
        return [(name, caption, (render.png if name in RASTERISED else _unrendered_png)(fig))
                for name, caption, fig in figures]

    out = tmp_path_factory.mktemp("solve")
    with pytest.MonkeyPatch.context() as patch, pytest.raises(SystemExit) as info:
        patch.setattr(render, "_rendered", some_rendered)
        cli.run(solve.main, [str(SEED_PROBLEM), "--out", str(out)])
    assert info.value.code == 0
    drawn = {p.name for p in (out / "figures").iterdir() if len(p.read_bytes()) > 5000}
    assert drawn == RASTERISED                     # every kind the report draws is rasterised here
    return out


def test_results_come_from_the_independent_check(seed_solved):
    results = json.loads((seed_solved / "results.json").read_text())
    assert results["all_level1"] is True
    for c in results["conditions"]:
        cl = c["closed_loop"]
        assert cl["level"] == 1 and cl["level1"] and cl["failures"] == []
        assert len(cl["eigenvalues"]["longitudinal"]) == 4 and len(cl["eigenvalues"]["lateral"]) == 4
        for mode in ("short_period", "phugoid", "roll_subsidence", "dutch_roll", "spiral"):
            assert cl[mode]["level"] == 1, (c["name"], mode)
        assert set(c["gains"]) == {"K_q", "K_r", "K_p"}
    d = results["design"]
    assert d["schedule"] == "per_condition" and d["feasible"] and d["solver"]["success"]
    assert d["size"]["conditions"] == 3 and d["size"]["variables"] > 0 and d["size"]["constraints"] > 0


def test_exports_parse_and_agree_with_gains_json(seed_solved):
    gains = json.loads((seed_solved / "gains.json").read_text())
    results = json.loads((seed_solved / "results.json").read_text())
    by_name = {c["name"]: c for c in gains["conditions"]}
    assert set(by_name) == {"C1", "C2", "C3"}
    for c in results["conditions"]:
        assert by_name[c["name"]]["gains"] == pytest.approx(c["gains"], rel=1e-9)
        assert by_name[c["name"]]["dynamic_pressure_pa"] == pytest.approx(c["dynamic_pressure_pa"], rel=1e-6)
    with open(seed_solved / "gains.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert list(rows[0]) == ["name", "altitude_m", "mach", "dynamic_pressure_pa", "K_q", "K_r", "K_p"]
    for row in rows:
        for g in ("K_q", "K_r", "K_p"):
            assert float(row[g]) == by_name[row["name"]]["gains"][g]
    root = ET.parse(seed_solved / "fcs_jsbsim.xml").getroot()
    assert root.tag == "system"
    tables = root.findall(".//scheduled_gain/table")
    assert len(tables) == 3
    qbar_to_gains = {round(c["dynamic_pressure_pa"] / PSF, 6): c["gains"] for c in gains["conditions"]}
    for sg in root.findall(".//scheduled_gain"):
        table = sg.find("table")
        assert table.find("independentVar").text.strip() == "aero/qbar-psf"
        rows = [list(map(float, line.split())) for line in table.find("tableData").text.strip().splitlines()]
        breakpoints = [r[0] for r in rows]
        assert all(a < b for a, b in zip(breakpoints, breakpoints[1:]))
        feedback = sg.find("input").text.strip()
        gain = {"velocities/q-aero-rad_sec": "K_q", "velocities/p-aero-rad_sec": "K_p",
                "velocities/r-aero-rad_sec": "K_r"}[feedback]
        for q_psf, value in rows:
            assert value == pytest.approx(qbar_to_gains[round(q_psf, 6)][gain], rel=1e-9)
    # the tables are the only components: JSBSim holds a table's end values beyond its
    # breakpoints (flown in tests/test_jsbsim_solve_exports.py), so nothing else may act
    channels = root.findall("channel")
    assert [c.get("name") for c in channels] == ["SAS pitch", "SAS roll", "SAS yaw"]
    assert all([child.tag for child in c] == ["scheduled_gain"] for c in channels)


def test_report_links_its_figures(seed_solved):
    report = (seed_solved / "report.md").read_text()
    for name in ("poles", "cap_zeta", "dutch_roll", "gains_qbar"):
        assert (seed_solved / "figures" / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
        assert f"(figures/{name}.png)" in report
    assert "Every condition reaches Level 1" in report


def test_impossible_limits_exit_1_with_diagnosis_and_no_gain_files(tmp_path, capsys, unrendered_figures):
    # the report is written (report.md asserted), its figures not rasterised: they are not read here
    path = problem_file(tmp_path, lambda d: d.update({"design": {"limits": {"K_r": [0.0, 0.05]}}}))
    out = tmp_path / "out"
    code, stdout, stderr = run_solve([path, "--out", out], capsys)
    assert code == 1
    assert "C3: Dutch-roll damping ratio ζd, minimum violated by" in stderr
    assert "C1: best level reached 2" in stderr
    results = json.loads((out / "results.json").read_text())
    assert results["all_level1"] is False and results["design"]["relaxed"] is True
    assert (out / "report.md").exists()
    for name in ("gains.json", "gains.csv", "fcs_jsbsim.xml"):
        assert not (out / name).exists()


@pytest.mark.parametrize("schedule", ["fixed", "qbar"])
def test_other_schedules_from_the_command_line(tmp_path, capsys, schedule):
    path = problem_file(tmp_path, lambda d: d.update({"design": {"schedule": schedule}}))
    code, stdout, _ = run_solve([path, "--out", tmp_path / "o", "--no-report"], capsys)
    assert code == 0 and f"{schedule} schedule" in stdout
    assert not (tmp_path / "o" / "report.md").exists()
    results = json.loads((tmp_path / "o" / "results.json").read_text())
    assert results["design"]["coefficients"].keys() == {"K_q", "K_r", "K_p"}
    assert ET.parse(tmp_path / "o" / "fcs_jsbsim.xml").getroot().tag == "system"
