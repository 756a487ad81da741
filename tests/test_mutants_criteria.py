"""The criteria's grades say what they measured, in their units (issue 23's mutation run of
qualities/criteria/*, the part's first survivors): the stick force per g in N/g and lb/g with
its Table V bounds, the limit load factor by class."""

from __future__ import annotations

import math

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
