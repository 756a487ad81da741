"""Reliability II (issue 22): nothing deleted that we did not write, every input bounded, every crash named.

Each test is one adversarial case of the README's reliability section, with what it gets.
"""

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

import fcs_design as fd
from fcs_design.commands import analyze, check, cli, fly, solve
from fcs_design.errors import InputError, Interrupted
from fcs_design.io import outputs
from fcs_design.io.bounds import Bounds, check_work
from fcs_design.fields import MAX_YAML_NODES, load_yaml
from fcs_design.io.gains_input import load_gains
from fcs_design.io.outputs import MARKER, check_output_folder, write_all
from fcs_design.io.problem import load_problem

from conftest import ROOT, SEED_AIRCRAFT, SEED_PROBLEM
from test_cli_bad_input import problem_file


def run(module, args, capsys):
    with pytest.raises(SystemExit) as info:
        cli.run(module.main, [str(a) for a in args])
    captured = capsys.readouterr()
    return info.value.code, captured.out, captured.err


def seed_mapping(**extra):
    data = yaml.safe_load(SEED_PROBLEM.read_text())
    data["aircraft"] = str(SEED_AIRCRAFT)
    data.update(extra)
    return data


# --- nothing deleted that fcs-design did not write -------------------------------------------------

def test_out_with_glob_characters_never_deletes_a_users_folder(tmp_path):
    backup = tmp_path / ".mybackup.2024.old"
    backup.mkdir()
    (backup / "thesis.tex").write_text("mine")
    write_all(tmp_path / "*", {"results.json": "{}"})
    write_all(tmp_path / "*", {"results.json": "{}"})          # the second run cleans up stale temporaries
    assert (backup / "thesis.tex").read_text() == "mine"
    assert (tmp_path / "*" / "results.json").exists()


def test_stale_temporaries_are_removed_only_when_named_and_marked_as_ours(tmp_path):
    ours = tmp_path / ".out.abcd1234.new"
    ours.mkdir()
    (ours / MARKER).write_text("x")
    unmarked = tmp_path / ".out.abcd5678.old"          # the right name, but no marker: not ours
    unmarked.mkdir()
    (unmarked / "data.csv").write_text("mine")
    other = tmp_path / ".out.backup.2024.new"          # the marker, but not a name we make
    other.mkdir()
    (other / MARKER).write_text("x")
    write_all(tmp_path / "out", {"results.json": "{}"})
    assert not ours.exists()
    assert (unmarked / "data.csv").exists() and (other / MARKER).exists()


def test_solve_and_fly_default_folders_are_siblings_that_never_touch_each_other(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    reports = tmp_path / "reports"
    write_all(reports / "seed", {"results.json": "{}"})                    # solve
    write_all(reports / "seed-fly", {"fly.json": "{}"})                    # fly (its default folder)
    write_all(reports / "seed", {"results.json": "{}", "report.md": ""})   # solve again
    assert (reports / "seed-fly" / "fly.json").exists()
    write_all(reports / "seed-fly", {"fly.json": "{}"})                    # fly again
    assert (reports / "seed" / "report.md").exists()


def test_fly_default_folder_is_the_sibling(tmp_path, monkeypatch):
    import inspect

    assert 'f"{problem.name}-fly"' in inspect.getsource(fly.main)


def test_an_older_fly_subfolder_is_refused_with_its_reason(tmp_path):
    old = tmp_path / "seed" / "fly"
    write_all(old, {"fly.json": "{}"})
    with pytest.raises(InputError, match="older fcs-design fly"):
        check_output_folder(tmp_path / "seed")
    assert (old / "fly.json").exists()


def test_out_a_symlink_is_followed_and_the_set_swapped_in_at_its_target(tmp_path):
    target = tmp_path / "real"
    write_all(target, {"results.json": "old", "gains.json": "old"})
    link = tmp_path / "link"
    link.symlink_to(target, target_is_directory=True)
    write_all(link, {"results.json": "new"})
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert (target / "results.json").read_text() == "new" and not (target / "gains.json").exists()
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == [".real.lock"]


def test_out_a_symlink_to_nothing_is_refused(tmp_path):
    (tmp_path / "link").symlink_to(tmp_path / "nowhere")
    with pytest.raises(InputError, match="symbolic link to .* which does not exist"):
        check_output_folder(tmp_path / "link")


def test_out_a_300_character_name_is_refused_as_bad_input(tmp_path, capsys):
    code, _, err = run(analyze, [SEED_PROBLEM, "--out", tmp_path / ("x" * 300)], capsys)
    assert code == 2 and "--out" in err and "at most 200 bytes" in err and "Traceback" not in err
    code, _, err = run(analyze, [SEED_PROBLEM, "--out", tmp_path / ("y" * 300) / "z"], capsys)
    assert code == 2 and "--out" in err and "Traceback" not in err


def test_ctrl_c_right_after_the_swap_says_the_new_set_is_in_place(tmp_path, monkeypatch, capsys):
    write_all(tmp_path / "o", {"results.json": "old"})
    real = outputs._exchange

    def exchange_then_ctrl_c(a, b):
        done = real(a, b)
        os.kill(os.getpid(), signal.SIGINT)        # held back until the swap is over, as a real Ctrl-C
        return done

    monkeypatch.setattr(outputs, "_exchange", exchange_then_ctrl_c)
    with pytest.raises(Interrupted) as info:
        write_all(tmp_path / "o", {"results.json": "new"})
    assert info.value.written is True
    assert (tmp_path / "o" / "results.json").read_text() == "new"
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith((".new", ".old"))] == []

    def main(argv):
        write_all(tmp_path / "o", {"results.json": "newer"})
        return 0

    with pytest.raises(SystemExit) as exit_info:
        cli.run(main, [])
    assert exit_info.value.code == 130
    assert "new output set was swapped in" in capsys.readouterr().err


def test_ctrl_c_before_the_swap_leaves_the_previous_set(tmp_path, monkeypatch, capsys):
    write_all(tmp_path / "o", {"results.json": "old"})

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(outputs, "_write_tree", interrupted)

    def main(argv):
        write_all(tmp_path / "o", {"results.json": "new"})
        return 0

    with pytest.raises(SystemExit) as info:
        cli.run(main, [])
    assert info.value.code == 130 and "previous output set is untouched" in capsys.readouterr().err
    assert (tmp_path / "o" / "results.json").read_text() == "old"


# --- reads bounded by bytes read; FIFOs and devices refused ----------------------------------------

def test_gains_file_linked_to_dev_zero_or_a_fifo_is_refused_at_once(tmp_path):
    zero = tmp_path / "zero.json"
    zero.symlink_to("/dev/zero")
    with pytest.raises(InputError, match="expected a regular file, got a character device"):
        load_gains(zero, ["C1"])
    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)
    t = time.perf_counter()
    with pytest.raises(InputError, match="got a FIFO"):
        load_gains(fifo, ["C1"])
    assert time.perf_counter() - t < 1.0


def test_problem_file_a_device_is_refused(tmp_path, capsys):
    code, _, err = run(analyze, ["/dev/zero", "--out", tmp_path / "o"], capsys)
    assert code == 2 and "character device" in err


# --- bounds stated and enforced before the work ----------------------------------------------------

def _conditions(n):
    return [{"name": f"P{i}", "altitude_m": 3000.0 + i, "mach": 0.7} for i in range(n)]


def test_too_many_conditions_are_refused_before_any_is_read(tmp_path, capsys):
    data = seed_mapping(conditions=_conditions(5) + ["not even a condition"])
    with pytest.raises(InputError, match=r"conditions: 6, more than the bound of 4 .*--max-conditions"):
        load_problem(data, bounds=Bounds(max_conditions=4))
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(seed_mapping(conditions=_conditions(5))))
    code, _, err = run(solve, [path, "--out", tmp_path / "o", "--max-conditions", "4"], capsys)
    assert code == 2 and "--max-conditions" in err and not (tmp_path / "o").exists()


def test_the_default_bounds_agree(tmp_path):
    from fcs_design.io.bounds import DEFAULT_BOUNDS, response_samples

    # at the condition bound the response bound is not what refuses a plain problem
    problem = load_problem(seed_mapping(conditions=_conditions(3)))
    per_condition = response_samples(problem) // 3
    assert per_condition == 6510
    assert DEFAULT_BOUNDS.max_conditions * per_condition <= DEFAULT_BOUNDS.max_response_samples


def test_the_default_condition_bound_is_stated(tmp_path):
    data = seed_mapping(conditions=_conditions(4_001))
    t = time.perf_counter()
    with pytest.raises(InputError, match="more than the bound of 4000"):
        load_problem(data)
    assert time.perf_counter() - t < 2.0


def test_robust_work_over_all_conditions_is_bounded():
    problem = load_problem(ROOT / "problems" / "seed_fighter_robust.yaml")
    robust = problem.design.robust
    n = len(problem.conditions)
    with pytest.raises(InputError, match=r"robust design's plants.*--max-robust-design-plants"):
        check_work(problem, Bounds(max_robust_design_plants=n * (1 + robust.samples) - 1))
    with pytest.raises(InputError, match=r"check_samples.*--max-robust-check-plants"):
        check_work(problem, Bounds(max_robust_check_plants=n * robust.check_samples - 1))
    check_work(problem)          # the shipped problem is within the defaults


def test_envelope_points_and_midpoints_are_bounded():
    problem = load_problem(ROOT / "problems" / "seed_fighter_envelope.yaml")
    assert problem.design.interpolation == "altitude_mach"
    with pytest.raises(InputError, match=r"midpoints\).*--max-envelope-points"):
        check_work(problem, Bounds(max_envelope_points=len(problem.conditions) + 1))
    check_work(problem)


def test_time_response_samples_are_bounded_but_not_for_analyze(tmp_path, capsys):
    problem = load_problem(SEED_PROBLEM)
    with pytest.raises(InputError, match="time responses' samples.*--max-response-samples"):
        check_work(problem, Bounds(max_response_samples=1000))
    check_work(problem, Bounds(max_response_samples=1000), responses=False)
    code, _, err = run(solve, [SEED_PROBLEM, "--out", tmp_path / "o", "--max-response-samples", "1000"], capsys)
    assert code == 2 and "--max-response-samples" in err


def test_a_bound_option_must_be_a_positive_whole_number(tmp_path, capsys):
    code, _, err = run(analyze, [SEED_PROBLEM, "--out", tmp_path / "o", "--max-conditions", "2.5"], capsys)
    assert code == 2 and "whole number" in err


def test_the_api_takes_bounds_too():
    with pytest.raises(InputError, match="max_conditions"):
        fd.analyze(fd.load_problem(SEED_PROBLEM), bounds=Bounds(max_conditions=2))


def test_two_million_yaml_values_are_refused_fast_before_composing(tmp_path):
    path = tmp_path / "big.yaml"
    path.write_text("a: [" + ",".join(["1"] * 2_000_000) + "]\n")
    assert path.stat().st_size < 4 * 2**20
    t = time.perf_counter()
    with pytest.raises(InputError, match=f"more than {MAX_YAML_NODES} values"):
        load_yaml(path)
    assert time.perf_counter() - t < 15.0        # about 1.5 s; the node graph took 126 s


def test_a_million_brackets_do_not_crash_the_c_loader(tmp_path):
    path = tmp_path / "deep.yaml"
    path.write_text("[" * 1_000_000 + "]" * 1_000_000)
    with pytest.raises(InputError, match="nested more than 32 levels"):
        load_yaml(path)


def test_the_c_loader_is_used_and_keeps_every_refusal(tmp_path):
    from fcs_design.fields import _loader_class

    if yaml.__with_libyaml__:
        assert issubclass(_loader_class()[0], yaml.CSafeLoader)
    cases = {"a: 1\na: 2\n": "duplicate key", "a: !!python/object:os.system x\n": "could not determine",
             "a: &x [1, 2]\nb: &y [*x, *x]\nc: *c\n": "undefined alias", "\ta: 1": "YAML syntax error"}
    for text, message in cases.items():
        path = tmp_path / "t.yaml"
        path.write_text(text)
        with pytest.raises(InputError, match=message):
            load_yaml(path)
    bomb = "a: &a [1,1,1,1,1,1,1,1,1,1]\n" + "".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 10)}]\n" for i in range(6))
    (tmp_path / "bomb.yaml").write_text(bomb)
    with pytest.raises(InputError, match="once its aliases are expanded"):
        load_yaml(tmp_path / "bomb.yaml")


# --- numbers ---------------------------------------------------------------------------------------

def test_exponent_floats_are_numbers(tmp_path):
    path = tmp_path / "t.yaml"
    path.write_text("a: [6e1, 1e-3, 1.0e5, 2E+2, -3e0, .5e1, 1_000, 0x10, '6e1', 2.5]\n")
    assert load_yaml(path)["a"] == [60.0, 0.001, 1e5, 200.0, -3.0, 5.0, 1000, 16, "6e1", 2.5]


def test_an_actuator_rate_limit_written_6e1_is_read(tmp_path):
    full = (ROOT / "problems" / "seed_fighter_full.yaml").read_text().replace("rate_limit_degps: 60.0",
                                                                                "rate_limit_degps: 6e1")
    shutil_copy = problem_file(tmp_path)            # the aircraft next to it
    path = shutil_copy.parent / "full.yaml"
    path.write_text(full)
    problem = load_problem(path)
    [elevator] = [a for a in problem.loop.actuators if a.surface == "elevator"]
    assert abs(elevator.rate_limit_radps - np.radians(60.0)) < 1e-12


@pytest.mark.parametrize("key,value", [("samples", 2.5), ("seed", 1.5), ("check_samples", 10.5),
                                       ("check_seed", 0.1), ("samples", True)])
def test_robust_integers_are_never_truncated(key, value):
    data = seed_mapping(design={"robust": {key: value}})
    with pytest.raises(InputError, match=f"design.robust.{key}: expected a whole number"):
        load_problem(data)


def test_numpy_scalars_are_numbers_in_the_api():
    data = seed_mapping(conditions=[{"name": "C1", "altitude_m": np.float64(5000.0), "mach": np.float32(0.8)},
                                    {"name": "C2", "altitude_m": np.int64(8000), "mach": np.float16(0.8)}])
    problem = fd.load_problem(data)
    assert abs(problem.conditions[0].condition.mach - 0.8) < 1e-6
    with pytest.raises(InputError, match="expected a finite number"):
        fd.load_problem(seed_mapping(conditions=[{"name": "C1", "altitude_m": 5000.0, "mach": np.bool_(True)}]))


def test_numpy_matrices_are_accepted_in_a_state_space_block():
    data = {"name": "np", "flying_qualities": {"class": "IV", "category": "A"},
            "conditions": [{"name": "C1", "altitude_m": 5000.0, "mach": 0.8, "state_space": {"lateral": {
                "states": ["beta", "phi", "p", "r"], "inputs": ["aileron", "rudder"],
                "A": np.array([[-0.1, 0.0, 0.0, -1.0], [0.0, 0.0, 1.0, 0.0], [-10.0, 0.0, -2.0, 0.5],
                               [5.0, 0.0, 0.0, -0.3]], dtype=np.float32),
                "B": np.array([[0.0, 0.01], [0.0, 0.0], [-20.0, 1.0], [0.5, -3.0]])}}}]}
    problem = fd.load_problem(data)
    assert problem.conditions[0].state_space["lateral"].model.A.dtype == float


# --- crashes named: one line, exit 2 -----------------------------------------------------------------

def test_nul_byte_in_a_problem_file(tmp_path, capsys):
    path = tmp_path / "p.yaml"
    path.write_bytes(SEED_PROBLEM.read_bytes().replace(b"name: seed_fighter", b"name: seed\x00fighter"))
    code, _, err = run(analyze, [path, "--out", tmp_path / "o"], capsys)
    assert code == 2 and "control characters are not allowed" in err and "Traceback" not in err


@pytest.mark.parametrize("text,message", [
    ("[" * 100_000 + "]" * 100_000, "JSON nested too deeply"),
    ('{"K_q": ' + "9" * 5000 + "}", "more than 4300 digits"),
    ('{"K_q": ' + "9" * 400 + "}", "integer of about 400 digits"),
    ('{"K_q": NaN}', "finite number"),
    ('{"K_q": 1e999}', "finite number"),
    ('{"C1": {"K_q": 0.1}, "' + "x" * 5000 + '": {"K_q": 0.1}}', "is not in the problem"),
])
def test_hostile_gains_files_are_one_line(tmp_path, capsys, text, message):
    gains = tmp_path / "g.json"
    gains.write_text(text)
    code, _, err = run(check, [SEED_PROBLEM, gains, "--out", tmp_path / "o"], capsys)
    assert code == 2 and message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and len(err) < 500


@pytest.mark.parametrize("call,exc,message", [
    (lambda: fd.load_problem(None), TypeError, "got NoneType"),
    (lambda: fd.load_problem(42), TypeError, "got int"),
    (lambda: fd.load_problem(["a"]), TypeError, "got list"),
    (lambda: fd.load_problem(b"problems/seed_fighter.yaml"), TypeError, "got bytes"),
    (lambda: fd.load_problem({"name": "x"}, base_dir=123), TypeError, "base_dir"),
    (lambda: fd.load_problem(""), InputError, "empty name"),
    (lambda: fd.analyze(None), TypeError, "analyze: expected a problem"),
    (lambda: fd.solve(None), TypeError, "solve: expected a problem"),
    (lambda: fd.solve(fd.load_problem(SEED_PROBLEM), designer=42), TypeError, "expected a designer"),
])
def test_the_api_refuses_wrong_types_in_one_clear_line(call, exc, message):
    with pytest.raises(exc, match=message):
        call()


def test_the_api_accepts_a_path_for_analyze():
    analysis = fd.analyze("problems/seed_fighter.yaml")
    assert sorted(analysis.open_loop) == ["C1", "C2", "C3"]
    with pytest.raises(TypeError, match="expected a folder path"):
        fd.write_outputs(analysis, None)
    with pytest.raises(ValueError, match="expected axis 'longitudinal' or 'lateral', got 'sideways'"):
        analysis.to_statespace("C1", "sideways")
    with pytest.raises(TypeError, match="condition name"):
        analysis.to_statespace(1, "lateral")


# --- an unexpected exception is a bug, and says so --------------------------------------------------

def test_an_unexpected_exception_exits_70_naming_the_saved_traceback(monkeypatch, capsys, tmp_path):
    import fcs_design.qualities.analysis as analysis_module

    def broken(problem):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(analysis_module, "analyze_problem", broken)
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    code, _, err = run(analyze, [SEED_PROBLEM, "--out", tmp_path / "o"], capsys)
    assert code == cli.EXIT_BUG == 70
    assert len(err.strip().splitlines()) == 1 and "bug in fcs-design" in err and "Traceback" not in err
    [saved] = tmp_path.glob("fcs-design-crash-*.txt")
    assert str(saved) in err and "ZeroDivisionError: a bug" in saved.read_text()


def test_the_exit_codes_are_in_every_help(capsys):
    for module in (analyze, solve, check, fly):
        with pytest.raises(SystemExit):
            module.main(["--help"])
        assert "70 an unexpected error, a bug in fcs-design" in capsys.readouterr().out.replace("\n", " ")


# --- noise -----------------------------------------------------------------------------------------

def test_warnings_beyond_ten_are_summarised_in_one_line(capsys):
    cli.print_warnings([f"w{i}" for i in range(25)], "warning: ")
    lines = capsys.readouterr().err.splitlines()
    assert lines[:10] == [f"warning: w{i}" for i in range(10)]
    assert lines[10:] == ["warning: ... and 15 more (all 25 are listed in results.json)"]


def test_numpy_runtime_warnings_are_not_printed(capsys):
    def main(argv):
        with np.errstate(all="warn"):
            np.float64(1.0) / np.float64(0.0)
            np.log(np.zeros(2))
        return 0

    with pytest.raises(SystemExit):
        cli.run(main, [])
    assert "RuntimeWarning" not in capsys.readouterr().err


# --- fly writes nothing of a failed design; saturation in the verdict ------------------------------

def test_fly_writes_nothing_of_a_design_that_is_not_level1(tmp_path, monkeypatch, capsys):
    import jsbsim  # noqa: F401  (a test dependency: its absence fails the suite, never skips it)
    import fcs_design.design.run as run_module

    real = run_module.solve_problem
    monkeypatch.setattr(run_module, "solve_problem",
                        lambda problem, *a, **k: dataclasses.replace(real(problem, *a, **k), all_level1=False))
    out = tmp_path / "fly"
    code, stdout, err = run(fly, [SEED_PROBLEM, "--out", out, "--no-study"], capsys)
    assert code == 1 and "nothing flown and nothing written" in stdout
    assert not out.exists()


def test_limits_too_small_to_move_the_surface_make_the_condition_not_ready(tmp_path, capsys):
    full = (ROOT / "problems" / "seed_fighter_full.yaml").read_text().replace(
        "position_limit_deg: 25.0, rate_limit_degps: 60.0", "position_limit_deg: 1.0e-300, rate_limit_degps: 1.0e-300")
    path = problem_file(tmp_path).parent / "tiny.yaml"
    path.write_text(full)
    code, stdout, err = run(solve, [path, "--out", tmp_path / "o", "--no-report"], capsys)
    assert code == 1
    assert "the elevator stays on its position limit 1e-300 deg" in err
    assert "a surface stays on its limit" in stdout and "no gain files written" in stdout
    assert not (tmp_path / "o" / "gains.json").exists()
    results = json.loads((tmp_path / "o" / "results.json").read_text())
    assert any("stays on its position limit" in line for line in results["design"]["diagnosis"])


def test_the_printed_time_is_the_whole_commands_with_its_parts(tmp_path, capsys):
    t = time.perf_counter()
    code, stdout, _ = run(solve, [SEED_PROBLEM, "--out", tmp_path / "o", "--no-report"], capsys)
    wall = time.perf_counter() - t
    [line] = [x for x in stdout.splitlines() if x.startswith("solve:")]
    import re

    total = float(re.search(r"([\d.]+) s in all", line).group(1))
    parts = [float(x) for x in re.findall(r"([\d.]+) s(?=[,)])", line.split("in all", 1)[1])]
    for what in ("load and models", "design and check", "margins and responses", "outputs"):
        assert what in line
    assert abs(sum(parts) - total) <= 0.01 * len(parts) + 1e-9 and total <= wall + 0.005   # printed to 0.01 s


def test_a_subprocess_crash_free_bad_input_exit_code():
    # the real command, end to end: a problem that is a folder is bad input, exit 2, one line
    proc = subprocess.run([sys.executable, "-m", "fcs_design.analyze", str(ROOT / "problems")],
                          capture_output=True, text=True, cwd=ROOT, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "a folder" in proc.stderr


def test_problem_file_a_fifo_or_a_link_to_one_is_refused_at_once(tmp_path, capsys):
    fifo = tmp_path / "p.yaml"
    os.mkfifo(fifo)
    link = tmp_path / "link.yaml"
    link.symlink_to(fifo)
    for path in (fifo, link):
        t = time.perf_counter()
        code, _, err = run(analyze, [path, "--out", tmp_path / "o"], capsys)
        assert code == 2 and "got a FIFO" in err and time.perf_counter() - t < 2.0


def test_out_of_memory_is_named_and_not_exit_1(monkeypatch, capsys, tmp_path):
    import tempfile

    import fcs_design.qualities.analysis as analysis_module

    def hungry(problem):
        raise MemoryError

    monkeypatch.setattr(analysis_module, "analyze_problem", hungry)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    code, _, err = run(analyze, [SEED_PROBLEM, "--out", tmp_path / "o"], capsys)
    assert code == 70 and "out of memory" in err and "--max-" in err


def test_a_file_of_too_many_conditions_is_refused_from_the_parser_events(tmp_path):
    rows = "".join(f"- {{name: P{i}, altitude_m: {3000 + i % 5000}, mach: 0.7}}\n" for i in range(30_000))
    path = tmp_path / "many.yaml"
    path.write_text(f"name: many\naircraft: {SEED_AIRCRAFT}\nflying_qualities: {{class: IV, category: A}}\n"
                    f"conditions:\n{rows}")
    t = time.perf_counter()
    with pytest.raises(InputError, match="conditions: 30000, more than the bound of 4000"):
        load_problem(path)
    assert time.perf_counter() - t < 3.0          # counted from the events: nothing composed or built


def test_top_level_list_lengths_are_counted_from_the_events():
    from fcs_design.fields import _loader_class, _prescan

    loader, refused = _loader_class()
    text = "a: [1, 2, [3, 4]]\nb: {x: [1]}\nc: []\nd: [{e: 1}, {f: [1, 2]}]\n"
    assert _prescan(text, loader, refused) == {"a": 3, "c": 0, "d": 2}
    assert _prescan("- 1\n- 2\n", loader, refused) == {}


@pytest.mark.parametrize("kind,message", [("folder", "got a folder"), ("latin1", "not UTF-8"),
                                          ("bom", None), ("huge", "more than the limit")])
def test_gains_files_of_every_kind_are_read_or_refused_in_one_line(tmp_path, kind, message, monkeypatch):
    import fcs_design.io.gains_input as gains_input

    path = tmp_path / "g.json"
    if kind == "folder":
        path.mkdir()
    elif kind == "latin1":
        path.write_bytes('{"K_q": 0.1, "é": 1}'.encode("latin-1"))
    elif kind == "bom":
        path.write_bytes(b"\xef\xbb\xbf" + b'{"K_q": 0.1}')
    else:
        monkeypatch.setattr(gains_input, "MAX_GAINS_FILE_BYTES", 100)
        path.write_text('{"K_q": ' + " " * 200 + "0.1}")
    if message is None:
        assert load_gains(path, ["C1"]) == {"C1": {"K_q": 0.1}}
    else:
        with pytest.raises(InputError, match=message):
            load_gains(path, ["C1"])
