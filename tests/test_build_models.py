"""plant.models.build_models: each axis from the user's matrices or from the tables, the
problem's linear_model and extrapolation policy applied, and the refusals (a trim beyond
what a wing can lift, a lost lift slope, a lookup outside the tables under `error`) naming
the file and the condition's field. Written against the plant mutation part's survivors."""

import dataclasses

import numpy as np
import pytest

from fcs_design.errors import InputError
from fcs_design.io.problem import load_problem
from fcs_design.plant.models import CL_TRIM_MAX, build_models
from fcs_design.plant.perturbation import perturbed_problem


@pytest.fixture(scope="module")
def seed():
    return load_problem("problems/seed_fighter.yaml")


def test_a_users_matrices_are_the_models_as_given():
    b747 = load_problem("problems/b747_etkin.yaml")
    cruise = b747.conditions[0]
    lon, lat, approx, extrapolations, notes = build_models(b747, cruise)
    for model, axis in ((lon, "longitudinal"), (lat, "lateral")):
        user = cruise.state_space[axis]
        assert model.axis == axis and model.source == "state_space"
        assert model.states == user.model.states and model.inputs == user.model.inputs == ()
        np.testing.assert_array_equal(model.A, user.model.A)
        assert model.B.shape == (4, 0)                         # no B given: no input columns
    assert (lon.n_alpha_g_per_rad, lon.n_alpha_basis) == (7.10, "given")
    assert extrapolations == () and notes == ()
    assert all(v is None for v in approx.__dict__.values())   # no table: no literal approximations


def test_a_users_input_matrix_is_kept():
    problem = load_problem("problems/b747_yaw_damper.yaml")
    cspec = problem.conditions[0]
    _, lat, *_ = build_models(problem, cspec)
    user = cspec.state_space["lateral"].model
    np.testing.assert_array_equal(lat.B, user.B)
    assert lat.B.shape[1] >= 1 and lat.inputs == user.inputs


def test_an_axis_with_neither_table_nor_matrices_is_none_and_said():
    b747 = load_problem("problems/b747_etkin.yaml")
    cruise = b747.conditions[0]
    longitudinal_only = dataclasses.replace(cruise, state_space={"longitudinal": cruise.state_space["longitudinal"]})
    lon, lat, _, _, notes = build_models(b747, longitudinal_only)
    assert lon is not None and lat is None
    assert notes == ("no lateral model: neither a lateral table nor a state_space block",)


def test_table_models_follow_the_problems_linear_model(seed):
    report = load_problem("problems/seed_fighter_report.yaml")
    standard_lon, standard_lat, *_ = build_models(seed, seed.conditions[0])
    report_lon, report_lat, *_ = build_models(report, report.conditions[0])
    assert standard_lon.source == report_lon.source == "tables"
    # README, Conventions: MIL-F-8785C's n/alpha 26.5 g/rad at C1, the report's shortcut 28.1
    assert standard_lon.n_alpha_g_per_rad == pytest.approx(26.5169, abs=1e-4)
    assert report_lon.n_alpha_g_per_rad == pytest.approx(28.1099, abs=1e-4)
    assert not np.allclose(standard_lat.A, report_lat.A)       # eq. (45)'s xi3, xi4 only in the report's


def test_each_table_lookup_is_reported_with_its_extrapolation(seed):
    *_, extrapolations, notes = build_models(seed, seed.conditions[2])
    assert [(e.table, e.policy, e.mach_beyond, e.altitude_beyond_km) for e in extrapolations] == [
        ("longitudinal", "linear", 0.0, 4.0), ("lateral", "linear", pytest.approx(0.135), 6.0)]
    assert notes == ()


def test_outside_the_tables_under_error_names_file_and_condition(seed):
    with pytest.raises(InputError) as info:
        build_models(dataclasses.replace(seed, extrapolation="error"), seed.conditions[2])
    assert info.value.field == "conditions[2]"
    assert str(info.value) == ("problems/seed_fighter.yaml: conditions[2]: longitudinal table covers altitude "
                               "0-10 km and, there, Mach 0.7-1.505; got 14 km, Mach 1.4 (extrapolation: error)")


def test_a_trim_beyond_what_a_wing_lifts_is_refused_at_the_conditions_mach(seed):
    heavy = dataclasses.replace(seed, aircraft=dataclasses.replace(seed.aircraft, mass_kg=200000.0))
    with pytest.raises(InputError) as info:
        build_models(heavy, seed.conditions[0])
    assert info.value.field == "conditions[0].mach"
    assert str(info.value) == ("problems/seed_fighter.yaml: conditions[0].mach: at 5000 m, Mach 0.8 straight and "
                               "level flight needs a lift coefficient W/(q̄S) = 3.52, expected <= 3 (what a wing "
                               "can trim): fly faster or lower")
    # on the bound itself: accepted (CL = W/(q̄S) = 3 exactly)
    c = seed.conditions[0].condition
    at_bound = CL_TRIM_MAX * c.dynamic_pressure_pa * seed.aircraft.wing_area_m2 / c.gravity_mps2
    ok = dataclasses.replace(seed, aircraft=dataclasses.replace(seed.aircraft, mass_kg=at_bound * (1 - 1e-12)))
    assert build_models(ok, seed.conditions[0])[0] is not None


def test_a_lost_lift_slope_is_refused_naming_the_tables_range(seed):
    with pytest.raises(InputError) as info:
        build_models(perturbed_problem(seed, {"CL_alpha": -1.0}), seed.conditions[0])
    assert info.value.field == "conditions[0].mach"
    assert str(info.value) == ("problems/seed_fighter.yaml: conditions[0].mach: at 5000 m, Mach 0.8 the "
                               "longitudinal table gives CL_alpha = -2.973 /rad, expected > 0; the table covers "
                               "Mach 0.6-1.712 and altitude 0-10 km (extrapolation: linear)")


def test_a_small_positive_lift_slope_is_modelled_whatever_its_n_alpha(seed):
    """CL_alpha > 0 is all the check asks: a tenth of the seed's slope is modelled with a small
    n/alpha (0.60 g/rad at 0.08), a hundredth with none (the q/δe zero not positive: CAP not
    graded), and 0 itself is refused."""
    small = build_models(perturbed_problem(seed, {"CL_alpha": 0.08}), seed.conditions[0])[0]
    assert 0.0 < small.n_alpha_g_per_rad < 1.0
    assert build_models(perturbed_problem(seed, {"CL_alpha": 0.01}), seed.conditions[0])[0].n_alpha_g_per_rad is None
    with pytest.raises(InputError, match="gives CL_alpha = 0 /rad, expected > 0"):
        build_models(perturbed_problem(seed, {"CL_alpha": 0.0}), seed.conditions[0])


def test_table_models_carry_the_literal_approximations_of_both_axes(seed):
    _, _, approx, _, _ = build_models(seed, seed.conditions[0])
    for name in ("short_period_frequency_radps", "short_period_damping_ratio", "roll_time_constant_s",
                 "dutch_roll_frequency_radps", "dutch_roll_damping_ratio"):
        assert getattr(approx, name) is not None and getattr(approx, name) > 0, name
