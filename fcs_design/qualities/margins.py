"""Loop-at-a-time stability margins, the loop broken at each actuator input.

For every loop (pitch at the elevator, roll at the aileron, yaw at the rudder) the
return ratio L(s) is taken with that loop broken at its surface command and every
other loop closed (:meth:`~fcs_design.laws.closed_loop.Interconnection.broken_loop`),
in the negative-feedback sense (the closed loop is 1/(1 + L)). The transport delay
enters as the exact e^{-jωτ}, not as the Padé approximant of the design model.

Reported per loop:

* closed-loop stability, decided here: the closed loop 1/(1 + L) has its right-half-plane
  poles counted by the eigenvalues of A − B C (no delay) or, with the exact delay, by the
  Nyquist criterion Z = P − N (P open-loop unstable poles, N the counter-clockwise
  encirclements of −1, counted at the crossings of the real axis left of −1 from ω = 0 up).
  A loop whose closed loop is unstable is never ``ok`` and its first failure line says so;
  its margins are reported as python-control gives them (they are not margins then);
* gain margin: python-control's ``stability_margins`` choice, the phase crossover (from
  :data:`MIN_FREQUENCY_RADPS`, 0.06 Hz, up) whose 1/|L| is nearest 0 dB, in dB and signed
  (−17.5 dB for L = 60/(s + 1)³, whose closed loop is unstable); None without a crossover;
* gain-increase margin: the smallest upward factor (> 1) at those crossovers [dB];
* gain-reduction margin: the largest factor below one at any phase crossover (zero
  frequency included), in dB (negative): an unstable airframe, or a conditionally stable
  loop, loses stability at that gain reduction;
* phase margin: python-control's, 180° + ∠L(jω_c) wrapped to [−180°, 180°), at the gain
  crossover from 0.06 Hz up where it is smallest in magnitude, signed as python-control
  gives it; graded by its magnitude (the phase change, lead or lag, that takes L(jω_c)
  to −1) once the closed loop is known stable;
* the delay margin: the exact ((∠L(jω_c) + 180°) mod 360°)/ω_c, the smallest over those
  crossovers (the lag a pure delay adds before L(jω_c) reaches −1);
* the balanced (skew 0) disk margin α = min 2|1 + L|/|1 − L| over the same band as the
  gain and phase margins (from 0.06 Hz up), with its disk-based gain and phase margins,
  graded against :data:`REQUIRED_DISK_MARGIN`.

MIL-F-9490D asks at least 6 dB and 45° from 0.06 Hz up (:data:`REQUIRED_GAIN_MARGIN_DB`,
:data:`REQUIRED_PHASE_MARGIN_DEG`). No disk-margin requirement was found in MIL-F-9490D,
MIL-DTL-9490E or SAE AS94900 (their texts were not available here, and their summaries
quote only the classical 6 dB / 45°); the disk margin is graded against the smallest
balanced disk that contains MIL-F-9490D's ±6 dB, α = 2 (g − 1)/(g + 1) = 0.6646 with
g = 10^(6/20) = 1.9953 (about 2/3, the value for g = 2; disk gain margin ±6 dB, disk phase
margin ±36.76° = 2 atan(α/2)), following Seiler, Packard and Gahinet,
"An introduction to disk margins", IEEE Control Systems Magazine 40(5), 2020, eq. for the
balanced disk's real-axis intercepts (and Blight, Dailey and Gangsaas, Int. J. Control 59(1),
1994, who use the disk to stand for the classical margins). The crossovers are those
python-control's ``stability_margins`` finds (tested equal to python-control's, which is not
imported here: it brings its plotting stack, 2.5 s, into every solve); the disk margin is
``control.disk_margins``'s balanced formula, minimised over frequency (tested equal to it).

How: every loop's response is evaluated on a grid of its own, 10^-3 to 10^3.5 rad/s -- a
coarse log grid (300 points) plus points packed about each lightly damped pole and zero
(on its own width |Re p|, however narrow) and, with a delay, linear points that keep the
delay's phase turn under 45° a step. Crossovers are bracketed on it and refined on the
exact response (Illinois regula falsi, to a relative 1e-14); the disk margin's minimum is
refined by golden section about every grid local minimum near the grid's and in every
interval whose chord passes closer to −1 than the grid's minimum. On the seed's full loops
at 3-1000 conditions this gives the crossovers, gain, phase and delay margins of the
4000-point grid it replaced to 4e-14 (relative) and disk margins at or below that grid's,
by at most 5.5e-4 (the 4000-point grid's own error; a 100 000-point grid agrees with the
refined value to 1e-6): ``benchmarks/bench_margins.py`` times it.

Examples
--------
>>> import numpy as np
>>> m = loop_margins(np.array([[-1.0]]), np.array([[1.0]]), np.array([[4.0]]), "pitch", "elevator")
>>> m.gain_margin_db is None, round(m.phase_margin_deg, 3), round(m.crossover_radps, 4)
(True, 104.478, 3.873)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from fcs_design.laws.registry import LAWS, LOOPS

__all__ = ["MIN_FREQUENCY_RADPS", "REQUIRED_GAIN_MARGIN_DB", "REQUIRED_PHASE_MARGIN_DEG", "REQUIRED_DISK_MARGIN",
           "LoopMargins",
           "loop_margins", "many_loop_margins", "condition_margins", "design_margins", "margins_met",
           "margin_diagnosis"]

MIN_FREQUENCY_RADPS = 2.0 * math.pi * 0.06     # MIL-F-9490D: margins apply from 0.06 Hz up
REQUIRED_GAIN_MARGIN_DB = 6.0
REQUIRED_PHASE_MARGIN_DEG = 45.0
# The balanced disk whose real-axis intercepts are MIL-F-9490D's ±6 dB: (1 ± α/2) = g^±1 (1 ∓ α/2)
# gives α = 2 (g − 1)/(g + 1): 0.6646 for g = 10^(6/20) (2/3 for g = 2; see the module text: no
# specification text found).
_REQUIRED_GAIN = 10.0 ** (REQUIRED_GAIN_MARGIN_DB / 20.0)
REQUIRED_DISK_MARGIN = 2.0 * (_REQUIRED_GAIN - 1.0) / (_REQUIRED_GAIN + 1.0)
_PADE_ORDER = 10        # delay approximant for the stability count of a loop with a pole at s = 0
# Frequency range of the margins [rad/s]: below every airframe mode, above every actuator
# of interest. Crossovers are bracketed on a per-loop grid and refined on the exact
# response; the grid is a coarse log grid plus points packed around every pole and zero
# of the loop (where the response turns fast: a lightly damped mode or notch is resolved
# on its own width |Re p|, however narrow) and, with a delay, linear points that keep the
# delay's phase turn below 45 deg a step.
_LOW_RADPS, _HIGH_RADPS = 1e-3, 10.0 ** 3.5
_BASE_POINTS = 300
_BASE_GRID = np.logspace(math.log10(_LOW_RADPS), math.log10(_HIGH_RADPS), _BASE_POINTS)
_BASE_RATIO = _BASE_GRID[1] / _BASE_GRID[0]
# offsets around a pole or zero p, in units of |Re p|, about ω = |Im p|; the lower member
# of a complex pair takes the midpoints (a pair is not placed twice on the same points)
_FEATURE_OFFSETS = np.array([-6.0, -3.0, -2.0, -1.25, -0.75, -0.4, -0.15, 0.0, 0.15, 0.4, 0.75, 1.25, 2.0, 3.0, 6.0])
_PAIRED_OFFSETS = np.append(0.5 * (_FEATURE_OFFSETS[1:] + _FEATURE_OFFSETS[:-1]), 9.0)
_FEATURE_DAMPING = 0.5    # poles and zeros with ζ below this get points of their own
_DELAY_STEP_RAD = math.pi / 4.0     # largest phase turn of e^{-jωτ} between grid points
_ROOT_STEPS = 60      # at most; about eight are needed
_ROOT_TOL = 1e-14     # relative step at which a root is converged
_GOLDEN_STEPS = 32    # the bracket shrinks 0.618^32 = 2e-7: the minimum's value to ~1e-13
_DISK_BAND = 1.1     # grid local minima within 10 % of the grid minimum are refined
_CONDITION_LIMIT = 1e8   # eigenvector condition number above which the modal expansion is not trusted
_CHUNK = 8   # loops per grid evaluation: (8, points, n) complex stays in cache


@dataclass(frozen=True)
class LoopMargins:
    """The margins of one loop at one condition (None: no crossover, an infinite margin).

    Attributes
    ----------
    loop, surface : str
    gain_margin_db : float or None
    gain_margin_frequency_radps : float or None
    gain_reduction_margin_db : float or None
        Only where the broken loop is open-loop unstable.
    phase_margin_deg : float or None
    crossover_radps : float or None
        The gain crossover of the worst phase margin.
    crossovers_radps : tuple of float
        Every gain crossover from 0.06 Hz up.
    delay_margin_s : float or None
    disk_margin : float
        Balanced disk margin α (skew 0).
    disk_gain_margin_db, disk_phase_margin_deg : float
    unstable_poles : int
        Open-loop unstable poles of the broken loop.
    failures : tuple of str
        Requirements not met (empty when the closed loop is stable with ≥ 6 dB, 45° and
        the disk margin :data:`REQUIRED_DISK_MARGIN`); an unstable closed loop's first line says so.
    disk_frequency_radps : float or None
        Where the disk margin's minimum of 2|1 + L|/|1 − L| is (from 0.06 Hz up).
    gain_increase_margin_db : float or None
        The smallest upward gain factor (> 1) at a phase crossover from 0.06 Hz up [dB].
    closed_loop_unstable_poles : int
        Poles of the closed loop 1/(1 + L) in the right half-plane.
    stability_method : str
        How they were counted: ``eigenvalues`` (of A − B C, no delay), ``nyquist`` (the
        encirclements of −1 by the exact delayed L(jω)) or ``pade`` (eigenvalues with a
        Padé approximant of the delay, where L has a pole on the jω axis).
    """

    loop: str
    surface: str
    gain_margin_db: float | None
    gain_margin_frequency_radps: float | None
    gain_reduction_margin_db: float | None
    phase_margin_deg: float | None
    crossover_radps: float | None
    crossovers_radps: tuple
    delay_margin_s: float | None
    disk_margin: float
    disk_gain_margin_db: float
    disk_phase_margin_deg: float
    unstable_poles: int
    failures: tuple = ()
    disk_frequency_radps: float | None = None
    gain_increase_margin_db: float | None = None
    closed_loop_unstable_poles: int = 0
    stability_method: str = "eigenvalues"

    @property
    def closed_loop_stable(self):
        """Whether the closed loop 1/(1 + L) has no pole in the right half-plane."""
        return self.closed_loop_unstable_poles == 0

    @property
    def ok(self):
        """Stable closed loop and every requirement met (never true of an unstable loop)."""
        return self.closed_loop_stable and not self.failures


def _db(x):
    return 20.0 * math.log10(x)


def _responder(A, B, C):
    """ω -> L(jω) of the state space (A, B, C), for arrays of frequencies.

    By the modal expansion Σ_k r_k/(jω − λ_k) when A's eigenvectors are well conditioned
    (A is decomposed once; each evaluation then costs microseconds), else by batched solves.
    """
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) < _CONDITION_LIMIT:
        modal = _Modal(lam[None], _residues(V[None], B[None], C[None]))
    else:
        modal = _Solved(A[None], B[None], C[None])
    return lambda w: modal.at(np.zeros(np.size(w), dtype=int), np.atleast_1d(np.asarray(w, dtype=float)))


def _response(A, B, C, w):
    """L(jω) of the state space (A, B, C) at the frequencies ``w``."""
    return _responder(A, B, C)(w)


def _residues(V, B, C):
    """Modal residues r_k of C (sI − A)⁻¹ B = Σ r_k/(s − λ_k), stacked: (m, n)."""
    return (C @ V)[:, 0, :] * np.linalg.solve(V, B)[:, :, 0]


class _Modal:
    """L(jω) of stacked loops by their modal expansions (without the delay)."""

    def __init__(self, lam, r):
        self.lam, self.r = lam, r

    def at(self, which, x):
        """L of loop ``which[i]`` at ω = ``x[i]``."""
        return self.bind(which)(np.arange(len(which)), x)

    def bind(self, which):
        """(i, x) -> L of loop ``which[i]`` at ω = x: the loops' modes gathered once, for the
        many evaluations of a refinement."""
        r, lam = self.r[which], self.lam[which]
        return lambda i, x: (r[i] / (1j * x[:, None] - lam[i])).sum(axis=1)

    def grid(self, W):
        """L of every loop j on its grid W[j], chunked so the (chunk, points, n) temporary stays small."""
        out = np.empty(W.shape, dtype=complex)
        for j in range(0, len(W), _CHUNK):
            s = slice(j, j + _CHUNK)
            out[s] = (self.r[s, None, :] / (1j * W[s, :, None] - self.lam[s, None, :])).sum(axis=2)
        return out


class _Solved:
    """L(jω) of stacked loops by solves of (jωI − A) x = B: loops whose eigenvectors are
    badly conditioned (a defective A), where the modal expansion loses its digits."""

    def __init__(self, A, B, C):
        self.A, self.B, self.C = A, B.astype(complex), C

    def at(self, which, x):
        n = self.A.shape[1]
        M = 1j * x[:, None, None] * np.eye(n) - self.A[which]
        return (self.C[which] @ np.linalg.solve(M, self.B[which]))[:, 0, 0]

    def bind(self, which):
        which = np.asarray(which)
        return lambda i, x: self.at(which[i], x)

    def grid(self, W):
        m, p = W.shape
        return self.at(np.repeat(np.arange(m), p), W.ravel()).reshape(m, p)


def _illinois(g, a, b, iterations=_ROOT_STEPS):
    """Roots of the continuous g between a[i] and b[i], where g changes sign, all at once.

    The Illinois variant of regula falsi: the root stays bracketed (as in bisection) and
    converges superlinearly, to a relative step of :data:`_ROOT_TOL` in about eight steps
    instead of bisection's forty. ``g(i, x)`` evaluates the brackets ``i`` at the points
    ``x``; a bracket that has converged is frozen and no longer evaluated, so each follows
    the same steps as it would alone (the same numbers batched or not).
    """
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    if a.size == 0:
        return a
    every = np.arange(a.size)
    fa, fb = g(every, a), g(every, b)
    x = np.where(np.abs(fa) < np.abs(fb), a, b)
    active = (fa != 0.0) & (fb != 0.0)
    x[fa == 0.0], x[fb == 0.0] = a[fa == 0.0], b[fb == 0.0]
    side = np.zeros(a.size, dtype=int)           # which end was kept last: -1 a, +1 b
    for _ in range(iterations):
        i = np.flatnonzero(active)
        if not i.size:
            break
        ai, bi, fai, fbi = a[i], b[i], fa[i], fb[i]
        c = (ai * fbi - bi * fai) / (fbi - fai)
        c = np.where((c > ai) & (c < bi), c, 0.5 * (ai + bi))   # round-off: stay inside
        fc = g(i, c)
        left = np.sign(fc) == np.sign(fai)       # the root is in [c, b]: a <- c
        a[i], fa[i] = np.where(left, c, ai), np.where(left, fc, fai)
        b[i], fb[i] = np.where(left, bi, c), np.where(left, fbi, fc)
        # Illinois: an end kept twice running has its value halved (no one-sided creep)
        keep_b = left & (side[i] == 1)
        keep_a = ~left & (side[i] == -1)
        fb[i[keep_b]] *= 0.5
        fa[i[keep_a]] *= 0.5
        side[i] = np.where(left, 1, -1)
        done = (np.abs(c - x[i]) <= _ROOT_TOL * np.abs(c)) | (fc == 0.0) | (b[i] - a[i] <= _ROOT_TOL * np.abs(c))
        x[i] = c
        active[i[done]] = False
    return x


def _golden_minimum(f, a, b, iterations=_GOLDEN_STEPS):
    """(x, f(x)) at the minimum of f on each [a[i], b[i]] by golden-section search, all at once
    (``f(i, x)`` evaluates the brackets ``i`` at the points ``x``).

    Each bracket shrinks by 0.618 a step as it would alone (the same numbers batched or not).
    """
    inv = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    every = np.arange(a.size)
    c, d = b - inv * (b - a), a + inv * (b - a)
    fc, fd = f(every, c), f(every, d)
    for _ in range(iterations):
        left = fc < fd                       # the minimum is in [a, d]: d <- c, new c
        a, b = np.where(left, a, c), np.where(left, d, b)
        keep = np.where(left, c, d)          # the interior point carried over
        fkeep = np.where(left, fc, fd)
        new = np.where(left, b - inv * (b - a), a + inv * (b - a))
        fnew = f(every, new)
        c, fc = np.where(left, new, keep), np.where(left, fnew, fkeep)
        d, fd = np.where(left, keep, new), np.where(left, fkeep, fnew)
    x = np.where(fc < fd, c, d)
    return x, np.minimum(fc, fd)


def _zeros(A, B, C):
    """The finite zeros of every stacked SISO loop C (sI − A)⁻¹ B, with some spurious zeros at 0.

    With relative degree d (the first Markov parameter C A^{d−1} B that is not zero), the
    zero dynamics A − B C A^d/(C A^{d−1} B) have the n − d zeros as eigenvalues and d more
    at the origin. Used only to place grid points: a misplaced zero costs resolution, not
    a crossover (the coarse grid is always there).
    """
    m, n, _ = A.shape
    zeros = np.zeros((m, n), dtype=complex)
    markov = np.zeros(m)
    done = np.zeros(m, dtype=bool)
    CAd = np.zeros((m, 1, n))
    power = C.copy()                         # C A^{k-1}
    for k in range(1, n + 1):
        value = (power @ B)[:, 0, 0]
        tol = 1e-9 * np.linalg.norm(power, axis=(1, 2)) * np.linalg.norm(B, axis=(1, 2))
        new = ~done & (np.abs(value) > tol)
        power = power @ A
        CAd[new], markov[new] = power[new], value[new]
        done |= new
        if done.all():
            break
    if done.any():
        Az = A[done] - B[done] @ CAd[done] / markov[done, None, None]
        zeros[done] = np.linalg.eigvals(Az)
    return zeros


def _loop_grids(lam, zeros, delay_s, min_frequency_radps=MIN_FREQUENCY_RADPS):
    """Per loop, the sorted frequencies [rad/s] its response is evaluated on: (m, points).

    ``lam`` and ``zeros`` (m, ·) are the loops' poles and zeros, where the response turns fast.
    (A narrow dip of the disk margin's ratio, at a lightly damped closed-loop pole, needs no
    points of its own: :func:`_disk_brackets` finds it from the grid's chords.)
    """
    # the band's lower end is a grid point: the disk margin's minimum over the band may sit on it
    base = np.append(_BASE_GRID, min_frequency_radps) if _LOW_RADPS < min_frequency_radps < _HIGH_RADPS else _BASE_GRID
    if delay_s > 0.0:
        step = _DELAY_STEP_RAD / delay_s
        start = step / (_BASE_RATIO - 1.0)           # where the log step grows past it
        if start < _HIGH_RADPS:
            base = np.concatenate([base, np.arange(start, _HIGH_RADPS, step)])
    features = np.concatenate([lam, zeros], axis=1)
    # well-damped poles and zeros (and those at the origin) turn the response no faster than
    # the log grid resolves: their points are parked at the top end and cut off below
    resonant = (np.abs(features) >= _LOW_RADPS) & (np.abs(features.real) < _FEATURE_DAMPING * np.abs(features))
    floor = 1e-6 * np.abs(features) + 1e-9
    width = np.maximum(np.abs(features.real), floor)
    offsets = np.where(features.imag[:, :, None] < 0.0, _PAIRED_OFFSETS, _FEATURE_OFFSETS)
    # an undamped pole (on the jω axis) would have its centre point on the pole itself, where
    # L is infinite: its points move up by half their spacing
    centre = np.abs(features.imag) + np.where(np.abs(features.real) < floor, 0.5 * floor, 0.0)
    points = centre[:, :, None] + width[:, :, None] * offsets
    points = np.where(resonant[:, :, None], np.clip(points, _LOW_RADPS, _HIGH_RADPS), _HIGH_RADPS)
    W = np.sort(np.concatenate([np.broadcast_to(base, (len(lam), base.size)), points.reshape(len(lam), -1)],
                               axis=1), axis=1)
    # every row ends at the top end; columns past the longest row's first top point are repeats
    width_needed = int(np.max(np.argmax(W >= _HIGH_RADPS, axis=1))) + 1
    return W[:, :width_needed]


def _group_margins(response, W, delay_s, min_frequency_radps=MIN_FREQUENCY_RADPS):
    """Per loop on its grid W[j]: (gm, pm, phase-crossover ω, gain-crossover ω, disk α, its ω,
    encirclements), the crossovers as lists, every loop's brackets refined together; the
    zero-frequency crossover is the caller's.

    The encirclements are the counter-clockwise turns of L(jω) about −1 over ω in (0, ∞)
    and its mirror (−∞, 0): every crossing of the real axis left of −1 counts twice, +1
    each where Im L goes from positive to negative (the caller adds the crossing at ω = 0).
    """
    m = len(W)

    def L(which, x):
        return response.at(which, x) * np.exp(-1j * x * delay_s)

    def bound(which):
        """(i, x) -> L of loop which[i] at x, delay included."""
        at = response.bind(which)
        return lambda i, x: at(i, x) * np.exp(-1j * x * delay_s)

    L_grid = response.grid(W) * np.exp(-1j * W * delay_s)

    def brackets(mask):
        j, k = np.nonzero(mask)
        return j, W[j, k], W[j, k + 1]

    jg, a, b = brackets(np.diff(np.abs(L_grid) > 1.0, axis=1))
    Lg = bound(jg)
    wgc = _illinois(lambda i, x: np.abs(Lg(i, x)) - 1.0, a, b)
    pm = (np.degrees(np.angle(L(jg, wgc))) % 360.0) - 180.0 if wgc.size else wgc
    above = L_grid.imag > 0.0
    jp, kp = np.nonzero(np.diff(above, axis=1))
    a, b = W[jp, kp], W[jp, kp + 1]
    downward = np.where(above[jp, kp], 1, -1)            # Im L from + to −: counter-clockwise about −1
    Lp = bound(jp)
    roots = _illinois(lambda i, x: Lp(i, x).imag, a, b)
    at = L(jp, roots) if roots.size else roots.astype(complex)
    keep = at.real < 0.0
    left_of = keep & (np.abs(at) > 1.0)
    turns = np.zeros(m, dtype=int)
    np.add.at(turns, jp[left_of], 2 * downward[left_of])
    jp, wpc, gm = jp[keep], roots[keep], 1.0 / np.abs(at[keep])
    alpha, w_alpha = _disk_batched(bound, W, L_grid, min_frequency_radps)
    gm_of, pm_of = _split(jp, m, gm, wpc), _split(jg, m, pm, wgc)
    return [(g, p, wp, wg, al, wa, int(n)) for (g, wp), (p, wg), al, wa, n
            in zip(gm_of, pm_of, alpha.tolist(), w_alpha.tolist(), turns.tolist())]


def _split(owner, m, *arrays):
    """Per loop j < m, the lists of the values whose owner is j."""
    order = np.argsort(owner, kind="stable")
    cuts = np.searchsorted(owner[order], np.arange(m + 1)).tolist()
    sorted_lists = [x[order].tolist() for x in arrays]       # Python floats: the per-loop work is scalar
    return [tuple(x[cuts[j]:cuts[j + 1]] for x in sorted_lists) for j in range(m)]


def _disk_ratio(L):
    with np.errstate(divide="ignore", invalid="ignore"):
        return 2.0 * np.abs(1.0 + L) / np.abs(1.0 - L)


def _disk_batched(bound, W, L_grid, min_frequency_radps=MIN_FREQUENCY_RADPS):
    """Balanced disk margin α = min 2|1 + L|/|1 − L| (skew 0, python-control's definition) of
    every loop over ω ≥ ``min_frequency_radps``, with its frequency: the grid minimum, refined
    by golden section where a lower value may lie between grid points (:func:`_disk_brackets`)."""
    f = _disk_ratio(L_grid)
    f = np.where(np.isnan(f) | (W < min_frequency_radps), np.inf, f)
    at = np.argmin(f, axis=1)
    rows = np.arange(len(W))
    alpha, w_alpha = f[rows, at], W[rows, at]
    j, lo, hi = _disk_brackets(W, L_grid, f, alpha)
    inside = hi > min_frequency_radps                 # intervals below the band are not the disk margin's
    j, lo, hi = j[inside], np.maximum(lo[inside], min_frequency_radps), hi[inside]
    if j.size:
        Lj = bound(j)
        x, value = _golden_minimum(lambda i, x: _disk_ratio(Lj(i, x)), lo, hi)
        order = np.lexsort((value, j))                    # per loop, its lowest refined minimum first
        first = order[np.r_[True, j[order][1:] != j[order][:-1]]]
        better = value[first] < alpha[j[first]]
        alpha[j[first[better]]], w_alpha[j[first[better]]] = value[first[better]], x[first[better]]
    return alpha, w_alpha


def _disk_brackets(W, L_grid, f, alpha):
    """(loop, low ω, high ω) of the brackets the disk margin's minimum is sought in.

    * every grid local minimum within :data:`_DISK_BAND` of the loop's grid minimum,
      between its neighbours (of a run of repeated points only the first counts, the right
      neighbour being the next higher frequency);
    * every other grid interval where the ratio on the chord L_k -> L_k+1 falls below the
      grid minimum (:func:`_chord_ratio`): a narrow dip, L sweeping fast past −1 between two
      grid points where both ends, and their neighbours, look ordinary.
    """
    last = W.shape[1] - 1
    band = _DISK_BAND * alpha[:, None]
    inner = f[:, 1:-1]
    j, k = np.nonzero((inner < f[:, :-2]) & (inner <= f[:, 2:]) & (inner <= band))
    k = k + 1
    right = np.minimum(k + 1, last)
    while True:                                  # past repeated points
        same = (W[j, right] <= W[j, k]) & (right < last)
        if not same.any():
            break
        right = np.where(same, right + 1, right)
    covered = np.zeros((W.shape[0], last), dtype=bool)        # the intervals about the local minima
    covered[j, k - 1] = True
    covered[j, np.minimum(k, last - 1)] = True
    # A cheap bound first: on the chord |1 + P| ≥ min(|1 + L|) at its ends − half its length,
    # and |1 − P| ≤ max(|1 − L|) at its ends; only where that bound is below the grid
    # minimum is the chord's own minimum (:func:`_chord_ratio`) worked out.
    plus, minus = np.abs(1.0 + L_grid), np.abs(1.0 - L_grid)
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = 2.0 * (np.minimum(plus[:, 1:], plus[:, :-1]) - 0.5 * np.abs(np.diff(L_grid, axis=1))) \
            / np.maximum(minus[:, 1:], minus[:, :-1])
    jc, kc = np.nonzero((bound < alpha[:, None]) & ~covered & (W[:, 1:] > W[:, :-1]))
    exact = _chord_ratio(L_grid[jc, kc], L_grid[jc, kc + 1])
    jc, kc = jc[exact < alpha[jc]], kc[exact < alpha[jc]]
    return (np.concatenate([j, jc]), np.concatenate([W[j, k - 1], W[jc, kc]]),
            np.concatenate([W[j, right], W[jc, kc + 1]]))


def _chord_ratio(L0, L1):
    """min over t in [0, 1] of 2|1 + P|/|1 − P| on the chord P = L0 + t (L1 − L0), elementwise.

    The squared ratio is a ratio of quadratics in t, (a t² + b t + c)/(a t² + e t + h); it is
    stationary where (a e − a b) t² + 2 a (h − c) t + (b h − c e) = 0, solved in closed form.
    """
    d = L1 - L0
    a = d.real ** 2 + d.imag ** 2
    b = 2.0 * ((1.0 + L0) * d.conj()).real
    c = np.abs(1.0 + L0) ** 2
    e = -2.0 * ((1.0 - L0) * d.conj()).real
    h = np.abs(1.0 - L0) ** 2
    qa, qb, qc = a * (e - b), 2.0 * a * (h - c), b * h - c * e
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.sqrt(np.maximum(qb * qb - 4.0 * qa * qc, 0.0))
        linear = np.abs(qa) <= 1e-12 * (np.abs(qb) + np.abs(qc) + 1e-300)
        t1 = np.where(linear, -qc / qb, (-qb + root) / (2.0 * qa))
        t2 = np.where(linear, -qc / qb, (-qb - root) / (2.0 * qa))
        best = np.minimum(c / h, (a + b + c) / (a + e + h))
        for t in (t1, t2):
            t = np.clip(np.where(np.isfinite(t), t, 0.0), 0.0, 1.0)
            best = np.minimum(best, (a * t * t + b * t + c) / (a * t * t + e * t + h))
    return 2.0 * np.sqrt(np.where(np.isnan(best), np.inf, best))


def _disk(alpha):
    """(α, disk gain margin [dB], disk phase margin [deg]) of a balanced disk margin α."""
    return alpha, _disk_gain_db(alpha), math.degrees(2.0 * math.atan(alpha / 2.0))


def _disk_gain_db(alpha):
    return math.inf if alpha >= 2.0 else _db((1.0 + alpha / 2.0) / (1.0 - alpha / 2.0))


def loop_margins(A, B, C, loop, surface, delay_s=0.0, min_frequency_radps=MIN_FREQUENCY_RADPS):
    """Margins of the return ratio L(s) = C (sI − A)⁻¹ B e^{−s delay}.

    Parameters
    ----------
    A, B, C : numpy.ndarray
        The broken loop (negative-feedback sense), without the delay.
    loop, surface : str
        Names, for the record.
    delay_s : float
        Exact transport delay in the loop [s].
    min_frequency_radps : float
        Crossovers below this are not graded (the gain-reduction margin excepted).

    Returns
    -------
    LoopMargins
    """
    return many_loop_margins([(A, B, C)], [(loop, surface)], delay_s, min_frequency_radps)[0]


def _assemble(loop, surface, alpha, w_alpha, gm, pm, wpc, wgc, unstable, min_frequency_radps, closed=0,
              method="eigenvalues"):
    """LoopMargins from the disk margin and every crossover (see :func:`loop_margins`)."""
    alpha, dgm, dpm = _disk(alpha)
    # Crossovers above the grid (10^3.5 rad/s) are round-off: a loop rolling off as 1/s²
    # creeps to −180° and "crosses" it where |L| is 1e-15.
    top = _HIGH_RADPS
    phase_crossings = [(float(g), float(w)) for g, w in zip(gm, wpc) if w <= top]
    gain_crossings = [(float(p), float(w)) for p, w in zip(pm, wgc) if w <= top]
    band = [(g, w) for g, w in phase_crossings if w >= min_frequency_radps and math.isfinite(g) and g > 0.0]
    # python-control's choice: the crossover whose 1/|L| is nearest 0 dB, signed
    chosen = min(band, key=lambda x: (abs(math.log(x[0])), x[1])) if band else None
    up = [(g, w) for g, w in band if g > 1.0]
    increase = min(up) if up else None
    down = [g for g, _ in phase_crossings if 0.0 < g < 1.0]
    reduction = _db(max(down)) if down else None
    # python-control's phase margin is 180° + the phase wrapped to [−180°, 180°); its choice is the
    # crossover where that is smallest in magnitude, reported signed. Its magnitude is the phase
    # change (lead or lag) that takes L(jω_c) to −1: graded once the closed loop is stable.
    graded = [(p, w) for p, w in gain_crossings if w >= min_frequency_radps and math.isfinite(p)]
    worst = min(graded, key=lambda x: (abs(x[0]), x[1])) if graded else None
    # the lag a pure delay adds before L(jω_c) reaches −1: ((∠L + 180°) mod 360°)/ω_c
    delays = [math.radians(p % 360.0) / w for p, w in graded if w > 0.0]
    failures = []
    where = f"{loop} loop (broken at the {surface})"
    if closed:
        failures.append(f"{where}: closed loop unstable, {closed} pole{'s' if closed > 1 else ''} in the right "
                        f"half-plane (by {method}): its margins are not margins")
    if increase is not None and _db(increase[0]) < REQUIRED_GAIN_MARGIN_DB:
        failures.append(f"{where}: gain margin {_db(increase[0]):.2f} dB at {increase[1]:.3g} rad/s "
                        f"(required >= {REQUIRED_GAIN_MARGIN_DB:g} dB)")
    if reduction is not None and reduction > -REQUIRED_GAIN_MARGIN_DB:
        failures.append(f"{where}: gain-reduction margin {reduction:.2f} dB (required <= "
                        f"-{REQUIRED_GAIN_MARGIN_DB:g} dB{' on an unstable airframe' if unstable else ''})")
    if worst is not None and abs(worst[0]) < REQUIRED_PHASE_MARGIN_DEG:
        failures.append(f"{where}: phase margin {worst[0]:.1f} deg at {worst[1]:.3g} rad/s "
                        f"(required >= {REQUIRED_PHASE_MARGIN_DEG:g} deg from 0.06 Hz up)")
    if alpha < REQUIRED_DISK_MARGIN:
        failures.append(f"{where}: disk margin {alpha:.3f} at {w_alpha:.3g} rad/s (required >= "
                        f"{REQUIRED_DISK_MARGIN:.3f}, the balanced disk of ±{REQUIRED_GAIN_MARGIN_DB:g} dB, "
                        "from 0.06 Hz up)")
    return LoopMargins(
        loop=loop, surface=surface,
        gain_margin_db=None if chosen is None else _db(chosen[0]),
        gain_margin_frequency_radps=None if chosen is None else float(chosen[1]),
        gain_reduction_margin_db=reduction,
        phase_margin_deg=None if worst is None else float(worst[0]),
        crossover_radps=None if worst is None else float(worst[1]),
        crossovers_radps=tuple(float(w) for _, w in sorted(graded, key=lambda x: x[1])),
        delay_margin_s=min(delays) if delays else None,
        disk_margin=alpha, disk_gain_margin_db=dgm, disk_phase_margin_deg=dpm,
        unstable_poles=unstable, failures=tuple(failures), disk_frequency_radps=w_alpha,
        gain_increase_margin_db=None if increase is None else _db(increase[0]),
        closed_loop_unstable_poles=int(closed), stability_method=method)


def _broken_loops(models, gains, elements):
    """[(loop name, surface, A, B, C)] of one condition's loops, each broken at its surface."""
    from fcs_design.laws.closed_loop import build

    undelayed = replace(elements, delay_s=0.0)
    out = []
    for model in models:
        if model is None:
            continue
        names = tuple(g for g in gains if LAWS[g].axis == model.axis)
        if not names:
            continue
        loop = build(model, names, undelayed)
        for name, (axis, surface) in LOOPS.items():
            if axis != model.axis or not any(LAWS[g].surface == surface for g in names):
                continue
            out.append((name, surface) + loop.broken_loop(gains, surface))
    return out


def condition_margins(models, gains, elements):
    """Every closed loop's margins at one condition: {loop: LoopMargins}.

    Parameters
    ----------
    models : iterable of fcs_design.plant.linear_model.LinearModel or None
        The condition's airframe models (longitudinal, lateral).
    gains : dict
        gain -> value.
    elements : fcs_design.laws.closed_loop.LoopElements
    """
    loops = _broken_loops(models, gains, elements)
    found = many_loop_margins([(A, B, C) for _, _, A, B, C in loops], [(n, s) for n, s, *_ in loops],
                              float(elements.delay_s))
    return {n: m for (n, *_), m in zip(loops, found)}


def many_loop_margins(systems, names, delay_s=0.0, min_frequency_radps=MIN_FREQUENCY_RADPS):
    """:func:`loop_margins` of many broken loops at once, batched.

    Loops of one size are eigen-decomposed in one stacked call, their responses evaluated
    on their grids in chunks, and every loop's crossovers (bisection) and disk-margin
    minima (golden section) refined over all brackets together: each bracket follows the
    same steps as alone, so the numbers do not depend on the batch. A loop whose
    eigenvectors are badly conditioned is evaluated by solves instead of its modes.

    Parameters
    ----------
    systems : sequence of (A, B, C)
    names : sequence of (loop, surface)
    delay_s : float

    Returns
    -------
    list of LoopMargins, in the order of ``systems``
    """
    found = _system_crossings(systems, delay_s, min_frequency_radps)
    return [_assemble(*name, alpha, w_alpha, gm, pm, wpc, wgc, unstable, min_frequency_radps, closed, method)
            for name, (gm, pm, wpc, wgc, alpha, w_alpha, unstable, closed, method) in zip(names, found)]


def _system_crossings(systems, delay_s, min_frequency_radps=MIN_FREQUENCY_RADPS):
    """Per (A, B, C): (gm, pm [deg], phase-crossover ω, gain-crossover ω, disk α, its ω,
    open-loop unstable poles, closed-loop unstable poles, how they were counted), the
    crossovers as lists, as python-control's ``stability_margins(returnall=True)`` gives them
    over the grid's range (zero frequency included): gm is 1/|L| where ∠L = −180°, pm is
    180° + ∠L(jω_c) wrapped to [−180°, 180°); the disk margin over ω ≥ ``min_frequency_radps``."""
    out = [None] * len(systems)
    by_size = {}
    for k, (A, _, _) in enumerate(systems):
        by_size.setdefault(A.shape[0], []).append(k)
    for size, ks in by_size.items():
        A = np.stack([systems[k][0] for k in ks]).astype(float)
        B = np.stack([systems[k][1] for k in ks]).astype(float)
        C = np.stack([systems[k][2] for k in ks]).astype(float)
        lam, V = np.linalg.eig(A)
        good = np.linalg.cond(V) < _CONDITION_LIMIT
        W = _loop_grids(lam, _zeros(A, B, C), delay_s, min_frequency_radps)
        unstable = np.sum(lam.real > 0.0, axis=1)
        # closed-loop poles in the right half-plane, without the delay: A − B C (u = −y)
        closed = np.sum(_right_half_plane(np.linalg.eigvals(A - B @ C)), axis=1)
        # a pole on the jω axis (at the origin, or undamped) puts L(jω) at infinity on the Nyquist
        # contour, which would need an indentation: such loops are counted with a Padé delay instead
        on_axis = np.any(np.abs(lam.real) <= 1e-9 * (1.0 + np.abs(lam)), axis=1)
        dc = _zero_frequency(A, B, C)
        for part in (good, ~good):
            idx = np.flatnonzero(part)
            if not idx.size:
                continue
            if part is good:
                response = _Modal(lam[idx], _residues(V[idx], B[idx], C[idx]))
            else:
                response = _Solved(A[idx], B[idx], C[idx])
            first = response.at(np.arange(idx.size), W[idx, 0]) * np.exp(-1j * W[idx, 0] * delay_s)
            found = _group_margins(response, W[idx], delay_s, min_frequency_radps)
            for i, L0plus, (gm, pm, wpc, wgc, alpha, w_alpha, turns) in zip(idx, first, found):
                at_zero = dc[i] is not None and dc[i].real < 0.0 and abs(dc[i].imag) <= 1e-12 * abs(dc[i])
                if at_zero:
                    wpc, gm = [0.0] + wpc, [1.0 / abs(dc[i])] + gm
                if delay_s <= 0.0:
                    count, method = int(closed[i]), "eigenvalues"
                elif dc[i] is None or on_axis[i]:
                    count, method = _pade_unstable(A[i], B[i], C[i], delay_s), "pade"
                else:
                    # Nyquist: Z = P − N, N counter-clockwise; the crossing at ω = 0 (L(0) < −1)
                    # is passed once, from ω < 0 to ω > 0
                    if at_zero and abs(dc[i]) > 1.0:
                        turns += 1 if L0plus.imag < 0.0 else -1
                    count, method = int(unstable[i]) - turns, "nyquist"
                out[ks[i]] = (gm, pm, wpc, wgc, alpha, w_alpha, int(unstable[i]), count, method)
    return out


def _right_half_plane(roots):
    """Roots in the open right half-plane (a root on the axis to round-off is not counted)."""
    return roots.real > 1e-9 * (1.0 + np.abs(roots))


def _pade_unstable(A, B, C, delay_s, order=_PADE_ORDER):
    """Right-half-plane poles of 1/(1 + L) with the delay replaced by its [order/order] Padé
    approximant: the count where L has a pole on the jω axis (the Nyquist count's contour
    would need its indentation). The approximant is exact in phase to ωτ ≈ order."""
    from math import factorial

    from scipy.signal import tf2ss

    c = [factorial(2 * order - k) * factorial(order) / (factorial(2 * order) * factorial(k) * factorial(order - k))
         for k in range(order + 1)]
    num = [ck * (-delay_s) ** k for k, ck in enumerate(c)][::-1]
    den = [ck * delay_s ** k for k, ck in enumerate(c)][::-1]
    Az, Bz, Cz, Dz = tf2ss(num, den)
    n, nz = A.shape[0], Az.shape[0]
    At = np.block([[A, B @ Cz], [np.zeros((nz, n)), Az]])
    Bt = np.vstack([B @ Dz, Bz])
    Ct = np.hstack([C, np.zeros((1, nz))])
    return int(np.sum(_right_half_plane(np.linalg.eigvals(At - Bt @ Ct))))


def _zero_frequency(A, B, C):
    """L(0) = −C A⁻¹ B of every stacked loop (None where A is singular)."""
    try:
        return [complex(x) for x in (C @ np.linalg.solve(-A, B))[:, 0, 0]]
    except np.linalg.LinAlgError:
        pass
    out = []
    for a, b, c in zip(A, B, C):
        try:
            out.append(complex((c @ np.linalg.solve(-a, b))[0, 0]))
        except np.linalg.LinAlgError:
            out.append(None)
    return out


def design_margins(analysis, gains_by_condition, elements):
    """{condition: {loop: LoopMargins}} for every condition of a problem's analysis.

    Every condition's loops are evaluated together (:func:`many_loop_margins`).
    """
    loops = [(c.name,) + item for c in analysis.conditions
             for item in _broken_loops((c.open_loop.longitudinal, c.open_loop.lateral),
                                       gains_by_condition[c.name], elements.at(c.name))]
    found = many_loop_margins([(A, B, C) for *_, A, B, C in loops], [(n, s) for _, n, s, *_ in loops],
                              float(elements.delay_s))
    out = {c.name: {} for c in analysis.conditions}
    for (condition, name, *_), m in zip(loops, found):
        out[condition][name] = m
    return out


def margins_met(margins):
    """Whether every loop of every condition is closed-loop stable with its margins met."""
    return all(m.ok for loops in margins.values() for m in loops.values())


def margin_diagnosis(margins):
    """One line per margin not met, named by condition."""
    return tuple(f"{name}: {line}" for name, loops in margins.items() for m in loops.values()
                 for line in m.failures)
