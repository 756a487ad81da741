"""Benchmark: a JSBSim aircraft in (two conditions imported) and its design flown back.

    python benchmarks/bench_jsbsim_import.py [--problem problems/jsbsim_a4.yaml]

Times, in this process: **import** = ``load_problem`` on the JSBSim problem (trim,
central-difference linearisation, FGLinearization cross-check, augmentation scan, per
condition); **design** = ``solve_problem``; **fly** = installing the exported SAS in a copy
of the aircraft and flying every condition open and closed loop (6 flights each, 1 kHz,
AB3) with the fits. The issue's budgets: import <= 10 s, fly <= 30 s for two conditions.
Prints the load average beside the times (the machine is shared). Not a test.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MPLBACKEND", "Agg")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--problem", default=str(ROOT / "problems" / "jsbsim_a4.yaml"))
    args = p.parse_args()
    from fcs_design.design.run import solve_problem
    from fcs_design.io.export import export_files
    from fcs_design.io.problem import load_problem
    from fcs_design.io.results import solve_record
    from fcs_design.report.render import gain_schedule
    from fcs_design.sim.jsbsim_fly import fly_source

    t0 = time.perf_counter()
    problem = load_problem(args.problem)
    t1 = time.perf_counter()
    outcome = solve_problem(problem)
    sas = export_files(gain_schedule(outcome, solve_record(outcome)))["fcs_jsbsim.xml"]
    t2 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        flights, _ = fly_source(problem, outcome, sas, tmp)
    t3 = time.perf_counter()
    n = len(problem.conditions)
    print(f"{problem.name}: {n} conditions; load average {os.getloadavg()[0]:.2f} (1 min), {os.cpu_count()} cores")
    print(f"import {t1 - t0:.2f} s (budget 10 s), design {t2 - t1:.2f} s, fly {t3 - t2:.2f} s (budget 30 s, "
          f"{sum(len(f.histories) for f in flights)} flights)")


if __name__ == "__main__":
    main()
