"""Every vertex of the derivative box, 512 x 3 conditions of ``problems/seed_fighter_robust.yaml``:
the batched robustness (``design.robustness.robustness(..., vertices=True)``) against the
one-plant-at-a-time path (``check_condition`` and ``condition_margins`` per plant), the latter
timed on 60 vertices per condition and extrapolated. Not a test; wall and CPU time (the machine
is shared: CPU time is the figure to compare) and the load average are printed.

    python benchmarks/bench_vertices.py
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_problems import REPO  # noqa: E402,F401  (puts the work tree on sys.path)

import os, time
from fcs_design.io.problem import load_problem
from fcs_design.design.run import solve_problem
from fcs_design.design.robustness import robustness
from fcs_design.design.verify import check_condition
from fcs_design.plant.perturbation import PerturbationSpec, vertex_factors, perturbed_problem, DEFAULT_DERIVATIVES
from fcs_design.plant.models import build_models
from fcs_design.qualities.margins import condition_margins
p = load_problem(REPO / "problems" / "seed_fighter_robust.yaml")
import dataclasses
p0 = dataclasses.replace(p, design=dataclasses.replace(p.design, robust=None))
out = solve_problem(p0)
gains = {c.name: c.gains for c in out.checks}
t, c = time.perf_counter(), time.process_time()
r = robustness(p, gains, PerturbationSpec(max_vertices=1, samples=1), elements=p.loop, vertices=True)
wall, cpu = time.perf_counter() - t, time.process_time() - c
print(f"batched: 3 x (512 vertices + 1 sample): wall {wall:.2f} s, cpu {cpu:.2f} s, load {os.getloadavg()}")
for x in r: print(" ", x.name, f"{x.elapsed_s:.2f} s", x.vertices.fraction_level1, x.vertices.fraction_margins_ok)
V = vertex_factors(DEFAULT_DERIVATIVES, 0.2)[::9][:60]
t, c = time.perf_counter(), time.process_time()
for cs in p.conditions:
    for row in V:
        lon, lat, *_ = build_models(perturbed_problem(p, dict(zip(DEFAULT_DERIVATIVES, map(float, row)))), cs)
        check_condition(cs.name, lon, lat, gains[cs.name], p.flying_qualities, p.loop)
        condition_margins((lon, lat), gains[cs.name], p.loop)
wall1, cpu1 = time.perf_counter() - t, time.process_time() - c
print(f"one at a time: 3 x 60 plants wall {wall1:.2f} s cpu {cpu1:.2f} s -> 3 x 513 extrapolated wall {wall1*513/60:.1f} s, cpu {cpu1*513/60:.1f} s; load {os.getloadavg()}")
print(f"ratio (cpu) {cpu1*513/60/cpu:.1f}x")
