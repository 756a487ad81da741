"""The modal criteria say what they bound and grade (issue 23's mutation run of the modal
criteria, part criteria_modal): each design expression bounds the quantity it names from the
side it names, at the moved target and normalised by the unmoved Level 1 bound; each grade
reads the mode it names and says why where there is none."""

from __future__ import annotations

import math

import pytest

from fcs_design.design.targets import design_targets
from fcs_design.qualities.criteria import Evidence, registered_criterion
from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec, level_bounds

from test_flying_qualities import GOOD_PHUGOID, lat, lon, oscillatory, real

LN2 = math.log(2.0)


@pytest.fixture(scope="module")
def targets():
    """Class IV Category A, moved 10 % inside, with a design floor on T_R of 0.2 s and the φ/β rule."""
    bounds = level_bounds(FlyingQualitiesSpec("IV", "A"))
    return design_targets(bounds, 0.10, roll_time_constant_min_s=0.2)


def _rows(name):
    return {r.name: r for r in registered_criterion(name).requirements()}


def _posed(row, targets):
    return row.axis, row.quantity, row.sense, row.target(targets), row.normaliser(targets)


def test_the_short_period_poses_its_damping_band_cap_band_and_frequency_floor(targets):
    b = targets.level1
    rows = _rows("short_period")
    assert list(rows) == ["short_period_damping_min", "short_period_damping_max", "cap_min", "cap_max",
                          "short_period_frequency_min"]
    assert _posed(rows["short_period_damping_min"], targets) == (
        "longitudinal", "zeta_sp", +1, targets.short_period_damping[0], b.short_period_damping_min)
    assert _posed(rows["short_period_damping_max"], targets) == (
        "longitudinal", "zeta_sp", -1, targets.short_period_damping[1], b.short_period_damping_max)
    assert _posed(rows["cap_min"], targets) == ("longitudinal", "cap", +1, targets.cap[0], b.cap_min)
    assert _posed(rows["cap_max"], targets) == ("longitudinal", "cap", -1, targets.cap[1], b.cap_max)
    assert _posed(rows["short_period_frequency_min"], targets) == (
        "longitudinal", "omega_sp", +1, targets.short_period_frequency_min_radps, b.short_period_frequency_min_radps)
    # where no ωsp floor applies (Category B), the normaliser is 1 rad/s rather than a division by None
    plain = design_targets(level_bounds(FlyingQualitiesSpec("IV", "B")), 0.10)
    assert plain.level1.short_period_frequency_min_radps is None
    assert rows["short_period_frequency_min"].normaliser(plain) == 1.0
    assert all(r.label for r in rows.values())


def test_the_phugoid_poses_its_damping_floor(targets):
    (row,) = registered_criterion("phugoid").requirements()
    assert row.name == "phugoid_damping_min"
    assert _posed(row, targets) == ("longitudinal", "zeta_p", +1, targets.phugoid_damping_min,
                                    targets.level1.phugoid_damping_min)


def test_the_roll_mode_bounds_its_root_from_both_sides_as_one_over_t_r(targets):
    rows = _rows("roll_subsidence")
    assert list(rows) == ["roll_time_constant_max", "roll_time_constant_min"]
    # T_R <= T_max is 1/T_R >= 1/T_max (a minimum on the root's rate); the design floor the other way
    assert _posed(rows["roll_time_constant_max"], targets) == (
        "lateral", "roll_rate", +1, pytest.approx(1.0 / targets.roll_time_constant_max_s),
        pytest.approx(1.0 / targets.level1.roll_time_constant_max_s))
    assert _posed(rows["roll_time_constant_min"], targets) == ("lateral", "roll_rate", -1, pytest.approx(5.0),
                                                               pytest.approx(5.0))
    no_floor = design_targets(targets.level1, 0.10)
    assert rows["roll_time_constant_min"].target(no_floor) is None


def test_the_spiral_bounds_its_root_by_the_time_to_double(targets):
    (row,) = registered_criterion("spiral").requirements()
    assert row.name == "spiral_time_to_double_min"
    axis, quantity, sense, target, scale = _posed(row, targets)
    assert (axis, quantity, sense) == ("lateral", "spiral", -1)
    assert target == pytest.approx(LN2 / (targets.level1.spiral_time_to_double_min_s * 1.1))
    assert scale == pytest.approx(LN2 / targets.level1.spiral_time_to_double_min_s)


def test_the_dutch_roll_poses_its_three_floors_and_the_phi_beta_row_only_with_the_rule(targets):
    b = targets.level1
    rows = _rows("dutch_roll")
    assert list(rows) == ["dutch_roll_damping_min", "dutch_roll_zeta_omega_min", "dutch_roll_frequency_min",
                          "dutch_roll_zeta_omega_phi_beta"]
    assert _posed(rows["dutch_roll_damping_min"], targets) == (
        "lateral", "zeta_d", +1, targets.dutch_roll_damping_min, b.dutch_roll_damping_min)
    assert _posed(rows["dutch_roll_zeta_omega_min"], targets) == (
        "lateral", "zeta_omega_d", +1, targets.dutch_roll_zeta_omega_min_radps, b.dutch_roll_zeta_omega_min_radps)
    assert _posed(rows["dutch_roll_frequency_min"], targets) == (
        "lateral", "omega_d", +1, targets.dutch_roll_frequency_min_radps, b.dutch_roll_frequency_min_radps)
    row = rows["dutch_roll_zeta_omega_phi_beta"]
    assert targets.dutch_roll_zeta_omega_increase_s is not None
    assert _posed(row, targets) == ("lateral", "zeta_omega_d_less_phi_beta_increase", +1,
                                    targets.dutch_roll_zeta_omega_min_radps, b.dutch_roll_zeta_omega_min_radps)
    from dataclasses import replace

    assert row.target(replace(targets, dutch_roll_zeta_omega_increase_s=None)) is None


def test_the_checked_only_modal_criteria_pose_nothing():
    for name in ("roll_spiral", "equivalent_systems"):
        assert registered_criterion(name).requirements() == ()
        assert registered_criterion(name).designed == "checked only"
    assert registered_criterion("short_period").designed == "posed"


SPEC = FlyingQualitiesSpec("IV", "A")


def test_each_modal_criterion_says_why_it_has_no_mode_to_grade():
    sp = oscillatory("short_period", 0.6, 3.0)
    cases = {
        ("short_period", Evidence()): "longitudinal modes not given: not graded",
        ("short_period", Evidence(longitudinal_modes=lon(phugoid=GOOD_PHUGOID))): "short period not identified: not graded",
        ("phugoid", Evidence()): "longitudinal modes not given: not graded",
        ("phugoid", Evidence(longitudinal_modes=lon(short_period=sp))): "phugoid not identified: not graded",
        ("dutch_roll", Evidence()): "lateral-directional modes not given: not graded",
        ("dutch_roll", Evidence(lateral_modes=lat(roll=real("roll_subsidence", -3.0)))): "Dutch roll not identified: not graded",
        ("roll_subsidence", Evidence()): "lateral-directional modes not given: not graded",
        ("roll_subsidence", Evidence(lateral_modes=lat())): "roll subsidence not identified: not graded",
        ("spiral", Evidence(lateral_modes=lat())): "spiral not identified: not graded",
    }
    for (name, evidence), note in cases.items():
        g = registered_criterion(name).evaluate(evidence, SPEC)
        assert g.mode == name and g.level is None and note in g.note, (name, g.note)
    assert registered_criterion("roll_spiral").evaluate(Evidence(), SPEC) is None
    assert registered_criterion("roll_spiral").evaluate(Evidence(lateral_modes=lat()), SPEC) is None
