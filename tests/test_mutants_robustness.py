"""design/robustness.py against the plant-by-plant check it batches (no solve: fixed gains).

seed_fighter_full at C3 with gains that are Level 1 on half the vertices of a ±30 % box of
four derivatives, and a 20 ms delay that costs half of them their margins: every count,
the worst plant, the set's smallest margins and the full-stick roll are recomputed here
from the one-plant check (design.verify.check_condition), the one-condition margins
(qualities.margins.condition_margins) and the one-batch roll
(qualities.authority.full_stick_roll_on_plants) on the same plants.
"""

import dataclasses
import math

import numpy as np
import pytest

from fcs_design.design.robustness import PLANT_EVALUATORS, check_plants, robustness
from fcs_design.design.verify import check_condition
from fcs_design.io.problem import load_problem
from fcs_design.plant.models import build_models
from fcs_design.plant.perturbation import PerturbationSpec, perturbation_factors, perturbed_problem, vertex_factors
from fcs_design.qualities.margins import condition_margins

from conftest import ROOT

DERIVATIVES = ("Cm_q", "Cm_alpha", "Cl_p", "Cn_r")
GAINS = {"K_q": 0.16, "K_p": 0.6, "K_r": 2.0}
SPEC = PerturbationSpec(DERIVATIVES, 0.3, max_vertices=1, samples=4, seed=3)     # Monte Carlo, and vertices


def _plants(problem, cspec, factors):
    return [tuple(build_models(perturbed_problem(problem, dict(zip(DERIVATIVES, map(float, row)))), cspec)[:2])
            for row in factors]


@pytest.fixture(scope="module")
def box():
    problem = load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    elements = dataclasses.replace(problem.loop, delay_s=0.02)
    cspec = problem.conditions[2]
    gains = {c.name: GAINS for c in problem.conditions}
    result, = robustness(problem, gains, SPEC, conditions=["C3"], elements=elements, vertices=True)
    sets = {}
    for method, factors in (("vertices", vertex_factors(DERIVATIVES, 0.3)), ("monte_carlo", perturbation_factors(SPEC))):
        plants = _plants(problem, cspec, factors)
        checks = [check_condition("C3", lon, lat, GAINS, problem.flying_qualities, elements) for lon, lat in plants]
        margins = [condition_margins(p, GAINS, elements) for p in plants]
        sets[method] = factors, plants, checks, margins
    return problem, elements, result, sets


def _limiting(check):
    return min(((f"{m.mode}.{c.parameter}", c.margin) for m in check.closed_loop.grade.values() for c in m.checks),
               key=lambda x: x[1])


def test_the_box_is_mixed_so_that_every_count_is_a_count(box):
    *_, sets = box
    _, _, checks, margins = sets["vertices"]
    level1 = [c.level1 for c in checks]
    ok = [all(m.ok for m in loops.values()) for loops in margins]
    assert 0 < sum(level1) < len(level1) and 0 < sum(ok) < len(ok)
    assert 0 < sum(a and b for a, b in zip(level1, ok)) < min(sum(level1), sum(ok))


@pytest.mark.parametrize("method", ["vertices", "monte_carlo"])
def test_each_sets_fractions_are_the_one_plant_checks_counted(box, method):
    _, _, result, sets = box
    got = result.vertices if method == "vertices" else result.sampled
    factors, _, checks, margins = sets[method]
    level1 = [c.level1 for c in checks]
    ok = [all(m.ok for m in loops.values()) for loops in margins]
    assert got.method == method and got.samples == len(factors) == (16 if method == "vertices" else 4)
    assert got.fraction_level1 == pytest.approx(np.mean(level1), abs=1e-15)
    assert got.fraction_margins_ok == pytest.approx(np.mean(ok), abs=1e-15)
    assert got.fraction_all == pytest.approx(np.mean([a and b for a, b in zip(level1, ok)]), abs=1e-15)


@pytest.mark.parametrize("method", ["vertices", "monte_carlo"])
def test_the_worst_plant_is_the_most_severe_and_carries_its_own_check_and_margins(box, method):
    """Worst: not Level 1 with margins first, then not Level 1, then the highest Level, then the
    smallest Level 1 margin, then margins not met (design/robustness.py's severity)."""
    _, _, result, sets = box
    got = (result.vertices if method == "vertices" else result.sampled).worst
    factors, _, checks, margins = sets[method]
    ok = [all(m.ok for m in loops.values()) for loops in margins]

    def severity(i):
        c = checks[i]
        level = c.closed_loop.grade.level
        return (not (c.level1 and ok[i]), not c.level1, 5 if level is None else level, -_limiting(c)[1], not ok[i])

    i = max(range(len(checks)), key=severity)
    assert got.factors == {d: pytest.approx(float(f), abs=1e-15) for d, f in zip(DERIVATIVES, factors[i])}
    assert got.level == checks[i].closed_loop.grade.level and got.level1 == checks[i].level1 is False
    assert (got.requirement, got.margin) == (_limiting(checks[i])[0], pytest.approx(_limiting(checks[i])[1]))
    assert got.margins_ok == ok[i]
    assert set(got.margins) == set(margins[i]) == {"pitch", "roll", "yaw"}
    for loop, m in margins[i].items():
        assert got.margins[loop].disk_margin == pytest.approx(m.disk_margin, rel=1e-9)
        assert got.margins[loop].phase_margin_deg == pytest.approx(m.phase_margin_deg, rel=1e-9)
    # the check's lines first, then the margins' lines, each named by its condition
    margin_lines = tuple(f"C3: {line}" for m in margins[i].values() for line in m.failures)
    assert got.failures == tuple(checks[i].failures) + margin_lines
    assert margin_lines or ok[i]


def test_the_worst_margins_are_the_smallest_over_the_set(box):
    _, _, result, sets = box
    *_, margins = sets["vertices"]
    worst = result.vertices.worst_margins
    assert set(worst) == {"pitch", "roll", "yaw"}
    for loop, w in worst.items():
        ms = [loops[loop] for loops in margins]
        assert w["disk_margin_min"] == pytest.approx(min(m.disk_margin for m in ms), rel=1e-9)
        phases = [abs(m.phase_margin_deg) for m in ms if m.phase_margin_deg is not None]
        assert w["phase_margin_min_deg"] == (pytest.approx(min(phases), rel=1e-9) if phases else None)
        gains = [m.gain_increase_margin_db for m in ms if m.gain_increase_margin_db is not None]
        assert w["gain_increase_margin_min_db"] == (pytest.approx(min(gains), rel=1e-9) if gains else None)
        assert w["closed_loop_unstable_plants"] == sum(not m.closed_loop_stable for m in ms)


def test_worst_margins_take_the_least_of_each_kind_and_count_unstable_loops():
    """Loops given one by one: the least disk margin, the least |phase margin| (a negative phase
    margin is as far from -180 deg as its magnitude says), the least gain-increase margin of the
    plants that have one, and each plant whose closed loop is unstable."""
    from types import SimpleNamespace as M

    from fcs_design.design.robustness import _worst_margins

    plants = [{"roll": M(disk_margin=0.9, phase_margin_deg=-50.0, gain_increase_margin_db=None, closed_loop_stable=True)},
              {"roll": M(disk_margin=0.4, phase_margin_deg=None, gain_increase_margin_db=9.0, closed_loop_stable=False)},
              {"roll": M(disk_margin=0.7, phase_margin_deg=60.0, gain_increase_margin_db=6.0, closed_loop_stable=True)},
              {"roll": M(disk_margin=1.2, phase_margin_deg=45.0, gain_increase_margin_db=12.0, closed_loop_stable=False)}]
    assert _worst_margins(plants) == {"roll": {"disk_margin_min": 0.4, "phase_margin_min_deg": 45.0,
                                               "gain_increase_margin_min_db": 6.0, "closed_loop_unstable_plants": 2}}
    first = [{"roll": M(disk_margin=0.9, phase_margin_deg=-30.0, gain_increase_margin_db=3.0, closed_loop_stable=True)},
             {"roll": M(disk_margin=1.0, phase_margin_deg=40.0, gain_increase_margin_db=5.0, closed_loop_stable=True)}]
    assert _worst_margins(first)["roll"]["phase_margin_min_deg"] == 30.0
    assert _worst_margins(first)["roll"]["gain_increase_margin_min_db"] == 3.0


def test_the_condition_record_describes_the_sampled_set(box):
    _, _, result, sets = box
    assert (result.name, result.method, result.fraction, result.samples, result.seed) == ("C3", "monte_carlo", 0.3, 4, 3)
    assert result.fraction_level1 == result.sampled.fraction_level1 and result.worst == result.sampled.worst
    assert result.n_level1 == sum(c.level1 for c in sets["monte_carlo"][2])
    assert result.elapsed_s > 0.0


def test_a_spec_by_vertices_is_its_own_vertex_set_without_a_seed(box):
    problem, elements, _, sets = box
    spec = PerturbationSpec(DERIVATIVES[:2], 0.3, max_vertices=4)
    r, = robustness(problem, {"C3": GAINS}, spec, conditions=["C3"], elements=elements, vertices=True)
    assert r.method == "vertices" and r.seed is None and r.samples == 4
    assert r.vertices is r.sampled
    plants = [tuple(build_models(perturbed_problem(problem, dict(zip(DERIVATIVES[:2], map(float, row)))),
                                 problem.conditions[2])[:2]) for row in vertex_factors(DERIVATIVES[:2], 0.3)]
    level1 = [check_condition("C3", lon, lat, GAINS, problem.flying_qualities, elements).level1 for lon, lat in plants]
    assert r.fraction_level1 == pytest.approx(np.mean(level1))


def test_more_vertices_than_the_check_grades_are_skipped_and_the_samples_kept(box, monkeypatch):
    import fcs_design.design.robustness as robustness_module

    problem, elements, _, _ = box
    spec = PerturbationSpec(DERIVATIVES[:3], 0.3, max_vertices=1, samples=1, seed=3)
    monkeypatch.setattr(robustness_module, "MAX_CHECK_VERTICES", 7)       # 2^3 = 8 vertices: too many
    r, = robustness(problem, {"C3": GAINS}, spec, conditions=["C3"], elements=elements, vertices=True)
    assert r.vertices is None and r.sampled.samples == 1
    monkeypatch.setattr(robustness_module, "MAX_CHECK_VERTICES", 8)       # exactly 8: graded
    r, = robustness(problem, {"C3": GAINS}, spec, conditions=["C3"], elements=elements, vertices=True)
    assert r.vertices.samples == 8 and r.vertices.method == "vertices"


def test_vertices_not_asked_are_not_graded(box):
    _, _, result, _ = box
    problem, elements, _, _ = box
    import time

    t0 = time.perf_counter()
    r, = robustness(problem, {"C3": GAINS}, PerturbationSpec(DERIVATIVES[:2], 0.3, max_vertices=1, samples=1),
                    conditions=["C3"], elements=elements)
    assert r.vertices is None and result.vertices is not None
    assert 0.0 < r.elapsed_s <= time.perf_counter() - t0              # the condition's own wall time


def test_every_condition_in_the_problems_order_unless_named(box):
    problem, elements, _, _ = box
    gains = {c.name: GAINS for c in problem.conditions}
    spec = PerturbationSpec(("Cm_q",), 0.1, max_vertices=1, samples=1, seed=0)
    assert [r.name for r in robustness(problem, gains, spec, elements=elements)] == ["C1", "C2", "C3"]
    assert [r.name for r in robustness(problem, gains, spec, conditions=("C3", "C1"), elements=elements)] == ["C1", "C3"]


def test_without_elements_the_loops_are_ideal(box):
    from fcs_design.laws.closed_loop import IDEAL

    problem, _, _, sets = box
    r, = robustness(problem, {"C3": GAINS}, PerturbationSpec(DERIVATIVES, 0.3, max_vertices=1, samples=2, seed=3),
                    conditions=["C3"])
    _, plants, _, _ = sets["monte_carlo"]
    ideal = [check_condition("C3", lon, lat, GAINS, problem.flying_qualities, IDEAL) for lon, lat in plants[:2]]
    assert r.fraction_level1 == pytest.approx(np.mean([c.level1 for c in ideal]))
    assert set(r.worst.margins) == {"pitch", "roll", "yaw"}


def test_the_batched_check_is_the_one_plant_check_and_a_missing_axis_is_checked_alone(box):
    problem, elements, _, sets = box
    _, plants, checks, _ = sets["vertices"]
    batched = check_plants("C3", plants, GAINS, problem.flying_qualities, elements)
    assert [b.failures for b in batched] == [c.failures for c in checks]
    assert [b.closed_loop.grade.level for b in batched] == [c.closed_loop.grade.level for c in checks]
    # the longitudinal models alone (no lateral axis): not batched, the same verdicts
    alone = check_plants("C3", [(lon, None) for lon, _ in plants[:3]], GAINS, problem.flying_qualities, elements)
    for b, (lon, _) in zip(alone, plants[:3]):
        one = check_condition("C3", lon, None, GAINS, problem.flying_qualities, elements)
        assert b.failures == one.failures and b.level1 == one.level1
        assert b.closed_loop.lateral_modes is None


def test_a_plant_evaluator_failing_some_plants_takes_them_out_of_the_fraction_all(box, monkeypatch):
    problem, elements, result, sets = box
    _, plants, checks, margins = sets["monte_carlo"]
    calls = []

    def slow_roll(lon, lat, gains, el, spec):
        # fails the plants whose roll damping derivative was scaled up (Cl_p factor > 1)
        calls.append(lat)
        k = len(calls) - 1
        met = perturbation_factors(SPEC)[k % 4][2] <= 1.0
        return met, 0.0 if met else -1.0, None if met else "test hook: too slow"

    monkeypatch.setitem(PLANT_EVALUATORS, "test_slow_roll", slow_roll)
    r, = robustness(problem, {"C3": GAINS}, SPEC, conditions=["C3"], elements=elements)
    hook = [f[2] <= 1.0 for f in perturbation_factors(SPEC)]
    assert 0 < sum(hook) < 4 and len(calls) == 4
    ok = [all(m.ok for m in loops.values()) for loops in margins]
    assert r.sampled.fraction_all == pytest.approx(np.mean([c.level1 and a and h for c, a, h in zip(checks, ok, hook)]))
    assert r.sampled.fraction_level1 == result.sampled.fraction_level1          # the modal fraction unchanged
    worst = r.sampled.worst
    i = [tuple(row) for row in perturbation_factors(SPEC)].index(tuple(worst.factors[d] for d in DERIVATIVES))
    assert ("C3: test hook: too slow" in worst.failures) == (not hook[i])


def test_a_met_evaluator_adds_no_line_and_an_unmet_one_without_a_line_adds_none(box, monkeypatch):
    problem, elements, result, _ = box
    monkeypatch.setitem(PLANT_EVALUATORS, "test_silent", lambda *args: (False, -1.0, None))
    r, = robustness(problem, {"C3": GAINS}, SPEC, conditions=["C3"], elements=elements)
    assert r.sampled.fraction_all == 0.0 and r.sampled.fraction_margins_ok == result.sampled.fraction_margins_ok
    assert not any(line is None or line == "C3: None" for line in r.sampled.worst.failures)


# -- the full-stick roll (MIL-F-8785C 3.3.4) on every plant --------------------------------------

def _flown(problem, elements, plants, bank, command_gain=1.0):
    from fcs_design.qualities.authority import full_stick_roll_on_plants

    roll, times = full_stick_roll_on_plants([lat for _, lat in plants], GAINS, elements, bank, command_gain,
                                            getattr(problem, "pilot", None))
    return roll, times


def test_the_roll_is_flown_on_every_plant_and_reported_on_an_unverified_row(box):
    problem, elements, result, sets = box
    factors, plants, _, _ = sets["vertices"]
    roll = result.vertices.roll_performance
    manoeuvre, times = _flown(problem, elements, plants, 90.0)
    assert roll["bank_deg"] == 90.0 and roll["level1_time_s"] == 1.3 and not roll["gating"]
    assert "unverified" in roll["note"]
    assert roll["command_deg"] == pytest.approx(math.degrees(manoeuvre.amplitude_rad), abs=1e-6)
    i = max(range(len(times)), key=lambda k: math.inf if times[k] is None else times[k])
    assert roll["worst"]["time_s"] == pytest.approx(times[i], rel=1e-9)
    assert roll["worst"]["factors"] == {d: pytest.approx(float(f)) for d, f in zip(DERIVATIVES, factors[i])}
    assert roll["worst"]["factors"]["Cl_p"] == 1.3                      # the most roll damping is the slowest
    # its Level by the row's times (1.3, 1.7, 2.6 s), graded though not gating
    slowest = times[i]
    assert roll["worst"]["level"] == next((k + 1 for k, limit in enumerate((1.3, 1.7, 2.6)) if slowest <= limit), 4)
    assert roll["fraction_level1"] == pytest.approx(np.mean([t is not None and t <= 1.3 for t in times]))
    # not gating: the fractions are the modes' and margins' alone
    assert result.vertices.fraction_all == pytest.approx(
        np.mean([c.level1 and all(m.ok for m in loops.values()) for c, loops in zip(sets["vertices"][2], sets["vertices"][3])]))


def test_a_verified_row_counts_the_plants_that_miss_it_and_says_why(box, monkeypatch):
    from fcs_design.qualities.criteria import roll_performance

    problem, elements, result, sets = box
    factors, plants, checks, margins = sets["vertices"]
    _, times = _flown(problem, elements, plants, 90.0)
    limit = float(np.median(times))                       # half the plants bank in time
    monkeypatch.setitem(roll_performance.ROLL_PERFORMANCE, ("IV", "A"), (90.0, (limit, 5.0, 6.0), True))
    r, = robustness(problem, {"C3": GAINS}, PerturbationSpec(DERIVATIVES, 0.3, max_vertices=16), conditions=["C3"],
                    elements=elements)
    roll = r.vertices.roll_performance
    in_time = [t <= limit for t in times]
    assert roll["gating"] and roll["fraction_level1"] == pytest.approx(np.mean(in_time)) and 0 < sum(in_time) < 16
    ok = [all(m.ok for m in loops.values()) for loops in margins]
    assert r.vertices.fraction_all == pytest.approx(np.mean([c.level1 and a and t
                                                             for c, a, t in zip(checks, ok, in_time)]))
    i = [tuple(row) for row in factors].index(tuple(r.worst.factors[d] for d in DERIVATIVES))
    line = f"C3: roll performance {times[i]:.3f} s to 90 deg with full stick (Level 1 needs {limit:g} s)"
    assert (line in r.worst.failures) == (not in_time[i])
    assert r.worst.failures[-1] == line or in_time[i]


def test_a_condition_command_gain_is_flown_on_every_plant(box):
    problem, elements, result, sets = box
    _, plants, _, _ = sets["monte_carlo"]
    r, = robustness(problem, {"C3": GAINS}, SPEC, conditions=["C3"], elements=elements,
                    command_gains={"C3": {"aileron": 0.5, "elevator": 2.0}})
    manoeuvre, times = _flown(problem, elements, plants, 90.0, 0.5)
    slowest = max(t for t in times if t is not None) if any(t is not None for t in times) else None
    roll = r.sampled.roll_performance
    assert roll["worst"]["time_s"] == (None if slowest is None or None in times else pytest.approx(slowest, rel=1e-9))
    assert roll["worst"]["time_s"] != result.sampled.roll_performance["worst"]["time_s"]
    # a command gain without the aileron's, or for another condition: the full stick as without one
    for command in ({"C3": {"elevator": 2.0}}, {"C1": {"aileron": 0.5}}):
        again, = robustness(problem, {"C3": GAINS}, SPEC, conditions=["C3"], elements=elements, command_gains=command)
        assert again.sampled.roll_performance == result.sampled.roll_performance


def test_without_the_criterion_selected_no_roll_is_flown(box):
    from fcs_design.qualities.criteria import registered

    problem, elements, result, _ = box
    names = tuple(c.name for c in registered() if c.name != "roll_performance")
    without = dataclasses.replace(problem, flying_qualities=dataclasses.replace(problem.flying_qualities, criteria=names))
    r, = robustness(without, {"C3": GAINS}, SPEC, conditions=["C3"], elements=elements)
    assert r.sampled.roll_performance is None
    assert r.sampled.fraction_all == result.sampled.fraction_all


# -- the worst plant's order, the axes alone, the compensator's matrices, the hook's arguments -------

def _fake_check(level1, level, margins):
    from types import SimpleNamespace as N

    grade = {"short_period": N(mode="short_period", checks=[N(parameter=f"p{i}", margin=m) for i, m in enumerate(margins)])}
    return N(level1=level1, closed_loop=N(grade=N(level=level, values=grade.values)))


def test_a_worse_level_is_more_severe_than_a_larger_miss_and_the_limiting_requirement_is_the_least_margin():
    from fcs_design.design.robustness import _limiting, _severity

    level3 = _fake_check(False, 3, [0.2, -0.1])
    level2 = _fake_check(False, 2, [-0.9, 0.5])
    level1 = _fake_check(True, 1, [0.05, 0.3])
    ungraded = _fake_check(False, None, [0.1])
    assert _limiting(level3) == ("short_period.p1", -0.1) and _limiting(level2) == ("short_period.p0", -0.9)
    assert max([level2, level3, level1], key=_severity) is level3         # Level 3 however small its miss
    assert max([level1, level2], key=_severity) is level2
    assert max([level3, ungraded], key=_severity) is ungraded              # no Level at all: the worst
    # the same Level: the larger miss
    assert max([_fake_check(False, 2, [-0.2]), level2], key=_severity) is level2
    assert _limiting(_fake_check(True, 1, [])) == ("none", math.inf)


def test_lateral_only_plants_are_checked_alone(box):
    problem, elements, _, sets = box
    _, plants, _, _ = sets["vertices"]
    alone = check_plants("C3", [(None, lat) for _, lat in plants[:3]], GAINS, problem.flying_qualities, elements)
    for b, (_, lat) in zip(alone, plants[:3]):
        one = check_condition("C3", None, lat, GAINS, problem.flying_qualities, elements)
        assert b.failures == one.failures and b.level1 == one.level1 and b.closed_loop.longitudinal_modes is None
        assert b.closed_loop.lateral_modes.dutch_roll.eigenvalues == one.closed_loop.lateral_modes.dutch_roll.eigenvalues


def test_a_compensators_plants_are_closed_with_its_conditions_matrices(box):
    """LQG/LTR compensators scheduled over the three conditions: C3's plants fly C3's matrices."""
    from fcs_design.design.lqg_ltr import LQGLTR
    from fcs_design.design.run import build_plants, modelled_axes_only
    from fcs_design.design.targets import design_targets
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.qualities.flying_qualities import level_bounds

    problem, _, _, sets = box
    analysis = analyze_problem(problem)
    config = dataclasses.replace(modelled_axes_only(problem.design, analysis), designer_settings={"recovery": 20.0})
    spec = problem.flying_qualities
    targets = design_targets(level_bounds(spec, 1), config.margin, config.roll_time_constant_min_s, spec)
    designed = LQGLTR().design(build_plants(analysis, config), targets, config)
    elements = dataclasses.replace(problem.loop, compensators=tuple(designed.compensators))
    zero = {g: 0.0 for g in GAINS}
    r, = robustness(problem, {"C3": zero}, PerturbationSpec(DERIVATIVES, 0.3, max_vertices=1, samples=2, seed=3),
                    conditions=["C3"], elements=elements)
    _, plants, _, _ = sets["monte_carlo"]
    checks = [check_condition("C3", lon, lat, zero, problem.flying_qualities, elements) for lon, lat in plants[:2]]
    assert r.fraction_level1 == pytest.approx(np.mean([c.level1 for c in checks]))
    worst = max(range(2), key=lambda i: (not checks[i].level1, checks[i].closed_loop.grade.level or 5,
                                         -_limiting(checks[i])[1]))
    assert r.worst.failures[:len(checks[worst].failures)] == checks[worst].failures
    # and its margins are the recovered loop's, the compensator closed (not the bare airframe's)
    assert set(r.worst.margins) == {"pitch", "roll", "yaw"}


def test_each_evaluator_is_given_the_plants_models_the_gains_the_conditions_loop_and_the_spec(box, monkeypatch):
    problem, elements, _, sets = box
    _, plants, _, _ = sets["monte_carlo"]
    seen = []
    monkeypatch.setitem(PLANT_EVALUATORS, "test_arguments",
                        lambda lon, lat, gains, el, spec: seen.append((lon, lat, gains, el, spec)) or (True, 0.0, None))
    robustness(problem, {"C3": GAINS}, SPEC, conditions=["C3"], elements=elements)
    assert len(seen) == 4
    for (lon, lat, gains, el, spec), (lon0, lat0) in zip(seen, plants):
        np.testing.assert_allclose(lon.A, lon0.A, rtol=1e-12)
        np.testing.assert_allclose(lat.A, lat0.A, rtol=1e-12)
        assert gains == GAINS and el == elements.at("C3") and spec == problem.flying_qualities


def test_a_row_no_plant_meets_puts_its_line_last_on_the_worst_plant(box, monkeypatch):
    from fcs_design.qualities.criteria import roll_performance

    problem, elements, _, sets = box
    factors, plants, _, _ = sets["vertices"]
    _, times = _flown(problem, elements, plants, 90.0)
    limit = 0.5 * min(times)
    monkeypatch.setitem(roll_performance.ROLL_PERFORMANCE, ("IV", "A"), (90.0, (limit, 5.0, 6.0), True))
    r, = robustness(problem, {"C3": GAINS}, PerturbationSpec(DERIVATIVES, 0.3, max_vertices=16), conditions=["C3"],
                    elements=elements)
    assert r.vertices.roll_performance["fraction_level1"] == 0.0 and r.vertices.fraction_all == 0.0
    i = [tuple(row) for row in factors].index(tuple(r.worst.factors[d] for d in DERIVATIVES))
    assert r.worst.failures[-1] == (f"C3: roll performance {times[i]:.3f} s to 90 deg with full stick "
                                    f"(Level 1 needs {limit:g} s)")


def test_no_roll_is_flown_without_a_row_a_lateral_model_its_bank_angle_or_its_aileron(box):
    """The full-stick roll needs the spec's row of MIL-F-8785C 3.3.4 (Class III has none here),
    and every plant's lateral model with φ and the aileron: else nothing is counted against them."""
    from fcs_design.design.robustness import _roll_performance

    problem, elements, _, sets = box
    factors, plants, _, _ = sets["monte_carlo"]
    spec = problem.flying_qualities
    unchanged = (None, [True] * 2, [()] * 2)
    run = lambda p, s=spec: _roll_performance(p, GAINS, s, elements.at("C3"), DERIVATIVES, factors[:2], "C3")
    assert run(plants[:2])[0] is not None                                   # the plants as they are: flown
    assert run(plants[:2], dataclasses.replace(spec, aircraft_class="III")) == unchanged
    assert run([(lon, None) for lon, _ in plants[:2]]) == unchanged
    lon, lat = plants[0]
    i = lat.inputs.index("aileron")
    no_aileron = dataclasses.replace(lat, inputs=tuple(x for x in lat.inputs if x != "aileron"),
                                     B=np.delete(lat.B, i, axis=1))
    assert run([(lon, no_aileron), plants[1]]) == unchanged
    j = lat.states.index("phi")
    keep = [k for k in range(len(lat.states)) if k != j]
    no_phi = dataclasses.replace(lat, states=tuple(lat.states[k] for k in keep), A=lat.A[np.ix_(keep, keep)],
                                 B=lat.B[keep])
    assert run([plants[1], (lon, no_phi)]) == unchanged


def test_the_pilots_full_stick_is_the_rolls_command_flown_through_the_command_gain(box):
    """A pilot side whose full lateral stick is 11.5 deg of aileron (the manoeuvre's full stick, said
    at a command gain of 1), flown through the condition's command gain of 1.5 on every plant."""
    from fcs_design.laws.command import PilotAxis, PilotSide

    problem, elements, _, sets = box
    side = PilotSide((PilotAxis("roll", "aileron", math.radians(11.5), None),))
    piloted = dataclasses.replace(problem, pilot=side)
    r, = robustness(piloted, {"C3": GAINS}, SPEC, conditions=["C3"], elements=elements,
                    command_gains={"C3": {"aileron": 1.5}})
    roll = r.sampled.roll_performance
    assert roll["command_deg"] == pytest.approx(11.5, abs=1e-9)
    from fcs_design.qualities.authority import full_stick_roll_on_plants

    _, plants, _, _ = sets["monte_carlo"]
    _, times = full_stick_roll_on_plants([lat for _, lat in plants], GAINS, elements.at("C3"), 90.0, 1.5, side)
    slowest = max(times, key=lambda t: math.inf if t is None else t)
    assert roll["worst"]["time_s"] == (None if slowest is None else pytest.approx(slowest, rel=1e-9))


def test_a_bank_no_plant_reaches_is_said_not_reached(box, monkeypatch):
    from fcs_design.qualities.criteria import roll_performance

    problem, elements, _, _ = box
    monkeypatch.setitem(roll_performance.ROLL_PERFORMANCE, ("IV", "A"), (5000.0, (1.0, 2.0, 3.0), True))
    r, = robustness(problem, {"C3": GAINS}, SPEC, conditions=["C3"], elements=elements)
    roll = r.sampled.roll_performance
    assert roll["worst"]["time_s"] is None and roll["fraction_level1"] == 0.0 and r.sampled.fraction_all == 0.0
    assert r.worst.failures[-1] == "C3: roll performance not reached to 5000 deg with full stick (Level 1 needs 1 s)"


def test_the_vertices_fly_the_same_pilot_and_command_gain_as_the_samples(box):
    from fcs_design.laws.command import PilotAxis, PilotSide

    problem, elements, _, _ = box
    piloted = dataclasses.replace(problem, pilot=PilotSide((PilotAxis("roll", "aileron", math.radians(11.5), None),)))
    spec = PerturbationSpec(("Cl_p", "Cn_r"), 0.3, max_vertices=1, samples=1, seed=3)
    r, = robustness(piloted, {"C3": GAINS}, spec, conditions=["C3"], elements=elements, vertices=True,
                    command_gains={"C3": {"aileron": 1.5}})
    assert r.vertices.samples == 4 and r.vertices.roll_performance["command_deg"] == pytest.approx(11.5, abs=1e-9)
    from fcs_design.qualities.authority import full_stick_roll_on_plants

    laterals = [build_models(perturbed_problem(problem, dict(zip(("Cl_p", "Cn_r"), map(float, row)))),
                             problem.conditions[2])[1] for row in vertex_factors(("Cl_p", "Cn_r"), 0.3)]
    _, times = full_stick_roll_on_plants(laterals, GAINS, elements.at("C3"), 90.0, 1.5, piloted.pilot)
    assert r.vertices.roll_performance["worst"]["time_s"] == pytest.approx(max(times), rel=1e-9)
