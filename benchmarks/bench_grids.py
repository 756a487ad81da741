"""Grids the project does not ship: the whole ``solve --no-report`` on rectangular grids drawn from a seed.

Not a test. Every other benchmark designs on one set of points (the Halton points of
``bench_problems.py``); this one makes sure no figure depends on that set. A *grid* is a
rectangle inside the seed's envelope (altitude 1-8 km, Mach 0.65-0.85) with an altitude :
Mach aspect; for a size N it has round(sqrt(N a)) altitudes x round(sqrt(N / a)) Machs
(so about N conditions), evenly spaced over its ranges. Grid ``issue`` is issue 24's
25 x 40 grid over the whole envelope (at N = 1000 exactly 25 x 40); grid ``seed:K`` draws
its ranges (each at least a third of the envelope's) and its aspect (1/4 to 4) from
``numpy.random.default_rng(K)``, so anyone can regenerate it.

For every grid and size, the full loops of ``problems/seed_fighter_full.yaml`` (the seed's
actuators, washout; its atmosphere and flying qualities) at those conditions are written to
a problem file and ``python -m fcs_design.solve FILE --no-report --out TMP`` runs in a
fresh subprocess. Printed per size: the IPOPT iterations and solve time (the design line),
the whole process's wall and CPU time (user + system, from ``os.wait4``) and its peak RSS
(``ru_maxrss``), the exit code, and the load average before the run. The iteration count
does not depend on the machine's load: it is the figure to compare.

    python benchmarks/bench_grids.py [--grids issue seed:1 seed:2] [--sizes 10 30 100 300 1000 3000]
                                     [--out benchmarks/results] [--timeout 900]

Writes ``grids.csv`` and ``grids_raw.json`` in ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
FULL_PROBLEM = REPO / "problems" / "seed_fighter_full.yaml"
ALTITUDE_M = (1000.0, 8000.0)
MACH = (0.65, 0.85)
DEFAULT_GRIDS = ("issue", "seed:1", "seed:2")
DEFAULT_SIZES = (10, 30, 100, 300, 1000, 3000)


def grid_spec(name):
    """(altitude range [m], Mach range, aspect n_alt / n_mach) of a grid name."""
    if name == "issue":
        return ALTITUDE_M, MACH, 25 / 40
    if not name.startswith("seed:"):
        raise SystemExit(f"bench_grids: grid {name!r}: expected 'issue' or 'seed:K'")
    import numpy as np

    rng = np.random.default_rng(int(name.split(":", 1)[1]))

    def sub_range(lo, hi):
        width = (hi - lo) * rng.uniform(1 / 3, 1.0)
        start = lo + (hi - lo - width) * rng.uniform()
        return (float(start), float(start + width))

    alt, mach = sub_range(*ALTITUDE_M), sub_range(*MACH)
    return alt, mach, float(4.0 ** rng.uniform(-1.0, 1.0))


def grid_points(name, n):
    """The (altitude_m, mach) points of grid ``name`` at about N conditions."""
    (h0, h1), (m0, m1), aspect = grid_spec(name)
    n_alt = max(1, round(math.sqrt(n * aspect)))
    n_mach = max(1, round(n / n_alt))

    def spaced(lo, hi, k):
        return [lo] if k == 1 else [lo + (hi - lo) * i / (k - 1) for i in range(k)]

    return [(h, m) for h in spaced(h0, h1, n_alt) for m in spaced(m0, m1, n_mach)]


def problem_text(points):
    """The full-loop seed problem at these conditions (aircraft path made absolute)."""
    import yaml

    problem = yaml.safe_load(FULL_PROBLEM.read_text())
    problem["aircraft"] = str((FULL_PROBLEM.parent / problem["aircraft"]).resolve())
    problem["name"] = "bench_grid"
    problem["conditions"] = [{"name": f"G{i}", "altitude_m": round(h, 3), "mach": round(m, 6)}
                             for i, (h, m) in enumerate(points)]
    return yaml.safe_dump(problem, sort_keys=False)


DESIGN_LINE = re.compile(r"IPOPT (\w+) in (\d+) iterations, ([\d.]+) s")
SOLVE_LINE = re.compile(r"solve: (\d+) design points, ([\d.]+) s in all \(([^)]*)\)")


def run_solve(problem_file, out_dir, timeout):
    """``solve --no-report`` in a subprocess: a dict of its figures."""
    cmd = [sys.executable, "-m", "fcs_design.solve", str(problem_file), "--no-report", "--out", str(out_dir)]
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=out, stderr=err, cwd=REPO, env=env)
        rc, usage = None, None
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                rc = os.waitstatus_to_exitcode(status)
                break
            if time.perf_counter() - t0 > timeout:
                proc.kill()
                _, status, usage = os.wait4(proc.pid, 0)
                break
            time.sleep(0.02)
        wall = time.perf_counter() - t0
        proc.returncode = rc if rc is not None else -9
        out.seek(0)
        err.seek(0)
        text = out.read().decode(errors="replace")
        errors = [line for line in err.read().decode(errors="replace").splitlines()
                  if not line.startswith("warning:") and not line.startswith("...")]
    row = {"exit": rc, "wall_s": round(wall, 3), "cpu_s": round(usage.ru_utime + usage.ru_stime, 3),
           "peak_mib": round(usage.ru_maxrss / 1024, 1), "stopped": rc is None}
    design = DESIGN_LINE.search(text)
    if design:
        row.update(ipopt_status=design.group(1), iterations=int(design.group(2)), ipopt_s=float(design.group(3)))
    solve = SOLVE_LINE.search(text)
    if solve:
        row.update(design_points=int(solve.group(1)), solve_line_s=float(solve.group(2)), parts=solve.group(3))
    if rc not in (0, 1):
        row["error"] = "\n".join(errors[-5:])
    return row


COLUMNS = ["grid", "n", "n_alt", "n_mach", "load_before", "exit", "ipopt_status", "iterations", "ipopt_s",
           "solve_line_s", "wall_s", "cpu_s", "peak_mib", "parts"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grids", nargs="+", default=list(DEFAULT_GRIDS))
    ap.add_argument("--sizes", nargs="+", type=int, default=list(DEFAULT_SIZES))
    ap.add_argument("--out", type=Path, default=HERE / "results")
    ap.add_argument("--timeout", type=float, default=900.0)
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args(argv)
    rows = []
    print(f"{'grid':>8} {'N':>5} {'alt x M':>8} {'load':>5} {'exit':>4} {'IPOPT it':>8} {'IPOPT s':>8} "
          f"{'wall s':>7} {'CPU s':>7} {'peak MiB':>8}", flush=True)
    for name in args.grids:
        (h0, h1), (m0, m1), aspect = grid_spec(name)
        print(f"# grid {name}: altitude {h0:.0f}-{h1:.0f} m, Mach {m0:.4f}-{m1:.4f}, aspect {aspect:.3f}",
              flush=True)
        for n in args.sizes:
            points = grid_points(name, n)
            n_alt = len({h for h, _ in points})
            with tempfile.TemporaryDirectory(prefix="bench_grids_") as tmp:
                problem = Path(tmp) / "grid.yaml"
                problem.write_text(problem_text(points))
                load = round(os.getloadavg()[0], 2)
                row = {"grid": name, "n": len(points), "n_alt": n_alt, "n_mach": len(points) // n_alt,
                       "load_before": load, **run_solve(problem, Path(tmp) / "out", args.timeout)}
            rows.append(row)
            print(f"{name:>8} {row['n']:>5} {n_alt:>3}x{row['n_mach']:<4} {load:>5.2f} {str(row['exit']):>4} "
                  f"{row.get('iterations', '-'):>8} {row.get('ipopt_s', float('nan')):>8.3f} "
                  f"{row['wall_s']:>7.2f} {row['cpu_s']:>7.2f} {row['peak_mib']:>8.0f}"
                  + (f"  {row['error']}" if row.get("error") else ""), flush=True)
    if not args.no_write:
        args.out.mkdir(parents=True, exist_ok=True)
        with open(args.out / "grids.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="ignore")
            w.writeheader()
            w.writerows(rows)
        (args.out / "grids_raw.json").write_text(json.dumps(
            {"load_at_end": [round(v, 2) for v in os.getloadavg()], "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
