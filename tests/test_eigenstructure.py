"""Eigenstructure assignment: the achievable eigenvectors by hand, exact full-state assignment, solve."""

import numpy as np
import pytest

import fcs_design as fd
from fcs_design.design import eigenstructure as es

from conftest import SEED_PROBLEM

# the double integrator x1' = x2, x2' = u
A = np.array([[0.0, 1.0], [0.0, 0.0]])
B = np.array([[0.0], [1.0]])


def test_the_achievable_eigenvectors_are_the_projections_worked_by_hand():
    # lambda = -2: N = (lambda I - A)^-1 B = [1/lambda², 1/lambda] = [0.25, -0.5]
    # desired [1, x] (x1 specified): z = 1/0.25 = 4, v = [1, -2], w = 4
    v, w = es.achievable(A, B, -2.0, np.array([1.0, 0.0]), np.array([True, False]))
    np.testing.assert_allclose(v, [1.0, -2.0], atol=1e-14)
    np.testing.assert_allclose(w, [4.0], atol=1e-14)
    # desired [1, 1], both specified: z minimises |0.25 z - 1|² + |-0.5 z - 1|², z = -0.25/0.3125 = -0.8
    v, w = es.achievable(A, B, -2.0, np.array([1.0, 1.0]), np.array([True, True]))
    np.testing.assert_allclose(w, [-0.8], atol=1e-14)
    np.testing.assert_allclose(v, [-0.2, 0.4], atol=1e-14)
    # lambda = -3, desired [x, 1]: N = [1/9, -1/3], z = -3, v = [-1/3, 1]
    v3, w3 = es.achievable(A, B, -3.0, np.array([0.0, 1.0]), np.array([False, True]))
    np.testing.assert_allclose(v3, [-1.0 / 3.0, 1.0], atol=1e-14)
    # full state: K V = W, V = [[1, -1/3], [-2, 1]], W = [4, -3]: K = W V^-1 = [-6, -5]
    v2, w2 = es.achievable(A, B, -2.0, np.array([1.0, 0.0]), np.array([True, False]))
    structure = [(0, np.eye(2)[0]), (0, np.eye(2)[1])]
    k, residual = es.assign(structure, [v2, v3], [w2, w3], 1)
    np.testing.assert_allclose(k, [-6.0, -5.0], atol=1e-12)
    assert residual < 1e-12


def test_full_state_assignment_places_every_eigenvalue_exactly_with_its_achievable_vector():
    rng = np.random.default_rng(7)
    n, m = 5, 2
    a, b = rng.normal(size=(n, n)), rng.normal(size=(n, m))
    wanted = [complex(-1.0, 2.0), complex(-1.0, -2.0), -3.0, -0.5, -6.0]
    vectors, inputs = [], []
    for i, lam in enumerate(wanted):
        desired = np.zeros(n, dtype=complex)
        desired[i] = 1.0
        mask = np.zeros(n, dtype=bool)
        mask[[i, (i + 1) % n]] = True
        v, w = es.achievable(a, b, lam, desired, mask)
        vectors.append(v)
        inputs.append(w)
    pairs = [(v, w) for lam, v, w in zip(wanted, vectors, inputs) if not (isinstance(lam, complex) and lam.imag < 0)]
    structure = [(s, np.eye(n)[i]) for s in range(m) for i in range(n)]
    k, residual = es.assign(structure, [p[0] for p in pairs], [p[1] for p in pairs], m)
    F = np.zeros((m, n))
    for value, (s, row) in zip(k, structure):
        F[s] += value * row
    got = np.linalg.eigvals(a + b @ F)
    for lam in wanted:
        assert np.min(np.abs(got - lam)) < 1e-8
    # the closed loop's eigenvectors are the achievable ones (up to scale)
    eig, vec = np.linalg.eig(a + b @ F)
    for lam, v in zip(wanted, vectors):
        j = int(np.argmin(np.abs(eig - lam)))
        if np.iscomplexobj(lam) and lam.imag < 0:
            continue
        scale = np.vdot(vec[:, j], v) / np.vdot(vec[:, j], vec[:, j])
        np.testing.assert_allclose(scale * vec[:, j], v, atol=1e-8 * np.linalg.norm(v))


def test_the_desired_eigenvalues_lie_inside_the_level1_targets():
    from fcs_design.design.targets import design_targets
    from fcs_design.qualities.flying_qualities import FlyingQualitiesSpec, level_bounds

    t = design_targets(level_bounds(FlyingQualitiesSpec("IV", "A")), 0.10)
    lon = es.desired_modes("longitudinal", t, None, n_alpha=20.0)
    sp = lon["short_period"]
    zeta, omega = -sp.real / abs(sp), abs(sp)
    assert t.short_period_damping[0] <= zeta <= t.short_period_damping[1]
    assert t.cap[0] <= omega ** 2 / 20.0 <= t.cap[1]
    lat = es.desired_modes("lateral", t, None)
    assert abs(lat["dutch_roll"]) == pytest.approx(max(2.0, t.dutch_roll_frequency_min_radps))
    dr = lat["dutch_roll"]
    assert -dr.real / abs(dr) >= t.dutch_roll_damping_min and -dr.real >= t.dutch_roll_zeta_omega_min_radps
    assert -1.0 / lat["roll_subsidence"].real <= t.roll_time_constant_max_s


def test_solve_with_eigenstructure_reports_desired_and_achievable_vectors():
    design = fd.solve(fd.load_problem(SEED_PROBLEM), designer="eigenstructure")
    d = design.outcome.design
    assert d.designer == "eigenstructure"
    assert design.all_level1 == all(c.level1 for c in design.outcome.checks)
    for rec in d.report["conditions"]:
        lat = rec["lateral"]
        assert lat["assigned"][0] == "dutch_roll" and "roll_subsidence" in lat["assigned"]
        for mode in lat["modes"].values():
            assert 0.0 <= mode["distance"] <= 1.0 + 1e-12
            assert set(mode["desired_vector"]) <= {"beta", "p", "phi", "r"}
        assert rec["longitudinal"]["assigned"] == ["short_period"]
    # the gains are finite and modest: no round-off gain on an undetermined law
    assert all(abs(v) < 5.0 for g in design.gains.values() for v in g.values())
    if not design.all_level1:
        assert any("is Level" in line for line in design.outcome.diagnosis)
