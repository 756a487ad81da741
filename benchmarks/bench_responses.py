"""Saturating time responses at N full-loop conditions: ``condition_responses``, timed.

Not a test. For each N, the full-loop problem of ``bench_problems.case_problem("full", N)``
(``seed_fighter_full.yaml``'s loops: 20 rad/s first-order actuators with position and rate
limits, 1 s yaw washout) is analysed and designed once (``design.run._solve``), and its
gains are kept in ``--cache`` (a pickle per N, reused by later runs: designing 1000
conditions takes longer than flying them). Then ``condition_responses`` (every manoeuvre,
open and closed loop) is timed with ``time.perf_counter``, best of ``--repeats``:

* ``composed`` (the default integrator): RK4 whose steps free of any limit are composed in
  closed form, several at a time;
* ``plain`` (``--plain``): the same RK4 stage by stage on every step, the integrator the
  package had before (kept as ``simulate_many(..., method="plain")``, the reference).

With both, the largest difference between the two over every response's peaks (surface
deflection and rate, per condition, open and closed loop) and over every sample of the
airframe states is printed too. Also timed: ``responses_record`` for every condition
(what ``results.json`` asks of the responses).

``--before DIR`` also times ``condition_responses`` of another checkout of the package
(say ``git archive main | tar -x -C /tmp/main``), on the same inputs, in a subprocess with
``DIR`` first on ``sys.path``, taking turns with this tree's (also in a subprocess then),
so that both see the same machine load.

    python benchmarks/bench_responses.py [--sizes 3 300 1000] [--repeats 3] [--plain]
                                         [--before DIR] [--cache /tmp/fcs_bench_responses]
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_problems import REPO  # noqa: E402,F401  (puts the work tree first on sys.path)


def inputs(n, cache):
    """(analysis, gains by condition, loop elements) of the N-condition full-loop problem."""
    path = Path(cache) / f"full_{n}.pickle"
    if path.exists():
        with path.open("rb") as fh:
            return pickle.load(fh)
    from bench_problems import case_problem
    from fcs_design.design.run import _solve
    from fcs_design.qualities.analysis import analyze_problem

    problem = case_problem("full", n)
    analysis = analyze_problem(problem)
    out = _solve(problem, analysis)
    data = (analysis, {c.name: c.gains for c in out.checks}, problem.loop)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("wb") as fh:
        pickle.dump(data, fh)
    return data


def timed(fn, repeats):
    best, value = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - t0)
    return best, value


def differences(a, b):
    """Largest |a - b| over the peaks (rad, rad/s) and over the airframe states' samples."""
    import numpy as np

    peak = state = 0.0
    for name in a:
        for which in ("open_loop", "closed_loop"):
            ra, rb = a[name][which], b[name][which]
            for s, h in ra.surfaces.items():
                g = rb.surfaces[s]
                peak = max(peak, float(np.max(np.abs(h.peak_rad - g.peak_rad))))
                if h.rate_radps is not None:
                    peak = max(peak, float(np.max(np.abs(h.peak_rate_radps - g.peak_rate_radps))))
            for s, x in ra.states.items():
                state = max(state, float(np.max(np.abs(x - rb.states[s]))))
    return peak, state


def worker(n, cache, repeats):
    """Best-of-``repeats`` seconds of ``condition_responses`` of the package first on sys.path (JSON on stdout)."""
    from fcs_design.qualities import time_response as tr

    analysis, gains, loop = inputs(n, cache)
    best, _ = timed(lambda: tr.condition_responses(analysis, gains, loop), repeats)
    print(json.dumps({"n": n, "seconds": best, "package": tr.__file__}))


def in_subprocess(tree, n, cache, repeats):
    env = dict(os.environ, PYTHONPATH=str(tree))
    # bench_problems puts this work tree first on sys.path when imported: the tree timed goes before it
    cmd = [sys.executable, "-c", f"import sys; sys.path.insert(0, {str(HERE)!r}); import bench_responses as b; "
           f"sys.path.insert(0, {str(tree)!r}); b.worker({n}, {str(cache)!r}, {repeats})"]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def before_after(args):
    """This tree's condition_responses against another checkout's, taking turns, each in a subprocess."""
    print(f"load average {[round(v, 2) for v in os.getloadavg()]}")
    print(f"{'N':>6} {'before_s':>9} {'after_s':>9} {'speed-up':>9}   (before: {args.before})")
    for n in args.sizes:
        inputs(n, args.cache)                    # designed once, by this tree, before either is timed
        before = in_subprocess(Path(args.before).resolve(), n, args.cache, args.repeats)
        after = in_subprocess(REPO, n, args.cache, args.repeats)
        assert Path(after["package"]).resolve().is_relative_to(REPO), after["package"]
        assert Path(before["package"]).resolve().is_relative_to(Path(args.before).resolve()), before["package"]
        print(f"{n:>6} {before['seconds']:>9.3f} {after['seconds']:>9.3f} {before['seconds'] / after['seconds']:>9.1f}",
              flush=True)
    print(f"load average {[round(v, 2) for v in os.getloadavg()]}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[3, 300, 1000])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--plain", action="store_true", help="also time the plain RK4 (the former integrator)")
    ap.add_argument("--before", help="another checkout of the package to time against (a directory)")
    ap.add_argument("--cache", default=os.path.join("/tmp", "fcs_bench_responses"))
    args = ap.parse_args(argv)
    if args.before:
        return before_after(args)

    from fcs_design.io import results
    from fcs_design.qualities import time_response as tr

    print(f"load average {[round(v, 2) for v in os.getloadavg()]}")
    print(f"{'N':>6} {'composed_s':>11} {'plain_s':>9} {'speed-up':>9} {'record_s':>9} "
          f"{'max|dpeak|':>11} {'max|dstate|':>12}")
    for n in args.sizes:
        analysis, gains, loop = inputs(n, args.cache)
        fast_s, fast = timed(lambda: tr.condition_responses(analysis, gains, loop), args.repeats)
        names = [c.name for c in analysis.conditions]
        record_s, _ = timed(lambda: [results.responses_record(fast, c) for c in names], 1)
        plain_s = dpeak = dstate = None
        if args.plain:
            plain_s, plain = timed(lambda: tr.condition_responses(analysis, gains, loop, method="plain"),
                                   args.repeats)
            dpeak, dstate = differences(fast, plain)
        fmt = (lambda v, f: "-" if v is None else format(v, f))
        print(f"{n:>6} {fast_s:>11.3f} {fmt(plain_s, '9.3f')} "
              f"{fmt(None if plain_s is None else plain_s / fast_s, '9.1f')} {record_s:>9.3f} "
              f"{fmt(dpeak, '11.2e')} {fmt(dstate, '12.2e')}", flush=True)
    print(f"load average {[round(v, 2) for v in os.getloadavg()]}")


if __name__ == "__main__":
    main()
