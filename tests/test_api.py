"""The public API: a light import, problems from mappings, results that show themselves."""

import subprocess
import sys

import pytest

import fcs_design as fd

from conftest import ROOT, SEED_AIRCRAFT


def test_importing_the_package_loads_no_heavy_library():
    code = ("import sys, fcs_design; heavy = [m for m in ('casadi', 'control', 'matplotlib', 'cvxpy', 'jsbsim') "
            "if m in sys.modules]; print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "[]"


def test_a_problem_built_in_code():
    problem = fd.load_problem({
        "name": "two", "aircraft": str(SEED_AIRCRAFT.relative_to(ROOT)), "atmosphere": "report",
        "flying_qualities": {"class": "IV", "category": "A"},
        "conditions": [{"name": "C1", "altitude_m": 5000.0, "mach": 0.8},
                       {"name": "C2", "altitude_m": 8000.0, "mach": 0.8}]}, base_dir=ROOT)
    design = fd.solve(problem)
    assert design.all_level1
    assert set(design.gains) == {"C1", "C2"} and set(design.gains["C1"]) == {"K_q", "K_p", "K_r"}
    assert "Level 1 everywhere" in repr(design) and "K_q" in repr(design)
    table = design._repr_markdown_()
    assert table.startswith("| condition | mode | open loop | level | closed loop | level |")
    assert design.timings.solve_s > 0 and design.timings.verify_s > 0


def test_a_mapping_with_a_bad_field_names_it():
    with pytest.raises(fd.InputError, match=r"<problem>: conditions\[0\]\.mach"):
        fd.load_problem({"flying_qualities": {"class": "IV", "category": "A"}, "aircraft": str(SEED_AIRCRAFT),
                         "conditions": [{"name": "C1", "altitude_m": 5000.0, "mach": -1.0}]})


def test_statespace_of_the_closed_loop_is_the_checked_one():
    import numpy as np

    design = fd.solve(fd.load_problem(ROOT / "problems" / "seed_fighter.yaml"))
    sys_ = design.to_statespace("C2", "longitudinal")
    assert sys_.state_labels == ["u", "alpha", "q", "theta"] and sys_.input_labels == ["elevator_command"]
    checked = design.closed_loop["C2"].longitudinal_modes.eigenvalues
    assert np.allclose(np.sort_complex(np.linalg.eigvals(sys_.A)), np.sort_complex(np.array(checked)))
    with pytest.raises(KeyError, match="no condition named"):
        design.to_statespace("C9", "lateral")


def test_the_commands_run_as_modules_and_as_the_console_script_without_shadowing_the_api(tmp_path):
    import shutil

    # `python -m` runs the shim as __main__: the package's solve stays the API function
    code = ("import runpy, sys, fcs_design as fd; sys.argv = ['x', '--version']\n"
            "try:\n    runpy.run_module('fcs_design.solve', run_name='__main__')\n"
            "except SystemExit:\n    pass\n"
            "print(callable(fd.solve), type(fd.solve).__name__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.stdout.strip().splitlines()[-1] == "True function"
    script = shutil.which("fcs-design")
    assert script, "the fcs-design console script is installed by `pip install -e .`"
    for cmd in (["solve", str(ROOT / "problems" / "seed_fighter.yaml"), "--no-report", "--out", str(tmp_path / "s")],
                # b747_yaw_damper: a lateral state-space model, no tables, so no static-derivative figures
                # to draw (the seed's analyze draws six: about 3 s of CPU in each of the two runs)
                ["analyze", str(ROOT / "problems" / "b747_yaw_damper.yaml"), "--out", str(tmp_path / "a")]):
        proc = subprocess.run([script, *cmd], capture_output=True, text=True, cwd=tmp_path)
        same = subprocess.run([sys.executable, "-m", f"fcs_design.{cmd[0]}", *cmd[1:-1], str(tmp_path / "m")],
                              capture_output=True, text=True, cwd=ROOT)
        assert proc.returncode == same.returncode == 0, proc.stderr
        assert proc.stdout.splitlines()[0] == same.stdout.splitlines()[0]
    bad = subprocess.run([script, "sideways"], capture_output=True, text=True)
    assert bad.returncode == 2 and "fcs-design" in bad.stdout
