"""Expensive results shared by test modules, made once per pytest-xdist worker and cached here.

* :func:`solved` (``tmp_path_factory``, a name of :data:`RUNS`): the output folder of a real
  ``python -m fcs_design.solve --no-report`` run, one in-process call of the command's
  ``main`` on a problem file written next to its output.
* :func:`full_c1_report`: seed_fighter_full at C1 solved, its record and every file of its
  whole report, the figures made but not rasterised.
* :func:`full_written` (``tmp_path_factory``): seed_fighter_full at its three conditions
  solved through the API (``fd.solve``) and written with its whole report
  (``fd.write_outputs``), as ``solve`` does, the figures made but not rasterised:
  (design, folder), about 5 s of CPU.
* :func:`combat_full`: seed_fighter_combat_full solved (``fd.solve``), about 3 s of CPU.
* :func:`lqg`: seed_fighter_lqg solved (``solve_problem``, the LQG/LTR designer), about 2 s.

A test file using one of them should be in the group of the files already using it
(tests/conftest.py's ``SHARED_GROUPS``), so that both run on the worker that made it; a new
result worth sharing goes here, not in a second module-scoped copy.
"""

from __future__ import annotations

import json

import pytest
import yaml

from fcs_design.commands import cli, solve
from fcs_design.qualities.criteria import registered

from conftest import ROOT, SEED_AIRCRAFT, _unrendered_png

CONDITIONS = [{"name": "C1", "altitude_m": 5000.0, "mach": 0.8},
              {"name": "C2", "altitude_m": 8000.0, "mach": 0.8},
              {"name": "C3", "altitude_m": 14000.0, "mach": 1.4}]

_ALL_BUT_ROLL_PERFORMANCE = [c.name for c in registered() if c.name != "roll_performance"]

# name -> (flying_qualities, design section)
RUNS = {
    "per_condition": ({"class": "IV", "category": "A"}, {}),
    "fixed": ({"class": "IV", "category": "A"}, {"schedule": "fixed"}),
    "qbar": ({"class": "IV", "category": "A"}, {"schedule": "qbar"}),
    # alpha and beta feedback forced away from 0, on a q-bar schedule
    "qbar_alpha_beta": ({"class": "IV", "category": "A"},
                        {"schedule": "qbar", "feedback": {"pitch": ["q", "alpha"], "yaw": ["r", "beta"]},
                         "limits": {"K_alpha": [0.05, 0.5], "K_beta": [-0.5, -0.05]}}),
    "per_condition_alpha_beta": ({"class": "IV", "category": "A"},
                                 {"feedback": {"pitch": ["q", "alpha"], "yaw": ["r", "beta"]},
                                  "limits": {"K_alpha": [0.05, 0.5], "K_beta": [-0.5, -0.05]}}),
    # roll performance (3.3.4) deselected: with these dampers C3 banks 90 deg in 1.58 s, beyond the
    # 1.3 s of Class IV's (unverified) row, so the solve exits 1 and writes no gains
    # (tests/test_pilot_criteria.py holds that); these runs test the written design's modes
    "combat": ({"class": "IV", "category": "A", "flight_phase": "CO", "criteria": _ALL_BUT_ROLL_PERFORMANCE}, {}),
    "class_III_C": ({"class": "III", "category": "C"}, {}),
}

_CACHE = {}


def solved(tmp_path_factory, name):
    """The output folder of the run ``name`` (exit code 0 asserted)."""
    if name not in _CACHE:
        folder = tmp_path_factory.mktemp(f"solve_{name}")
        fq, design = RUNS[name]
        problem = {"name": f"seed_{name}", "aircraft": str(SEED_AIRCRAFT), "atmosphere": "report",
                   "extrapolation": "linear", "flying_qualities": fq, "conditions": CONDITIONS}
        if design:
            problem["design"] = design
        path = folder / "problem.yaml"
        path.write_text(yaml.safe_dump(problem, sort_keys=False))
        out = folder / "out"
        with pytest.raises(SystemExit) as info:
            cli.run(solve.main, [str(path), "--out", str(out), "--no-report"])
        assert info.value.code == 0, name
        _CACHE[name] = out
    return _CACHE[name]


def read(folder, file):
    return json.loads((folder / file).read_text())


_FULL_C1 = {}


def full_c1_report():
    """seed_fighter_full at C1 alone, solved in this process, its record and every file of
    its whole report made here ({name: bytes}, the forked worker not used: one condition is
    below render.PARALLEL_MIN_CONDITIONS): (outcome, record, files), made once per worker.

    Every figure is made but not rasterised (conftest's stub; about 4 s of CPU saved): the
    figures a forked worker draws (the static derivatives, the time responses) are rendered
    and compared byte for byte by tests/test_report_worker.py, a few of them, on its own;
    seed_fighter's report is rendered and read by tests/test_solve_cli.py's seed_solved. The
    files are the report's own otherwise; callers must not change them."""
    if not _FULL_C1:
        import dataclasses

        import fcs_design as fd
        from fcs_design.design.run import solve_problem
        from fcs_design.io.results import solve_record
        from fcs_design.report import render

        problem = fd.load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
        outcome = solve_problem(dataclasses.replace(problem, conditions=problem.conditions[:1]))
        record = solve_record(outcome)
        with pytest.MonkeyPatch.context() as patch:
            patch.setattr(render, "png", _unrendered_png)
            files = render.solve_files(outcome, record, with_report=True)
        _FULL_C1["run"] = (outcome, record, files)
    return _FULL_C1["run"]


_FULL = {}


def full_written(tmp_path_factory):
    """seed_fighter_full solved (fd.solve) and its whole report written (fd.write_outputs):
    (design, folder), made once per worker; ``design.ready`` (what ``solve``'s exit code 0
    says) asserted. Callers must not change the design or the folder."""
    if not _FULL:
        import fcs_design as fd

        problem = fd.load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
        design = fd.solve(problem)
        assert design.ready, design.outcome.diagnosis
        folder = tmp_path_factory.mktemp("seed_fighter_full") / "with"
        # the whole report's text and files, its figures made but not rasterised (the stub of
        # conftest's unrendered_figures): its readers read results.json, report.md and which
        # figure files are there, no pixels; full_c1_report above renders this problem's static
        # and response figures, tests/test_solve_cli.py's seed_solved seed_fighter's whole report
        from fcs_design.report import render

        with pytest.MonkeyPatch.context() as patch:
            patch.setattr(render, "png", lambda fig, dpi=110: b"\x89PNG\r\n\x1a\nnot rendered (tests/solved_runs.py)")
            fd.write_outputs(design, folder)
        _FULL["run"] = (design, folder)
    return _FULL["run"]


_COMBAT = {}


def combat_full():
    """seed_fighter_combat_full (every cockpit criterion designed for) solved by fd.solve, made
    once per worker. Callers must not change it."""
    if not _COMBAT:
        import fcs_design as fd

        _COMBAT["design"] = fd.solve(fd.load_problem(ROOT / "problems" / "seed_fighter_combat_full.yaml"))
    return _COMBAT["design"]


_LQG = {}


def lqg():
    """seed_fighter_lqg (the LQG/LTR compensators) solved by solve_problem, made once per worker.
    Callers must not change it."""
    if not _LQG:
        import fcs_design as fd
        from fcs_design.design.run import solve_problem

        _LQG["outcome"] = solve_problem(fd.load_problem(ROOT / "problems" / "seed_fighter_lqg.yaml"))
    return _LQG["outcome"]
