"""The output set: replaced whole, never mixed, locked, umask honoured, Ctrl-C harmless."""

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from fcs_design.commands import analyze, cli, solve
from fcs_design.errors import InputError, OutputError
from fcs_design.io import outputs
from fcs_design.io.outputs import MARKER, check_output_folder, write_all

from conftest import ROOT
from test_cli_bad_input import problem_file, run


def names(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file() and p.name != MARKER)


def test_files_a_run_does_not_write_are_gone(tmp_path):
    out = tmp_path / "out"
    write_all(out, {"a.txt": "1", "figures/x.png": b"png", "gains.csv": "g"})
    write_all(out, {"a.txt": "2"})
    assert names(out) == ["a.txt"] and (out / "a.txt").read_text() == "2"
    assert not (out / "figures").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == [".out.lock", "out"]   # no temporary folder left


def test_a_write_error_half_way_leaves_the_previous_set(tmp_path, monkeypatch):
    out = tmp_path / "out"
    write_all(out, {"a.txt": "old", "b.txt": "old"})
    real_open = open
    calls = []

    def failing_open(path, *args, **kwargs):
        calls.append(path)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr("builtins.open", failing_open)
    with pytest.raises(OutputError, match="No space left on device; the previous set is untouched"):
        write_all(out, {"a.txt": "new", "b.txt": "new", "c.txt": "new"})
    monkeypatch.undo()
    assert names(out) == ["a.txt", "b.txt"] and (out / "a.txt").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".out.lock", "out"]


def test_interrupt_before_the_swap_leaves_the_previous_set(tmp_path, monkeypatch):
    out = tmp_path / "out"
    write_all(out, {"a.txt": "old"})
    monkeypatch.setattr(outputs, "_swap", lambda *a: (_ for _ in ()).throw(KeyboardInterrupt()))
    with pytest.raises(KeyboardInterrupt):
        write_all(out, {"a.txt": "new", "b.txt": "new"})
    assert names(out) == ["a.txt"] and (out / "a.txt").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".out.lock", "out"]


def test_swap_without_renameat2_still_replaces_the_whole_set(tmp_path, monkeypatch):
    monkeypatch.setattr(outputs, "_exchange", lambda a, b: False)
    out = tmp_path / "out"
    write_all(out, {"a.txt": "old", "b.txt": "old"})
    write_all(out, {"c.txt": "new"})
    assert names(out) == ["c.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == [".out.lock", "out"]


def test_output_files_honour_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        write_all(tmp_path / "out", {"a.txt": "1", "figures/x.png": b"2"})
    finally:
        os.umask(old)
    assert (tmp_path / "out" / "a.txt").stat().st_mode & 0o777 == 0o644
    assert (tmp_path / "out" / "figures" / "x.png").stat().st_mode & 0o777 == 0o644
    assert (tmp_path / "out").stat().st_mode & 0o777 == 0o755


def test_concurrent_writers_never_mix_their_sets(tmp_path):
    out = tmp_path / "out"
    sets = [{f"{w}_{i}.txt": str(w) for i in range(20)} for w in range(4)]
    errors = []

    def writer(files):
        try:
            for _ in range(5):
                write_all(out, files)
        except Exception as exc:     # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=writer, args=(s,)) for s in sets]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert names(out) in [sorted(s) for s in sets]


def test_lock_serialises_writers(tmp_path):
    """While one run holds the lock, another waits for it rather than writing beside it."""
    out = tmp_path / "out"
    done = threading.Event()
    with outputs._locked(tmp_path, "out"):
        t = threading.Thread(target=lambda: (write_all(out, {"a.txt": "1"}), done.set()))
        t.start()
        time.sleep(0.3)
        assert not done.is_set() and not out.exists()
    t.join(5)
    assert done.is_set() and names(out) == ["a.txt"]


def test_a_folder_with_foreign_files_is_never_replaced(tmp_path):
    (tmp_path / "mine.txt").write_text("keep")
    with pytest.raises(InputError, match="mine.txt, which fcs-design did not write"):
        write_all(tmp_path, {"results.json": "{}"})
    assert (tmp_path / "mine.txt").read_text() == "keep"


def test_an_old_set_without_marker_is_replaced(tmp_path):
    out = tmp_path / "out"
    (out / "figures").mkdir(parents=True)
    for n in ("results.json", "gains.csv", "figures/a.png"):
        (out / n).write_text("old")
    write_all(out, {"results.json": "new"})
    assert names(out) == ["results.json"]


@pytest.mark.parametrize("make, expected", [
    (lambda p: (p.write_text("x"), p)[1], "is a file"),
    (lambda p: (p.mkdir(), (p / "figures").write_text("x"), p)[2], "figures, which fcs-design did not write"),
    (lambda p: (p.write_text("x"), p / "sub")[1], "is a file"),
    (lambda p: os.devnull, "outside /proc, /sys, /dev"),
    (lambda p: "/proc/fcs", "outside /proc, /sys, /dev"),
    (lambda p: "/sys/fcs", "outside /proc, /sys, /dev"),
    (lambda p: "/", "root"),
], ids=["file", "figures is a file", "under a file", "dev null", "proc", "sys", "root"])
def test_bad_out_is_refused_before_any_work(tmp_path, capsys, make, expected):
    out = make(tmp_path / "o")
    with pytest.raises(InputError, match=expected):
        check_output_folder(out)
    path = problem_file(tmp_path / "p")
    for module in (analyze, solve):
        code, stdout, stderr = run(module, [path, "--out", out], capsys)
        assert code == 2 and stdout == "" and len(stderr.strip().splitlines()) == 1
        assert "--out" in stderr and "Traceback" not in stderr


def test_failing_solve_leaves_no_old_gain_files(tmp_path, capsys):
    out = tmp_path / "out"
    good = problem_file(tmp_path / "good")
    assert run(solve, [good, "--out", out, "--no-report"], capsys)[0] == 0
    assert {"gains.csv", "gains.json", "fcs_jsbsim.xml"} <= set(names(out))

    def tight(d):   # no gains can meet Level 1 within limits this small
        d["design"] = {"limits": {"K_q": [0.0, 1e-6], "K_p": [0.0, 1e-6], "K_r": [0.0, 1e-6]}}
    bad = problem_file(tmp_path / "bad", tight)
    code, _, _ = run(solve, [bad, "--out", out, "--no-report"], capsys)
    assert code == 1
    assert names(out) == ["results.json"]


# analyze's figures made, not rasterised (conftest's unrendered_figures): only exit codes and file names are read
def test_analyze_after_solve_leaves_no_gain_files(tmp_path, capsys, unrendered_figures):
    out = tmp_path / "out"
    path = problem_file(tmp_path)
    assert run(solve, [path, "--out", out, "--no-report"], capsys)[0] == 0
    assert run(analyze, [path, "--out", out], capsys)[0] == 0
    assert not {"gains.csv", "gains.json", "fcs_jsbsim.xml"} & set(names(out))


# analyze's figures made, not rasterised (conftest's unrendered_figures): only exit codes and file names are read
def test_write_error_exit_code_is_3(tmp_path, capsys, monkeypatch, unrendered_figures):
    path = problem_file(tmp_path)
    monkeypatch.setattr(outputs, "_write_tree", lambda *a: (_ for _ in ()).throw(OSError(13, "Permission denied")))
    code, _, err = run(analyze, [path, "--out", tmp_path / "o"], capsys)
    assert code == cli.EXIT_OUTPUT_ERROR == 3
    assert err.strip().splitlines()[-1:] == [f"error: cannot write the output set in {tmp_path / 'o'}: Permission denied; "
                                        "the previous set is untouched"]


def test_sigint_exits_130_with_the_previous_set_intact(tmp_path):
    out = tmp_path / "out"
    write_all(out, {"results.json": "old"})
    path = problem_file(tmp_path)
    # the real command, interrupted while it works (the design is made slow by a sleeping check)
    code = ("import time, sys; import fcs_design.design.precheck as p; "
            "p.check_before_design = lambda *a: (print('ready', flush=True), time.sleep(30)); "
            "from fcs_design.commands import cli, solve; sys.argv[1:] = %r; cli.run(solve.main)"
            % [str(path), "--out", str(out)])
    proc = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 130
    assert "Traceback" not in stderr and "Exception ignored" not in stderr
    assert stderr.strip().splitlines() == ["interrupted: no output written (the previous output set is untouched)"]
    assert names(out) == ["results.json"] and (out / "results.json").read_text() == "old"
