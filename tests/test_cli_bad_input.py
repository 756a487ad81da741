"""Bad input: one line on stderr naming file, field and valid range; exit 2; no files."""

import shutil
import subprocess
import sys

import pytest
import yaml

from fcs_design.commands import analyze, cli, solve

from conftest import ROOT, SEED_PROBLEM

GOOD = yaml.safe_load(SEED_PROBLEM.read_text())


def problem_file(tmp_path, mutate=None, text=None):
    """A copy of the seed problem next to a copy of its aircraft, mutated."""
    shutil.copytree(ROOT / "data" / "seed_fighter", tmp_path / "data" / "seed_fighter")
    (tmp_path / "problems").mkdir()
    path = tmp_path / "problems" / "p.yaml"
    if text is None:
        data = yaml.safe_load(SEED_PROBLEM.read_text())
        if mutate:
            mutate(data)
        text = yaml.safe_dump(data, sort_keys=False)
    path.write_text(text)
    return path


def run(module, args, capsys):
    with pytest.raises(SystemExit) as info:
        cli.run(module.main, [str(a) for a in args])
    captured = capsys.readouterr()
    return info.value.code, captured.out, captured.err


def cond(i, **changes):
    def mutate(d):
        d["conditions"][i].update(changes)
    return mutate


def drop(key):
    return lambda d: d.pop(key)


CASES = {
    "typo key": (cond(0, altitdue_m=5000.0), "conditions[0].altitdue_m: unknown key 'altitdue_m'"),
    "wrong type": (cond(1, mach="fast"), "conditions[1].mach: expected a finite number (0.05 <= mach <= 5)"),
    "negative altitude": (cond(0, altitude_m=-100.0), "conditions[0].altitude_m: expected 0 <= altitude_m <= 20000"),
    "above atmosphere": (cond(2, altitude_m=25000.0), "conditions[2].altitude_m: expected 0 <= altitude_m <= 20000 m (report atmosphere), got 25000"),
    "zero mach": (cond(0, mach=0.0), "conditions[0].mach: expected 0.05 <= mach <= 5, got 0"),
    "negative mach": (cond(0, mach=-0.3), "conditions[0].mach: expected 0.05 <= mach <= 5, got -0.3"),
    "unknown class": (lambda d: d["flying_qualities"].update({"class": "V"}), "flying_qualities.class: expected one of I, II-C, II-L, III, IV, got 'V'"),
    "unknown category": (lambda d: d["flying_qualities"].update({"category": "D"}), "flying_qualities.category: expected one of A, B, C, got 'D'"),
    "unknown atmosphere": (lambda d: d.update({"atmosphere": "mars"}), "atmosphere: expected one of us1976, report, got 'mars'"),
    "unknown policy": (lambda d: d.update({"extrapolation": "spline"}), "extrapolation: expected one of linear, clamp, error, got 'spline'"),
    "error policy outside table": (lambda d: d.update({"extrapolation": "error"}), "conditions[2]: longitudinal table covers altitude 0-10 km"),
    "missing conditions": (drop("conditions"), "conditions: required field is missing"),
    "duplicate names": (cond(1, name="C1"), "conditions[1].name: expected unique condition names"),
    "unknown schedule": (lambda d: d.update({"design": {"schedule": "gain_scheduled"}}), "design.schedule: expected one of per_condition, fixed, qbar, got 'gain_scheduled'"),
    "limits min > max": (lambda d: d.update({"design": {"limits": {"K_q": [0.5, -0.5]}}}), "design.limits.K_q: expected min <= max, got [0.5, -0.5]"),
    "negative margin": (lambda d: d.update({"design": {"margin": -0.1}}), "design.margin: expected 0 <= margin <= 0.45, got -0.1"),
    "unknown objective": (lambda d: d.update({"design": {"objective": "fast"}}), "design.objective: expected one of min_effort, max_margin"),
    # theta is a pitch outer loop (K_theta) since issue 21; phi is the roll loop's, not pitch's
    "bad feedback": (lambda d: d.update({"design": {"feedback": {"pitch": ["phi"]}}}), "design.feedback.pitch: expected a list of states from q, alpha, theta"),
    "unknown linear model": (lambda d: d.update({"linear_model": "textbook"}), "linear_model: expected one of standard, report, got 'textbook'"),
    "phase of another category": (lambda d: d["flying_qualities"].update({"flight_phase": "PA"}), "flying_qualities.flight_phase: expected one of CO, GA, WD, AR, RC, RR, TF, AS, FF, got 'PA'"),
}


@pytest.mark.parametrize("module", [analyze, solve], ids=["analyze", "solve"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_problem_field(tmp_path, capsys, module, case):
    mutate, expected = CASES[case]
    path = problem_file(tmp_path, mutate)
    out = tmp_path / "out"
    code, stdout, stderr = run(module, [path, "--out", out], capsys)
    assert code == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith(f"error: {path}: ")
    assert expected in lines[0]
    assert "Traceback" not in stderr
    assert not out.exists()


def test_yaml_syntax_error(tmp_path, capsys):
    path = problem_file(tmp_path, text="name: x\nconditions: [\n  {name: C1, altitude_m: 5000\n")
    code, _, err = run(analyze, [path, "--out", tmp_path / "o"], capsys)
    assert code == 2 and "YAML syntax error at line" in err and len(err.strip().splitlines()) == 1


def test_missing_file(tmp_path, capsys):
    code, _, err = run(analyze, [tmp_path / "none.yaml"], capsys)
    assert code == 2 and "cannot read file" in err and str(tmp_path / "none.yaml") in err


def test_bad_table_is_named(tmp_path, capsys):
    path = problem_file(tmp_path)
    table = tmp_path / "data" / "seed_fighter" / "lateral.csv"
    table.write_text(table.read_text().replace("-0.001162", "oops", 1))
    code, _, err = run(analyze, [path, "--out", tmp_path / "o"], capsys)
    assert code == 2 and f"{table}: row 2, column Cl_beta: expected a finite number, got 'oops'" in err
    assert not (tmp_path / "o").exists()


def test_bad_aircraft_field(tmp_path, capsys):
    path = problem_file(tmp_path)
    ac = tmp_path / "data" / "seed_fighter" / "aircraft.yaml"
    ac.write_text(ac.read_text().replace("mass_kg: 6000.0", "mass_kg: -6000.0"))
    code, _, err = run(analyze, [path, "--out", tmp_path / "o"], capsys)
    assert code == 2 and f"{ac}: mass.mass_kg: expected 0 < mass_kg <= 2e+06 kg, got -6000" in err


# analyze's figures made, not rasterised (conftest's unrendered_figures): only the exit code and results.json are read
def test_copied_problem_resolves_paths_from_its_own_folder(tmp_path, capsys, unrendered_figures):
    path = problem_file(tmp_path)
    code, out, _ = run(analyze, [path, "--out", tmp_path / "o"], capsys)
    assert code == 0 and (tmp_path / "o" / "results.json").exists()


def test_subprocess_prints_no_traceback(tmp_path):
    path = problem_file(tmp_path, cond(0, mach=-1.0))
    proc = subprocess.run([sys.executable, "-m", "fcs_design.analyze", str(path), "--out", str(tmp_path / "o")],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists()


# --- issue 12: bounded input, refused values, safe names, exit codes ----------------------

import copy
import json
import os
import signal
import stat
import time

import numpy as np

from fcs_design import fields

B747 = yaml.safe_load((ROOT / "problems" / "b747_etkin.yaml").read_text())


def one_line_error(module, path, capsys, tmp_path, *extra):
    """Run, expect exit 2 with one line on stderr, no traceback and no output; return the line."""
    out = tmp_path / "out"
    code, stdout, stderr = run(module, [path, "--out", out, *extra], capsys)
    lines = stderr.strip().splitlines()
    assert code == 2, stderr
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    assert not out.exists()
    return lines[0]


def text_problem(tmp_path, text):
    return problem_file(tmp_path, text=text)


SEED_HEAD = ("name: p\naircraft: ../data/seed_fighter/aircraft.yaml\natmosphere: report\n"
             "flying_qualities: {class: IV, category: A}\n")


def test_aircraft_from_dev_zero_is_refused_without_reading(tmp_path, capsys):
    path = problem_file(tmp_path, lambda d: d.update({"aircraft": "/dev/zero"}))
    line = one_line_error(analyze, path, capsys, tmp_path)
    assert line == "error: /dev/zero: cannot read aircraft file: expected a regular file, got a character device"


def test_fifo_problem_is_refused_without_blocking(tmp_path, capsys):
    fifo = tmp_path / "p.yaml"
    os.mkfifo(fifo)
    line = one_line_error(analyze, fifo, capsys, tmp_path)     # would block forever if opened
    assert line.endswith("cannot read file: expected a regular file, got a FIFO")


def test_folder_as_table_is_refused(tmp_path, capsys):
    path = problem_file(tmp_path)
    table = tmp_path / "data" / "seed_fighter" / "lateral.csv"
    table.unlink()
    table.mkdir()
    line = one_line_error(analyze, path, capsys, tmp_path)
    assert line == f"error: {table}: cannot read lateral table: expected a regular file, got a folder"


@pytest.mark.parametrize("which", ["problem", "aircraft", "table"])
def test_files_larger_than_the_limit_are_refused(tmp_path, capsys, monkeypatch, which):
    path = problem_file(tmp_path)
    target = {"problem": path, "aircraft": tmp_path / "data" / "seed_fighter" / "aircraft.yaml",
              "table": tmp_path / "data" / "seed_fighter" / "longitudinal.csv"}[which]
    monkeypatch.setattr(fields, "MAX_INPUT_BYTES", target.stat().st_size - 1)   # mocked, not a 4 MB file
    line = one_line_error(analyze, path, capsys, tmp_path)
    assert line.startswith(f"error: {target}: cannot read ") and "more than the limit of" in line
    assert fields.MAX_INPUT_BYTES != 4 * 2**20 and fields.read_input.__defaults__ == ("file", None)


def test_documented_limit_is_4_mib():
    assert fields.MAX_INPUT_BYTES == 4 * 2**20


def billion_laughs(levels=9, fanout=9):
    lines = ["a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * fanout) + "]")
    return lines, f"*a{levels - 1}"


@pytest.mark.parametrize("where", ["mach", "matrix", "name"])
def test_billion_laughs_is_refused_quickly(tmp_path, capsys, where):
    anchors, bomb = billion_laughs()            # 9**9 values once expanded
    value = {"mach": f"  - {{name: C1, altitude_m: 5000, mach: {bomb}}}\n",
             "matrix": "  - {name: C1, altitude_m: 5000, mach: 0.8, state_space: {longitudinal: "
                       f"{{states: [u, alpha, q, theta], A: {bomb}}}}}}}\n",
             "name": "  - {name: C1, altitude_m: 5000, mach: 0.8}\n"}[where]
    head = SEED_HEAD.replace("name: p", f"name: {bomb}") if where == "name" else SEED_HEAD
    text = "anchors:\n" + "\n".join("  " + l for l in anchors) + "\n" + head + "conditions:\n" + value
    path = text_problem(tmp_path, text)
    t = time.perf_counter()
    line = one_line_error(analyze, path, capsys, tmp_path)
    assert time.perf_counter() - t < 5
    assert "more than 1000000 values once its aliases are expanded" in line and len(line) < 400


def test_recursive_alias_is_refused(tmp_path, capsys):
    path = text_problem(tmp_path, SEED_HEAD + "conditions: &c [*c]\n")
    assert "an alias refers to a value that contains it" in one_line_error(analyze, path, capsys, tmp_path)


def test_deep_nesting_is_refused(tmp_path, capsys):
    deep = "[" * 40 + "]" * 40
    path = text_problem(tmp_path, SEED_HEAD + f"conditions: {deep}\n")
    assert "nested more than 32 levels deep" in one_line_error(analyze, path, capsys, tmp_path)
    very_deep = "[" * 100000 + "]" * 100000
    path.write_text(SEED_HEAD + f"conditions: {very_deep}\n")
    assert "nested more than 32 levels deep" in one_line_error(analyze, path, capsys, tmp_path)


def test_a_huge_bad_value_is_echoed_as_a_short_excerpt(tmp_path, capsys):
    path = problem_file(tmp_path, cond(0, mach="x" * 100_000))
    line = one_line_error(analyze, path, capsys, tmp_path)
    assert "conditions[0].mach: expected a finite number" in line and len(line) < 300
    path = problem_file(tmp_path / "b", cond(0, mach=list(range(5000))))
    line = one_line_error(analyze, path, capsys, tmp_path)
    assert "(a list of 5000 items)" in line and len(line) < 300


HUGE = int("9" * 400)

MORE_CASES = {
    "400-digit altitude": (cond(0, altitude_m=HUGE), "conditions[0].altitude_m: expected a finite number (0 <= altitude_m <= 20000 m (report atmosphere)), got an integer of about 400 digits"),
    "mach 1e-9": (cond(0, mach=1e-9), "conditions[0].mach: expected 0.05 <= mach <= 5, got 1e-09"),
    "mach 9.9": (cond(2, mach=9.9), "conditions[2].mach: expected 0.05 <= mach <= 5, got 9.9"),
    "mach 3 beyond the tables' lift": (cond(2, mach=3.0), "conditions[2].mach: at 14000 m, Mach 3 the longitudinal table gives CL_alpha = -0.06439 /rad, expected > 0; the table covers Mach 0.6-1.712"),
    "mach 0.06 cannot trim": (cond(2, mach=0.06), "conditions[2].mach: at 14000 m, Mach 0.06 straight and level flight needs a lift coefficient W/(q̄S) = 72, expected <= 3"),
    "max_iter 2.7": (lambda d: d.update({"design": {"max_iter": 2.7}}), "design.max_iter: expected a whole number (1 <= max_iter <= 100000), got 2.7"),
    "max_iter true": (lambda d: d.update({"design": {"max_iter": True}}), "design.max_iter: expected a whole number (1 <= max_iter <= 100000), got True"),
    "feedback [q, q]": (lambda d: d.update({"design": {"feedback": {"pitch": ["q", "q"]}}}), "design.feedback.pitch: expected each state once, got ['q', 'q']"),
    "feedback all empty": (lambda d: d.update({"design": {"feedback": {"pitch": [], "roll": [], "yaw": []}}}), "design.feedback: expected at least one state fed back"),
    "limits nan": (lambda d: d.update({"design": {"limits": {"K_q": [float("nan"), 1.0]}}}), "design.limits.K_q: expected [min, max] in rad per rad/s, finite, within +-100, got [nan, 1.0]"),
    "limits inf": (lambda d: d.update({"design": {"limits": {"K_q": [-float("inf"), float("inf")]}}}), "design.limits.K_q: expected [min, max] in rad per rad/s, finite, within +-100, got [-inf, inf]"),
    "absolute name": (lambda d: d.update({"name": "/tmp/x"}), "name: expected a name of 1 to 64 letters"),
    "escaping name": (lambda d: d.update({"name": "../../x"}), "name: expected a name of 1 to 64 letters"),
    "empty name": (lambda d: d.update({"name": ""}), "name: expected a name of 1 to 64 letters"),
    "dot name": (lambda d: d.update({"name": "."}), "name: expected a name of 1 to 64 letters"),
    "300-character name": (lambda d: d.update({"name": "n" * 300}), "name: expected a name of 1 to 64 letters"),
    "condition name with a newline": (cond(0, name="C\n1"), "conditions[0].name: expected a printable name of 1 to 64 characters"),
}


@pytest.mark.parametrize("case", sorted(MORE_CASES))
def test_more_bad_fields(tmp_path, capsys, case):
    mutate, expected = MORE_CASES[case]
    path = problem_file(tmp_path, mutate)
    line = one_line_error(solve, path, capsys, tmp_path)
    assert line.startswith(f"error: {path}: ") and expected in line, line


def test_name_refusal_makes_no_folder(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = problem_file(tmp_path, lambda d: d.update({"name": "n" * 300}))
    code, _, err = run(analyze, [path], capsys)
    assert code == 2 and not (tmp_path / "reports").exists()


def test_unsafe_file_name_without_name_is_refused(tmp_path, capsys):
    data = copy.deepcopy(GOOD)
    data.pop("name")
    path = problem_file(tmp_path, text=yaml.safe_dump(data))
    bad = path.with_name("my problem.yaml")
    path.rename(bad)
    line = one_line_error(analyze, bad, capsys, tmp_path)
    assert "name: expected a name (from the file name, as no name is given)" in line


def test_duplicate_yaml_key_is_refused(tmp_path, capsys):
    path = text_problem(tmp_path, SEED_HEAD + "conditions:\n  - {name: C1, altitude_m: 5000, mach: 0.8, mach: 0.9}\n")
    line = one_line_error(analyze, path, capsys, tmp_path)
    assert line == f"error: {path}: duplicate key 'mach' (the last would silently win) at line 6, column 45"


def state_space_problem(tmp_path, A_lon=None, B_lon=None, extra=""):
    cond_ = copy.deepcopy(B747["conditions"][0])
    lon = cond_["state_space"]["longitudinal"]
    lon["A"] = A_lon if A_lon is not None else lon["A"]
    if B_lon is not None:
        lon["B"], lon["inputs"] = B_lon, ["elevator"]
    data = {**{k: v for k, v in B747.items() if k != "conditions"}, "conditions": [cond_]}
    if extra:
        data.update(yaml.safe_load(extra))
    return problem_file(tmp_path, text=yaml.safe_dump(data, sort_keys=False))


def test_true_is_not_a_number_in_a_matrix(tmp_path, capsys):
    A = copy.deepcopy(B747["conditions"][0]["state_space"]["longitudinal"]["A"])
    A[3][2] = True
    line = one_line_error(analyze, state_space_problem(tmp_path, A), capsys, tmp_path)
    assert "conditions[0].state_space.longitudinal.A: expected numbers, got True at row 4, column 3" in line


def test_matrix_entries_are_bounded(tmp_path, capsys):
    A = copy.deepcopy(B747["conditions"][0]["state_space"]["longitudinal"]["A"])
    A[0][0] = 1e30
    line = one_line_error(analyze, state_space_problem(tmp_path, A), capsys, tmp_path)
    assert "expected finite numbers of magnitude <= 1e+06, got 1e+30 at row 1, column 1" in line


def test_zero_B_says_no_control_power(tmp_path, capsys, monkeypatch):
    import fcs_design.design.run as run_module

    monkeypatch.setattr(run_module, "solve_problem", lambda *a, **k: pytest.fail("designed before refusing"))
    path = state_space_problem(tmp_path, extra="design: {feedback: {pitch: [], roll: [p], yaw: [r]}}")
    data = yaml.safe_load(path.read_text())
    ss = data["conditions"][0]["state_space"]
    ss.pop("longitudinal")             # the 747's lateral open loop is Level 3 (Dutch roll)
    ss["lateral"].update({"B": [[0.0, 0.0]] * 4, "inputs": ["aileron", "rudder"]})
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    line = one_line_error(solve, path, capsys, tmp_path)
    assert line == (f"error: {path}: conditions[0].state_space.lateral.B: condition 'cruise': the aileron has "
                    "no control power (its column of B is all zeros), so K_p cannot change the lateral modes, "
                    "which are not Level 1 open loop")


# analyze's figures made, not rasterised (conftest's unrendered_figures): only exit codes and file names are read
def test_utf8_bom_in_a_table_is_accepted(tmp_path, capsys, unrendered_figures):
    path = problem_file(tmp_path)
    table = tmp_path / "data" / "seed_fighter" / "lateral.csv"
    table.write_bytes(b"\xef\xbb\xbf" + table.read_bytes())
    code, _, err = run(analyze, [path, "--out", tmp_path / "o"], capsys)
    assert code == 0, err


def test_duplicate_table_column_is_refused(tmp_path, capsys):
    path = problem_file(tmp_path)
    table = tmp_path / "data" / "seed_fighter" / "lateral.csv"
    lines = table.read_text().splitlines()
    lines = [l + "," + l.split(",")[2] for l in lines]     # CY_beta twice
    table.write_text("\n".join(lines) + "\n")
    line = one_line_error(analyze, path, capsys, tmp_path)
    assert line == f"error: {table}: duplicate column 'CY_beta' in the header"


def test_singular_inertia_is_refused(tmp_path, capsys):
    path = problem_file(tmp_path)
    ac = tmp_path / "data" / "seed_fighter" / "aircraft.yaml"
    ac.write_text(ac.read_text().replace("Ixz_kgm2: 0.0", "Ixz_kgm2: 14420.0"))
    line = one_line_error(analyze, path, capsys, tmp_path)
    assert f"{ac}: mass.Ixz_kgm2: expected Ixz^2 < Ix Iz" in line


def test_two_conditions_at_one_point_are_refused_before_designing(tmp_path, capsys, monkeypatch):
    import fcs_design.design.run as run_module

    monkeypatch.setattr(run_module, "solve_problem", lambda *a, **k: pytest.fail("designed before refusing"))

    def same_point(d):
        d["conditions"] = [{"name": "A", "altitude_m": 5000.0, "mach": 0.8},
                           {"name": "B", "altitude_m": 5000.0, "mach": 0.8}]
    path = problem_file(tmp_path, same_point)
    line = one_line_error(solve, path, capsys, tmp_path)
    assert "conditions: cannot export a per_condition gain schedule: conditions A and B are at the same altitude" in line
    # the same conditions with a schedule the export can represent are designed and exported;
    # with a design margin of 0.05 rather than the default 0.1, which IPOPT reaches on these
    # two coincident conditions only after restarts (2.2 s of CPU at 8a3d075, 4 s before;
    # 0.3 s with 0.05, 2026-12-20)
    path = problem_file(tmp_path / "q", lambda d: (same_point(d), d.update({"design": {"schedule": "qbar",
                                                                                        "margin": 0.05}})))
    monkeypatch.undo()
    code, _, err = run(solve, [path, "--out", tmp_path / "q" / "out", "--no-report"], capsys)
    assert code == 0 and "cannot export" not in err, err
    assert (tmp_path / "q" / "out" / "fcs_jsbsim.xml").is_file()


def test_same_qbar_conditions_are_designed_and_exported_over_altitude_and_mach(tmp_path, capsys):
    """Two conditions at one q̄, not on a grid: refused before the Mach-aware schedule, exported now."""
    def same_qbar(d):
        d["conditions"] = [{"name": "A", "altitude_m": 5000.0, "mach": 0.8},
                           {"name": "B", "altitude_m": 7000.0, "mach": 0.91767}]
    path = problem_file(tmp_path, same_qbar)
    code, _, err = run(solve, [path, "--out", tmp_path / "out", "--no-report"], capsys)
    assert code == 0, err
    text = (tmp_path / "out" / "fcs_jsbsim.xml").read_text()
    assert ("A and B share one dynamic pressure" in text or "B and A share one dynamic pressure" in text)
    assert 'lookup="column"' in text


def test_unstable_unidentified_condition_is_never_level1(tmp_path, capsys):
    path = problem_file(tmp_path)
    table = tmp_path / "data" / "seed_fighter" / "longitudinal.csv"
    rows = [l.split(",") for l in table.read_text().splitlines()]
    k = rows[0].index("Cm_alpha")
    for r in rows[1:]:
        r[k] = "0.02"                                       # statically unstable, per degree
    table.write_text("\n".join(",".join(r) for r in rows) + "\n")
    out = tmp_path / "out"
    code, stdout, _ = run(solve, [path, "--out", out, "--no-report"], capsys)
    assert code == 1
    record = json.loads((out / "results.json").read_text())
    assert all(c["closed_loop"]["level"] != 1 for c in record["conditions"])
    assert not any(l.split()[:2] == ["C1", "worst"] and l.endswith("L1") for l in stdout.splitlines())


# analyze's figures made, not rasterised (conftest's unrendered_figures): only exit codes and file names are read
def test_analyze_strict(tmp_path, capsys, unrendered_figures):
    path = problem_file(tmp_path)       # the seed's open loop is Level 2 at C1
    code, _, err = run(analyze, [path, "--out", tmp_path / "a"], capsys)
    assert code == 0
    code, _, err = run(analyze, [path, "--out", tmp_path / "b", "--strict"], capsys)
    assert code == 1 and "open loop not Level 1 at C1" in err


@pytest.mark.parametrize("module", [analyze, solve], ids=["analyze", "solve"])
def test_version_and_help(capsys, module):
    from fcs_design import __version__

    code, out, _ = run(module, ["--version"], capsys)
    assert code == 0 and __version__ in out
    code, out, _ = run(module, ["--help"], capsys)
    assert code == 0 and "reports/<name>/ under the current directory" in " ".join(out.split())
    assert "Exit codes:" in out


def test_python_m_fcs_design_lists_the_commands():
    proc = subprocess.run([sys.executable, "-m", "fcs_design"], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0
    assert "python -m fcs_design.analyze" in proc.stdout and "python -m fcs_design.solve" in proc.stdout
