"""The worst case over the derivative box: every vertex graded beside the random samples,
by the modes (batched independent check) and by each vertex plant's own stability margins."""

import math

import numpy as np
import pytest

from fcs_design.design.robustness import PLANT_EVALUATORS, check_plants, robustness
from fcs_design.design.run import solve_problem
from fcs_design.design.verify import check_condition
from fcs_design.io.problem import load_problem
from fcs_design.io.results import _robustness_record
from fcs_design.plant.models import build_models
from fcs_design.plant.perturbation import (DEFAULT_DERIVATIVES, PerturbationSpec, perturbed_problem,
                                           vertex_factors)
from fcs_design.qualities.margins import condition_margins

from conftest import ROOT

ROBUST = ROOT / "problems" / "seed_fighter_robust.yaml"
THREE = ("Cm_q", "Cl_p", "Cn_r")


@pytest.fixture(scope="module")
def designed():
    problem = load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    outcome = solve_problem(problem)
    return problem, {c.name: c.gains for c in outcome.checks}


def test_the_nine_default_derivatives_have_512_vertices_in_binary_order():
    v = vertex_factors(DEFAULT_DERIVATIVES, 0.2)
    assert v.shape == (512, 9) and len({tuple(r) for r in v}) == 512
    assert set(np.unique(v)) == {0.8, 1.2}
    assert v[1].tolist() == [0.8] * 8 + [1.2] and v[-1].tolist() == [1.2] * 9


def _plants(problem, cspec, factors, derivatives):
    return [build_models(perturbed_problem(problem, dict(zip(derivatives, map(float, row)))), cspec)[:2]
            for row in factors]


def test_the_batched_check_is_the_one_plant_check(designed):
    problem, gains = designed
    cspec = problem.conditions[2]
    factors = vertex_factors(THREE, 0.2)
    plants = _plants(problem, cspec, factors, THREE)
    batched = check_plants(cspec.name, plants, gains[cspec.name], problem.flying_qualities, problem.loop)
    for (lon, lat), b in zip(plants, batched):
        one = check_condition(cspec.name, lon, lat, gains[cspec.name], problem.flying_qualities, problem.loop)
        assert b.level1 == one.level1 and b.failures == one.failures
        assert b.closed_loop.grade.level == one.closed_loop.grade.level
        for mode in one.closed_loop.grade:
            assert [c.value for c in b.closed_loop.grade[mode].checks] == \
                pytest.approx([c.value for c in one.closed_loop.grade[mode].checks], rel=1e-9)


def test_every_vertex_is_graded_with_its_own_margins(designed):
    problem, gains = designed
    spec = PerturbationSpec(THREE, 0.2, max_vertices=1, samples=5, seed=3)
    result = robustness(problem, gains, spec, conditions=["C2"], elements=problem.loop, vertices=True)[0]
    v, s = result.vertices, result.sampled
    assert v.method == "vertices" and v.samples == 8 and s.method == "monte_carlo" and s.samples == 5
    # the fractions, counted here plant by plant with the one-plant check and condition_margins
    cspec = problem.conditions[1]
    plants = _plants(problem, cspec, vertex_factors(THREE, 0.2), THREE)
    level1, ok = [], []
    for lon, lat in plants:
        level1.append(check_condition("C2", lon, lat, gains["C2"], problem.flying_qualities, problem.loop).level1)
        ok.append(all(m.ok for m in condition_margins((lon, lat), gains["C2"], problem.loop).values()))
    assert v.fraction_level1 == pytest.approx(np.mean(level1))
    assert v.fraction_margins_ok == pytest.approx(np.mean(ok))
    # the worst vertex's margins are those of that vertex plant's closed loops
    w = v.worst
    lon, lat = build_models(perturbed_problem(problem, w.factors), cspec)[:2]
    again = condition_margins((lon, lat), gains["C2"], problem.loop)
    assert set(w.margins) == set(again) == {"pitch", "roll", "yaw"}
    for loop, m in again.items():
        assert w.margins[loop].disk_margin == pytest.approx(m.disk_margin, rel=1e-12)
        assert w.margins[loop].phase_margin_deg == m.phase_margin_deg
    # the smallest disk margin over the vertices is no larger than the worst vertex's
    for loop, worst in v.worst_margins.items():
        assert worst["disk_margin_min"] <= w.margins[loop].disk_margin
    record = _robustness_record(result)
    assert record["vertices"]["plants"] == 8 and set(record["vertices"]["worst"]["margins"]) == {"pitch", "roll", "yaw"}
    assert record["vertices"]["worst"]["factors"] == {k: pytest.approx(x) for k, x in w.factors.items()}
    assert record["samples"] == 5 and record["method"] == "monte_carlo"      # the keys as before


def test_a_plant_evaluator_counts_against_level1(designed, monkeypatch):
    """The hook the cockpit criteria (roll performance) join through: a plant it fails is not counted."""
    problem, gains = designed
    calls = []

    def never(lon, lat, g, elements, spec):
        calls.append(1)
        return False, -1.0, "roll performance: not met (test hook)"

    monkeypatch.setitem(PLANT_EVALUATORS, "test_never", never)
    r = robustness(problem, gains, PerturbationSpec(THREE[:1], 0.2, max_vertices=1, samples=2), conditions=["C1"],
                   elements=problem.loop, vertices=True)[0]
    assert len(calls) == 2 + 2 and r.vertices.fraction_all == 0.0 and r.sampled.fraction_all == 0.0
    assert any("test hook" in f for f in r.vertices.worst.failures)


@pytest.mark.slow
def test_the_robust_seed_at_its_512_vertices_is_worse_than_its_samples():
    """seed_fighter_robust.yaml: 100 % of 200 fresh samples Level 1, but not every vertex at C3."""
    import time

    problem = load_problem(ROBUST)
    outcome = solve_problem(problem)
    r = {x.name: x for x in outcome.robustness}
    assert r["C3"].fraction_level1 == 1.0 and r["C3"].vertices.samples == 512
    assert r["C3"].vertices.fraction_level1 < 1.0
    assert not r["C3"].vertices.worst.level1
    t = time.perf_counter()
    again = robustness(problem, {c.name: c.gains for c in outcome.checks}, PerturbationSpec(max_vertices=1, samples=1),
                       elements=problem.loop, vertices=True)
    assert time.perf_counter() - t < 120.0          # 3 x 513 plants: seconds on an idle machine
    assert [x.vertices.fraction_level1 for x in again] == [r[x.name].vertices.fraction_level1 for x in again]
