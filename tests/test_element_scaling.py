"""Issue 24: the element factors scaled by their own open-loop size keep IPOPT's iterations bounded.

Measured before the scaling (benchmarks/bench_grids.py, grid ``issue`` at 96 conditions): 109
IPOPT iterations, the first 60 spent at mu = 0.1 on the actuators' s^2 + a s + b rows (b = 400
for a 20 rad/s pair); with it 31. The bound asserted is the issue's (<= 60 at every size).
"""

import dataclasses

import pytest

from fcs_design.design.pole_matching import _factor_size
from fcs_design.design.run import _solve
from fcs_design.io.problem import ConditionSpec, flight_condition, load_problem
from fcs_design.plant.atmosphere import get_model
from fcs_design.qualities.analysis import analyze_problem

from conftest import ROOT


def test_factor_size_is_the_rate_and_one_where_there_is_none():
    assert list(_factor_size([20.0, 0.0, -1.0, float("nan"), 1e-9])) == [20.0, 1.0, 1.0, 1.0, 1.0]


@pytest.mark.slow
def test_an_8_x_12_grid_of_full_loops_solves_within_60_iterations():
    seed = load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    model = get_model(seed.atmosphere)
    points = [(1000.0 + 7000.0 * i / 7, 0.65 + 0.2 * j / 11) for i in range(8) for j in range(12)]
    conditions = tuple(ConditionSpec(name=f"G{k}", condition=flight_condition(f"G{k}", h, m, model), state_space={},
                                     field_path=f"conditions[{k}]") for k, (h, m) in enumerate(points))
    problem = dataclasses.replace(seed, conditions=conditions)
    outcome = _solve(problem, analyze_problem(problem))
    assert outcome.design.success and outcome.all_level1
    assert outcome.design.report["iterations"] <= 60
