"""Pitch-attitude bandwidth as a smooth design constraint: the phase of θ per pilot input at ω_req.

MIL-STD-1797A 4.2.1.2's phase bandwidth ω_BW,phase is the frequency at which the phase of
θ/F_s falls through −135 deg (:mod:`fcs_design.qualities.criteria.bandwidth`). The
pilot's command enters the surface command through the same column as every feedback
law of that surface (:meth:`fcs_design.laws.closed_loop.Interconnection.matrix`,
A_cl(K) = A + Σ K_g b c_gᵀ with b the pilot's column), so by the matrix determinant lemma

    θ/δ(s; K) = c_θ adj(sI − A_cl(K)) b / χ(s; K) = N(s) / χ(s; K),

with a numerator N(s) = c_θ adj(sI − A) b that the feedback gains do not change (the
zeros of a single-input loop are invariant under its state feedback; tested) and
χ(s; K) = Σ_S Π_{g∈S} K_g d_S(s), the multi-affine characteristic polynomial of
:mod:`fcs_design.design.margin_constraints`. A command gain or a prefilter on the
pilot's side multiplies N by a number per frequency (``path_factor``).

The phase of σ N/χ at ω_req is above −135 deg (on the branch (−135, 45] deg) iff

    Im(σ N(jω) conj(χ(jω; K)) e^{j 3π/4}) ≥ 0,

σ = ±1 orienting the response as the check does (the sign of the pitch rate's real part
at 0.3 rad/s: a nose-up stick may be a negative deflection). With N and the d_S numbers
per plant, that is a short smooth inequality in the gains. The wrong branch (a phase
beyond −360 deg that wraps into the half-plane) is not excluded by it; the independent
check (the whole frequency response, :func:`~fcs_design.qualities.criteria.bandwidth.attitude_bandwidth`)
decides, and the design is re-solved with a raised ω_req where it falls short
(:func:`fcs_design.design.run._with_pitch_bandwidth`). The gain bandwidth and τ_p are
checked only.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["phase_numbers", "posed_response", "orientation", "numerator", "ROTATION", "PhaseNumbers"]

ROTATION = complex(math.cos(3.0 * math.pi / 4.0), math.sin(3.0 * math.pi / 4.0))   # e^{j 3π/4}
_ORIENT_RADPS = 0.3      # the check's search start (bandwidth._SEARCH_FROM_RADPS): the rate's sign is read there


class PhaseNumbers(dict):
    """{"d": {S: (N,) complex}, "numerator": (N,) complex, "rotated": (N,) complex, "norm": (N,)}:
    d_S(jω_req) and σ·factor·N(jω_req) of each plant on one common scale (divided by one
    positive number per plant), the rotated numerator σ·factor·N·e^{j3π/4}, and |N|."""


def numerator(loop, surface, attitude, omega_radps):
    """N(jω) = c adj(jωI − A) b of the open loop's ``attitude`` per ``surface`` command: (F,) complex."""
    w = np.atleast_1d(np.asarray(omega_radps, dtype=float))
    n = loop.A.shape[0]
    c = np.zeros(n)
    c[loop.states.index(attitude)] = 1.0
    b = np.asarray(loop.command[surface], dtype=float)
    out = []
    for x in w:
        M = 1j * x * np.eye(n) - loop.A
        out.append(np.linalg.det(M) * (c @ np.linalg.solve(M, b.astype(complex))))
    return np.array(out)


def orientation(loop, gains, surface, rate):
    """σ = ±1: the sign of Re(rate/surface) at 0.3 rad/s of the loop closed with ``gains`` (as the check orients)."""
    from fcs_design.qualities.pilot_paths import frequency_response

    c = np.zeros(len(loop.states))
    c[loop.states.index(rate)] = 1.0
    g = frequency_response(loop.matrix(gains), loop.command[surface], c, 0.0, np.array([_ORIENT_RADPS]))[0]
    return -1.0 if g.real < 0 else 1.0


def phase_numbers(loops, gains, scales, surface, attitude, omega_radps, sign, path_factor=None):
    """:class:`PhaseNumbers` of N plants' loops (one axis) at ω_req (N,) [rad/s].

    ``sign`` (N,) is σ; ``path_factor`` (N,) complex the pilot-side factor (command gain,
    prefilter) at ω_req, default 1. The d_S are those of
    :func:`~fcs_design.design.margin_constraints.coefficients` (divided by the largest
    |χ_T| per plant) and N is divided by the same number: N/D = G₀ · d_∅, G₀ the open
    loop's response (χ_∅ = det(jωI − A)).
    """
    from fcs_design.design.margin_constraints import coefficients

    w = np.asarray(omega_radps, dtype=float).reshape(-1, 1)
    d = coefficients(loops, gains, w, scales)
    d = {S: v[:, 0] for S, v in d.items()}
    chi0 = np.array([np.prod(1j * w[k, 0] - np.linalg.eigvals(loop.A)) for k, loop in enumerate(loops)])
    N = np.array([numerator(loop, surface, attitude, w[k, 0])[0] for k, loop in enumerate(loops)]) * d[()] / chi0
    factor = np.ones(len(loops), dtype=complex) if path_factor is None else np.asarray(path_factor, dtype=complex)
    oriented = np.asarray(sign, dtype=float) * factor * N
    return PhaseNumbers(d=d, numerator=oriented, rotated=oriented * ROTATION,
                        norm=np.maximum(np.abs(oriented), 1e-300))


def posed_response(numbers, gains):
    """σ·factor·θ/δ at ω_req from the numbers, at numeric gains (gain -> (N,)): (N,) complex.

    What the designer constrains; tests hold it to the closed loop's own frequency response."""
    chi = 0.0
    for S, value in numbers["d"].items():
        chi = chi + math.prod(np.asarray(gains.get(g, 0.0), dtype=float) for g in S) * value
    return numbers["numerator"] / chi
