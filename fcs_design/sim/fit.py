"""Damping, frequency and time constants identified from simulated responses.

A free (or step) response of a linear system is a sum of modes. On a window of
one signal we fit

    y(t) = Σ_k e^{σ_k t} (a_k cos ω_k t + b_k sin ω_k t) + Σ_j c_j e^{λ_j t} + Σ_i d_i t^i

by variable projection: for given eigenvalues (σ_k ± iω_k, λ_j) the amplitudes
are a linear least-squares solution, and the eigenvalues are found by
:func:`scipy.optimize.least_squares` on the remaining residual. The polynomial
terms absorb modes much slower than the window (the phugoid, the spiral).

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0.0, 6.0, 601)
>>> y = np.exp(-0.9 * t) * np.sin(3.0 * t + 0.3) + 0.01 * t
>>> fit = fit_modes(t, y, oscillatory=[(-0.5, 2.5)], polynomial_degree=1)
>>> round(fit.oscillatory[0].damping_ratio, 6), round(fit.oscillatory[0].natural_frequency_radps, 6)
(0.287348, 3.132092)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["FittedOscillation", "ModalFit", "fit_modes"]


@dataclass(frozen=True)
class FittedOscillation:
    """A fitted complex pair σ ± iω."""

    real_1ps: float
    imag_radps: float

    @property
    def natural_frequency_radps(self):
        return math.hypot(self.real_1ps, self.imag_radps)

    @property
    def damping_ratio(self):
        return -self.real_1ps / self.natural_frequency_radps


@dataclass(frozen=True)
class ModalFit:
    """Result of :func:`fit_modes`: the fitted modes and how well they fit.

    ``rms_residual`` is relative to the RMS of the signal on the window.
    """

    oscillatory: tuple     # FittedOscillation
    real: tuple            # fitted real eigenvalues [1/s]
    rms_residual: float
    success: bool


def fit_modes(t, y, oscillatory=(), real=(), polynomial_degree=1, decaying_oscillatory=(), decaying_real=()):
    """Fit modes to one response window.

    Parameters
    ----------
    t, y : array_like
        Time [s] (the window; it is shifted to start at 0) and signal.
    oscillatory : sequence of (σ, ω)
        Initial guesses of the complex pairs [1/s, rad/s].
    real : sequence of float
        Initial guesses of real eigenvalues [1/s].
    polynomial_degree : int
        Degree of the polynomial for slow modes (-1 for none).
    decaying_oscillatory, decaying_real : sequence of int
        Indices of the pairs / real eigenvalues kept decaying (σ ≤ 0, λ ≤ 0): roots known
        to be stable, such as an actuator's, which a free fit could otherwise send to
        growing exponentials that overflow.

    Returns
    -------
    ModalFit
    """
    from scipy.optimize import least_squares

    t = np.asarray(t, dtype=float) - float(t[0])
    y = np.asarray(y, dtype=float)
    scale = float(np.sqrt(np.mean(y ** 2))) or 1.0
    yn = y / scale
    n_osc, n_real = len(oscillatory), len(real)
    theta0 = [v for pair in oscillatory for v in pair] + list(real)

    # the basis [e^{σt}cos ωt, e^{σt}sin ωt per pair, e^{λt} per real root, t^i], filled in place:
    # the polynomial's columns once, the modes' at each θ (least_squares calls this len(θ) + 1
    # times per step through its difference Jacobian), without a column_stack and temporaries
    # per call; the same operations on contiguous arrays as a column_stack of them, so the same
    # bits (tests/test_fit.py compares with that)
    n_modes = 2 * n_osc + n_real
    basis = np.empty((t.size, n_modes + polynomial_degree + 1))
    for i in range(polynomial_degree + 1):
        basis[:, n_modes + i] = t ** i
    phase, decay = np.empty_like(t), np.empty_like(t)

    def residual(theta):
        for k in range(n_osc):
            np.exp(np.multiply(theta[2 * k], t, out=decay), out=decay)
            np.multiply(theta[2 * k + 1], t, out=phase)
            np.multiply(decay, np.cos(phase), out=basis[:, 2 * k])
            np.multiply(decay, np.sin(phase), out=basis[:, 2 * k + 1])
        for j in range(n_real):
            # exp on a contiguous buffer, then copied: numpy's ufunc loops may take another path
            # (other last bits) for a strided output
            basis[:, 2 * n_osc + j] = np.exp(np.multiply(theta[2 * n_osc + j], t, out=phase), out=phase)
        coef, *_ = np.linalg.lstsq(basis, yn, rcond=None)
        return basis @ coef - yn

    lower = [-np.inf] * len(theta0)
    upper = [np.inf] * len(theta0)
    for k in range(n_osc):
        lower[2 * k + 1] = 1e-3         # ω > 0 keeps the pair a pair
    for k in decaying_oscillatory:
        upper[2 * k] = 0.0
    for j in decaying_real:
        upper[2 * n_osc + j] = 0.0
    # a start on a bound is not inside the box least_squares wants
    theta0 = [min(v, hi - 1e-9) if np.isfinite(hi) else v for v, hi in zip(theta0, upper)]
    result = least_squares(residual, theta0, bounds=(lower, upper), x_scale="jac", xtol=1e-12, ftol=1e-12,
                           gtol=1e-12, max_nfev=2000)
    theta = result.x
    rms = float(np.sqrt(np.mean(residual(theta) ** 2)))
    return ModalFit(oscillatory=tuple(FittedOscillation(float(theta[2 * k]), float(theta[2 * k + 1]))
                                      for k in range(n_osc)),
                    real=tuple(float(v) for v in theta[2 * n_osc:]), rms_residual=rms,
                    success=bool(result.success))
