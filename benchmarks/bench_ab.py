"""A/B: the same commands timed in two checkouts, taking turns, on problems of N conditions.

For a refactor that must be no slower (issue 18), on a machine that may be loaded: each
run alternates between the two trees, and CPU time (user + system) is reported beside
wall time, since it moves far less with the other processes on the machine. The problems
are the seed's (ideal loops) and the seed's full loops at N Halton points (altitude 1-8 km,
Mach 0.65-0.85), written as problem files so that both trees read the same input::

    python benchmarks/bench_ab.py OLD_TREE NEW_TREE --sizes 3 30 300 --repeats 3 [--grid issue|seed:K]

``--grid`` takes the points of a rectangular grid of ``bench_grids.py`` instead (issue 24's
``issue`` grid, or one drawn from a seed). The CPU time includes the forked workers' (they are
waited for): work moved to a worker shows in the wall time only.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))


# case -> the shipped problem it spreads over N points; "command": seed_fighter_combat_full with its
# pilot: section (the command gain designed with the dampers) in the new tree, without it in the old
SOURCES = {"ideal": "seed_fighter.yaml", "full": "seed_fighter_full.yaml", "command": "seed_fighter_combat_full.yaml"}


def _problem_file(folder, case, n, label=None, grid=None):
    from bench_problems import halton_points

    if grid is not None:             # a rectangular grid of bench_grids.py (about n points) instead
        from bench_grids import grid_points

        def halton_points(n):
            return grid_points(grid, n)
    source = REPO / "problems" / SOURCES[case]
    data = yaml.safe_load(source.read_text())
    if case == "command" and label == "old":
        data.pop("pilot", None)
    data["aircraft"] = str((source.parent / data["aircraft"]).resolve())
    data["name"] = f"ab_{case}_{n}"
    data["conditions"] = [{"name": f"P{i}", "altitude_m": round(h, 3), "mach": round(m, 5)}
                          for i, (h, m) in enumerate(halton_points(n))]
    path = Path(folder) / f"{case}_{n}{'' if label is None else '_' + label}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _run(tree, problem, out):
    """(wall [s], CPU [s], exit code, IPOPT iterations, peak RSS [MiB]) of one ``solve --no-report``; the
    CPU and the peak (``os.wait4``: the largest of the process and the workers it waited for) are its own."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    with tempfile.TemporaryFile() as stdout:
        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "fcs_design.solve", str(problem), "--no-report", "--out",
                                 str(out)], cwd=tree, env=env, stdout=stdout, stderr=subprocess.DEVNULL)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        stdout.seek(0)
        text = stdout.read().decode(errors="replace")
    cpu = usage.ru_utime + usage.ru_stime
    iterations = next((w for line in text.splitlines() if line.startswith("design:")
                       for w in [line.split(" in ")[1].split(" iterations")[0]]), "?")
    return wall, cpu, proc.returncode, iterations, usage.ru_maxrss / 1024


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("old", type=Path)
    p.add_argument("new", type=Path)
    p.add_argument("--sizes", type=int, nargs="+", default=[3, 30, 300])
    p.add_argument("--cases", nargs="+", default=["ideal", "full"])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--grid", help="the points of a bench_grids.py grid ('issue', 'seed:K') instead of the Halton points")
    args = p.parse_args(argv)
    print(f"load {os.getloadavg()[0]:.1f} at start; median of {args.repeats} runs each, the trees taking turns")
    print("| case | N | old wall [s] | new wall [s] | wall new/old | old CPU [s] | new CPU [s] | CPU new/old | "
          "peak MiB old/new | exit old/new | iterations old/new |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for case in args.cases:
            for n in args.sizes:
                problems = {label: _problem_file(tmp, case, n, label, args.grid) for label in ("old", "new")}
                runs = {"old": [], "new": []}
                for k in range(args.repeats):
                    for label, tree in (("old", args.old), ("new", args.new))[::1 if k % 2 == 0 else -1]:
                        runs[label].append(_run(tree, problems[label], Path(tmp) / f"out_{label}"))
                med = {label: (statistics.median(r[0] for r in rs), statistics.median(r[1] for r in rs),
                               max(r[4] for r in rs)) for label, rs in runs.items()}
                print(f"| {case} | {n} | {med['old'][0]:.2f} | {med['new'][0]:.2f} | "
                      f"{med['new'][0] / med['old'][0]:.2f} | {med['old'][1]:.2f} | "
                      f"{med['new'][1]:.2f} | {med['new'][1] / med['old'][1]:.2f} | "
                      f"{med['old'][2]:.0f}/{med['new'][2]:.0f} | "
                      f"{runs['old'][0][2]}/{runs['new'][0][2]} | {runs['old'][0][3]}/{runs['new'][0][3]} |",
                      flush=True)
    print(f"load {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
