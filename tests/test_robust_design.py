"""Robust design: the nominal and perturbed plants in one problem, graded on fresh plants."""

import dataclasses

import pytest

import fcs_design as fd
from fcs_design.design.config import DesignConfig, RobustConfig
from fcs_design.design.run import robust_plants, solve_problem
from fcs_design.design.verify import check_condition
from fcs_design.design.robustness import robustness
from fcs_design.plant.perturbation import perturbed_models
from fcs_design.qualities.analysis import analyze_problem

from conftest import SEED_PROBLEM

# without the grading on the box's 512 vertices per condition beside the fresh samples (3/4
# of the robust fixture's plants; no test here reads it): tests/test_robust_vertices.py grades
# and tests the vertices
ROBUST = RobustConfig(perturbation=0.2, samples=8, seed=1, check_samples=120, check_seed=2, check_vertices=False)


@pytest.fixture(scope="module")
def seed():
    return fd.load_problem(SEED_PROBLEM)


@pytest.fixture(scope="module")
def robust(seed):
    # without the LMI certificate solve_problem sets beside a robust design (cvxpy over up
    # to 64 vertices per axis and condition, most of this fixture's CPU): no test of this
    # fixture reads it; test_the_lmi_certificate_stands_beside_the_structured_design and
    # tests/test_lmi.py test the certificate
    import fcs_design.design.certificate as certificate

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(certificate, "certificates", lambda *args, **kwargs: ())
        return solve_problem(dataclasses.replace(seed, design=DesignConfig(robust=ROBUST)))


def test_every_plant_of_the_design_set_is_level1_by_the_check(seed, robust):
    assert robust.all_level1, robust.diagnosis
    plants = robust_plants(seed, analyze_problem(seed), DesignConfig(robust=ROBUST))
    assert plants.size == 3 * (1 + 8) and plants.group[:3] == (0, 1, 2) and plants.group[3:11] == (0,) * 8
    gains = {c.name: c.gains for c in robust.checks}
    for c in seed.conditions:
        for _, lon, lat in perturbed_models(seed, c, ROBUST.design_spec()):
            assert check_condition(c.name, lon, lat, gains[c.name], seed.flying_qualities).level1


def test_the_claimed_fraction_is_reproduced_by_another_seed(seed, robust):
    gains = {c.name: c.gains for c in robust.checks}
    again = robustness(seed, gains, dataclasses.replace(ROBUST.check_spec(), seed=7, samples=120))
    for claimed, fresh in zip(robust.robustness, again):
        assert claimed.samples == 120 and claimed.seed == 2
        # binomial sampling error of 120 plants: 3σ ≤ 0.14 at p = 0.5, far less near 1
        p = claimed.fraction_level1
        assert abs(fresh.fraction_level1 - p) <= 3 * max((p * (1 - p) / 120) ** 0.5, 1 / 120) + 1e-12


def test_robust_gains_survive_more_plants_than_the_nominal_design(seed, robust):
    nominal = solve_problem(seed)
    gains = {c.name: c.gains for c in nominal.checks}
    plain = robustness(seed, gains, ROBUST.check_spec())
    assert all(r.fraction_level1 >= p.fraction_level1 for r, p in zip(robust.robustness, plain))
    assert sum(r.fraction_level1 for r in robust.robustness) > sum(p.fraction_level1 for p in plain)
    assert min(r.fraction_level1 for r in robust.robustness) >= 0.95


def test_results_carry_the_fresh_fraction(robust):
    from fcs_design.io.results import solve_record

    record = solve_record(robust)
    for rec, r in zip(record["conditions"], robust.robustness):
        assert rec["robustness"]["fraction_level1"] == pytest.approx(r.fraction_level1)
        assert rec["robustness"]["samples"] == 120 and rec["robustness"]["perturbation"] == 0.2
    assert record["design"]["robust"]["fresh_seed"] == 2


@pytest.mark.parametrize("robust_section, message", [
    ({"vertices": True, "derivatives": ["Cm_alpha", "Cm_q", "Cm_de", "Cn_beta", "Cn_r", "Cl_p", "Cl_beta", "Cn_dr", "Cl_da", "Cn_p"]}, "more than 512"),
    ({"check_vertices": 1}, "check_vertices"),
    ({"derivatives": ["Cm_q", "Cx_nope"]}, "distinct table columns"),
    ({"perturbation": 0.9}, "perturbation"),
])
def test_bad_robust_sections_are_refused(tmp_path, robust_section, message):
    import yaml

    data = yaml.safe_load(SEED_PROBLEM.read_text())
    data["aircraft"] = str(SEED_PROBLEM.parents[1] / "data" / "seed_fighter" / "aircraft.yaml")
    data["design"] = {"robust": robust_section}
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(fd.InputError, match=message):
        fd.load_problem(path)


def test_the_lmi_certificate_stands_beside_the_structured_design(seed):
    """Feasible certificates put every vertex in the region; the structured count is numpy's own."""
    import numpy as np

    from fcs_design.design.certificate import certificates
    from fcs_design.plant.perturbation import PerturbationSpec

    one = dataclasses.replace(seed, conditions=seed.conditions[:1])
    outcome = solve_problem(dataclasses.replace(one, design=DesignConfig()))
    robust = dataclasses.replace(ROBUST, derivatives=("Cm_q", "Cm_de", "Cn_r", "Cn_dr", "Cl_p"))
    certs = certificates(one, outcome.checks, robust, one.loop)
    assert [(c.axis, c.vertices) for c in certs] == [("longitudinal", 4), ("lateral", 8)]
    gains = outcome.checks[0].gains
    for c in certs:
        assert c.feasible and c.lmi_all_in_region
        derivs = [d for d in robust.derivatives if (d.startswith("Cm") == (c.axis == "longitudinal"))]
        inside = 0
        for _, lon, lat in perturbed_models(one, one.conditions[0], PerturbationSpec(tuple(derivs), 0.2, 64, 1, 0)):
            m = lon if c.axis == "longitudinal" else lat
            K = np.zeros((m.B.shape[1], 4))
            if c.axis == "longitudinal":
                K[0, 2] = gains["K_q"]
            else:
                K[0, 2], K[1, 3] = gains["K_p"], gains["K_r"]
            poles = np.linalg.eigvals(m.A + m.B @ K)
            inside += bool(np.all(-poles.real > c.decay_rate_min_radps)
                           and np.all(-poles.real / np.abs(poles) >= c.damping_ratio_min - 1e-12))
        assert c.structured_in_region == inside


def test_the_shipped_robust_problem_is_the_full_loops_designed_robustly():
    full = fd.load_problem(SEED_PROBLEM.parent / "seed_fighter_full.yaml")
    robust = fd.load_problem(SEED_PROBLEM.parent / "seed_fighter_robust.yaml")
    assert robust.loop == full.loop and robust.conditions == full.conditions
    assert robust.design.robust == RobustConfig(perturbation=0.2, samples=16, seed=1, check_samples=200, check_seed=2)


def test_the_report_fits_equivalent_systems_of_the_real_loops():
    import json

    from solved_runs import full_c1_report

    # seed_fighter_full at C1, solved and its whole report drawn once (tests/solved_runs.py;
    # tests/test_report_worker.py compares the same report drawn with a forked worker)
    _, _, files = full_c1_report()
    [c1] = json.loads(files["results.json"])["conditions"]
    pitch = c1["equivalent_systems"]["pitch"]
    # a 20 rad/s actuator is about 1/20 s of equivalent delay: Level 1, and said so beside the modes
    assert 0.02 < pitch["delay_s"] < 0.08 and pitch["delay_level"] == 1
    assert pitch["modal_level"] == 1 and "## Equivalent systems" in files["report.md"]
    assert "roll" in c1["equivalent_systems"]
