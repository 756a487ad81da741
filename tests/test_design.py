"""The designer: Level 1 at every seed condition by an independent eigenvalue check."""

import dataclasses

import numpy as np
import pytest

from fcs_design.design import run as synthesis
from fcs_design.design.config import DesignConfig
from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec
from fcs_design.io.problem import load_problem
from fcs_design.design.verify import check_design

import independent_check
from conftest import SEED_PROBLEM


@pytest.fixture(scope="module")
def seed():
    return load_problem(SEED_PROBLEM)


def with_design(problem, **config):
    return dataclasses.replace(problem, design=DesignConfig(**config))


def assert_level1_by_numpy(problem, outcome):
    """The independent check of tests/independent_check.py on the designer's outcome.

    Own MIL-F-8785C bounds, own n/alpha, own modes, the omega_sp floor and the design
    margin; every gain designed must be present (none defaults to 0), and the package
    check's closed-loop eigenvalues must be the ones numpy finds with those gains.
    """
    fq = problem.flying_qualities
    bounds = independent_check.level1_bounds(fq.aircraft_class, fq.category, fq.flight_phase)
    for c, check in zip(outcome.analysis.conditions, outcome.checks):
        lon, lat = c.open_loop.longitudinal, c.open_loop.lateral
        assert set(check.gains) == set(problem.design.gains), c.name
        bad, m, n_alpha = independent_check.check_condition(
            independent_check.as_mapping(lon), independent_check.as_mapping(lat), check.gains,
            problem.design.gains, c.condition.airspeed_mps, bounds, problem.design.margin)
        assert not bad, (c.name, bad)
        assert lon.n_alpha_g_per_rad == pytest.approx(n_alpha, rel=1e-4), c.name
        own_lon, own_lat = m["eigenvalues"]
        assert independent_check.same_eigenvalues(own_lon, check.closed_loop.longitudinal_modes.eigenvalues, 1e-8)
        assert independent_check.same_eigenvalues(own_lat, check.closed_loop.lateral_modes.eigenvalues, 1e-8)


@pytest.mark.parametrize("schedule", ["per_condition", "fixed", "qbar"])
@pytest.mark.parametrize("objective", ["min_effort", "max_margin"])
def test_every_seed_condition_reaches_level1(seed, schedule, objective):
    problem = with_design(seed, schedule=schedule, objective=objective)
    outcome = synthesis.solve_problem(problem)
    assert outcome.all_level1, outcome.diagnosis
    assert all(c.level1 and c.closed_loop.grade.level == 1 for c in outcome.checks)
    assert_level1_by_numpy(problem, outcome)
    # a pitch damper damps with K_q > 0 because M_de < 0; yaw damper likewise with N_dr < 0
    assert all(c.gains["K_q"] > 0 and c.gains["K_r"] > 0 for c in outcome.checks)
    if schedule == "fixed":
        for g in problem.design.gains:
            assert len({round(c.gains[g], 12) for c in outcome.checks}) == 1, g
    if schedule == "qbar":
        assert set(outcome.design.coefficients) == set(problem.design.gains)
        for g, (k0, k1) in outcome.design.coefficients.items():
            for c, check in zip(outcome.analysis.conditions, outcome.checks):
                q = c.condition.dynamic_pressure_pa
                assert check.gains[g] == pytest.approx(k0 + k1 * outcome.design.qbar_ref_pa / q), g


def test_design_margin_is_kept_inside_the_level1_boundaries(seed):
    outcome = synthesis.solve_problem(with_design(seed, margin=0.10))
    for check in outcome.checks:
        dr = check.closed_loop.lateral_modes.dutch_roll
        sp = check.closed_loop.longitudinal_modes.short_period
        assert dr.damping_ratio >= 0.19 * 1.1 - 1e-6
        assert 0.35 + 0.095 - 1e-6 <= sp.damping_ratio <= 1.30 - 0.095 + 1e-6


def test_limits_making_level1_impossible_are_diagnosed(seed):
    outcome = synthesis.solve_problem(with_design(seed, limits={"K_r": (0.0, 0.05)}))
    assert not outcome.all_level1
    text = "\n".join(outcome.diagnosis)
    assert "has no solution" in text
    for name in ("C1", "C2", "C3"):
        assert f"{name}: Dutch-roll damping ratio ζd, minimum violated by" in text
        assert f"{name}: dutch_roll damping_ratio = " in text and f"{name}: best level reached 2" in text


def test_check_catches_an_optimiser_claiming_success_wrongly(seed):
    from fcs_design.design.pole_matching import PoleMatching

    class Lying:
        """A designer that claims success with the open-loop gains (Level 2 / worse than 3)."""

        name = "lying"

        def design(self, plants, targets, config, relaxed=False, fallback=False):
            result = PoleMatching().design(plants, targets, config, relaxed)
            if relaxed:
                return result
            zero = {g: np.zeros_like(v) for g, v in result.gains.items()}
            return dataclasses.replace(result, gains=zero, success=True)

    outcome = synthesis.solve_problem(seed, designer=Lying())
    assert outcome.first_attempt is not None and outcome.first_attempt.success
    # the relaxed design it falls back on does pass the check: a warning, not a failure
    assert outcome.all_level1 and not outcome.diagnosis
    assert "independent eigenvalue check disagrees" in outcome.warnings[0]


def test_check_design_grades_the_open_loop_as_the_analysis_does(seed):
    outcome = synthesis.solve_problem(seed)
    zero = {c.name: {g: 0.0 for g in ("K_q", "K_p", "K_r")} for c in outcome.analysis.conditions}
    checks = check_design(outcome.analysis, zero, FlyingQualitiesSpec("IV", "A"))
    # Dutch roll Level 3 at C1 and C2 on the consistent model with the φ/β rule; C3's short period worse than 3
    assert [c.closed_loop.grade.level for c in checks] == [3, 3, 4]
    assert [c.closed_loop.grade.level for c in checks] == [c.open_loop.grade.level
                                                           for c in outcome.analysis.conditions]
    assert not any(c.level1 for c in checks)


def test_optional_alpha_and_beta_feedback(seed):
    # limits force K_alpha and K_beta well away from 0 (the free design takes
    # K_alpha < 0 and K_beta > 0), so that dropping either anywhere shows
    gains = ("K_q", "K_alpha", "K_p", "K_r", "K_beta")
    problem = with_design(seed, gains=gains, limits={"K_alpha": (0.05, 0.5), "K_beta": (-0.5, -0.05)})
    outcome = synthesis.solve_problem(problem)
    assert outcome.all_level1, outcome.diagnosis
    for check in outcome.checks:
        assert set(check.gains) == set(gains)
        assert 0.05 - 1e-7 <= check.gains["K_alpha"] <= 0.5 + 1e-7
        assert -0.5 - 1e-7 <= check.gains["K_beta"] <= -0.05 + 1e-7
    assert_level1_by_numpy(problem, outcome)
    # the closed loop with K_alpha and K_beta differs from the one without them
    c, check = outcome.analysis.conditions[0], outcome.checks[0]
    without = {g: v for g, v in check.gains.items() if g not in ("K_alpha", "K_beta")}
    lon, lat = independent_check.closed_loop_matrices(independent_check.as_mapping(c.open_loop.longitudinal),
                                                       independent_check.as_mapping(c.open_loop.lateral),
                                                       without, ("K_q", "K_p", "K_r"))
    assert not independent_check.same_eigenvalues(np.linalg.eigvals(lon),
                                                  check.closed_loop.longitudinal_modes.eigenvalues, 1e-3)
    assert not independent_check.same_eigenvalues(np.linalg.eigvals(lat),
                                                  check.closed_loop.lateral_modes.eigenvalues, 1e-3)
    with pytest.raises(AssertionError, match="designed but absent"):
        independent_check.closed_loop_matrices(independent_check.as_mapping(c.open_loop.longitudinal),
                                               independent_check.as_mapping(c.open_loop.lateral), without, gains)


def test_batched_check_agrees_with_one_condition_at_a_time(seed):
    from fcs_design.design.verify import check_condition

    outcome = synthesis.solve_problem(seed)
    for c, batched in zip(outcome.analysis.conditions, outcome.checks):
        single = check_condition(c.name, c.open_loop.longitudinal, c.open_loop.lateral, batched.gains,
                                 seed.flying_qualities)
        assert single.level1 == batched.level1 and single.failures == batched.failures
        for axis in ("longitudinal_modes", "lateral_modes"):
            a, b = getattr(single.closed_loop, axis), getattr(batched.closed_loop, axis)
            assert np.allclose(sorted(a.eigenvalues, key=lambda v: (v.real, v.imag)),
                               sorted(b.eigenvalues, key=lambda v: (v.real, v.imag)), atol=1e-10)
        for mode in ("short_period", "phugoid", "dutch_roll", "roll_subsidence", "spiral"):
            ga, gb = getattr(single.closed_loop.grade, mode), getattr(batched.closed_loop.grade, mode)
            assert ga.level == gb.level and ga.margin == pytest.approx(gb.margin, abs=1e-9)


# In Categories B and C the φ/β rule's increased ζd·ωd minimum binds at C2: these
# fail unless the designer poses it.
@pytest.mark.parametrize("aircraft_class, category", [("I", "A"), ("II-C", "C"), ("II-L", "B"), ("III", "C"),
                                                      ("IV", "B"), ("IV", "C")])
def test_level1_for_the_class_and_category_a_problem_names(seed, aircraft_class, category):
    problem = dataclasses.replace(with_design(seed), flying_qualities=FlyingQualitiesSpec(aircraft_class, category))
    outcome = synthesis.solve_problem(problem)
    assert outcome.all_level1, outcome.diagnosis
    assert_level1_by_numpy(problem, outcome)
