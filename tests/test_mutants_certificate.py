"""design/certificate.py: the LMI certificate and the structured damper on the same vertex plants.

No solve: seed_fighter_full at C1 with fixed gains that keep half the vertices' poles in the
region (K_q = -0.08 leaves two of the four longitudinal vertices, K_r = 0.05 two of the eight
lateral ones). The structured count is recounted here from the eigenvalues of each vertex's
closed loop (laws.closed_loop's matrix with the gains), the region from the Level 1 bounds
of MIL-F-8785C the certificate says it takes (phugoid and short-period damping, Dutch roll
damping), and the LMI's K is checked on every vertex by numpy.
"""

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from fcs_design.design.certificate import DECAY_RATE_RADPS, certificates
from fcs_design.design.config import RobustConfig
from fcs_design.io.problem import load_problem
from fcs_design.laws.closed_loop import build
from fcs_design.plant.perturbation import PerturbationSpec, perturbed_models
from fcs_design.qualities.flying_qualities import level_bounds

from conftest import ROOT

GAINS = {"K_q": -0.08, "K_p": 0.6, "K_r": 0.05}
LONGITUDINAL, LATERAL = ("Cm_q", "Cm_alpha"), ("Cn_r", "Cn_beta", "Cl_p")
ROBUST = RobustConfig(perturbation=0.3, derivatives=LONGITUDINAL[:1] + LATERAL + LONGITUDINAL[1:])


@pytest.fixture(scope="module")
def certified():
    full = load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    one = dataclasses.replace(full, conditions=full.conditions[:1])
    return one, certificates(one, [SimpleNamespace(name="C1", gains=GAINS)], ROBUST, one.loop)


@pytest.fixture(scope="module")
def resolved(certified):
    """The LMI solved again here on each axis's augmented vertex plants (the loop's own states)."""
    from fcs_design.design.lmi import design_pole_region

    problem, certs = certified
    out = []
    for c, axis, derivatives in zip(certs, ("longitudinal", "lateral"), (LONGITUDINAL, LATERAL)):
        loops = _vertex_loops(problem, derivatives, axis)
        out.append((loops, design_pole_region([(loop.A, loop.input_matrix()) for loop in loops],
                                              c.decay_rate_min_radps, c.damping_ratio_min)))
    return out


def _vertex_loops(problem, derivatives, axis):
    loops = []
    for _, lon, lat in perturbed_models(problem, problem.conditions[0], PerturbationSpec(derivatives, 0.3, 64, 1, 0)):
        loops.append(build(lon if axis == "longitudinal" else lat, tuple(GAINS), problem.loop))
    return loops


def _in_region(A, decay, zeta_min):
    poles = np.linalg.eigvals(A)
    return bool(np.all(-poles.real > decay) and np.all(-poles.real / np.abs(poles) >= zeta_min - 1e-12))


def test_one_certificate_per_axis_on_its_own_derivatives_vertices(certified):
    _, certs = certified
    assert [(c.condition, c.axis, c.vertices) for c in certs] == [("C1", "longitudinal", 4), ("C1", "lateral", 8)]


def test_the_region_is_strict_stability_and_the_level1_damping_of_the_axis(certified):
    problem, certs = certified
    b = level_bounds(problem.flying_qualities, 1)
    lon, lat = certs
    assert DECAY_RATE_RADPS == 0.001 and lon.decay_rate_min_radps == lat.decay_rate_min_radps == 0.001
    assert lon.damping_ratio_min == min(b.short_period_damping_min, b.phugoid_damping_min) == 0.04
    assert lat.damping_ratio_min == b.dutch_roll_damping_min == 0.19


@pytest.mark.parametrize("k, axis, derivatives", [(0, "longitudinal", LONGITUDINAL), (1, "lateral", LATERAL)])
def test_the_structured_count_is_the_vertices_whose_closed_loop_is_in_the_region(certified, k, axis, derivatives):
    problem, certs = certified
    c = certs[k]
    loops = _vertex_loops(problem, derivatives, axis)
    inside = [_in_region(loop.matrix(GAINS), c.decay_rate_min_radps, c.damping_ratio_min) for loop in loops]
    assert c.structured_in_region == sum(inside) and 0 < sum(inside) < len(loops)


@pytest.mark.parametrize("k", [0, 1])
def test_a_feasible_certificate_is_a_state_feedback_placing_every_augmented_vertex_in_the_region(certified, resolved, k):
    """Re-solved on the augmented plants (airframe, actuators, washout: the loop's own states),
    the LMI's feedback puts every vertex in the region; the certificate says so and gives its norm."""
    _, certs = certified
    c = certs[k]
    loops, lmi = resolved[k]
    assert all(loop.A.shape[0] > 4 for loop in loops)               # actuators (and the washout) included
    assert c.feasible and c.lmi_all_in_region and c.status == lmi.status
    assert c.gain_norm == pytest.approx(lmi.gain_norm, rel=1e-6, abs=1e-9)
    for loop in loops:
        assert _in_region(loop.A + loop.input_matrix() @ lmi.K, c.decay_rate_min_radps, c.damping_ratio_min)


def test_an_axis_without_perturbed_derivatives_has_no_certificate(certified):
    problem, _ = certified
    only = dataclasses.replace(ROBUST, derivatives=LATERAL[:1])
    certs = certificates(problem, [SimpleNamespace(name="C1", gains=GAINS)], only, problem.loop)
    assert [(c.axis, c.vertices) for c in certs] == [("lateral", 2)]


def test_at_most_max_conditions_are_certified_in_the_problems_order(certified, monkeypatch):
    import fcs_design.design.certificate as certificate

    problem, _ = certified
    full = load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    only = dataclasses.replace(ROBUST, derivatives=LONGITUDINAL[:1])
    checks = [SimpleNamespace(name=c.name, gains=GAINS) for c in reversed(full.conditions)]
    monkeypatch.setattr(certificate, "MAX_CONDITIONS", 2)
    certs = certificates(full, checks, only, full.loop)
    assert [(c.condition, c.axis, c.vertices) for c in certs] == [("C1", "longitudinal", 2), ("C2", "longitudinal", 2)]
