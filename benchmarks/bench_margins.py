"""Loop-at-a-time stability margins at N full-loop conditions: how long ``design_margins`` takes.

Not a test. For each N, the seed aircraft at N Halton conditions with the loop elements of
``problems/seed_fighter_full.yaml`` (20 rad/s actuators, 1 s yaw washout; three loops per
condition: pitch, roll, yaw), designed once by ``design.run._solve``; then
``qualities.margins.design_margins(analysis, gains, loop)`` is timed (``time.perf_counter``,
the fastest of ``--repeats`` runs; the median is printed beside it) without a delay and
with an exact transport delay of ``--delay`` s in every loop (e^{-jωτ}). The design itself
is not timed. The load average (``os.getloadavg``) is printed beside every size: the
machine is shared, and a busy neighbour shows as a slower median.

    python benchmarks/bench_margins.py [--sizes 3 300 1000] [--delay 0.03] [--repeats 5] [--json PATH]
                                       [--against OLD/margins.py]

``--against`` loads another version of ``qualities/margins.py`` (e.g. main's, copied aside) as a
module of its own and times it alternately with this one on the same analysis and gains, in
the same process: on a shared machine only such a ratio means anything.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_problems import REPO, case_problem  # noqa: E402,F401  (puts the work tree on sys.path)


def gains_of(problem, analysis):
    """The design's gains per condition (what ``solve`` would grade)."""
    from fcs_design.design.run import _solve

    out = _solve(problem, analysis)
    return {c.name: c.gains for c in out.checks}


def timed(fn, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times), statistics.median(times)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[3, 300, 1000])
    parser.add_argument("--delay", type=float, default=0.03, help="transport delay of the second run [s]")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", type=Path, default=None, help="also write the figures here")
    parser.add_argument("--against", type=Path, default=None, help="another margins.py, timed alternately")
    args = parser.parse_args(argv)
    if args.against is not None:
        return compare(args)

    from fcs_design.qualities import margins
    from fcs_design.qualities.analysis import analyze_problem

    rows = []
    print(f"design_margins, full loops ({margins.__file__})")
    print(f"{'N':>6} {'loops':>6} {'delay s':>8} {'best s':>8} {'median s':>9} {'ms/cond':>8}  load")
    for n in args.sizes:
        problem = case_problem("full", n)
        analysis = analyze_problem(problem)
        gains = gains_of(problem, analysis)
        for delay in (0.0, args.delay):
            loop = dataclasses.replace(problem.loop, delay_s=delay)
            result = margins.design_margins(analysis, gains, loop)
            loops = sum(len(v) for v in result.values())
            best, median = timed(lambda: margins.design_margins(analysis, gains, loop), args.repeats)
            load = [round(v, 2) for v in os.getloadavg()]
            rows.append({"conditions": n, "loops": loops, "delay_s": delay, "best_s": best, "median_s": median,
                         "load": load})
            print(f"{n:>6} {loops:>6} {delay:>8.3f} {best:>8.3f} {median:>9.3f} {1e3 * best / n:>8.2f}  {load}",
                  flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2))


def compare(args):
    """Time this margins.py and ``args.against`` alternately, round by round, on the same inputs."""
    import importlib.util

    from fcs_design.qualities import margins
    from fcs_design.qualities.analysis import analyze_problem

    spec = importlib.util.spec_from_file_location("margins_against", args.against)
    other = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = other           # dataclasses look their module up
    spec.loader.exec_module(other)
    print(f"this: {margins.__file__}\nagainst: {args.against}")
    print(f"{'N':>6} {'delay s':>8} {'this s':>8} {'against s':>10} {'ratio':>7}  load")
    rows = []
    for n in args.sizes:
        problem = case_problem("full", n)
        analysis = analyze_problem(problem)
        gains = gains_of(problem, analysis)
        for delay in (0.0, args.delay):
            loop = dataclasses.replace(problem.loop, delay_s=delay)
            mine, theirs = [], []
            for _ in range(args.repeats):          # alternately: a busy neighbour slows both
                mine.append(timed(lambda: margins.design_margins(analysis, gains, loop), 1)[0])
                theirs.append(timed(lambda: other.design_margins(analysis, gains, loop), 1)[0])
            best, other_best = min(mine), min(theirs)
            load = [round(v, 2) for v in os.getloadavg()]
            rows.append({"conditions": n, "delay_s": delay, "this_s": best, "against_s": other_best, "load": load})
            print(f"{n:>6} {delay:>8.3f} {best:>8.3f} {other_best:>10.3f} {best / other_best:>7.2f}  {load}", flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
