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
        assert g.mode == name and g.level is None and g.note == note, (name, g.note)
    assert registered_criterion("roll_spiral").evaluate(Evidence(), SPEC) is None
    assert registered_criterion("roll_spiral").evaluate(Evidence(lateral_modes=lat()), SPEC) is None


# --- what each modal grade says beside its Level ------------------------------------------

def _check(grade, parameter):
    (found,) = [c for c in grade.checks if c.parameter == parameter]
    return found


def test_a_short_period_without_n_alpha_is_graded_without_cap_and_says_so():
    sp = oscillatory("short_period", 0.6, 3.0)
    g = registered_criterion("short_period").evaluate(Evidence(longitudinal_modes=lon(sp, GOOD_PHUGOID)), SPEC)
    assert {c.parameter for c in g.checks} == {"damping_ratio", "natural_frequency_radps"}
    assert g.note == "CAP not graded: n/alpha not given"
    g = registered_criterion("short_period").evaluate(
        Evidence(longitudinal_modes=lon(sp, GOOD_PHUGOID), n_alpha_g_per_rad=20.0), SPEC)
    assert _check(g, "cap").value == pytest.approx(9.0 / 20.0) and g.note is None and g.level == 1


def test_an_unstable_short_period_is_worse_than_level_3_and_says_its_time_to_double():
    sp = oscillatory("short_period", -0.1, 3.0)          # σ = +0.3 1/s: T2 = ln2/0.3 = 2.31 s
    g = registered_criterion("short_period").evaluate(
        Evidence(longitudinal_modes=lon(sp, GOOD_PHUGOID), n_alpha_g_per_rad=20.0), SPEC)
    assert g.level == 4
    assert g.note == "unstable short period (time to double 2.31 s): worse than Level 3"


def test_an_unstable_phugoid_is_graded_on_its_time_to_double_a_stable_one_on_its_damping_only():
    stable = registered_criterion("phugoid").evaluate(Evidence(longitudinal_modes=lon(phugoid=GOOD_PHUGOID)), SPEC)
    assert [c.parameter for c in stable.checks] == ["damping_ratio"] and stable.level == 1
    slow = oscillatory("phugoid", -0.1, 0.1)             # σ = 0.01 1/s: T2 = 69.3 s >= 55 s, Level 3
    g = registered_criterion("phugoid").evaluate(Evidence(longitudinal_modes=lon(phugoid=slow)), SPEC)
    assert _check(g, "time_to_double_s").value == pytest.approx(LN2 / 0.01)
    assert g.level == 3
    fast = oscillatory("phugoid", -0.5, 0.1)             # σ = 0.05: T2 = 13.9 s < 55 s
    assert registered_criterion("phugoid").evaluate(Evidence(longitudinal_modes=lon(phugoid=fast)), SPEC).level == 4


def test_a_roll_root_is_read_as_its_time_constant_and_an_unstable_one_says_its_root():
    g = registered_criterion("roll_subsidence").evaluate(
        Evidence(lateral_modes=lat(roll=real("roll_subsidence", -2.0))), SPEC)
    assert _check(g, "time_constant_s").value == pytest.approx(0.5) and g.level == 1
    from dataclasses import replace

    # a root without its time constant: T_R = -1/λ
    bare = replace(real("roll_subsidence", -0.8), time_constant_s=None)
    g = registered_criterion("roll_subsidence").evaluate(Evidence(lateral_modes=lat(roll=bare)), SPEC)
    assert _check(g, "time_constant_s").value == pytest.approx(1.25) and g.level == 2
    g = registered_criterion("roll_subsidence").evaluate(
        Evidence(lateral_modes=lat(roll=real("roll_subsidence", 0.5))), SPEC)
    assert g.level == 4 and _check(g, "time_constant_s").value is None
    assert g.note == "roll root not stable (lambda = 0.5 1/s): no time constant, worse than Level 3"
    # no root at all: only a positive time constant is trusted
    rootless = replace(real("roll_subsidence", -2.0), eigenvalues=(), time_constant_s=0.5)
    g = registered_criterion("roll_subsidence").evaluate(Evidence(lateral_modes=lat(roll=rootless)), SPEC)
    assert g.level == 1 and _check(g, "time_constant_s").value == 0.5
    for tau in (None, 0.0, -0.5):
        g = registered_criterion("roll_subsidence").evaluate(
            Evidence(lateral_modes=lat(roll=replace(rootless, time_constant_s=tau))), SPEC)
        assert g.level == 4 and "lambda = nan" in g.note


def test_a_stable_spiral_meets_every_level_and_an_unstable_one_is_graded_on_its_time_to_double():
    g = registered_criterion("spiral").evaluate(Evidence(lateral_modes=lat(spiral=real("spiral", -0.01))), SPEC)
    assert g.level == 1 and _check(g, "time_to_double_s").value == math.inf
    assert g.note == "stable spiral: meets every Level"
    g = registered_criterion("spiral").evaluate(Evidence(lateral_modes=lat(spiral=real("spiral", 0.1))), SPEC)
    assert _check(g, "time_to_double_s").value == pytest.approx(LN2 / 0.1) and g.level == 3   # 6.9 s: >= 4, < 8
    assert "stable spiral" not in (g.note or "")


def test_roll_and_spiral_coupled_are_left_to_the_roll_spiral_criterion():
    from fcs_design.qualities.criteria._reading import COUPLED

    rs = oscillatory("roll_spiral", 0.5, 1.5)
    modes = lat(roll=real("roll_subsidence", -2.0), spiral=real("spiral", -0.01), roll_spiral=rs)
    for name in ("roll_subsidence", "spiral"):
        g = registered_criterion(name).evaluate(Evidence(lateral_modes=modes), FlyingQualitiesSpec("IV", "C"))
        assert g.level is None and g.note == COUPLED
    g = registered_criterion("roll_spiral").evaluate(Evidence(lateral_modes=modes), FlyingQualitiesSpec("IV", "C"))
    assert g.mode == "roll_spiral" and _check(g, "zeta_omega").value == pytest.approx(0.75) and g.level == 1


def test_the_dutch_roll_says_when_phi_beta_is_unknown_and_when_it_raises_the_zeta_omega_floor():
    from dataclasses import replace

    dr = oscillatory("dutch_roll", 0.3, 3.0)
    g = registered_criterion("dutch_roll").evaluate(Evidence(lateral_modes=lat(dutch=dr)), SPEC)
    assert g.note == ("|phi/beta|_d unknown (no Dutch-roll eigenvector): Table VI's phi/beta increase of the "
                      "zeta_omega minimum not applied")
    assert {c.parameter: c.value for c in g.checks} == {"damping_ratio": 0.3, "zeta_omega": pytest.approx(0.9),
                                                        "natural_frequency_radps": 3.0}
    # ωd²|φ/β| = 9 x 4 = 36 > 20: the ζω floor rises by 0.014 x 16 at Level 1
    g = registered_criterion("dutch_roll").evaluate(Evidence(lateral_modes=lat(dutch=replace(dr, phi_beta_ratio=4.0))),
                                                    SPEC)
    assert _check(g, "zeta_omega").level1_min == pytest.approx(0.35 + 0.014 * 16.0)
    assert g.note == ("omega_d^2 |phi/beta|_d = 36 (rad/s)^2 > 20: zeta_omega minimum increased by 0.014 x "
                      "(36 - 20) at Level 1 (Table VI)")
    # exactly at the threshold: no increase, and nothing said
    g = registered_criterion("dutch_roll").evaluate(Evidence(lateral_modes=lat(dutch=replace(
        oscillatory("dutch_roll", 0.3, 2.0), phi_beta_ratio=5.0))), SPEC)
    assert 2.0 * 2.0 * 5.0 == 20.0 and g.note is None
    # below the threshold: the table's floor, no note
    g = registered_criterion("dutch_roll").evaluate(Evidence(lateral_modes=lat(dutch=replace(dr, phi_beta_ratio=2.0))),
                                                    SPEC)
    assert _check(g, "zeta_omega").level1_min == pytest.approx(0.35) and g.note is None


# --- one condition's grade ---------------------------------------------------------------

def _good_condition():
    longitudinal = lon(oscillatory("short_period", 0.6, 3.0), GOOD_PHUGOID)
    lateral = lat(roll=real("roll_subsidence", -2.0), dutch=oscillatory("dutch_roll", 0.4, 3.0),
                  spiral=real("spiral", -0.01))
    return longitudinal, lateral


def test_a_condition_grade_is_a_mapping_of_its_criteria_with_the_modes_as_attributes():
    from fcs_design.qualities.criteria import grade_condition

    g = grade_condition(*_good_condition(), 20.0, SPEC)
    assert list(g) == ["short_period", "phugoid", "roll_subsidence", "dutch_roll", "spiral"]
    assert len(g) == 5 and g["dutch_roll"] is g.dutch_roll and g.level == 1
    assert g.roll_spiral is None                          # registered, nothing to grade here
    assert g.stability_margins is None                    # registered, not a modal one
    with pytest.raises(AttributeError, match="no criterion named 'dutch_rol'"):
        g.dutch_rol
    with pytest.raises(AttributeError):
        g._private
    import copy

    assert copy.copy(g).level == 1                        # copying probes __getattr__ for dunders


@pytest.mark.parametrize("bad", [0.0, -3.0, math.nan, math.inf])
def test_n_alpha_must_be_a_positive_finite_number(bad):
    from fcs_design.errors import InputError
    from fcs_design.qualities.criteria import grade_condition

    with pytest.raises(InputError, match=r"expected n_alpha_g_per_rad > 0, got "):
        grade_condition(*_good_condition(), bad, SPEC)


def test_n_alpha_reaches_the_cap_as_a_number():
    from fcs_design.qualities.criteria import grade_condition, grade_longitudinal

    sp, ph = grade_longitudinal(_good_condition()[0], "20", SPEC)
    assert _check(sp, "cap").value == pytest.approx(0.45) and ph.level == 1
    g = grade_condition(*_good_condition(), None, SPEC)
    assert "cap" not in {c.parameter for c in g.short_period.checks}


def test_the_condition_level_is_the_worst_gating_grade():
    from fcs_design.qualities.criteria import grade_condition

    longitudinal, lateral = _good_condition()
    weak = lat(roll=lateral.roll_subsidence, dutch=oscillatory("dutch_roll", 0.1, 3.0), spiral=lateral.spiral)
    assert grade_condition(longitudinal, weak, 20.0, SPEC).level == 2
    # an axis absent: its criteria carry no Level and the other decides
    g = grade_condition(longitudinal, None, 20.0, SPEC)
    assert g.dutch_roll.level is None and g.level == 1


def test_a_selection_without_a_gating_modal_criterion_still_sees_an_unstable_root():
    from dataclasses import replace

    from fcs_design.qualities.criteria import grade_condition

    spec = replace(SPEC, criteria=("stability_margins",))
    longitudinal, lateral = _good_condition()
    g = grade_condition(longitudinal, lateral, 20.0, spec)
    assert len(g) == 0 and g.level == 1
    unstable = replace(lat(roll=lateral.roll_subsidence, dutch=lateral.dutch_roll, spiral=real("spiral", 0.1)),
                       eigenvalues=(-2.0, complex(-1.2, 2.75), complex(-1.2, -2.75), 0.1))
    assert grade_condition(longitudinal, unstable, 20.0, spec).level == 3   # T2 6.9 s: Level 3's 4 s met only
    # a gating criterion selected that cannot grade: no Level, not a pass
    spec = replace(SPEC, criteria=("short_period",))
    assert grade_condition(lon(phugoid=GOOD_PHUGOID), None, 20.0, spec).level is None


def test_what_the_mode_grades_cannot_see_limits_the_condition():
    from fcs_design.qualities.criteria import _unassessed_level

    longitudinal, lateral = _good_condition()
    assert _unassessed_level(longitudinal, lateral, SPEC) == 1
    assert _unassessed_level(None, None, SPEC) == 1
    assert _unassessed_level(lon(phugoid=GOOD_PHUGOID), None, SPEC) == 4
    assert _unassessed_level(lon(short_period=longitudinal.short_period), None, SPEC) == 4
    assert _unassessed_level(None, lat(roll=lateral.roll_subsidence, spiral=lateral.spiral), SPEC) == 4
    assert _unassessed_level(None, lat(dutch=lateral.dutch_roll, spiral=lateral.spiral), SPEC) == 4
    assert _unassessed_level(None, lat(dutch=lateral.dutch_roll, roll=lateral.roll_subsidence), SPEC) == 4
    # coupled: the roll-spiral stands for both roots
    assert _unassessed_level(None, lat(dutch=lateral.dutch_roll, roll_spiral=oscillatory("roll_spiral", 0.5, 1.0)),
                             SPEC) == 1
    # an unstable root nobody grades (ignored), by the spiral's time to double: ln2/σ against 12, 8, 4 s
    from fcs_design.qualities.modes import LateralModes

    def with_root(sigma):
        return LateralModes(roll_subsidence=lateral.roll_subsidence, spiral=lateral.spiral,
                            dutch_roll=lateral.dutch_roll, roll_spiral=None, eigenvalues=(),
                            ignored_eigenvalues=(complex(sigma, 0.0),))

    assert _unassessed_level(None, with_root(LN2 / 12.0), SPEC) == 1
    assert _unassessed_level(None, with_root(LN2 / 12.0 * 1.001), SPEC) == 2
    assert _unassessed_level(None, with_root(LN2 / 8.0 * 1.001), SPEC) == 3
    assert _unassessed_level(None, with_root(LN2 / 4.0 * 1.001), SPEC) == 4
    # an eigenvalue of the graded set counts too, and a stable root does not
    assert _unassessed_level(_lon_with(longitudinal, (complex(0.1, 0.0),)), None, SPEC) == 3
    assert _unassessed_level(_lon_with(longitudinal, (complex(-5.0, 0.0),)), None, SPEC) == 1


def _lon_with(modes, eigenvalues):
    from dataclasses import replace

    return replace(modes, eigenvalues=eigenvalues)


def test_grade_evidence_grades_the_selected_criteria_that_read_that_evidence():
    from dataclasses import replace
    from types import SimpleNamespace

    from fcs_design.qualities.criteria import grade_evidence

    m = SimpleNamespace(failures=(), closed_loop_unstable_poles=0, stability_method="eigenvalues",
                        gain_increase_margin_db=12.0, gain_reduction_margin_db=None, phase_margin_deg=60.0,
                        disk_margin=0.8, ok=True)
    grades = grade_evidence(Evidence(margins={"pitch": m}), SPEC, "margins")
    assert list(grades) == ["stability_margins"] and grades["stability_margins"].level == 1
    assert grade_evidence(Evidence(), SPEC, "margins") == {}
    assert grade_evidence(Evidence(margins={"pitch": m}), replace(SPEC, criteria=("short_period",)), "margins") == {}


# --- the registry ------------------------------------------------------------------------

class _Probe:
    """A user's criterion, made per test (a fresh subclass, so that class attributes can differ)."""

    @staticmethod
    def make(name="probe_criterion", needs=frozenset({"modes"}), **attributes):
        from fcs_design.qualities.criteria import Criterion

        cls = type("Probe", (Criterion,), {"name": name, "needs": needs, "source": "test",
                                           "evaluate": lambda self, e, s: None, **attributes})
        return cls()


def test_register_refuses_a_bad_name_unknown_evidence_and_a_second_criterion_of_one_name():
    from fcs_design.qualities.criteria import register_criterion, registered, unregister_criterion

    with pytest.raises(TypeError, match="expected a fcs_design Criterion instance, got str"):
        register_criterion("dutch_roll")
    for bad in ("", "two words", "1st"):
        with pytest.raises(ValueError, match="a criterion's name must be an identifier, got "):
            register_criterion(_Probe.make(bad))
    with pytest.raises(ValueError, match=r"criterion probe_criterion: unknown evidence \['wind'\] \(known: "):
        register_criterion(_Probe.make(needs=frozenset({"modes", "wind"})))
    before = registered()
    probe = _Probe.make()
    try:
        assert register_criterion(probe) is probe
        assert registered() == before + (probe,)
        with pytest.raises(ValueError, match="a criterion named 'probe_criterion' is registered already"):
            register_criterion(_Probe.make())
        other = _Probe.make()
        assert register_criterion(other, replace=True) is other
        assert registered()[-1] is other and len(registered()) == len(before) + 1
    finally:
        unregister_criterion("probe_criterion")
    assert registered() == before
    unregister_criterion("probe_criterion")              # removing one not registered is no error


def test_an_unknown_criterion_name_is_refused_naming_the_known_ones():
    from fcs_design.errors import InputError
    from fcs_design.qualities.criteria import registered

    with pytest.raises(InputError, match=r"expected a criterion one of short_period, phugoid, .*, got 'cap'") as info:
        registered_criterion("cap")
    assert info.value.__cause__ is None and info.value.__suppress_context__
    assert ", ".join(c.name for c in registered()) in str(info.value)


def test_a_spec_selects_its_criteria_in_its_order_and_the_need_filters_them():
    from dataclasses import replace

    from fcs_design.qualities.criteria import registered, selected, selection

    assert selection(SPEC) == registered()
    spec = replace(SPEC, criteria=("spiral", "stability_margins", "short_period"))
    assert [c.name for c in selection(spec)] == ["spiral", "stability_margins", "short_period"]
    assert [c.name for c in selected(spec)] == ["spiral", "stability_margins", "short_period"]
    assert [c.name for c in selected(spec, "modes")] == ["spiral", "short_period"]
    assert [c.name for c in selected(spec, "margins")] == ["stability_margins"]
    # a criterion that does not apply to the spec is selected but not graded
    never = _Probe.make("never_applies", applies=lambda self, s: False)
    from fcs_design.qualities.criteria import register_criterion, unregister_criterion

    register_criterion(never)
    try:
        spec = replace(SPEC, criteria=("never_applies", "spiral"))
        assert [c.name for c in selection(spec)] == ["never_applies", "spiral"]
        assert [c.name for c in selected(spec)] == ["spiral"]
    finally:
        unregister_criterion("never_applies")


def test_evidence_says_what_was_computed():
    e = Evidence()
    assert e.has("modes")                                 # the modes are always there to read
    assert not any(e.has(n) for n in ("margins", "equivalent_systems", "authority", "pilot_paths"))
    full = Evidence(margins={}, equivalents={}, authority={}, pilot_paths={})
    assert all(full.has(n) for n in ("margins", "equivalent_systems", "authority", "pilot_paths"))
    assert Evidence(equivalents={}).has("equivalent_systems") and not Evidence(equivalents={}).has("margins")
    with pytest.raises(KeyError):
        e.has("wind")


def test_a_criterion_by_default_applies_gates_reports_nothing_more_and_is_checked_only():
    from fcs_design.qualities.criteria import EVIDENCE

    assert EVIDENCE == ("modes", "margins", "equivalent_systems", "authority", "pilot_paths")
    probe = _Probe.make()
    assert probe.applies(SPEC) and probe.gates(SPEC)
    assert probe.values(Evidence(), None) == {} and probe.graded_values(Evidence(), None, SPEC) == {}
    assert probe.designed == "checked only" and repr(probe) == "<Criterion probe_criterion: test>"
    # graded_values defaults to values
    valued = _Probe.make(values=lambda self, e, g: {"x_s": 1.5})
    assert valued.graded_values(Evidence(), None, SPEC) == {"x_s": 1.5}
    assert not _Probe.make(gating=False).gates(SPEC)
    assert registered_criterion("dutch_roll").gates(SPEC) and not registered_criterion("equivalent_systems").gates(SPEC)


def test_the_equivalent_systems_are_fitted_for_the_first_max_conditions():
    from dataclasses import replace

    from fcs_design.qualities.criteria.equivalent_systems import MAX_CONDITIONS

    crit = registered_criterion("equivalent_systems")
    assert MAX_CONDITIONS == 20 and crit.max_conditions(SPEC) == 20
    spec = replace(SPEC, criterion_options=(("equivalent_systems", (("max_conditions", 3),)),))
    assert crit.max_conditions(spec) == 3
    assert crit.option_ranges == {"max_conditions": (0, 100_000)}


# --- grading a value against one bound per Level (the cockpit criteria's shared tables) ----

def test_a_value_takes_the_first_level_whose_bound_it_meets():
    from fcs_design.qualities.criteria._tables import level_of_max, level_of_min

    bounds = (1.0, 2.0, 3.0)
    assert [level_of_max(v, bounds) for v in (0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5)] == [1, 1, 2, 2, 3, 3, 4]
    assert [level_of_min(v, bounds[::-1]) for v in (3.5, 3.0, 2.5, 2.0, 1.5, 1.0, 0.5)] == [1, 1, 2, 2, 3, 3, 4]
    assert level_of_max(10.0, (1.0, None, 3.0)) == 2      # no bound at Level 2: met there
    assert level_of_min(-1.0, (1.0, 0.5, None)) == 3
    for missing in (None, math.nan, math.inf, -math.inf):
        assert level_of_max(missing, bounds) == 4 and level_of_min(missing, bounds) == 4


def test_a_checked_value_carries_its_level1_bound_and_its_margin_normalised_by_it():
    from fcs_design.qualities.criteria._tables import check_max, check_min

    c = check_max("phase_delay_s", 0.09, (0.12, 0.17, 0.21), " s")
    assert (c.parameter, c.value, c.level, c.level1_bound) == ("phase_delay_s", 0.09, 1, "phase_delay_s <= 0.12 s")
    assert c.margin == pytest.approx(0.25) and (c.level1_min, c.level1_max) == (None, 0.12)
    c = check_max("x", 0.3, (0.12, 0.17, 0.21))
    assert c.level == 4 and c.margin == pytest.approx(-1.5) and c.level1_bound == "x <= 0.12"
    c = check_min("omega_bw_radps", 3.0, (6.0, 3.5, 2.0), " rad/s")
    assert (c.level, c.level1_bound, c.level1_min, c.level1_max) == (3, "omega_bw_radps >= 6 rad/s", 6.0, None)
    assert c.margin == pytest.approx(-0.5)
    # a negative bound normalises by its size, so that inside stays positive
    assert check_min("y", -1.0, (-2.0, -3.0, -4.0)).margin == pytest.approx(0.5)
    assert check_max("y", -3.0, (-2.0, -1.0, 0.0)).margin == pytest.approx(0.5)
    for missing in (None, math.nan):
        assert check_max("x", missing, (1.0, 2.0, 3.0)).margin == -math.inf
        assert check_min("x", missing, (1.0, 2.0, 3.0)).margin == -math.inf


# --- reading a mode ----------------------------------------------------------------------

def test_a_mode_is_read_for_its_growth_time_to_double_and_zeta_omega():
    from dataclasses import replace

    from fcs_design.qualities.criteria._reading import growth_rate, shape_note, time_to_double, zeta_omega

    grow = real("spiral", 0.2)
    assert growth_rate(grow) == pytest.approx(0.2) and time_to_double(grow) == pytest.approx(LN2 / 0.2)
    assert time_to_double(replace(grow, time_to_double_s=None)) == pytest.approx(LN2 / 0.2)
    assert time_to_double(replace(grow, time_to_double_s=7)) == 7.0
    assert time_to_double(real("spiral", -0.2)) == math.inf
    assert time_to_double(replace(real("spiral", 0.0), time_to_double_s=None)) == math.inf
    assert growth_rate(replace(grow, eigenvalues=())) == -math.inf
    two = replace(grow, eigenvalues=(complex(-1.0, 0.0), complex(0.3, 0.0)))
    assert growth_rate(two) == pytest.approx(0.3)
    assert zeta_omega(oscillatory("dutch_roll", 0.2, 3.0)) == pytest.approx(0.6)
    assert zeta_omega(real("spiral", -0.1)) is None
    assert zeta_omega(replace(oscillatory("dutch_roll", 0.2, 3.0), natural_frequency_radps=None)) is None
    from test_flying_qualities import split

    s = split("short_period", -1.0, -4.0)                  # ζ = 5/4 = 1.25
    assert shape_note(s, "short period")[1] == ("short period split into two real roots: graded on its damping "
                                                "ratio (1.25) and sqrt(lambda1*lambda2) as its natural frequency")
    assert shape_note(replace(s, damping_ratio=None), "x")[1].startswith("x split into two real roots: graded on "
                                                                         "its damping ratio (n/a)")
    assert shape_note(oscillatory("dutch_roll", 0.2, 3.0), "Dutch roll") == [None]


# --- stability margins -------------------------------------------------------------------

def _margins(**changes):
    from types import SimpleNamespace

    values = dict(failures=(), closed_loop_unstable_poles=0, stability_method="eigenvalues",
                  gain_increase_margin_db=12.0, gain_reduction_margin_db=None, phase_margin_deg=-60.0,
                  disk_margin=0.8, ok=True)
    values.update(changes)
    return SimpleNamespace(**values)


def test_the_margin_checks_are_normalised_by_6_db_45_deg_and_the_6_db_disk():
    from fcs_design.qualities.criteria.stability_margins import DISK_MARGIN, GAIN_MARGIN_DB, PHASE_MARGIN_DEG

    g6 = 10.0 ** (6.0 / 20.0)                  # the balanced disk through +-6 dB: 2 (g - 1)/(g + 1) = 0.6646
    assert (GAIN_MARGIN_DB, PHASE_MARGIN_DEG, DISK_MARGIN) == (6.0, 45.0, pytest.approx(2 * (g6 - 1) / (g6 + 1)))
    g = registered_criterion("stability_margins").evaluate(
        Evidence(margins={"pitch": _margins(gain_reduction_margin_db=-9.0)}), SPEC)
    checks = {c.parameter: c for c in g.checks}
    assert g.mode == "stability_margins"
    assert list(checks) == ["pitch.closed_loop_unstable_poles", "pitch.gain_increase_margin_db",
                            "pitch.gain_reduction_margin_db", "pitch.phase_margin_deg", "pitch.disk_margin"]
    assert g.level == 1 and g.note is None
    stab = checks["pitch.closed_loop_unstable_poles"]
    assert (stab.value, stab.level, stab.margin, stab.level1_min, stab.level1_max) == (0, 1, math.inf, None, 0.0)
    assert stab.level1_bound == "pitch.closed_loop_unstable_poles = 0 (by eigenvalues)"
    gi = checks["pitch.gain_increase_margin_db"]
    assert (gi.value, gi.level, gi.margin, gi.level1_min, gi.level1_bound) == (
        12.0, 1, pytest.approx(1.0), 6.0, "pitch.gain_increase_margin_db >= 6")
    gr = checks["pitch.gain_reduction_margin_db"]
    assert gr.value == 9.0 and gr.margin == pytest.approx(0.5)              # graded as a positive reduction
    pm = checks["pitch.phase_margin_deg"]
    assert pm.value == 60.0 and pm.margin == pytest.approx(15.0 / 45.0) and pm.level1_bound.endswith(">= 45")
    dm = checks["pitch.disk_margin"]
    assert dm.value == 0.8 and dm.margin == pytest.approx((0.8 - DISK_MARGIN) / DISK_MARGIN)
    # no crossover: an infinite margin; no gain-reduction crossing: no check
    g = registered_criterion("stability_margins").evaluate(
        Evidence(margins={"yaw": _margins(gain_increase_margin_db=None, phase_margin_deg=None)}), SPEC)
    checks = {c.parameter: c for c in g.checks}
    assert "yaw.gain_reduction_margin_db" not in checks
    assert checks["yaw.gain_increase_margin_db"].margin == math.inf and checks["yaw.phase_margin_deg"].value is None


def test_each_margin_failure_fails_its_own_check_and_the_loop_fails_the_criterion():
    crit = registered_criterion("stability_margins")
    for kind, parameter in (("gain", "gain_increase_margin_db"), ("gain-reduction", "gain_reduction_margin_db"),
                            ("phase", "phase_margin_deg"), ("disk", "disk_margin")):
        m = _margins(failures=(f"{kind} margin 3 below 6",), ok=False, gain_reduction_margin_db=-3.0)
        g = crit.evaluate(Evidence(margins={"roll": m, "pitch": _margins()}), SPEC)
        levels = {c.parameter: c.level for c in g.checks}
        assert levels.pop(f"roll.{parameter}") == 4, kind
        assert set(levels.values()) == {1}, kind
        assert g.level == 4 and g.note == f"roll: {kind} margin 3 below 6"
    m = _margins(closed_loop_unstable_poles=2, stability_method="nyquist", ok=False,
                 failures=("closed loop unstable: 2 poles",))
    g = crit.evaluate(Evidence(margins={"pitch": m}), SPEC)
    stab = g.checks[0]
    assert (stab.level, stab.margin) == (4, -2.0) and "by nyquist" in stab.level1_bound and g.level == 4
    # a loop not ok without a listed failure still fails
    assert crit.evaluate(Evidence(margins={"pitch": _margins(ok=False)}), SPEC).level == 4
    assert crit.evaluate(Evidence(margins={}), SPEC) is None and crit.evaluate(Evidence(), SPEC) is None


# --- the run's survivors, by what they changed ---------------------------------------------------

def test_each_design_expression_is_named_in_words_for_the_diagnosis():
    """The designer's diagnosis and warnings name a requirement by its label (design/run.py)."""
    labels = {r.name: r.label for name in ("short_period", "phugoid", "roll_subsidence", "dutch_roll", "spiral")
              for r in registered_criterion(name).requirements()}
    assert labels == {
        "short_period_damping_min": "short-period damping ratio ζsp, minimum",
        "short_period_damping_max": "short-period damping ratio ζsp, maximum",
        "cap_min": "CAP, minimum", "cap_max": "CAP, maximum",
        "short_period_frequency_min": "short-period frequency ωsp, minimum",
        "phugoid_damping_min": "phugoid damping ratio ζp, minimum",
        "roll_time_constant_max": "roll-mode time constant T_R, maximum",
        "roll_time_constant_min": "roll-mode time constant T_R, design minimum",
        "dutch_roll_damping_min": "Dutch-roll damping ratio ζd, minimum",
        "dutch_roll_zeta_omega_min": "Dutch-roll ζd·ωd, minimum",
        "dutch_roll_frequency_min": "Dutch-roll frequency ωd, minimum",
        "dutch_roll_zeta_omega_phi_beta": "Dutch-roll ζd·ωd, minimum increased for ωd²|φ/β|d (Table VI)",
        "spiral_time_to_double_min": "spiral time to double, minimum",
    }


def test_the_roll_time_constant_is_normalised_by_one_over_its_level_1_maximum():
    # Class IV Category B: T_R <= 1.4 s at Level 1, so the root's normaliser is 1/1.4, not 1.4
    t = design_targets(level_bounds(FlyingQualitiesSpec("IV", "B")), 0.10)
    assert t.level1.roll_time_constant_max_s == 1.4
    row = _rows("roll_subsidence")["roll_time_constant_max"]
    assert row.normaliser(t) == pytest.approx(1.0 / 1.4) and row.target(t) == pytest.approx(1.0 / (1.4 * 0.9))


def test_a_users_margin_criterion_is_graded_on_the_spec_it_is_given():
    from dataclasses import replace

    from fcs_design.qualities.criteria import grade_evidence, register_criterion, unregister_criterion
    from fcs_design.qualities.flying_qualities import absent_grade

    probe = _Probe.make("margin_probe", needs=frozenset({"margins"}),
                        evaluate=lambda self, e, s: absent_grade(self.name, f"Category {s.category}"))
    register_criterion(probe)
    try:
        spec = replace(FlyingQualitiesSpec("IV", "C"), criteria=("margin_probe",))
        grades = grade_evidence(Evidence(margins={}), spec, "margins")
        assert grades["margin_probe"].note == "Category C"
    finally:
        unregister_criterion("margin_probe")


def test_the_default_graded_values_are_the_values_of_that_grade():
    probe = _Probe.make(values=lambda self, e, g: {"level": g.level})
    graded = registered_criterion("spiral").evaluate(Evidence(lateral_modes=lat(spiral=real("spiral", -0.01))), SPEC)
    assert probe.graded_values(Evidence(), graded, SPEC) == {"level": 1}


def test_a_bound_without_a_unit_is_written_bare():
    from fcs_design.qualities.criteria._tables import check_max, check_min

    assert check_min("ratio", 2.0, (1.0, 0.5, None)).level1_bound == "ratio >= 1"
    assert check_max("ratio", 0.5, (1.0, 2.0, None)).level1_bound == "ratio <= 1"


def test_the_roll_spiral_grade_carries_the_modes_note():
    from dataclasses import replace

    rs = replace(oscillatory("roll_spiral", 0.5, 1.5), note="roll and spiral coupled")
    g = registered_criterion("roll_spiral").evaluate(Evidence(lateral_modes=lat(roll_spiral=rs)),
                                                     FlyingQualitiesSpec("IV", "C"))
    assert g.note == "roll and spiral coupled" and g.level == 1


def test_a_condition_grades_private_names_and_an_unmade_grade_are_no_criteria():
    from fcs_design.qualities.criteria import ConditionGrade

    g = ConditionGrade({"_hidden": "a grade"}, 1)
    assert g["_hidden"] == "a grade"
    with pytest.raises(AttributeError, match="^_hidden$"):
        g._hidden
    # an instance not yet initialised (as copy and pickle make them) has no grades, and says so
    with pytest.raises(AttributeError, match="^grades$"):
        ConditionGrade.__new__(ConditionGrade).grades


def test_a_users_modal_criterion_reads_the_state_spaces_and_gates_by_the_spec():
    from dataclasses import replace

    from fcs_design.qualities.criteria import grade_condition, register_criterion, unregister_criterion
    from fcs_design.qualities.flying_qualities import Check, mode_grade

    seen = []

    def evaluate(self, evidence, spec):
        seen.append((evidence.longitudinal, evidence.lateral))
        return mode_grade(self.name, [Check("x", 1.0, 3, "x <= 0", -1.0)], [])

    # gating in Category A only: Level 3 there, reported only elsewhere
    probe = _Probe.make("model_probe", evaluate=evaluate, gates=lambda self, spec: spec.category == "A")
    register_criterion(probe)
    try:
        longitudinal, lateral = _good_condition()
        models = ("the longitudinal model", "the lateral model")
        for category, level in (("A", 3), ("B", 1)):
            spec = replace(FlyingQualitiesSpec("IV", category), criteria=("short_period", "model_probe"))
            g = grade_condition(longitudinal, lateral, 20.0, spec, models)
            assert g.level == level and g["model_probe"].level == 3
        assert seen == [models, models]
    finally:
        unregister_criterion("model_probe")


def test_the_coupled_roll_and_spiral_grades_keep_their_names():
    from fcs_design.qualities.criteria._reading import COUPLED

    modes = lat(dutch=oscillatory("dutch_roll", 0.4, 3.0), roll_spiral=oscillatory("roll_spiral", 0.5, 1.5))
    for name in ("roll_subsidence", "spiral"):
        g = registered_criterion(name).evaluate(Evidence(lateral_modes=modes), FlyingQualitiesSpec("IV", "C"))
        assert (g.mode, g.level, g.note) == (name, None, COUPLED)


def test_a_split_mode_is_said_split_under_its_own_name():
    from test_flying_qualities import split

    for name, label, evidence in (
            ("short_period", "short period", lambda m: Evidence(longitudinal_modes=lon(m, GOOD_PHUGOID),
                                                                n_alpha_g_per_rad=20.0)),
            ("phugoid", "phugoid", lambda m: Evidence(longitudinal_modes=lon(oscillatory("short_period", 0.6, 3.0), m))),
            ("dutch_roll", "Dutch roll", lambda m: Evidence(lateral_modes=lat(dutch=m)))):
        g = registered_criterion(name).evaluate(evidence(split(name, -1.0, -4.0)), SPEC)
        assert g.note.startswith(f"split; {label} split into two real roots: graded on its damping ratio (1.25) "
                                 "and sqrt(lambda1*lambda2) as its natural frequency"), name
