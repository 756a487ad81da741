"""Tests written against the surviving mutants of qualities/analysis.py (benchmarks/mutation.sh
time_response): the analysis of a pair of models is the modes of each (followed from the open
loop where it is given), graded with the n/α of the longitudinal one; a problem's analysis is
its models' at every condition, with their notes and extrapolation warnings."""

from __future__ import annotations

import numpy as np
import pytest

from fcs_design.plant.linear_model import LinearModel
from fcs_design.qualities.analysis import analyze_models, analyze_problem, build_models
from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec
from fcs_design.qualities.modes import eigen_decompositions

from conftest import ROOT

SPEC = FlyingQualitiesSpec("IV", "A")

# the hand-built closed loops of tests/test_modes_closed_loop.py: the 747's yaw damper (K = 2.85,
# MathWorks' "Design Yaw Damper for Jet Transport"), a relaxed-stability airframe with α and q
# fed back through a 13 rad/s actuator
LAT_STATES = ("beta", "r", "p", "phi")
LAT_A0 = np.array([[-0.0558, -0.9968, 0.0802, 0.0415], [0.598, -0.115, -0.0318, 0.0],
                   [-3.05, 0.388, -0.465, 0.0], [0.0, 0.0805, 1.0, 0.0]])
LAT_A = LAT_A0 + 2.85 * np.outer([0.00729, -0.475, 0.153, 0.0], [0.0, 1.0, 0.0, 0.0])
LON_STATES = ("u", "alpha", "q", "theta", "actuator_elevator")
LON_A0 = np.zeros((5, 5))
LON_A0[:4, :4] = [[-0.0092, 0.0223, 0.0, -0.0382], [-0.0765, -1.0798, 1.0, 0.0],
                  [0.0237, 2.0, -0.8851, 0.0], [0.0, 0.0, 1.0, 0.0]]
LON_A0[:4, 4] = [0.0, -0.1565, -22.6886, 0.0]
LON_A0[4, 4] = -13.0
LON_A = LON_A0.copy()
LON_A[4, 1] += 13.0 * 0.14
LON_A[4, 2] += 13.0 * 0.15
N_ALPHA = 12.5


def closed_models():
    lon = LinearModel("longitudinal", LON_STATES, (), LON_A, np.zeros((5, 0)), n_alpha_g_per_rad=N_ALPHA)
    lat = LinearModel("lateral", LAT_STATES, (), LAT_A, np.zeros((4, 0)))
    return lon, lat


def test_the_closed_loops_modes_are_followed_from_the_open_loop_and_graded_with_n_alpha():
    lon, lat = closed_models()
    for eigen in ((None, None), (eigen_decompositions(LON_A[None])[0], eigen_decompositions(LAT_A[None])[0])):
        m = analyze_models(lon, lat, SPEC, eigen=eigen, open_loop=(LON_A0, LAT_A0))
        assert m.longitudinal is lon and m.lateral is lat
        sp, ph = m.short_period, m.phugoid
        assert sp is m.longitudinal_modes.short_period and ph is m.longitudinal_modes.phugoid
        # the short period forms with the actuator (−6.68 ± j), the phugoid is the slow u/θ pair
        assert sp.shape == "oscillatory" and sp.eigenvalues[0].real == pytest.approx(-6.68, abs=0.01)
        assert ph.shape == "oscillatory" and ph.natural_frequency_radps < 0.05
        # the Dutch roll, roll and spiral at the ends of their root-locus branches (MathWorks: ζ about 0.45)
        dr, roll, spiral = m.dutch_roll, m.roll_subsidence, m.spiral
        assert dr is m.lateral_modes.dutch_roll and roll is m.lateral_modes.roll_subsidence
        assert spiral is m.lateral_modes.spiral and m.roll_spiral is None is m.lateral_modes.roll_spiral
        assert dr.damping_ratio == pytest.approx(0.4403, abs=1e-3)
        assert roll.time_constant_s == pytest.approx(1 / 1.0529, rel=1e-3)
        assert spiral.time_constant_s == pytest.approx(1 / 0.3422, rel=1e-3)
        # CAP = ωsp² / (n/α): the grade read the longitudinal model's n/α
        [cap] = [c for c in m.grade.grades["short_period"].checks if c.parameter == "cap"]
        assert cap.value == pytest.approx(sp.natural_frequency_radps ** 2 / N_ALPHA, rel=1e-12)
        assert m.grade.grades["dutch_roll"].checks[0].value == dr.damping_ratio
        assert m.grade.grades["roll_subsidence"].level is not None
    # without the open loop the Dutch roll cannot be told from the roll by participation (0.56 against 0.51)
    assert analyze_models(lon, lat, SPEC).dutch_roll is None


def test_an_axis_not_modelled_has_no_modes_and_no_n_alpha():
    lon, lat = closed_models()
    lateral_only = analyze_models(None, lat, SPEC, open_loop=(None, LAT_A0))
    assert lateral_only.longitudinal_modes is None and lateral_only.short_period is None
    assert lateral_only.phugoid is None and lateral_only.dutch_roll.damping_ratio == pytest.approx(0.4403, abs=1e-3)
    assert lateral_only.grade.grades["short_period"].level is None
    longitudinal_only = analyze_models(lon, None, SPEC, open_loop=(LON_A0, None))
    assert longitudinal_only.lateral_modes is None and longitudinal_only.dutch_roll is None
    assert longitudinal_only.spiral is None and longitudinal_only.roll_spiral is None
    assert longitudinal_only.roll_subsidence is None
    assert longitudinal_only.short_period.eigenvalues[0].real == pytest.approx(-6.68, abs=0.01)
    assert longitudinal_only.grade.grades["dutch_roll"].level is None


def test_a_criterion_reading_the_state_spaces_is_given_the_models_graded():
    from fcs_design.qualities.criteria import Criterion, register_criterion, unregister_criterion
    from fcs_design.qualities.flying_qualities import check_value, mode_grade

    seen = []

    class StateCount(Criterion):
        name, title, axis, source = "test_state_count", "State count", "lateral", "a test's own"

        def evaluate(self, evidence, spec):
            seen.append((evidence.longitudinal, evidence.lateral))
            return mode_grade(self.name, [check_value("states", float(len(evidence.lateral.states)),
                                                      ((0.0, None), (0.0, None), (0.0, None)))], [])

    register_criterion(StateCount())
    try:
        lon, lat = closed_models()
        m = analyze_models(lon, lat, SPEC, open_loop=(LON_A0, LAT_A0))
    finally:
        unregister_criterion("test_state_count")
    assert seen == [(lon, lat)]
    assert m.grade.grades["test_state_count"].checks[0].value == 4.0


def test_a_problems_analysis_is_its_models_at_every_condition_with_their_notes_and_warnings():
    import fcs_design as fd

    seed = fd.load_problem(ROOT / "problems" / "seed_fighter.yaml")
    analysis = analyze_problem(seed)
    assert analysis.problem is seed
    assert [c.spec for c in analysis.conditions] == list(seed.conditions)
    for c, spec in zip(analysis.conditions, seed.conditions):
        lon, lat, approx, extrapolation, notes = build_models(seed, spec)
        assert c.name == spec.name and c.condition is spec.condition
        assert c.extrapolation == extrapolation and c.approximations == approx and c.notes == notes == ()
        np.testing.assert_array_equal(c.open_loop.longitudinal.A, lon.A)
        np.testing.assert_array_equal(c.open_loop.lateral.A, lat.A)
        assert c.open_loop.grade.grades["short_period"].checks[1].value == pytest.approx(
            c.open_loop.short_period.natural_frequency_radps ** 2 / lon.n_alpha_g_per_rad, rel=1e-12)
    # C3 lies beyond both tables' data: one line naming it and each table extrapolated
    assert analysis.warnings == ["warning: C3: longitudinal table extrapolated (linear) 4.00 km beyond its data; "
                                 "lateral table extrapolated (linear) 0.135 Mach and 6.00 km beyond its data"]
    # a problem with no longitudinal model says so in its condition's notes
    yaw = fd.load_problem(ROOT / "problems" / "b747_yaw_damper.yaml")
    [cruise] = analyze_problem(yaw).conditions
    assert cruise.notes == ("no longitudinal model: neither a longitudinal table nor a state_space block",)
    assert cruise.open_loop.longitudinal is None and cruise.open_loop.short_period is None


def test_warnings_name_extrapolated_tables_and_sign_changes_then_the_sources_own_lines():
    from types import SimpleNamespace

    from fcs_design.qualities.analysis import ConditionAnalysis, ProblemAnalysis

    def table(name, extrapolated, sign_changes=()):
        return SimpleNamespace(extrapolated=extrapolated, sign_changes=sign_changes, describe=lambda: name)

    def condition(name, *tables):
        return ConditionAnalysis(SimpleNamespace(name=name), tables, None, None)

    conditions = (condition("A", table("a1", False), table("a2", False)),
                  condition("B", table("b1", True), table("b2", False, ("Cm_alpha",))),
                  condition("C", table("c1", False, ("Cn_beta",))))
    source = SimpleNamespace(notes=("augmentation removed: fcs/yaw-damper",))
    assert ProblemAnalysis(SimpleNamespace(source=source), conditions).warnings == [
        "warning: B: b1; b2", "warning: C: c1", "augmentation removed: fcs/yaw-damper"]
    assert ProblemAnalysis(SimpleNamespace(), conditions[:1]).warnings == []


def test_the_longitudinal_modes_are_followed_from_the_open_loop_too():
    """K_α = −0.3, K_q = 0.45 on the relaxed-stability airframe: followed from the open loop
    (modes.py's root-locus identification, tested against a brute-force follower in
    tests/test_modes_closed_loop.py), the phugoid is two stable real roots; by participation
    alone it would take the unstable one."""
    from fcs_design.qualities.modes import identify_longitudinal

    A = LON_A0.copy()
    A[4, 1] += 13.0 * -0.3
    A[4, 2] += 13.0 * 0.45
    lon = LinearModel("longitudinal", LON_STATES, (), A, np.zeros((5, 0)), n_alpha_g_per_rad=N_ALPHA)
    m = analyze_models(lon, None, SPEC, open_loop=(LON_A0, None))
    followed = identify_longitudinal(A, LON_STATES, open_loop=LON_A0).phugoid.eigenvalues
    assert m.phugoid.eigenvalues == pytest.approx(followed, abs=1e-12)
    assert max(z.real for z in m.phugoid.eigenvalues) < 0.0
    assert max(z.real for z in analyze_models(lon, None, SPEC).phugoid.eigenvalues) > 0.0
