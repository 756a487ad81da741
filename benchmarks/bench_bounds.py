"""Benchmark: time and peak memory of a whole ``solve`` at and below the condition bound.

    nice -n 10 python benchmarks/bench_bounds.py [--sizes 1000 2000 4000] [--report]

For each size N, a problem file of N conditions over the seed fighter's tables (a full
altitude x Mach grid of rows of 20 Machs, or with ``--layout halton`` the Halton points
of ``bench_problems.halton_points``; the seed's aircraft, atmosphere and class, ideal
loops, default design) is solved by ``python -m fcs_design.solve FILE --out DIR
--no-report --max-conditions N`` in a subprocess: the whole command, from reading the
file to the swapped-in output set. Its wall time and its peak resident memory
(``ru_maxrss`` of that child, from ``os.wait4``) are printed, with the time and memory
per condition, so that linear growth shows as flat columns. ``--report`` also draws
the report. Not a test: one run at 10^4 takes minutes and GiBs.

Why a grid by default: scattered points (Halton) come, from about a thousand on, to
share a q̄ within the export's grouping tolerance (``io.export._group``), and the JSBSim
export then falls back to an altitude x Mach table of N x N cells (``io.schedule.grid``):
measured with ``--layout halton``, outputs 12 s at 1000 and 167 s at 2000 conditions,
peak memory 0.73 and 2.3 GiB, which is the export's scaling, not the design's. A full
grid exports a table of N cells.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

REPO = Path(__file__).resolve().parents[1]


MACHS_PER_ROW = 20


def grid_points(n):
    """N points on a full altitude x Mach grid (rows of 20 Machs) over the Halton points' ranges."""
    from bench_problems import ALTITUDE_M, MACH

    rows = max(1, n // MACHS_PER_ROW)
    (h0, h1), (m0, m1) = ALTITUDE_M, MACH
    return [(h0 + (h1 - h0) * i / max(rows - 1, 1), m0 + (m1 - m0) * j / (MACHS_PER_ROW - 1))
            for i in range(rows) for j in range(MACHS_PER_ROW)][:n]


def problem_text(n, layout="grid"):
    from bench_problems import halton_points

    points = grid_points(n) if layout == "grid" else halton_points(n)
    rows = [f"  - {{name: P{i}, altitude_m: {h!r}, mach: {m!r}}}" for i, (h, m) in enumerate(points)]
    aircraft = (REPO / "data" / "seed_fighter" / "aircraft.yaml").resolve()
    return "\n".join([f"name: bounds_{n}", f"aircraft: {aircraft}", "atmosphere: report", "extrapolation: linear",
                      "flying_qualities: {class: IV, category: A}", "conditions:", *rows, ""])


def measure(n, report=False, layout="grid"):
    with tempfile.TemporaryDirectory(prefix="fcs-bench-bounds-") as tmp:
        path = Path(tmp) / f"bounds_{n}.yaml"
        path.write_text(problem_text(n, layout))
        cmd = [sys.executable, "-m", "fcs_design.solve", str(path), "--out", str(Path(tmp) / "out"),
               "--max-conditions", str(n), "--max-response-samples", str(10**12)] + ([] if report else ["--no-report"])
        env = dict(os.environ, PYTHONPATH=str(REPO), MPLBACKEND="Agg")
        t = time.perf_counter()
        child = subprocess.Popen(cmd, cwd=tmp, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        out, err = child.communicate()
        wall_s = time.perf_counter() - t
        # communicate() has reaped the child; its own rusage is in RUSAGE_CHILDREN only as a running maximum,
        # so the maximum is read per run in a fresh interpreter below (see main)
        return {"conditions": n, "exit": child.returncode, "wall_s": wall_s,
                "time_line": next((line for line in out.splitlines() if line.startswith("solve:")), ""),
                "stderr_tail": err.strip().splitlines()[-1:] if err.strip() else []}


def _one(n, report, layout):
    """Run one size in this process's child and print its result with its own peak memory."""
    import resource

    r = measure(n, report, layout)
    r["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    return r


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[1000, 2000, 4000])
    p.add_argument("--report", action="store_true", help="draw the report too")
    p.add_argument("--layout", choices=("grid", "halton"), default="grid",
                   help="conditions on a full altitude x Mach grid (default) or at Halton points")
    p.add_argument("--one", type=int, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.one:        # a fresh process per size: RUSAGE_CHILDREN is then that size's peak alone
        import json

        print(json.dumps(_one(args.one, args.report, args.layout)))
        return 0
    import json

    print(f"load: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f} (1/5/15 min)")
    print(f"{'N':>7s} {'exit':>4s} {'wall s':>8s} {'ms/cond':>8s} {'peak MiB':>9s} {'KiB/cond':>9s}")
    for n in args.sizes:
        run = subprocess.run([sys.executable, __file__, "--one", str(n), "--layout", args.layout]
                             + (["--report"] if args.report else []), capture_output=True, text=True, check=True)
        r = json.loads(run.stdout.strip().splitlines()[-1])
        print(f"{n:7d} {r['exit']:4d} {r['wall_s']:8.1f} {1000 * r['wall_s'] / n:8.2f} {r['peak_rss_mib']:9.0f} "
              f"{1024 * r['peak_rss_mib'] / n:9.1f}")
        print(f"        {r['time_line']}")
        for line in r["stderr_tail"]:
            print(f"        stderr: {line[:200]}")
        sys.stdout.flush()
    print(f"load after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
