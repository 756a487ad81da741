"""The modal fit of a response window (fcs_design.sim.fit), on signals whose modes are known:
what `fly` reads JSBSim's damping, frequency and time constants with. No flight here (the
flights are in tests/test_fly.py); these run in the fast subset and in the `fit` mutation part."""

import math

import numpy as np
import pytest

from fcs_design.sim.fit import FittedOscillation, fit_modes


def _two_modes(t):
    return np.exp(-0.8 * t) * np.cos(3.1 * t) + 0.5 * np.exp(-4.0 * t) + 0.02 - 0.003 * t


def test_a_window_starting_late_is_fitted_from_its_own_start():
    """The window is shifted to t = 0: the same signal sampled at 10..15 s gives the same roots."""
    t = np.linspace(0.0, 5.0, 2001)
    early = fit_modes(t, _two_modes(t), [(-0.5, 2.8)], real=[-3.0], polynomial_degree=1)
    late = fit_modes(t + 10.0, _two_modes(t), [(-0.5, 2.8)], real=[-3.0], polynomial_degree=1)
    for fit in (early, late):
        assert fit.success
        assert fit.oscillatory[0].real_1ps == pytest.approx(-0.8, rel=1e-6)
        assert fit.oscillatory[0].imag_radps == pytest.approx(3.1, rel=1e-6)
        assert fit.real == pytest.approx((-4.0,), rel=1e-6)
        assert fit.rms_residual < 1e-8


def test_the_polynomial_takes_a_slow_drift_of_the_degree_asked():
    t = np.linspace(0.0, 6.0, 1201)
    quadratic = np.exp(-0.6 * t) * np.sin(2.0 * t) + 0.05 * t ** 2
    fit = fit_modes(t, quadratic, [(-0.4, 1.8)], polynomial_degree=2)
    assert (fit.oscillatory[0].real_1ps, fit.oscillatory[0].imag_radps) == pytest.approx((-0.6, 2.0), rel=1e-6)
    assert fit.rms_residual < 1e-8
    # a linear polynomial cannot hold t^2: the residual says so
    assert fit_modes(t, quadratic, [(-0.4, 1.8)], polynomial_degree=1).rms_residual > 1e-4
    # no polynomial at all (-1): a pure mode is fitted, a constant offset is not
    pure = np.exp(-0.6 * t) * np.sin(2.0 * t)
    alone = fit_modes(t, pure, [(-0.4, 1.8)], polynomial_degree=-1)
    assert alone.oscillatory[0].damping_ratio == pytest.approx(0.6 / math.hypot(0.6, 2.0), rel=1e-6)
    assert alone.rms_residual < 1e-8
    assert fit_modes(t, pure + 0.3, [(-0.4, 1.8)], polynomial_degree=-1).rms_residual > 1e-3


def test_the_residual_is_relative_to_the_signals_rms():
    """A known misfit: a constant the fit has no term for (degree -1), the signal scaled by 1e6
    and by 1e-6: the relative residual and the roots do not move."""
    t = np.linspace(0.0, 4.0, 801)
    y = np.exp(-1.0 * t) * np.cos(4.0 * t) + 0.1
    fits = [fit_modes(t, k * y, [(-0.8, 3.5)], polynomial_degree=-1) for k in (1.0, 1e6, 1e-6)]
    for fit in fits[1:]:
        assert fit.rms_residual == pytest.approx(fits[0].rms_residual, rel=1e-6)
        assert fit.oscillatory[0].real_1ps == pytest.approx(fits[0].oscillatory[0].real_1ps, rel=1e-6)
    # the residual of the best fit without the constant, by hand: the same least squares on the
    # fitted roots, relative to the RMS of y
    s, w = fits[0].oscillatory[0].real_1ps, fits[0].oscillatory[0].imag_radps
    basis = np.column_stack([np.exp(s * t) * np.cos(w * t), np.exp(s * t) * np.sin(w * t)])
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    by_hand = np.sqrt(np.mean((basis @ coef - y) ** 2)) / np.sqrt(np.mean(y ** 2))
    assert fits[0].rms_residual == pytest.approx(by_hand, rel=1e-6) and fits[0].rms_residual > 1e-3
    # an all-zero signal is fitted without dividing by zero
    zero = fit_modes(t, np.zeros_like(t), [(-0.8, 3.5)], polynomial_degree=0)
    assert zero.rms_residual == 0.0


def test_two_pairs_and_two_real_roots_each_found():
    t = np.linspace(0.0, 8.0, 3201)
    y = (np.exp(-0.3 * t) * np.cos(1.2 * t) + 0.7 * np.exp(-2.0 * t) * np.sin(6.0 * t)
         + 0.4 * np.exp(-1.5 * t) - 0.2 * np.exp(-5.0 * t))
    fit = fit_modes(t, y, [(-0.25, 1.1), (-1.8, 5.8)], real=[-1.4, -4.6], polynomial_degree=-1)
    got = sorted((p.real_1ps, p.imag_radps) for p in fit.oscillatory)
    assert got[0] == pytest.approx((-2.0, 6.0), rel=1e-6) and got[1] == pytest.approx((-0.3, 1.2), rel=1e-6)
    assert sorted(fit.real) == pytest.approx([-5.0, -1.5], rel=1e-6)
    assert all(isinstance(p, FittedOscillation) for p in fit.oscillatory)
    assert all(isinstance(v, float) for v in fit.real) and isinstance(fit.rms_residual, float)


def test_decaying_roots_stay_decaying_from_a_start_on_the_bound():
    """A growing signal fitted with its pair and its real root held decaying (σ ≤ 0, λ ≤ 0), both
    started at 0: they end on the bound, not growing; left free they grow as the signal does."""
    t = np.linspace(0.0, 3.0, 601)
    y = np.exp(0.4 * t) * np.cos(2.0 * t) + np.exp(0.3 * t)
    held = fit_modes(t, y, [(0.0, 2.0)], real=[0.0], polynomial_degree=-1,
                     decaying_oscillatory=[0], decaying_real=[0])
    assert held.oscillatory[0].real_1ps <= 0.0 and held.real[0] <= 0.0
    assert held.rms_residual > 1e-3
    free = fit_modes(t, y, [(0.1, 2.0)], real=[0.1], polynomial_degree=-1)
    assert free.oscillatory[0].real_1ps == pytest.approx(0.4, rel=1e-6) and free.real[0] == pytest.approx(0.3, rel=1e-6)
    # only the indices named are held: the second pair, the second root
    two = fit_modes(t, y + np.exp(-1.0 * t) * np.sin(5.0 * t) + np.exp(-2.0 * t), [(0.1, 2.0), (-0.5, 4.5)],
                    real=[0.1, -1.0], polynomial_degree=-1, decaying_oscillatory=[1], decaying_real=[1])
    assert two.oscillatory[0].real_1ps == pytest.approx(0.4, rel=1e-5)
    assert two.oscillatory[1].real_1ps == pytest.approx(-1.0, rel=1e-5)
    assert sorted(two.real) == pytest.approx([-2.0, 0.3], rel=1e-5)


def test_a_pair_stays_a_pair():
    """ω is kept above 1e-3 rad/s: a pair guessed at ω = 0 on a non-oscillating signal cannot
    fold into two real roots or a negative frequency."""
    t = np.linspace(0.0, 4.0, 801)
    fit = fit_modes(t, np.exp(-1.0 * t), [(-1.0, 0.5)], polynomial_degree=-1)
    assert fit.oscillatory[0].imag_radps >= 1e-3


def test_damping_and_frequency_of_a_fitted_pair():
    pair = FittedOscillation(-0.6, 0.8)
    assert pair.natural_frequency_radps == pytest.approx(1.0, rel=1e-15)
    assert pair.damping_ratio == pytest.approx(0.6, rel=1e-15)
    assert FittedOscillation(0.3, 0.4).damping_ratio == pytest.approx(-0.6, rel=1e-15)


def test_the_polynomial_is_linear_unless_asked():
    t = np.linspace(0.0, 6.0, 1201)
    pure = np.exp(-0.6 * t) * np.sin(2.0 * t)
    assert fit_modes(t, pure + 0.05 - 0.01 * t, [(-0.4, 1.8)]).rms_residual < 1e-8       # a line: absorbed
    assert fit_modes(t, pure + 0.05 * t ** 2, [(-0.4, 1.8)]).rms_residual > 1e-4          # a parabola: not


def test_a_start_beyond_a_decaying_bound_is_moved_inside_it():
    """A pair held decaying but guessed growing (σ = +0.1) starts just inside its bound and
    finds the decaying root."""
    t = np.linspace(0.0, 4.0, 801)
    y = np.exp(-0.5 * t) * np.cos(3.0 * t)
    fit = fit_modes(t, y, [(0.1, 2.8)], real=[0.2], polynomial_degree=-1, decaying_oscillatory=[0], decaying_real=[0])
    assert fit.success and fit.oscillatory[0].real_1ps == pytest.approx(-0.5, rel=1e-6)
    assert fit.real[0] <= 0.0


def _column_stack_fit(t, y, oscillatory, real, degree, decaying_real=()):
    """fit_modes as first written: the basis made by np.column_stack at every residual."""
    from scipy.optimize import least_squares

    t = np.asarray(t, dtype=float) - float(t[0])
    yn = y / (float(np.sqrt(np.mean(y ** 2))) or 1.0)
    n_osc, n_real = len(oscillatory), len(real)

    def residual(theta):
        columns = []
        for k in range(n_osc):
            decay = np.exp(theta[2 * k] * t)
            columns += [decay * np.cos(theta[2 * k + 1] * t), decay * np.sin(theta[2 * k + 1] * t)]
        columns += [np.exp(theta[2 * n_osc + j] * t) for j in range(n_real)] + [t ** i for i in range(degree + 1)]
        basis = np.column_stack(columns)
        coef, *_ = np.linalg.lstsq(basis, yn, rcond=None)
        return basis @ coef - yn

    theta0 = [v for pair in oscillatory for v in pair] + list(real)
    upper = [np.inf] * len(theta0)
    for j in decaying_real:
        upper[2 * n_osc + j] = 0.0
    lower = [-np.inf if i >= 2 * n_osc or i % 2 == 0 else 1e-3 for i in range(len(theta0))]
    theta0 = [min(v, hi - 1e-9) if np.isfinite(hi) else v for v, hi in zip(theta0, upper)]
    result = least_squares(residual, theta0, bounds=(lower, upper), x_scale="jac", xtol=1e-12, ftol=1e-12,
                           gtol=1e-12, max_nfev=2000)
    return list(result.x), float(np.sqrt(np.mean(residual(result.x) ** 2)))


def test_the_basis_filled_in_place_gives_the_column_stacks_fit_bit_for_bit():
    """fit_modes fills its basis in place (speed); the fit is the same, to the last bit, as with a
    basis built afresh by np.column_stack, on a noisy two-pair, two-real-root, quadratic window."""
    rng = np.random.default_rng(7)
    t = np.linspace(3.0, 9.0, 1201)
    s = t - 3.0
    y = (np.exp(-0.4 * s) * np.sin(2.2 * s + 0.4) + 0.3 * np.exp(-1.5 * s) * np.cos(6.0 * s)
         + 0.2 * np.exp(-0.7 * s) - 0.1 * np.exp(-9.0 * s) + 0.01 * s ** 2 + 1e-4 * rng.standard_normal(s.size))
    guesses = dict(oscillatory=[(-0.3, 2.0), (-1.2, 5.5)], real=[-0.5, -7.0])
    fit = fit_modes(t, y, guesses["oscillatory"], real=guesses["real"], polynomial_degree=2, decaying_real=[1])
    theta, rms = _column_stack_fit(t, y, guesses["oscillatory"], guesses["real"], 2, decaying_real=[1])
    assert [v for o in fit.oscillatory for v in (o.real_1ps, o.imag_radps)] + list(fit.real) == theta
    assert fit.rms_residual == rms
