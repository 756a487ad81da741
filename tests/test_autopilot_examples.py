"""The textbook's autopilot examples: outer loops on θ and φ, their reference responses, the shipped problems."""

import math
from pathlib import Path

import numpy as np
import pytest

import fcs_design as fd
from fcs_design.laws.closed_loop import LoopElements, build
from fcs_design.laws.elements import StateSpace
from fcs_design.laws.registry import LAWS
from fcs_design.plant.linear_model import LinearModel
from fcs_design.qualities.command_tracking import reference_column, step_response

ROOT = Path(__file__).resolve().parents[1]
b = -3.0
# θ' = b δe: an attitude integrator, the simplest plant an attitude hold closes
PLANT = LinearModel("longitudinal", ("theta",), ("elevator",), np.array([[0.0]]), np.array([[b]]))


def test_the_outer_loop_laws_are_declared_once():
    assert LAWS["K_theta"].law == "elevator += K_theta * theta" and LAWS["K_theta"].outer
    assert LAWS["K_phi"].law == "aileron += K_phi * phi" and LAWS["K_phi"].jsbsim_signal == "attitude/phi-rad"
    assert not any(LAWS[g].outer for g in ("K_q", "K_p", "K_r", "K_alpha", "K_beta"))


def test_the_reference_enters_through_the_outer_loop_gain():
    K = 0.5                                   # θ' = b K (θ − θc): θ/θc = 1 − exp(b K t)
    loop = build(PLANT, ("K_theta",), LoopElements())
    column = reference_column(loop, {"K_theta": K}, "K_theta")
    np.testing.assert_allclose(column, [-K * b])
    t, y = step_response(loop.matrix({"K_theta": K}), column, np.array([1.0]), duration_s=2.0, dt_s=0.01)
    np.testing.assert_allclose(y, 1.0 - np.exp(b * K * t), atol=1e-12)


def test_a_compensator_reading_the_attitude_reads_its_error():
    # xc' = −c xc + (θ − θc), δe = k xc: at rest xc = 0, so θ = θc whatever k and c
    c, k = 2.0, 0.4
    comp = StateSpace("longitudinal", ("K_theta",), ("elevator",), (("C1", ((-c,),), ((1.0,),), ((k,),), ((0.0,),)),))
    loop = build(PLANT, ("K_theta",), LoopElements(compensators=(comp,)).at("C1"))
    gains = {"K_theta": 0.0}
    column = reference_column(loop, gains, "K_theta", comp)
    np.testing.assert_allclose(column, [0.0, -1.0])
    A = loop.matrix(gains)
    np.testing.assert_allclose(A, [[0.0, b * k], [1.0, -c]])
    steady = -np.array([1.0, 0.0]) @ np.linalg.solve(A, column)
    assert steady == pytest.approx(1.0, abs=1e-12)


def test_each_designer_reads_its_own_section_of_the_problem_file():
    from fcs_design.design.run import _designer

    problem = fd.load_problem(ROOT / "problems" / "seed_fighter_pitch_hold.yaml")
    assert problem.design.designer == "pole_matching" and problem.design.designer_settings == {}
    _, _, lqr = _designer("lqr", problem.design, problem)
    assert lqr.designer_settings == {"theta_max_deg": 5.0}
    _, _, lqg = _designer("lqg_ltr", problem.design, problem)
    assert lqg.designer_settings == {"theta_max_deg": 5.0, "q_max_degps": 50.0, "alpha_max_deg": 7.0}
    _, _, eig = _designer("eigenstructure", problem.design, problem)
    assert eig.designer_settings == {}


@pytest.mark.slow
@pytest.mark.parametrize("name, law", [("seed_fighter_pitch_hold", "K_theta"), ("seed_fighter_turn", "K_phi")])
def test_pole_matching_holds_the_attitude_at_level1(name, law):
    from fcs_design.design.run import solve_problem
    from fcs_design.io.results import solve_record
    from fcs_design.qualities.command_tracking import tracking

    outcome = solve_problem(fd.load_problem(ROOT / "problems" / f"{name}.yaml"))
    assert outcome.all_level1 and outcome.ready
    record = solve_record(outcome)
    assert law in record["design"]["control_laws"] and law in record["design"]["gain_units"]
    other = "K_phi" if law == "K_theta" else "K_theta"
    assert other not in record["design"]["control_laws"]          # an outer loop not closed is not listed
    gains = {c.name: c.gains for c in outcome.checks}
    figures = tracking(outcome.analysis, gains, outcome.analysis.problem.loop)
    assert set(figures) == {"C1", "C2", "C3"}
    for rows in figures.values():
        f = rows[law]
        assert 0.8 < f["final"] < 1.05 and f["rise_time_s"] < 15.0
        if law == "K_phi":
            assert f["beta_peak_per_phi"] < 0.05          # coordinated: under 0.05 rad of sideslip per rad of bank
    # exported: the attitude fed back is its change since engagement (the linear model's perturbation)
    from fcs_design.io.export import export_files
    from fcs_design.report.render import gain_schedule

    xml = export_files(gain_schedule(outcome, record))["fcs_jsbsim.xml"]
    signal = LAWS[law].signal
    assert f"<input>fcs/sas/{signal}-from-trim-rad</input>" in xml and LAWS[law].jsbsim_signal in xml
