"""The criteria's grades say what they measured, in their units (issue 23's mutation run of
qualities/criteria/*, the part's first survivors): the stick force per g in N/g and lb/g with
its Table V bounds, the limit load factor by class."""

from __future__ import annotations

import math
import re

import pytest

from fcs_design.laws.command import PilotAxis, PilotSide
from fcs_design.qualities.criteria import registered_criterion
from fcs_design.qualities.criteria.stick_force import (DEFAULT_LIMIT_LOAD_FACTOR_G, LBF_N, limit_load_factor_g,
                                                        table_v_bounds_n_per_g)
from fcs_design.qualities.flying_qualities import AIRCRAFT_CLASSES

from test_stick_force import A2, B2, G, U0, _evidence, _path, _q_ss, _spec


def test_stick_force_per_g_grades_both_table_v_bounds_in_n_per_g_and_reports_lb_per_g():
    criterion = registered_criterion("stick_force_per_g")
    n_per_deg = abs(U0 * _q_ss(A2, B2) / G) * math.pi / 180.0
    maxima, minima = table_v_bounds_n_per_g("centerstick", 20.0, 7.33)
    gradient = 0.5 * (maxima[0] + minima[0]) * n_per_deg
    evidence = _evidence(_path(), pilot=PilotSide((PilotAxis("pitch", "elevator", None, gradient),)))
    g = criterion.evaluate(evidence, _spec())
    value = gradient / n_per_deg
    assert g.mode == "stick_force_per_g" and g.level == 1
    assert [(c.parameter, c.value, c.level1_bound) for c in g.checks] == [
        ("stick_force_per_g_n_per_g", pytest.approx(value), f"stick_force_per_g_n_per_g <= {maxima[0]:g} N/g"),
        ("stick_force_per_g_n_per_g", pytest.approx(value), f"stick_force_per_g_n_per_g >= {minima[0]:g} N/g")]
    v = criterion.graded_values(evidence, g, _spec())
    assert v == {"stick_force_per_g_n_per_g": pytest.approx(value),
                 "stick_force_per_g_lb_per_g": pytest.approx(value / 4.4482216152605),
                 "load_factor_per_stick_deg_g": pytest.approx(n_per_deg), "n_alpha_g_per_rad": 20.0,
                 "limit_load_factor_g": 7.33, "level1_min_n_per_g": minima[0], "level1_max_n_per_g": maxima[0]}
    assert LBF_N == 4.4482216152605


def test_the_limit_load_factor_is_the_pilots_else_the_classs_own():
    assert {c: limit_load_factor_g(None, _spec(c)) for c in AIRCRAFT_CLASSES} == DEFAULT_LIMIT_LOAD_FACTOR_G
    assert limit_load_factor_g(PilotAxis("pitch", "elevator", None, 1.0, limit_load_factor_g=4.5), _spec("I")) == 4.5
    assert limit_load_factor_g(PilotAxis("pitch", "elevator", None, 1.0), _spec("I")) == 6.0


def _equivalent(level, delay_s, delay_level, noticeable=False):
    from types import SimpleNamespace

    return SimpleNamespace(level=level, delay_s=delay_s, delay_level=delay_level, mismatch_noticeable=noticeable)


def test_the_equivalent_systems_grade_holds_each_axis_level_and_delay_against_010_s():
    from fcs_design.qualities.criteria import Evidence
    from fcs_design.qualities.flying_qualities import Check

    criterion = registered_criterion("equivalent_systems")
    assert criterion.evaluate(Evidence(), _spec()) is None and criterion.evaluate(Evidence(equivalents={}), _spec()) is None
    g = criterion.evaluate(Evidence(equivalents={"pitch": _equivalent(1, 0.04, 1),
                                                 "roll": _equivalent(2, 0.14, 2, noticeable=True)}), _spec())
    assert g.mode == "equivalent_systems" and g.level == 2
    assert list(g.checks) == [
        Check("pitch.level", 1, 1, "equivalent Level 1", 1.0),
        Check("pitch.delay_s", 0.04, 1, "delay_s <= 0.10", pytest.approx(0.6), None, 0.10),
        Check("roll.level", 2, 2, "equivalent Level 1", -1.0),
        Check("roll.delay_s", 0.14, 2, "delay_s <= 0.10", pytest.approx(-0.4), None, 0.10)]
    assert "roll: the mismatch leaves the MUAD envelopes" in g.note and "pitch:" not in g.note
    good = criterion.evaluate(Evidence(equivalents={"pitch": _equivalent(1, 0.02, 1)}), _spec())
    assert good.level == 1 and good.margin == pytest.approx(0.8) and not good.note


def test_equivalent_systems_are_fitted_for_the_conditions_the_option_names():
    from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec

    criterion = registered_criterion("equivalent_systems")
    assert criterion.max_conditions(_spec()) == 20
    spec = FlyingQualitiesSpec("IV", "A", criterion_options=(("equivalent_systems", (("max_conditions", 3),)),))
    assert criterion.max_conditions(spec) == 3
    other = FlyingQualitiesSpec("IV", "A", criterion_options=(("olop", (("max_conditions", 3),)),))
    assert criterion.max_conditions(other) == 20


def test_registering_a_criterion_refuses_a_non_criterion_a_bad_name_and_unknown_evidence_in_one_line():
    from fcs_design.qualities.criteria import Criterion, register_criterion, registered, unregister_criterion

    with pytest.raises(TypeError, match="^expected a fcs_design Criterion instance, got dict$"):
        register_criterion({})

    class Bad(Criterion):
        name = "not an identifier"

    with pytest.raises(ValueError, match="^a criterion's name must be an identifier, got 'not an identifier'$"):
        register_criterion(Bad())
    Bad.name = ""
    with pytest.raises(ValueError, match="^a criterion's name must be an identifier, got ''$"):
        register_criterion(Bad())

    class Odd(Criterion):
        name, needs = "odd_one", frozenset({"modes", "telepathy"})

    with pytest.raises(ValueError, match=r"^criterion odd_one: unknown evidence \['telepathy'\] \(known: \('modes', "):
        register_criterion(Odd())

    class Mine(Criterion):
        name = "mine_for_the_test"

    before = registered()
    register_criterion(Mine())
    assert registered()[-1].name == "mine_for_the_test"
    unregister_criterion("mine_for_the_test")
    unregister_criterion("never_registered")          # nothing to remove: nothing happens
    assert registered() == before


def test_registering_a_designer_refuses_unknown_capabilities_in_one_line():
    from fcs_design.design.designers import CAPABILITIES, DesignerEntry, register_designer

    with pytest.raises(ValueError, match=rf"^designer odd: unknown capabilities \['mind_reading'\] \(known: "
                                         rf"{re.escape(str(CAPABILITIES))}\)$"):
        register_designer(DesignerEntry("odd", dict, frozenset({"mind_reading"}), "", {}))


def test_a_cockpit_criterion_that_does_not_apply_says_so_under_its_own_name():
    from fcs_design.design.loop_criteria import _inapplicable

    graded = _inapplicable(_spec("IV", "B"))
    g = graded["pitch_bandwidth"]
    assert g.mode == "pitch_bandwidth" and g.level is None and tuple(g.checks) == ()
    assert g.note == ("not graded: does not apply to Class IV, Category B "
                      f"({registered_criterion('pitch_bandwidth').source})")


def test_the_pitch_bandwidth_grades_the_pitch_paths_theta_over_elevator():
    from fcs_design.qualities.criteria import Evidence
    from fcs_design.qualities.criteria.bandwidth import BANDWIDTH_BOUNDS, grade_bandwidth, path_bandwidth

    criterion = registered_criterion("pitch_bandwidth")
    path = _path(k_q=-0.3)
    evidence = Evidence(pilot_paths={"longitudinal": path})
    bw = path_bandwidth(path, "theta", "q", "elevator")
    assert criterion.evaluate(evidence, _spec()) == grade_bandwidth("pitch_bandwidth", bw, BANDWIDTH_BOUNDS["A"])
    assert criterion.values(evidence, None) == dict(bw) and set(bw) >= {"omega_bw_radps", "phase_delay_s"}
    assert criterion.evaluate(Evidence(pilot_paths={"lateral": path}), _spec()) is None
    assert criterion.values(Evidence(), None) == {}
