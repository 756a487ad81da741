"""Perturbed derivatives: sampling, perturbed plants, and the robustness fractions."""

import dataclasses
import math

import numpy as np
import pytest

from fcs_design.design.run import solve_problem
from fcs_design.design.verify import check_condition
from fcs_design.errors import InputError
from fcs_design.io.problem import load_problem
from fcs_design.plant.linear_model import lateral_model, longitudinal_model
from fcs_design.design.robustness import robustness
from fcs_design.plant.perturbation import (
    DEFAULT_DERIVATIVES, PerturbationSpec, perturbation_factors, perturbed_aircraft, perturbed_models)
from fcs_design.qualities.analysis import build_models

from conftest import SEED_PROBLEM


@pytest.fixture(scope="module")
def seed():
    problem = load_problem(SEED_PROBLEM)
    outcome = solve_problem(problem)
    assert outcome.all_level1
    return problem, {c.name: c.gains for c in outcome.checks}


def test_vertices_when_few_enough_monte_carlo_otherwise():
    spec = PerturbationSpec(("Cm_q", "Cl_p", "Cn_r"), 0.2, max_vertices=8)
    factors = perturbation_factors(spec)
    assert spec.method == "vertices" and factors.shape == (8, 3)
    assert len({tuple(r) for r in factors.tolist()}) == 8
    assert np.allclose(np.abs(factors - 1.0), 0.2)
    default = PerturbationSpec(samples=50, seed=3)
    assert len(DEFAULT_DERIVATIVES) == 9 and 2 ** 9 > default.max_vertices
    mc = perturbation_factors(default)
    assert default.method == "monte_carlo" and mc.shape == (50, 9)
    assert np.all(np.abs(mc - 1.0) <= 0.2) and np.allclose(mc, perturbation_factors(default))
    assert not np.allclose(mc, perturbation_factors(PerturbationSpec(samples=50, seed=4)))


def test_bad_specs_refused():
    with pytest.raises(ValueError, match="fraction"):
        PerturbationSpec(fraction=1.5)
    with pytest.raises(ValueError, match="distinct"):
        PerturbationSpec(derivatives=("Cm_q", "Cm_q"))


def test_perturbed_plant_is_the_model_of_the_scaled_derivatives(seed):
    problem, _ = seed
    aircraft, cspec = problem.aircraft, problem.conditions[0]
    factors = {"Cm_q": 1.2, "Cm_de": 0.8, "Cn_beta": 0.8, "Cl_da": 1.2}
    before = {k: [a.copy() for a in v] for k, v in aircraft.longitudinal_table.data.items()}
    spec = PerturbationSpec(tuple(factors), 0.2, max_vertices=16)
    plants = perturbed_models(problem, cspec, spec)
    assert len(plants) == 16
    assert sum(all(math.isclose(f[k], v) for k, v in factors.items()) for f, _, _ in plants) == 1
    # independent path: look the nominal derivatives up, scale them, build the models
    condition = cspec.condition
    values = {}
    for table in (aircraft.longitudinal_table, aircraft.lateral_table):
        values.update(table.lookup(condition.altitude_m, condition.mach, problem.extrapolation).values)
    scaled = {k: v * factors.get(k, 1.0) for k, v in values.items()}
    lon_expected, _ = longitudinal_model(aircraft, condition, scaled)
    lat_expected, _ = lateral_model(aircraft, condition, scaled)
    lon, lat, *_ = build_models(dataclasses.replace(problem, aircraft=perturbed_aircraft(aircraft, factors)),
                                cspec)
    assert np.allclose(lon.A, lon_expected.A, rtol=1e-12) and np.allclose(lon.B, lon_expected.B, rtol=1e-12)
    assert np.allclose(lat.A, lat_expected.A, rtol=1e-12) and np.allclose(lat.B, lat_expected.B, rtol=1e-12)
    # and the nominal aircraft is untouched
    for k, v in aircraft.longitudinal_table.data.items():
        assert all(np.array_equal(a, b) for a, b in zip(v, before[k]))
    nominal_lon, *_ = build_models(problem, cspec)
    assert not np.allclose(lon.A, nominal_lon.A)


def test_more_pitch_damping_derivative_damps_the_short_period_more(seed):
    problem, _ = seed
    cspec = problem.conditions[0]
    spec = PerturbationSpec(("Cm_q",), 0.2, max_vertices=2)
    from fcs_design.qualities.modes import identify_longitudinal
    (f_lo, lon_lo, _), (f_hi, lon_hi, _) = perturbed_models(problem, cspec, spec)
    assert f_lo["Cm_q"] == pytest.approx(0.8) and f_hi["Cm_q"] == pytest.approx(1.2)
    zeta = [identify_longitudinal(m.A, m.states).short_period.damping_ratio for m in (lon_lo, lon_hi)]
    assert zeta[1] > zeta[0]


def test_unknown_derivative_and_user_models_refused(seed):
    problem, gains = seed
    with pytest.raises(ValueError, match="Cm_banana"):
        robustness(problem, gains, PerturbationSpec(("Cm_banana",), max_vertices=2))
    b747 = load_problem("problems/b747_etkin.yaml")
    with pytest.raises(InputError, match="state_space"):
        robustness(b747, {"cruise": {}}, PerturbationSpec(("Cm_q",), max_vertices=2))


@pytest.mark.parametrize("gains_of", ["designed", "open_loop"])
def test_zero_perturbation_reproduces_the_nominal_verdict(seed, gains_of):
    problem, designed = seed
    gains = designed if gains_of == "designed" else {c.name: {} for c in problem.conditions}
    results = robustness(problem, gains, PerturbationSpec(fraction=0.0, samples=3, seed=1))
    verdicts = []
    for cspec, result in zip(problem.conditions, results):
        lon, lat, *_ = build_models(problem, cspec)
        nominal = check_condition(cspec.name, lon, lat, gains[cspec.name], problem.flying_qualities)
        assert result.samples == 3 and result.method == "monte_carlo"
        assert result.fraction_level1 == (1.0 if nominal.level1 else 0.0)
        assert result.worst.level1 == nominal.level1 and result.worst.failures == nominal.failures
        assert result.worst.level == nominal.closed_loop.grade.level
        assert all(f == 1.0 for f in result.worst.factors.values())
        verdicts.append(nominal.level1)
    # the open loop of the seed is not Level 1 everywhere, the design is: both verdicts covered
    assert all(verdicts) == (gains_of == "designed")


def test_fraction_reproduced_by_resampling_with_another_seed(seed):
    problem, gains = seed
    n = 300
    first, second = (robustness(problem, gains, PerturbationSpec(samples=n, seed=s), conditions=["C2"])[0]
                     for s in (11, 12))
    p = (first.n_level1 + second.n_level1) / (2 * n)
    sigma = math.sqrt(max(p * (1 - p), 1.0 / n) * 2.0 / n)   # std of a difference of two fractions
    assert abs(first.fraction_level1 - second.fraction_level1) <= 4.0 * sigma
    # the ±20 % box costs the nominal design some Level 1 plants at C2 (margin 0.1 on ζd)
    assert 0.0 < first.fraction_level1 < 1.0
    assert not first.worst.level1 and first.worst.margin < 0
    assert first.worst.requirement.startswith("dutch_roll.") and first.worst.failures
    assert first.seed == 11 and second.seed == 12


def test_quiet_when_not_on_a_terminal(seed, capsys):
    problem, gains = seed
    robustness(problem, gains, PerturbationSpec(("Cm_q",), max_vertices=2))
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == ""


def test_loop_elements_are_those_of_the_check(seed):
    from fcs_design.laws.closed_loop import Actuator, LoopElements

    problem, gains = seed
    slow = LoopElements(actuators=tuple(Actuator(s, 3.0) for s in ("elevator", "aileron", "rudder")))
    result = robustness(problem, gains, PerturbationSpec(fraction=0.0, samples=2), elements=slow)
    for cspec, r in zip(problem.conditions, result):
        lon, lat, *_ = build_models(problem, cspec)
        nominal = check_condition(cspec.name, lon, lat, gains[cspec.name], problem.flying_qualities, slow)
        assert r.worst.failures == nominal.failures and r.worst.level1 == nominal.level1
    # 3 rad/s surfaces spoil the ideal-loop design somewhere
    assert not all(r.worst.level1 for r in result)


def test_each_bound_of_the_spec_is_where_it_says():
    """0 <= fraction < 1, samples >= 1, max_vertices >= 1, at least one derivative, each once:
    the bounds themselves accepted or refused, the line naming the values (written against
    the plant mutation part's survivors in PerturbationSpec)."""
    for fraction in (0.0, 0.999):
        assert PerturbationSpec(fraction=fraction).fraction == fraction
    for kwargs, line in ((dict(fraction=1.0), "expected 0 <= fraction < 1, got 1.0"),
                         (dict(fraction=-0.1), "expected 0 <= fraction < 1, got -0.1"),
                         (dict(samples=0), "expected samples >= 1 and max_vertices >= 1, got 0, 64"),
                         (dict(max_vertices=0), "expected samples >= 1 and max_vertices >= 1, got 200, 0"),
                         (dict(derivatives=()), "expected distinct derivative names, got ()")):
        with pytest.raises(ValueError) as info:
            PerturbationSpec(**kwargs)
        assert str(info.value) == line
    one = PerturbationSpec(("Cm_q",), 0.1, max_vertices=1, samples=1)
    assert one.method == "monte_carlo" and perturbation_factors(one).shape == (1, 1)
    assert PerturbationSpec(("Cm_q",), 0.1, max_vertices=2).method == "vertices"


def test_unknown_columns_are_all_named_with_the_columns_there_are(seed):
    problem, _ = seed
    with pytest.raises(ValueError) as info:
        perturbed_aircraft(problem.aircraft, {"Cm_q": 1.1, "Cx": 2.0, "Cy": 1.0})
    columns = sorted({*problem.aircraft.longitudinal_table.data, *problem.aircraft.lateral_table.data})
    assert str(info.value) == (f"cannot perturb Cx, Cy: not a column of the aircraft's tables "
                               f"(columns: {', '.join(columns)})")


def test_a_user_model_condition_is_refused_naming_file_and_condition():
    b747 = load_problem("problems/b747_etkin.yaml")
    with pytest.raises(InputError) as info:
        perturbed_models(b747, b747.conditions[0], PerturbationSpec(("Cm_q",), max_vertices=2))
    assert info.value.field == "conditions[0]" and str(info.value) == (
        "problems/b747_etkin.yaml: conditions[0]: condition 'cruise' brings its own state_space model: its "
        "derivatives cannot be perturbed (perturbation needs the aircraft's derivative tables)")


def test_only_the_table_holding_a_perturbed_column_is_replaced(seed):
    problem, _ = seed
    ac = problem.aircraft
    lon_only = perturbed_aircraft(ac, {"Cm_q": 1.2})
    assert lon_only.lateral_table is ac.lateral_table and lon_only.longitudinal_table is not ac.longitudinal_table
    assert np.allclose(lon_only.longitudinal_table.data["Cm_q"][0], 1.2 * np.asarray(ac.longitudinal_table.data["Cm_q"][0]))
    assert lon_only.longitudinal_table.data["Cm_de"] is ac.longitudinal_table.data["Cm_de"]
    both = perturbed_aircraft(ac, {"Cm_q": 0.9, "Cl_p": 1.1})
    assert np.allclose(both.lateral_table.data["Cl_p"][1], 1.1 * np.asarray(ac.lateral_table.data["Cl_p"][1]))
    fresh = load_problem(SEED_PROBLEM).aircraft.longitudinal_table.data["Cm_q"]       # the original untouched
    assert all(np.array_equal(a, b) for a, b in zip(ac.longitudinal_table.data["Cm_q"], fresh))


def test_monte_carlo_factors_are_one_plus_the_seeded_uniform_draws():
    """Reproducible from the spec alone: 1 + U(-fraction, fraction) from numpy's default_rng(seed)."""
    spec = PerturbationSpec(("Cm_q", "Cl_p", "Cn_r"), 0.2, max_vertices=4, samples=7, seed=5)
    expected = 1.0 + np.random.default_rng(5).uniform(-0.2, 0.2, size=(7, 3))
    np.testing.assert_array_equal(perturbation_factors(spec), expected)


def test_an_aircraft_with_a_user_model_condition_cannot_be_perturbed_there(seed):
    problem, _ = seed
    b747 = load_problem("problems/b747_etkin.yaml")
    mixed = dataclasses.replace(problem.conditions[0], state_space=b747.conditions[0].state_space)
    with pytest.raises(InputError, match="brings its own state_space model"):
        perturbed_models(problem, mixed, PerturbationSpec(("Cm_q",), max_vertices=2))
