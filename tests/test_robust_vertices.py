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
def designed(tmp_path_factory):
    # seed_fighter_full solved once for the files that read it (tests/solved_runs.py)
    from solved_runs import full_written

    design, _ = full_written(tmp_path_factory)
    return design.problem, {c.name: c.gains for c in design.outcome.checks}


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
def test_the_robust_seed_at_its_512_vertices_is_worse_than_its_samples(monkeypatch):
    """seed_fighter_robust.yaml at C3: 100 % of 200 fresh samples Level 1, but not every vertex.

    C3 alone (the problem's own condition, its robust section as shipped): designed, sampled
    and graded at its 512 vertices as in the three-condition solve, where each of C1 and C2
    costs as much again (both also miss a few vertices there, 2026-12-20: 96.9 %, C3 84.4 %;
    alone, C3 is designed on its own design set and misses 85.9 %). The LMI certificate
    solve_problem sets beside a robust design (cvxpy, about half this test's CPU) is left
    out: nothing here reads it, and tests/test_robust_design.py and tests/test_lmi.py test
    the certificate itself."""
    import dataclasses
    import time

    import fcs_design.design.certificate as certificate

    monkeypatch.setattr(certificate, "certificates", lambda *args, **kwargs: ())
    shipped = load_problem(ROBUST)
    assert shipped.conditions[2].name == "C3"
    problem = dataclasses.replace(shipped, conditions=shipped.conditions[2:])
    outcome = solve_problem(problem)
    r = {x.name: x for x in outcome.robustness}
    assert r["C3"].fraction_level1 == 1.0 and r["C3"].vertices.samples == 512
    assert r["C3"].vertices.fraction_level1 < 1.0
    assert not r["C3"].vertices.worst.level1
    # the vertices graded again at C3 (the condition whose box is not all Level 1), with
    # other samples: the same fraction, in seconds
    t = time.perf_counter()
    again = robustness(problem, {c.name: c.gains for c in outcome.checks}, PerturbationSpec(max_vertices=1, samples=1),
                       conditions=["C3"], elements=problem.loop, vertices=True)
    assert time.perf_counter() - t < 40.0          # 513 plants: seconds on an idle machine
    assert [x.name for x in again] == ["C3"]
    assert again[0].vertices.fraction_level1 == r["C3"].vertices.fraction_level1


def test_roll_performance_is_flown_on_every_vertex(designed, monkeypatch):
    """MIL-F-8785C 3.3.4 on the box: the full-stick roll flown on each vertex plant with the limits.

    Batched, it times each plant as the condition's own authority manoeuvre times the nominal
    plant; the slowest vertex has the least aileron power and the most roll damping; on an
    unverified row (Class IV) it is reported, not counted; on a verified row a plant that
    misses it is not counted and its line joins the worst plant's failures."""
    import dataclasses

    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.qualities.authority import condition_authority, full_stick_roll_on_plants, time_to_bank_s
    from fcs_design.qualities.criteria import roll_performance

    problem, gains = designed
    derivatives = ("Cl_p", "Cl_da")
    spec = PerturbationSpec(derivatives, 0.2, max_vertices=1, samples=3, seed=1)
    nominal = build_models(problem, problem.conditions[2])[1]
    _, (t_nominal,) = full_stick_roll_on_plants([nominal], gains["C3"], problem.loop, 90.0)
    flown = condition_authority(analyze_problem(problem), gains, problem.loop)["full_stick_roll"]
    closed, k = flown["closed_loop"], flown["conditions"].index("C3")
    assert t_nominal == pytest.approx(time_to_bank_s(closed.time_s, closed.states["phi"][k], 90.0), rel=1e-12)
    r = robustness(problem, gains, spec, conditions=["C3"], elements=problem.loop, vertices=True)[0]
    roll = r.vertices.roll_performance
    assert roll["bank_deg"] == 90.0 and not roll["gating"] and "unverified" in roll["note"]
    assert roll["worst"]["factors"] == {"Cl_p": 1.2, "Cl_da": 0.8}       # more damping, less power
    assert roll["worst"]["time_s"] > t_nominal
    assert _robustness_record(r)["vertices"]["roll_performance"]["worst"]["time_s"] == \
        pytest.approx(roll["worst"]["time_s"], abs=1e-6)
    from fcs_design.report.render import _vertices_markdown

    [line] = [l for l in _vertices_markdown({"conditions": [{"name": "C3", "robustness": _robustness_record(r)}]})
              if l.startswith("Full-stick roll")]
    assert f"the slowest in {roll['worst']['time_s']:.3f} s" in line and "not counted: unverified row" in line
    # not gating: the fractions are those of the same plants without the criterion
    from fcs_design.qualities.criteria import registered

    names = [c.name for c in registered() if c.name != "roll_performance"]
    without = dataclasses.replace(problem, flying_qualities=dataclasses.replace(problem.flying_qualities,
                                                                                criteria=tuple(names)))
    w = robustness(without, gains, spec, conditions=["C3"], elements=problem.loop, vertices=True)[0].vertices
    assert w.roll_performance is None and w.fraction_all == r.vertices.fraction_all
    # a verified row asking for 90 deg in the nominal plant's own time: the slower vertices miss it
    monkeypatch.setitem(roll_performance.ROLL_PERFORMANCE, ("IV", "A"), (90.0, (t_nominal, 5.0, 6.0), True))
    g = robustness(problem, gains, spec, conditions=["C3"], elements=problem.loop, vertices=True)[0].vertices
    assert g.roll_performance["gating"] and 0.0 < g.roll_performance["fraction_level1"] < 1.0
    assert g.fraction_all <= g.roll_performance["fraction_level1"] < r.vertices.fraction_all + 1e-12
    assert any("roll performance" in f and "with full stick" in f for f in g.worst.failures)
