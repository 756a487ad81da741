"""design/lmi.py on problems whose answers are known by hand.

A scalar plant x' = a x + u asked for Re s < -α: with P ⪰ 1 and the least ||Y||, the LMI's
optimum is P = 1, K = -(a + α) - strictness/2 (the decay inequality 2(a + K) + 2α ≤ -strictness
at its bound); a gain bound below |K| is infeasible. A lightly damped oscillator asked for a
damping cone only reaches it through the cone's inequality. Each region verdict is numpy's
eigenvalues read as decay -Re s and damping -Re s / |s|.
"""

from types import SimpleNamespace

import numpy as np
import pytest

from fcs_design.design.lmi import design_pole_region, region_poles

SCALAR = (np.array([[1.0]]), np.array([[1.0]]))
# x'' + 0.1 x' + 25 x = u: poles -0.05 ± 5j (ζ = 0.01)
OSCILLATOR = (np.array([[0.0, 1.0], [-25.0, -0.1]]), np.array([[0.0], [1.0]]))


def _decay_damping(poles):
    poles = np.asarray(poles)
    return float(np.min(-poles.real)), float(np.min(-poles.real / np.abs(poles)))


def test_the_scalar_optimum_is_the_decay_inequality_at_its_bound():
    d = design_pole_region([SCALAR], decay_rate_radps=2.0)
    assert d.feasible and d.all_in_region and d.K.shape == (1, 1)
    assert d.K[0, 0] == pytest.approx(-3.0005, abs=2e-5)
    assert d.gain_norm == pytest.approx(3.0005, abs=2e-5)
    assert d.decay_rate_min_radps == 2.0 and d.damping_ratio_min == 0.0 and d.solver == "CLARABEL"
    assert d.status in ("optimal", "optimal_inaccurate")
    # a looser strictness: the same bound, moved by half of it
    assert design_pole_region([SCALAR], decay_rate_radps=2.0, strictness=0.1).K[0, 0] == pytest.approx(-3.05, abs=2e-5)


def test_a_gain_bound_below_the_least_gain_is_infeasible_above_it_feasible():
    # the least |K| is 3.0005: ||Y|| <= 2.9 cannot, 3.1 can (t <= 9.61 against 9.003)
    low = design_pole_region([SCALAR], decay_rate_radps=2.0, gain_bound=2.9)
    assert low.feasible is False and low.status.startswith("infeasible") and low.K is None and low.gain_norm is None
    assert low.vertices == () and low.solver == "CLARABEL"
    assert low.decay_rate_min_radps == 2.0 and low.damping_ratio_min == 0.0
    high = design_pole_region([SCALAR], decay_rate_radps=2.0, gain_bound=3.1)
    assert high.feasible is True and high.all_in_region and abs(high.K[0, 0]) <= 3.1


def test_the_default_region_is_the_open_left_half_plane():
    d = design_pole_region([SCALAR])
    assert d.decay_rate_min_radps == 0.0 and d.K[0, 0] == pytest.approx(-1.0005, abs=2e-5)
    slow, = region_poles([(np.array([[-0.5]]), np.array([[1.0]]))], np.zeros((1, 1)))
    assert slow.in_region and slow.decay_rate_radps == pytest.approx(0.5)


def test_the_damping_cone_is_imposed_where_the_decay_alone_leaves_the_oscillator_light():
    alone = design_pole_region([OSCILLATOR], decay_rate_radps=0.5)
    assert _decay_damping(alone.vertices[0].poles)[1] < 0.3          # the decay moves the real part only
    d = design_pole_region([OSCILLATOR], decay_rate_radps=0.5, damping_ratio_min=0.6)
    assert d.feasible and d.all_in_region and d.damping_ratio_min == 0.6
    poles = np.linalg.eigvals(OSCILLATOR[0] + OSCILLATOR[1] @ d.K)
    decay, damping = _decay_damping(poles)
    assert decay > 0.5 and damping >= 0.6 - 1e-9
    assert d.vertices == region_poles([OSCILLATOR], d.K, 0.5, 0.6)


def test_a_two_input_plant_gets_a_two_row_gain_with_its_spectral_norm():
    A = np.array([[0.5, 1.0, 0.0], [0.0, 0.2, 1.0], [0.3, 0.0, -0.1]])
    B = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    d = design_pole_region([SimpleNamespace(A=A, B=B)], decay_rate_radps=0.5, damping_ratio_min=0.4)
    assert d.feasible and d.all_in_region and d.K.shape == (2, 3)
    assert d.gain_norm == pytest.approx(np.linalg.svd(d.K, compute_uv=False)[0], rel=1e-12)
    assert d.gain_norm < np.linalg.norm(d.K)                            # not the Frobenius norm
    decay, damping = _decay_damping(np.linalg.eigvals(A + B @ d.K))
    assert decay > 0.5 and damping >= 0.4 - 1e-9
    # B given as nested lists, the vertex as an (A, B) pair: the same plant
    again = design_pole_region([(A.tolist(), B.tolist())], decay_rate_radps=0.5, damping_ratio_min=0.4)
    np.testing.assert_allclose(again.K, d.K, rtol=1e-6, atol=1e-9)


def test_another_solver_takes_its_own_defaults():
    d = design_pole_region([SCALAR], decay_rate_radps=2.0, solver="SCS")
    assert d.solver == "SCS" and d.feasible and d.all_in_region
    assert d.K[0, 0] == pytest.approx(-3.0005, abs=1e-3)
    # a solver not installed: said in the status, nothing designed
    missing = design_pole_region([SCALAR], decay_rate_radps=2.0, solver="MOSEK")
    assert missing.feasible is False and missing.status.startswith("solver_error: ") and missing.K is None
    assert missing.solver == "MOSEK"


def test_region_poles_reads_decay_and_damping_off_the_eigenvalues():
    A, B = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])
    # s² + 6 s + 25: -3 ± 4j, |s| = 5, ζ = 0.6 exactly: on the cone's boundary, inside
    v, = region_poles([(A, B)], [[-25.0, -6.0]], 1.0, 0.6)
    assert v.in_region and v.decay_rate_radps == pytest.approx(3.0) and v.damping_ratio == pytest.approx(0.6)
    np.testing.assert_allclose(sorted(v.poles, key=lambda p: p.imag), [-3 - 4j, -3 + 4j], atol=1e-12)
    assert all(isinstance(p, complex) for p in v.poles)
    # s² + 2 s + 101: -1 ± 10j: decay enough, damping 0.0995 is not
    v, = region_poles([(A, B)], [[-101.0, -2.0]], 0.5, 0.5)
    assert not v.in_region and v.decay_rate_radps == pytest.approx(1.0)
    assert v.damping_ratio == pytest.approx(1.0 / np.sqrt(101.0))
    # slow poles (|s| < 1): s² + 0.6 s + 0.25, -0.3 ± 0.4j, ζ = 0.6
    v, = region_poles([(A, B)], [[-0.25, -0.6]], 0.1, 0.5)
    assert v.in_region and v.damping_ratio == pytest.approx(0.6)
    # decay below the bound, damping fine (two real poles -0.3 and -3): out
    v, = region_poles([(A, B)], [[-0.9, -3.3]], 0.5, 0.0)
    assert not v.in_region and v.decay_rate_radps == pytest.approx(0.3) and v.damping_ratio == pytest.approx(1.0)


def test_bad_plants_are_refused_naming_what_is_wrong():
    with pytest.raises(ValueError, match="at least one vertex plant"):
        design_pole_region([])
    with pytest.raises(ValueError, match="square A"):
        region_poles([(np.ones((2, 3)), np.ones((2, 1)))], np.zeros((1, 3)))


def test_two_decoupled_scalar_plants_need_the_larger_ones_least_gain():
    """x1' = x1 + u1, x2' = 2 x2 + u2 asked for Re s < -1: the second needs |k2| = 3.0005 (the
    scalar bound), the first less: the least ||Y||₂ = ||K||₂ (P = I) is 3.0005."""
    d = design_pole_region([(np.diag([1.0, 2.0]), np.eye(2))], decay_rate_radps=1.0)
    assert d.feasible and d.all_in_region
    assert d.gain_norm == pytest.approx(3.0005, abs=1e-4)


def test_each_vertex_is_judged_against_the_region_asked_for():
    """A slow decay bound (0.05 1/s) with a wide cone (ζ ≥ 0.5): the oscillator's design decays at
    about 0.33 1/s, inside this region (and not inside one asking 0.5 1/s)."""
    d = design_pole_region([OSCILLATOR], decay_rate_radps=0.05, damping_ratio_min=0.5)
    v, = d.vertices
    assert d.all_in_region and 0.05 < v.decay_rate_radps < 0.5 and v.damping_ratio >= 0.5 - 1e-9
    assert not region_poles([OSCILLATOR], d.K, 0.5, 0.5)[0].in_region
