"""MIL-STD-1797A low-order equivalent systems (LOES) of a higher-order response.

An augmented aircraft has more poles than the airframe (actuators, filters, delays),
so its modal parameters alone do not say how it flies. MIL-STD-1797A grades instead
the low-order system that best matches the pilot-input frequency response over the
band that matters to the pilot (0.1-10 rad/s):

* pitch, q/δe-stick:  K (s + 1/Tθ2) e^{-τ s} / (s² + 2 ζsp ωsp s + ωsp²)
* roll,  p/δa-stick:  K e^{-τ s} / (s + 1/T_R), or the lateral form with the
  Dutch roll (below)

The match is the standard mismatch cost (MIL-STD-1797A; Hodgkinson, *Aircraft
Handling Qualities*, 1999)::

    M = (20/n) Σ_i [ (G_hos - G_loes)² + 0.01745 (Φ_hos - Φ_loes)² ]

with gains G in dB and phases Φ in degrees at n (about 20) frequencies spaced
logarithmically over the band. 1/Tθ2 may be fixed to the airframe's value
(MIL-STD-1797A allows it; it stops the fit trading the zero against the delay).

The equivalent delay is graded (MIL-STD-1797A, pitch and roll alike): Level 1
τ ≤ 0.10 s, Level 2 ≤ 0.20 s, Level 3 ≤ 0.25 s; beyond that "worse than Level 3"
(level 4, the package's convention).

Mismatch envelopes. MIL-STD-1797A judges a fit by the envelopes of *maximum
unnoticeable added dynamics* (MUAD; Wood and Hodgkinson, 1980): the gain [dB] and
phase [deg] of the mismatch HOS/LOES, i.e. of the dynamics the higher-order system
adds to its equivalent, must stay between an upper and a lower bound at every fitted
frequency, or the pilot would notice the difference. The bounds are the gain in dB
(gain envelopes) and the phase in degrees (phase envelopes) at s = jω of::

    gain,  upper  (3.16 s² + 31.61 s + 22.79) / (s² + 27.14 s + 1.84)
    gain,  lower  (0.0955 s² + 9.92 s + 2.15) / (s² + 11.6 s + 4.95)
    phase, upper  (68.89 s² + 1100.12 s − 275.22) / (s² + 39.94 s + 9.99) · e^{+0.006 s}
    phase, lower  (475.32 s² + 184100 s + 29456.1) / (s² + 11.66 s + 0.0389) · e^{−0.0072 s}

Source. These are the transfer-function fits to the MUAD envelopes as commonly
quoted in the LOES literature after Wood and Hodgkinson; no primary or secondary
text giving them could be found in the reference material searched (the `search`
tool, corpora docs/pages/code/issues, queries "maximum unnoticeable added
dynamics", "MUAD envelope", "mismatch envelope LOES 1797" and the coefficients
themselves, 2026-12-13). The only hit is TU Delft's "A Cybernetic Analysis of
Maximum Unnoticeable Added Dynamics for Different Baseline Controlled Systems"
(https://repository.tudelft.nl/record/uuid:fcb300ef-b222-4e08-a94e-2f6bea6ad43a),
which confirms the use of the envelopes for LOES adequacy but not these numbers.
They are therefore *unverified against a source*; what was checked (tests) is their
shape: the gain bounds are within ±1.7 dB between 1.6 and 4 rad/s and widen to
+16.9/−6.6 dB at 0.1 rad/s and +3.5/−3.6 dB at 10 rad/s; the phase bounds are
+17°/−14° at their narrowest (1.6-4 rad/s), widening to +24°/−44° at 10 rad/s and
to +136°/−57° at 0.1 rad/s (the upper phase bound tends to +180° as ω -> 0, its
numerator's constant being negative, so it constrains little below about 0.3 rad/s).

The cost M is still reported (a number users compare across fits; Hodgkinson's
guide: M below about 10 is usually unnoticeable), but ``mismatch_noticeable`` is the
envelope test: True when the mismatch leaves an envelope at any fitted frequency,
and the breaches say where (frequency, which bound, by how much).

Roll forms. The first-order roll LOES holds only where the aileron barely excites
the Dutch roll; MIL-STD-1797A's lateral LOES keeps it. It is written there for the
bank angle::

    φ/δa = K (s² + 2 ζφ ωφ s + ωφ²) e^{-τ s} / ((s + 1/T_S)(s + 1/T_R)(s² + 2 ζd ωd s + ωd²))

and the roll rate, p = s φ (exactly so in the stability axes of a level trim, and
to within the small r·tanθ term otherwise), has the same form times s::

    p/δa = K s (s² + 2 ζφ ωφ s + ωφ²) e^{-τ s} / ((s + 1/T_S)(s + 1/T_R)(s² + 2 ζd ωd s + ωd²))

which is what :func:`fit_lateral` fits to p/δa by default. The form without the s
(as the φ/δa form, but fitted to p) is kept as ``rate_output=False``: it is the
right form for a φ/δa response. Fitted to p/δa it can match only by splitting its
numerator quadratic into two real zeros, one near the origin standing in for the
missing s, so ζφ and ωφ lose their meaning (tested: on seed_fighter_full C1, M 5.4
with ζφ at its bound of 5, against M 0.24 with the s).

The spiral root 1/T_S is fixed by default (see :func:`fit_lateral`): it lies far
below the band (|1/T_S| ~ 0.01-0.05 1/s against 0.1 rad/s), where s/(s + 1/T_S)
is nearly 1 and 1/T_S trades freely against K and 1/T_R, so a free 1/T_S makes
the fit ill-posed without telling the pilot anything. :func:`condition_equivalents`
fixes it to the higher-order system's own spiral root (a true pole of the response).

Units: frequencies rad/s, delays s, 1/Tθ2 and 1/T_R in 1/s, gains in the response's
own units (e.g. rad/s per rad of stick command).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "BAND_RADPS", "PHASE_WEIGHT", "DELAY_LEVEL_BOUNDS_S", "MUAD_ENVELOPES",
    "MuadBreach", "MuadVerdict", "PitchEquivalent", "RollEquivalent", "LateralEquivalent",
    "frequency_response", "fit_frequencies", "mismatch_cost", "muad_bounds", "muad_check",
    "pitch_loes", "roll_loes", "lateral_loes", "fit_pitch", "fit_roll", "fit_lateral",
    "delay_level", "condition_equivalents", "ConditionEquivalents", "GradedPitch", "GradedFirstOrderRoll",
    "GradedLateral",
]

BAND_RADPS = (0.1, 10.0)
PHASE_WEIGHT = 0.01745          # dB² per deg²: 1 dB of gain error counts as ~7.6 deg of phase
DELAY_LEVEL_BOUNDS_S = (0.10, 0.20, 0.25)   # Level 1, 2, 3 upper bounds on τ

# The MUAD envelopes (module notes: coefficients not verified against a source):
# bound name -> (numerator, denominator, delay [s]; e^{-delay s}, so a negative delay is a lead)
MUAD_ENVELOPES = {
    "gain_upper": ((3.16, 31.61, 22.79), (1.0, 27.14, 1.84), 0.0),
    "gain_lower": ((0.0955, 9.92, 2.15), (1.0, 11.6, 4.95), 0.0),
    "phase_upper": ((68.89, 1100.12, -275.22), (1.0, 39.94, 9.99), -0.006),
    "phase_lower": ((475.32, 184100.0, 29456.1), (1.0, 11.66, 0.0389), 0.0072),
}


@dataclass(frozen=True)
class MuadBreach:
    """One fitted frequency at which the mismatch leaves one MUAD envelope.

    Attributes
    ----------
    bound : str
        ``gain_upper``, ``gain_lower``, ``phase_upper`` or ``phase_lower``.
    frequency_radps : float
    mismatch : float
        The mismatch HOS/LOES there: gain [dB] or phase [deg].
    limit : float
        The envelope there, same unit.
    """

    bound: str
    frequency_radps: float
    mismatch: float
    limit: float


@dataclass(frozen=True)
class MuadVerdict:
    """The MUAD envelope test of one fit: ``within`` when nothing is breached."""

    within: bool
    breaches: tuple = ()

    def summary(self):
        """JSON-ready: ``{"within": .., "breaches": [{bound, frequencies_radps, worst ...}]}``,
        one entry per breached bound (its frequencies and its largest excess)."""
        out = []
        for bound in MUAD_ENVELOPES:
            hits = [b for b in self.breaches if b.bound == bound]
            if not hits:
                continue
            worst = max(hits, key=lambda b: abs(b.mismatch - b.limit))
            out.append({"bound": bound, "frequencies_radps": [round(b.frequency_radps, 4) for b in hits],
                        "worst_frequency_radps": round(worst.frequency_radps, 4),
                        "worst_mismatch": round(worst.mismatch, 4), "worst_limit": round(worst.limit, 4)})
        return {"within": self.within, "breaches": out}


@dataclass(frozen=True)
class PitchEquivalent:
    """The pitch-rate LOES fitted to a q/δe-stick response.

    Attributes
    ----------
    gain : float
        K (signed), in the response's units times rad/s.
    damping_ratio : float
        ζsp of the equivalent short period.
    natural_frequency_radps : float
        ωsp of the equivalent short period.
    inv_t_theta2_per_s : float
        1/Tθ2, fitted or fixed.
    inv_t_theta2_fixed : bool
        True when 1/Tθ2 was fixed by the caller.
    delay_s : float
        Equivalent time delay τθ.
    mismatch : float
        The mismatch cost M at the fit.
    delay_level : int
        Level of the equivalent delay (1, 2, 3, or 4 = worse than Level 3).
    mismatch_noticeable : bool
        The mismatch leaves a MUAD envelope at some fitted frequency (``muad``).
    band_radps : tuple of float
        (lowest, highest) fitted frequency.
    n_frequencies : int
    muad : MuadVerdict
        The envelope test and where it fails.
    """

    gain: float
    damping_ratio: float
    natural_frequency_radps: float
    inv_t_theta2_per_s: float
    inv_t_theta2_fixed: bool
    delay_s: float
    mismatch: float
    delay_level: int
    mismatch_noticeable: bool
    band_radps: tuple
    n_frequencies: int
    muad: MuadVerdict = MuadVerdict(True)

    def response(self, omega_radps):
        """The LOES frequency response at ``omega_radps``."""
        return pitch_loes(omega_radps, self.gain, self.damping_ratio, self.natural_frequency_radps,
                          self.inv_t_theta2_per_s, self.delay_s)


@dataclass(frozen=True)
class RollEquivalent:
    """The first-order roll-rate LOES fitted to a p/δa-stick response.

    Attributes
    ----------
    gain : float
        K (signed).
    inv_roll_time_constant_per_s : float
        1/T_R.
    roll_time_constant_s : float
        T_R.
    delay_s : float
        Equivalent roll time delay τp.
    mismatch, delay_level, mismatch_noticeable, band_radps, n_frequencies, muad
        As in :class:`PitchEquivalent`.
    """

    gain: float
    inv_roll_time_constant_per_s: float
    roll_time_constant_s: float
    delay_s: float
    mismatch: float
    delay_level: int
    mismatch_noticeable: bool
    band_radps: tuple
    n_frequencies: int
    muad: MuadVerdict = MuadVerdict(True)

    def response(self, omega_radps):
        """The LOES frequency response at ``omega_radps``."""
        return roll_loes(omega_radps, self.gain, self.inv_roll_time_constant_per_s, self.delay_s)


@dataclass(frozen=True)
class LateralEquivalent:
    """The lateral LOES with the Dutch roll fitted to a p/δa-stick response.

    Attributes
    ----------
    gain : float
        K (signed).
    numerator_damping_ratio, numerator_frequency_radps : float
        ζφ, ωφ of the numerator quadratic.
    inv_spiral_time_constant_per_s : float
        1/T_S (negative for a divergent spiral).
    spiral_fixed : bool
        True when 1/T_S was fixed by the caller (the default of
        :func:`condition_equivalents`), False when fitted.
    inv_roll_time_constant_per_s, roll_time_constant_s : float
        1/T_R and T_R.
    dutch_roll_damping_ratio, dutch_roll_frequency_radps : float
        ζd, ωd of the equivalent Dutch roll.
    delay_s : float
        Equivalent roll time delay τp.
    mismatch, delay_level, mismatch_noticeable, band_radps, n_frequencies, muad
        As in :class:`PitchEquivalent`.
    rate_output : bool
        True for the roll-rate form (with the numerator's s), False for the
        bank-angle form (module notes).
    """

    gain: float
    numerator_damping_ratio: float
    numerator_frequency_radps: float
    inv_spiral_time_constant_per_s: float
    spiral_fixed: bool
    inv_roll_time_constant_per_s: float
    roll_time_constant_s: float
    dutch_roll_damping_ratio: float
    dutch_roll_frequency_radps: float
    delay_s: float
    mismatch: float
    delay_level: int
    mismatch_noticeable: bool
    band_radps: tuple
    n_frequencies: int
    muad: MuadVerdict = MuadVerdict(True)
    rate_output: bool = True

    def response(self, omega_radps):
        """The LOES frequency response at ``omega_radps``."""
        return lateral_loes(omega_radps, self.gain, self.numerator_damping_ratio, self.numerator_frequency_radps,
                            self.inv_spiral_time_constant_per_s, self.inv_roll_time_constant_per_s,
                            self.dutch_roll_damping_ratio, self.dutch_roll_frequency_radps, self.delay_s,
                            self.rate_output)


def fit_frequencies(band_radps=BAND_RADPS, n=20):
    """``n`` frequencies spaced logarithmically over ``band_radps`` (ends included).

    >>> w = fit_frequencies()
    >>> len(w), float(w[0]), float(w[-1])
    (20, 0.1, 10.0)
    """
    lo, hi = band_radps
    if not (0.0 < lo < hi) or n < 2:
        raise ValueError(f"expected 0 < low < high and n >= 2, got band {band_radps}, n = {n}")
    return np.geomspace(lo, hi, int(n))


def frequency_response(system):
    """A function ω [rad/s] -> complex response of a SISO system.

    Parameters
    ----------
    system : callable, (num, den), (A, B, C, D), or a python-control LTI system
        A callable is used as given (called with an array of ω). ``(num, den)`` are
        polynomial coefficients in s, highest power first. ``(A, B, C, D)`` is a
        state-space model of any order with one input and one output. A
        ``control.StateSpace`` or ``control.TransferFunction`` must be SISO.

    Examples
    --------
    >>> h = frequency_response(([1.0], [1.0, 1.0]))       # 1/(s + 1)
    >>> complex(np.round(h(np.array([1.0]))[0], 6))
    (0.5-0.5j)
    """
    if hasattr(system, "ninputs") and hasattr(system, "noutputs"):
        if system.ninputs != 1 or system.noutputs != 1:
            raise ValueError(f"expected a SISO system, got {system.noutputs} outputs x "
                             f"{system.ninputs} inputs")
        return lambda w: np.asarray(system(1j * np.asarray(w, dtype=float)), dtype=complex).reshape(-1)
    if callable(system):
        return lambda w: np.asarray(system(np.asarray(w, dtype=float)), dtype=complex).reshape(-1)
    if isinstance(system, (tuple, list)) and len(system) == 2:
        num, den = (np.atleast_1d(np.asarray(p, dtype=float)) for p in system)
        return lambda w: np.polyval(num, 1j * np.asarray(w, dtype=float)) / \
            np.polyval(den, 1j * np.asarray(w, dtype=float))
    if isinstance(system, (tuple, list)) and len(system) == 4:
        return _state_space_response(*system)
    raise TypeError("expected a callable, (num, den), (A, B, C, D) or a python-control system, "
                    f"got {type(system).__name__}")


def _state_space_response(A, B, C, D):
    A = np.atleast_2d(np.asarray(A, dtype=float))
    n = A.shape[0]
    B = np.asarray(B, dtype=float).reshape(n, -1)
    C = np.asarray(C, dtype=float).reshape(-1, n)
    D = np.asarray(D, dtype=float).reshape(C.shape[0], B.shape[1])
    if B.shape[1] != 1 or C.shape[0] != 1:
        raise ValueError(f"expected one input and one output, got B {B.shape}, C {C.shape}")

    def response(w):
        w = np.atleast_1d(np.asarray(w, dtype=float))
        M = 1j * w[:, None, None] * np.eye(n) - A                     # (k, n, n)
        x = np.linalg.solve(M, np.broadcast_to(B, (len(w), n, 1)))
        return (C @ x)[:, 0, 0] + D[0, 0]
    return response


def pitch_loes(omega_radps, gain, damping_ratio, natural_frequency_radps, inv_t_theta2_per_s, delay_s):
    """K (s + 1/Tθ2) e^{-τ s} / (s² + 2 ζ ω s + ω²) at s = jω."""
    s = 1j * np.asarray(omega_radps, dtype=float)
    w0 = natural_frequency_radps
    return gain * (s + inv_t_theta2_per_s) * np.exp(-delay_s * s) / (s * s + 2 * damping_ratio * w0 * s + w0 * w0)


def roll_loes(omega_radps, gain, inv_roll_time_constant_per_s, delay_s):
    """K e^{-τ s} / (s + 1/T_R) at s = jω."""
    s = 1j * np.asarray(omega_radps, dtype=float)
    return gain * np.exp(-delay_s * s) / (s + inv_roll_time_constant_per_s)


def lateral_loes(omega_radps, gain, numerator_damping_ratio, numerator_frequency_radps, inv_spiral_per_s,
                 inv_roll_per_s, dutch_roll_damping_ratio, dutch_roll_frequency_radps, delay_s, rate_output=True):
    """K [s] (s² + 2ζφωφ s + ωφ²) e^{-τ s} / ((s + 1/T_S)(s + 1/T_R)(s² + 2ζdωd s + ωd²)) at s = jω.

    The factor s (the roll rate, p = s φ) is there when ``rate_output``; without it
    this is the bank-angle form φ/δa (module notes).
    """
    s = 1j * np.asarray(omega_radps, dtype=float)
    wp, wd = numerator_frequency_radps, dutch_roll_frequency_radps
    num = s * s + 2 * numerator_damping_ratio * wp * s + wp * wp
    den = (s + inv_spiral_per_s) * (s + inv_roll_per_s) * (s * s + 2 * dutch_roll_damping_ratio * wd * s + wd * wd)
    return gain * (s if rate_output else 1.0) * num * np.exp(-delay_s * s) / den


# --- the mismatch: its cost and its envelopes -------------------------------------

def _errors(hos, loes):
    """Gain error [dB] and phase error [deg] of loes against hos (phase wrapped to ±180°)."""
    ratio = loes / hos
    return 20.0 * np.log10(np.abs(ratio)), np.degrees(np.angle(ratio))


def mismatch_cost(hos, loes):
    """The MIL-STD-1797A mismatch M of two responses sampled at the same n frequencies.

    >>> w = fit_frequencies()
    >>> h = roll_loes(w, 2.0, 1.5, 0.05)
    >>> round(float(mismatch_cost(h, h)), 12)
    0.0
    >>> round(float(mismatch_cost(h, 10 ** (1 / 20) * h)), 6)     # 1 dB everywhere: 20
    20.0
    """
    gain_db, phase_deg = _errors(np.asarray(hos), np.asarray(loes))
    return 20.0 / len(gain_db) * float(np.sum(gain_db ** 2 + PHASE_WEIGHT * phase_deg ** 2))


def muad_bounds(omega_radps):
    """The four MUAD envelopes at ``omega_radps`` [rad/s]: {bound: array}, gains in dB, phases in deg.

    The phase of each phase envelope is taken as that of its numerator less that of
    its denominator, each in (0°, 180°) for ω > 0, so no branch of the angle is chosen
    by accident.

    >>> b = muad_bounds([2.5])
    >>> [round(float(b[k][0]), 2) for k in ("gain_upper", "gain_lower", "phase_upper", "phase_lower")]
    [1.31, -1.35, 17.4, -16.35]
    """
    w = np.atleast_1d(np.asarray(omega_radps, dtype=float))
    s = 1j * w
    out = {}
    for name, (num, den, delay) in MUAD_ENVELOPES.items():
        n, d = np.polyval(num, s), np.polyval(den, s)
        if name.startswith("gain"):
            out[name] = 20.0 * np.log10(np.abs(n) / np.abs(d))
        else:
            out[name] = np.degrees(np.angle(n) - np.angle(d) - delay * w)
    return out


def muad_check(omega_radps, hos, loes):
    """Whether the mismatch HOS/LOES stays within the MUAD envelopes at each ``omega_radps``.

    Returns
    -------
    MuadVerdict
        ``within`` and every (frequency, bound) breached.

    Examples
    --------
    >>> w = fit_frequencies()
    >>> h = roll_loes(w, 2.0, 1.5, 0.05)
    >>> muad_check(w, h, h).within
    True
    >>> v = muad_check(w, h * np.exp(-1j * 0.1 * w), h)      # 0.1 s of unmodelled delay
    >>> v.within, sorted({b.bound for b in v.breaches})
    (False, ['phase_lower'])
    >>> [round(b.frequency_radps, 2) for b in v.breaches]     # beyond -44° at 10 rad/s, -16° at 2.5
    [3.79, 4.83, 6.16, 7.85, 10.0]
    """
    w = np.atleast_1d(np.asarray(omega_radps, dtype=float))
    ratio = np.asarray(hos) / np.asarray(loes)
    gain_db, phase_deg = 20.0 * np.log10(np.abs(ratio)), np.degrees(np.angle(ratio))
    bounds = muad_bounds(w)
    breaches = []
    for name, value, above in (("gain_upper", gain_db, True), ("gain_lower", gain_db, False),
                               ("phase_upper", phase_deg, True), ("phase_lower", phase_deg, False)):
        limit = bounds[name]
        out = value > limit if above else value < limit
        breaches += [MuadBreach(name, float(w[i]), float(value[i]), float(limit[i])) for i in np.flatnonzero(out)]
    breaches.sort(key=lambda b: (b.frequency_radps, b.bound))
    return MuadVerdict(within=not breaches, breaches=tuple(breaches))


def _residuals(hos, loes):
    gain_db, phase_deg = _errors(hos, loes)
    scale = math.sqrt(20.0 / len(gain_db))
    return scale * np.concatenate([gain_db, math.sqrt(PHASE_WEIGHT) * phase_deg])


def delay_level(delay_s):
    """Level of an equivalent time delay (MIL-STD-1797A): 1, 2, 3 or 4 (worse than 3).

    >>> [delay_level(t) for t in (0.05, 0.15, 0.22, 0.3)]
    [1, 2, 3, 4]
    """
    from fcs_design.qualities.flying_qualities import level_of

    return level_of(delay_s, tuple((None, bound) for bound in DELAY_LEVEL_BOUNDS_S))


# --- fitting -------------------------------------------------------------------

def _best_log_gain(hos, unit_loes):
    """log|K| minimising the gain part of the cost for a unit-gain LOES (closed form)."""
    return float(np.mean(np.log(np.abs(hos)) - np.log(np.abs(unit_loes))))


def _fit(w, hos, model, unpack, starts, lower, upper, n_best=3):
    """Least squares of the mismatch from the most promising starts.

    ``model(w, sign, *params)`` is the LOES; ``unpack(x)`` its parameters from the
    optimiser's x (x[0] = log|K|, set here in closed form at each start). Every start
    is tried with either sign of K and costed *before* any iteration; only the
    ``n_best`` cheapest are iterated (a wrong sign costs 180° of phase everywhere and
    is never among them), and the iterating stops as soon as two of them end at the
    same cost (the same minimum found twice). Returns (result, sign).
    """
    from scipy.optimize import least_squares

    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    candidates = []
    for x0 in starts:
        x0 = np.clip(np.asarray(x0, dtype=float), lower + 1e-9, upper - 1e-9)
        unit = model(w, 1.0, *unpack(np.r_[0.0, x0[1:]]))
        if not np.all(np.isfinite(unit)) or np.any(unit == 0):
            continue
        x0[0] = np.clip(_best_log_gain(hos, unit), lower[0] + 1e-9, upper[0] - 1e-9)
        for sign in (1.0, -1.0):
            r = _residuals(hos, model(w, sign, *unpack(x0)))
            candidates.append((float(r @ r), sign, x0))
    candidates.sort(key=lambda c: c[0])
    best = None
    for _, sign, x0 in candidates[:n_best]:
        def residual(x, sign=sign):
            return _residuals(hos, model(w, sign, *unpack(x)))
        try:
            result = least_squares(residual, x0, bounds=(lower, upper), method="trf",
                                   x_scale="jac", xtol=1e-10, ftol=1e-12, gtol=1e-10, max_nfev=300)
        except (ValueError, np.linalg.LinAlgError):
            continue
        if best is not None and abs(result.cost - best[0].cost) <= 1e-6 * max(best[0].cost, 1e-12):
            return best if best[0].cost <= result.cost else (result, sign)
        if best is None or result.cost < best[0].cost:
            best = (result, sign)
    if best is None:
        raise RuntimeError("the equivalent-system fit failed from every start")
    return best


def _sampled(system, band_radps, n_frequencies):
    w = fit_frequencies(band_radps, n_frequencies)
    hos = frequency_response(system)(w)
    if hos.shape != w.shape or not np.all(np.isfinite(hos)) or np.any(hos == 0):
        raise ValueError("the response must be finite and non-zero at every fitted frequency")
    return w, hos


def _verdict(w, hos, loes):
    """(cost, MUAD verdict) of a fitted LOES."""
    return mismatch_cost(hos, loes), muad_check(w, hos, loes)


def fit_pitch(system, inv_t_theta2_per_s=None, band_radps=BAND_RADPS, n_frequencies=20, start=None):
    """Fit the pitch-rate LOES to a q/δe-stick response.

    Parameters
    ----------
    system
        The higher-order response, in any form :func:`frequency_response` takes.
    inv_t_theta2_per_s : float, optional
        Fix 1/Tθ2 to this value [1/s] (e.g. the airframe's); fitted when None.
    band_radps : (float, float)
        Fitted band [rad/s].
    n_frequencies : int
        Number of log-spaced frequencies.
    start : (float, float), optional
        (ζ, ω [rad/s]) of a likely short period (e.g. the modal one), added to the
        starts.

    Returns
    -------
    PitchEquivalent

    Examples
    --------
    >>> h = lambda w: pitch_loes(w, -4.0, 0.6, 3.0, 1.2, 0.08)
    >>> fit = fit_pitch(h)
    >>> round(fit.damping_ratio, 4), round(fit.natural_frequency_radps, 4), round(fit.delay_s, 4)
    (0.6, 3.0, 0.08)
    """
    w, hos = _sampled(system, band_radps, n_frequencies)
    fixed = inv_t_theta2_per_s is not None
    if fixed and not inv_t_theta2_per_s > 0:
        raise ValueError(f"expected 1/T_theta2 > 0, got {inv_t_theta2_per_s}")

    def unpack(x):
        z = inv_t_theta2_per_s if fixed else math.exp(x[4])
        return math.exp(x[0]), x[1], math.exp(x[2]), z, x[3]

    def model(w, sign, k, *rest):
        return pitch_loes(w, sign * k, *rest)

    # x = [log|K|, ζ, log ω, τ, (log 1/Tθ2)]
    lower = [-50.0, 0.01, math.log(0.01), 0.0] + ([] if fixed else [math.log(1e-3)])
    upper = [50.0, 5.0, math.log(1000.0), 1.0] + ([] if fixed else [math.log(1000.0)])
    grid = [(0.5, w0) for w0 in (1.0, 4.0)] + ([tuple(start)] if start is not None else [])
    starts = [[0.0, zeta0, math.log(w0), tau0] + ([] if fixed else [math.log(z0)])
              for (zeta0, w0), tau0, z0 in itertools.product(grid, (0.0, 0.1), (None,) if fixed else (0.5, 2.0))]
    result, sign = _fit(w, hos, model, unpack, starts, lower, upper)
    k, zeta, w0, z, tau = unpack(result.x)
    gain = sign * k
    cost, muad = _verdict(w, hos, pitch_loes(w, gain, zeta, w0, z, tau))
    return PitchEquivalent(gain=gain, damping_ratio=float(zeta), natural_frequency_radps=w0,
                           inv_t_theta2_per_s=float(z), inv_t_theta2_fixed=fixed, delay_s=float(tau),
                           mismatch=cost, delay_level=delay_level(tau), mismatch_noticeable=not muad.within,
                           band_radps=(float(w[0]), float(w[-1])), n_frequencies=len(w), muad=muad)


def fit_roll(system, band_radps=BAND_RADPS, n_frequencies=20):
    """Fit the first-order roll-rate LOES K e^{-τ s}/(s + 1/T_R) to a p/δa-stick response.

    The first-order form holds where the Dutch roll is not excited by the aileron
    (|φ/β| small, or ωφ ≈ ωd); a response with a marked Dutch-roll content fits
    poorly, and is then flagged by ``mismatch_noticeable`` when the mismatch leaves
    the MUAD envelopes. :func:`fit_lateral` keeps the Dutch roll.

    Examples
    --------
    >>> fit = fit_roll(([3.0], [1.0, 2.0]))               # 3/(s + 2), no delay
    >>> round(fit.roll_time_constant_s, 4), round(fit.delay_s, 6), fit.delay_level
    (0.5, 0.0, 1)
    """
    w, hos = _sampled(system, band_radps, n_frequencies)

    def unpack(x):
        return math.exp(x[0]), math.exp(x[1]), x[2]

    def model(w, sign, k, *rest):
        return roll_loes(w, sign * k, *rest)

    # x = [log|K|, log 1/T_R, τ]
    lower = [-50.0, math.log(1e-3), 0.0]
    upper = [50.0, math.log(1000.0), 1.0]
    starts = [[0.0, math.log(inv_tr0), tau0] for inv_tr0, tau0 in itertools.product((0.3, 1.0, 3.0, 10.0), (0.0, 0.1))]
    result, sign = _fit(w, hos, model, unpack, starts, lower, upper)
    k, inv_tr, tau = unpack(result.x)
    gain = sign * k
    cost, muad = _verdict(w, hos, roll_loes(w, gain, inv_tr, tau))
    return RollEquivalent(gain=gain, inv_roll_time_constant_per_s=inv_tr, roll_time_constant_s=1.0 / inv_tr,
                          delay_s=float(tau), mismatch=cost, delay_level=delay_level(tau),
                          mismatch_noticeable=not muad.within,
                          band_radps=(float(w[0]), float(w[-1])), n_frequencies=len(w), muad=muad)


def _numerator_start(w, hos, den, tau):
    """(ζφ, ωφ) of the quadratic K (s² + a s + b) best matching hos·den·e^{τs} (linear least squares).

    With the poles and the delay set, the numerator is linear in (K, K a, K b); its
    relative error is minimised, so every frequency counts alike, as in the cost.
    Returns None when the quadratic found has no positive ωφ².
    """
    s = 1j * w
    target = hos * den * np.exp(tau * s)
    basis = np.stack([s * s, s, np.ones_like(s)], axis=1) / target[:, None]
    M = np.concatenate([basis.real, basis.imag])
    rhs = np.concatenate([np.ones(len(w)), np.zeros(len(w))])
    (k2, k1, k0), *_ = np.linalg.lstsq(M, rhs, rcond=None)
    if k2 == 0 or not k0 / k2 > 0:
        return None
    wp = math.sqrt(k0 / k2)
    return k1 / k2 / (2.0 * wp), wp


def fit_lateral(system, inv_spiral_time_constant_per_s=0.0, start=None, band_radps=BAND_RADPS,
                n_frequencies=20, rate_output=True):
    """Fit the lateral LOES with the Dutch roll to a p/δa-stick response (module notes).

    Parameters
    ----------
    system
        The higher-order response, in any form :func:`frequency_response` takes.
    inv_spiral_time_constant_per_s : float or None
        1/T_S [1/s], fixed (the default 0: a neutral spiral); None fits it too
        (within ±1 1/s), which is ill-posed when the spiral root is far below the
        band (module notes).
    start : dict, optional
        A likely answer to start from, e.g. the modal values:
        ``{"inv_roll_per_s": .., "dutch_roll_damping_ratio": .., "dutch_roll_frequency_radps": ..}``.
        The numerator's start is solved for (linear least squares) at each start.
    band_radps, n_frequencies
        As in :func:`fit_pitch`.
    rate_output : bool
        True (default): the roll-rate form, for p/δa. False: the form without the
        numerator's s, for φ/δa (module notes).

    Returns
    -------
    LateralEquivalent

    Examples
    --------
    >>> h = lambda w: lateral_loes(w, 20.0, 0.25, 2.5, 0.02, 1.5, 0.2, 3.0, 0.06)
    >>> f = fit_lateral(h, inv_spiral_time_constant_per_s=0.02)
    >>> [round(v, 4) for v in (f.roll_time_constant_s, f.dutch_roll_damping_ratio,
    ...                        f.dutch_roll_frequency_radps, f.delay_s)]
    [0.6667, 0.2, 3.0, 0.06]
    """
    w, hos = _sampled(system, band_radps, n_frequencies)
    free_spiral = inv_spiral_time_constant_per_s is None

    def unpack(x):
        spiral = x[7] if free_spiral else inv_spiral_time_constant_per_s
        return (math.exp(x[0]), x[1], math.exp(x[2]), spiral, math.exp(x[3]), x[4], math.exp(x[5]), x[6])

    def model(w, sign, k, *rest):
        return lateral_loes(w, sign * k, *rest, rate_output=rate_output)

    # x = [log|K|, ζφ, log ωφ, log 1/T_R, ζd, log ωd, τ, (1/T_S)]
    lower = [-50.0, -1.0, math.log(0.01), math.log(1e-3), -0.5, math.log(0.05), 0.0] + ([-1.0] if free_spiral else [])
    upper = [50.0, 5.0, math.log(1000.0), math.log(1000.0), 3.0, math.log(100.0), 1.0] + ([1.0] if free_spiral else [])
    spiral0 = 0.0 if free_spiral else inv_spiral_time_constant_per_s
    guesses = [(inv_r, 0.3, w_d) for inv_r, w_d in itertools.product((0.5, 2.0, 8.0), (1.0, 3.0))]
    if start is not None:
        guesses.insert(0, (start["inv_roll_per_s"], start["dutch_roll_damping_ratio"],
                           start["dutch_roll_frequency_radps"]))
    starts = []
    for (inv_r, zeta_d, w_d), tau in itertools.product(guesses, (0.0, 0.05)):
        inv_r, zeta_d, w_d = max(inv_r, 1.1e-3), min(max(zeta_d, -0.49), 2.9), max(w_d, 0.051)
        s = 1j * w
        den = (s + spiral0) * (s + inv_r) * (s * s + 2 * zeta_d * w_d * s + w_d * w_d) / (s if rate_output else 1.0)
        numerator = _numerator_start(w, hos, den, tau) or (zeta_d, w_d)
        zeta_p, w_p = min(max(numerator[0], -0.99), 4.9), min(max(numerator[1], 0.011), 999.0)
        starts.append([0.0, zeta_p, math.log(w_p), math.log(inv_r), zeta_d, math.log(w_d), tau]
                      + ([spiral0] if free_spiral else []))
    result, sign = _fit(w, hos, model, unpack, starts, lower, upper)
    k, zeta_p, w_p, spiral, inv_r, zeta_d, w_d, tau = unpack(result.x)
    gain = sign * k
    cost, muad = _verdict(w, hos, lateral_loes(w, gain, zeta_p, w_p, spiral, inv_r, zeta_d, w_d, tau, rate_output))
    return LateralEquivalent(
        gain=gain, numerator_damping_ratio=float(zeta_p), numerator_frequency_radps=w_p,
        inv_spiral_time_constant_per_s=float(spiral), spiral_fixed=not free_spiral,
        inv_roll_time_constant_per_s=inv_r, roll_time_constant_s=1.0 / inv_r,
        dutch_roll_damping_ratio=float(zeta_d), dutch_roll_frequency_radps=w_d, delay_s=float(tau),
        mismatch=cost, delay_level=delay_level(tau), mismatch_noticeable=not muad.within,
        band_radps=(float(w[0]), float(w[-1])), n_frequencies=len(w), muad=muad, rate_output=rate_output)


# --- grading one closed loop -----------------------------------------------------

# The equivalents are graded by the same criteria, on the same MIL-F-8785C rows, as the modes
# (fcs_design.qualities.criteria and the one bounds implementation of flying_qualities).

def _pitch_level(zeta, cap, spec):
    from fcs_design.qualities.flying_qualities import grade_values

    return grade_values("short_period", {"damping_ratio": zeta, "cap": cap}, spec).level


def _roll_level(time_constant_s, spec):
    from fcs_design.qualities.criteria.roll_mode import grade_roll

    return grade_roll(_Equivalent(eigenvalues=(), time_constant_s=time_constant_s), spec).level


def _dutch_roll_level(zeta, omega, phi_beta, spec):
    """Table VI's minima (ζd, ωd, and ζd·ωd with the φ/β increase) on the equivalent's ζd, ωd."""
    from fcs_design.qualities.criteria.dutch_roll import grade_dutch_roll

    return grade_dutch_roll(_Equivalent(damping_ratio=zeta, natural_frequency_radps=omega,
                                        phi_beta_ratio=phi_beta), spec).level


@dataclass(frozen=True)
class _Equivalent:
    """An equivalent system's parameters, read by the modal criteria as a mode would be."""

    damping_ratio: float | None = None
    natural_frequency_radps: float | None = None
    phi_beta_ratio: float | None = None
    time_constant_s: float | None = None
    eigenvalues: tuple = ()
    shape: str = "oscillatory"
    note: str | None = None


def _worst(*levels):
    known = [lv for lv in levels if lv is not None]
    return max(known) if known else None


def _siso(model, output, surface):
    C = np.zeros((1, model.A.shape[0]))
    C[0, model.states.index(output)] = 1.0
    return (model.A, model.B[:, [model.inputs.index(surface)]], C, np.zeros((1, 1)))


ROLL_FORMS = ("dutch_roll", "first_order")


def condition_equivalents(modal, spec, roll_form="dutch_roll"):
    """The pitch and roll LOES of one closed loop, graded, beside its modal grades.

    Parameters
    ----------
    modal : fcs_design.qualities.analysis.ModalAnalysis
        The closed loop (states: airframe then elements; inputs: surface commands).
    spec : fcs_design.qualities.flying_qualities.FlyingQualitiesSpec
        The class, category and flight phase whose MIL-F-8785C rows grade the equivalents.
    roll_form : str
        ``dutch_roll`` (default): :func:`fit_lateral`, started from the closed loop's
        modes, its spiral fixed to the closed loop's spiral root; it falls back to
        the first-order form (and says so in ``form``) where the closed loop has no
        identified roll, real spiral and oscillatory Dutch-roll modes (e.g. a coupled
        roll-spiral oscillation). A roll coupled with the aileron actuator into a pair
        is fitted in this form, started from the pair's real part. ``first_order``:
        :func:`fit_roll`.

    Returns
    -------
    ConditionEquivalents
        ``pitch`` and ``roll`` (None for an axis without its surface; results.json holds
        them as ``{"pitch": {...}, "roll": {...}}``, :mod:`fcs_design.io.results`). Each gives the equivalents, the mismatch cost, the MUAD verdict
        (``mismatch_noticeable`` and ``muad`` with the breaches), the delay and its
        level, the equivalent's level (the worse of its parameters' and its delay's)
        and the modal level, with ``levels_agree``.
    """
    if roll_form not in ROLL_FORMS:
        raise ValueError(f"roll_form must be one of {ROLL_FORMS}, got {roll_form!r}")
    pitch = roll = None
    lon, lat = modal.longitudinal, modal.lateral
    if lon is not None and "elevator" in lon.inputs and lon.n_alpha_g_per_rad:
        pitch = _pitch_record(modal, spec)
    if lat is not None and "aileron" in lat.inputs:
        dr, roll, spiral = modal.dutch_roll, modal.roll_subsidence, modal.spiral
        # a roll root coupled with the aileron actuator into a well-damped pair is still the
        # roll (the check grades it by its real part): the LOES is what measures it then
        modes_known = (roll is not None and all(m is not None and m.shape == shape
                                                for m, shape in ((dr, "oscillatory"), (spiral, "real"))))
        if roll_form == "dutch_roll" and modes_known:
            roll = _lateral_record(modal, spec)
        else:
            roll = _first_order_record(modal, spec)
            if roll_form == "dutch_roll":
                roll = dataclasses.replace(roll, note="first-order form: the closed loop has no identified roll, "
                                           "real spiral and oscillatory Dutch-roll modes to start the Dutch-roll "
                                           "form from")
    return ConditionEquivalents(pitch, roll)


@dataclass(frozen=True)
class GradedPitch:
    """The graded pitch LOES of one closed loop (q per elevator command), beside its modal level."""

    damping_ratio: float
    natural_frequency_radps: float
    cap: float
    inv_t_theta2_per_s: float
    delay_s: float
    delay_level: int
    mismatch: float
    mismatch_noticeable: bool
    muad: object                 # MuadVerdict
    level: int
    modal_level: int | None
    levels_agree: bool


@dataclass(frozen=True)
class GradedFirstOrderRoll:
    """The graded first-order roll LOES (p per aileron command)."""

    form: str
    roll_time_constant_s: float
    delay_s: float
    delay_level: int
    mismatch: float
    mismatch_noticeable: bool
    muad: object
    level: int
    modal_level: int | None
    levels_agree: bool
    note: str | None = None      # why the Dutch-roll form was not fitted, when it was asked


@dataclass(frozen=True)
class GradedLateral:
    """The graded lateral LOES with the Dutch roll (p per aileron command)."""

    form: str
    roll_time_constant_s: float
    dutch_roll_damping_ratio: float
    dutch_roll_frequency_radps: float
    dutch_roll_zeta_omega_radps: float
    numerator_damping_ratio: float
    numerator_frequency_radps: float
    inv_spiral_time_constant_per_s: float
    spiral_fixed: bool
    delay_s: float
    delay_level: int
    mismatch: float
    mismatch_noticeable: bool
    muad: object
    roll_level: int
    dutch_roll_level: int
    level: int
    modal_roll_level: int | None
    modal_dutch_roll_level: int | None
    modal_level: int | None
    levels_agree: bool


@dataclass(frozen=True)
class ConditionEquivalents:
    """One condition's equivalent systems: ``pitch`` and ``roll`` (None where the axis or surface is absent)."""

    pitch: GradedPitch | None = None
    roll: GradedFirstOrderRoll | GradedLateral | None = None

    def items(self):
        """(axis, equivalent) of those fitted, pitch first."""
        return tuple((axis, e) for axis, e in (("pitch", self.pitch), ("roll", self.roll)) if e is not None)


def _pitch_record(modal, spec):
    lon, sp = modal.longitudinal, modal.short_period
    start = None
    if sp is not None and sp.damping_ratio is not None and sp.natural_frequency_radps is not None:
        start = (min(max(sp.damping_ratio, 0.02), 4.9), sp.natural_frequency_radps)
    e = fit_pitch(_siso(lon, "q", "elevator"), start=start)
    cap = e.natural_frequency_radps**2 / lon.n_alpha_g_per_rad
    level = max(_pitch_level(e.damping_ratio, cap, spec), e.delay_level)
    modal_level = None if modal.grade.short_period is None else modal.grade.short_period.level
    return GradedPitch(e.damping_ratio, e.natural_frequency_radps, cap, e.inv_t_theta2_per_s, e.delay_s,
                           e.delay_level, e.mismatch, e.mismatch_noticeable, e.muad, level, modal_level,
                           level == modal_level)


def _first_order_record(modal, spec):
    e = fit_roll(_siso(modal.lateral, "p", "aileron"))
    level = max(_roll_level(e.roll_time_constant_s, spec), e.delay_level)
    modal_level = None if modal.grade.roll_subsidence is None else modal.grade.roll_subsidence.level
    return GradedFirstOrderRoll("first_order", e.roll_time_constant_s, e.delay_s, e.delay_level, e.mismatch,
                                    e.mismatch_noticeable, e.muad, level, modal_level, level == modal_level)


def _lateral_record(modal, spec):
    dr, roll, spiral = modal.dutch_roll, modal.roll_subsidence, modal.spiral
    start = {"inv_roll_per_s": -roll.eigenvalues[0].real, "dutch_roll_damping_ratio": dr.damping_ratio,
             "dutch_roll_frequency_radps": dr.natural_frequency_radps}
    e = fit_lateral(_siso(modal.lateral, "p", "aileron"),
                    inv_spiral_time_constant_per_s=-spiral.eigenvalues[0].real, start=start)
    # the LOES does not give φ/β: Table VI's increase uses the closed loop's modal |φ/β|
    roll_level = _roll_level(e.roll_time_constant_s, spec)
    dutch_level = _dutch_roll_level(e.dutch_roll_damping_ratio, e.dutch_roll_frequency_radps,
                                    dr.phi_beta_ratio, spec)
    level = max(roll_level, dutch_level, e.delay_level)
    g = modal.grade
    modal_roll = None if g.roll_subsidence is None else g.roll_subsidence.level
    modal_dutch = None if g.dutch_roll is None else g.dutch_roll.level
    modal_level = _worst(modal_roll, modal_dutch)
    return GradedLateral("dutch_roll", e.roll_time_constant_s, e.dutch_roll_damping_ratio,
                             e.dutch_roll_frequency_radps, e.dutch_roll_damping_ratio * e.dutch_roll_frequency_radps,
                             e.numerator_damping_ratio, e.numerator_frequency_radps,
                             e.inv_spiral_time_constant_per_s, e.spiral_fixed, e.delay_s, e.delay_level, e.mismatch,
                             e.mismatch_noticeable, e.muad, roll_level, dutch_level, level, modal_roll, modal_dutch,
                             modal_level, level == modal_level)
