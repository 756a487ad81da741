"""Attitude bandwidth and phase delay: MIL-STD-1797A 4.2.1.2 (pitch) and the roll counterpart.

Read from the closed loop's frequency response of the attitude per pilot input
(θ/δe, φ/δa through :mod:`fcs_design.qualities.pilot_paths`: actuators, sensors,
filters and the delay's Padé states inside), as the bandwidth criterion defines it
(MIL-STD-1797A 4.2.1.2, Hoh and Hodgkinson, "Bandwidth — a criterion for highly
augmented airplanes", AGARD-CP-333):

* ω180: the frequency of −180 deg phase;
* ω_BW,phase: of −135 deg (45 deg phase margin for the pilot's pure gain);
* ω_BW,gain: where the gain is 6 dB above its value at ω180;
* ω_BW = the lesser of the two (a rate-response type is normally phase-limited; the
  lesser is the conservative reading and is said in the values);
* τ_p = −(Φ(2 ω180) + 180 deg) / (2 ω180) [s], Φ in rad.

Boundaries: Category A, Level 1 ω_BW >= 6.5 rad/s with τ_p <= 0.12 s; Category C,
Level 1 ω_BW >= 2.5 rad/s with τ_p <= 0.12 s — the rectangular Level 1 boxes as the
figure of 4.2.1.2 is commonly reproduced; the Level 2 limits applied (τ_p <= 0.20 s,
ω_BW >= 4.0 / 1.5 rad/s in A / C) are **unverified**: the figure itself was not found
in the sources searched (only a later, curved, "to be checked" boundary set). Category B
has no bandwidth boundary: not graded. Roll-attitude bandwidth (MIL-STD-1797A 4.5.1.x):
its boundaries were **not found**; ω_BW and τ_p of φ/δa are computed and reported, with
no Level.

Neither gates ``ready`` (the boundaries are not verified); both are in results.json and
the report, with the chart of τ_p against ω_BW.
"""

from __future__ import annotations

import math

import numpy as np

from fcs_design.qualities.criteria._tables import check_max, check_min
from fcs_design.qualities.criteria.base import Criterion
from fcs_design.qualities.flying_qualities import mode_grade

__all__ = ["PitchBandwidth", "RollBandwidth", "attitude_bandwidth", "BANDWIDTH_BOUNDS", "Bandwidth"]

# category -> ((ω_BW minimum at Levels 1, 2, 3) [rad/s], (τ_p maximum at Levels 1, 2, 3) [s])
BANDWIDTH_BOUNDS = {"A": ((6.5, 4.0, None), (0.12, 0.20, None)),
                    "C": ((2.5, 1.5, None), (0.12, 0.20, None))}
_SEARCH_FROM_RADPS = 0.3     # crossings are sought above the phugoid (its phase swing is not the pilot's)


class Bandwidth(dict):
    """{omega_180_radps, omega_bw_phase_radps, omega_bw_gain_radps, omega_bw_radps, phase_delay_s}."""


def _crossing(omega, y, level):
    """First frequency (log-interpolated) at which ``y`` falls through ``level``, or None."""
    below = np.flatnonzero((y[:-1] > level) & (y[1:] <= level))
    if below.size == 0:
        return None
    k = int(below[0])
    w0, w1, y0, y1 = math.log(omega[k]), math.log(omega[k + 1]), y[k], y[k + 1]
    return math.exp(w0 + (w1 - w0) * (level - y0) / (y1 - y0))


def _phase_deg(omega, G):
    """Unwrapped phase [deg], anchored so that it lies in (−360, 0] at the search start."""
    phase = np.degrees(np.unwrap(np.angle(G)))
    k = int(np.searchsorted(omega, _SEARCH_FROM_RADPS))
    return phase - 360.0 * math.ceil(phase[k] / 360.0)


def attitude_bandwidth(omega, G, rate=None):
    """The bandwidth and phase delay of an attitude response ``G`` over ``omega`` [rad/s].

    ``rate``: the matching rate response, whose low-frequency sign orients G (a nose-up
    input may be a negative deflection); default: G's own.
    """
    omega = np.asarray(omega, dtype=float)
    G = np.asarray(G, dtype=complex)
    k = int(np.searchsorted(omega, _SEARCH_FROM_RADPS))
    ref = (1j * omega[k] * G[k]) if rate is None else rate[k]
    G = G * (-1.0 if ref.real < 0 else 1.0)
    phase = _phase_deg(omega, G)
    gain = 20.0 * np.log10(np.maximum(np.abs(G), 1e-300))
    w, ph, gn = omega[k:], phase[k:], gain[k:]
    w180 = _crossing(w, ph, -180.0)
    wphase = _crossing(w, ph, -135.0)
    wgain = tau = None
    if w180 is not None:
        g180 = float(np.interp(math.log(w180), np.log(w), gn))
        wgain = _crossing(w, gn, g180 + 6.0)
        if 2.0 * w180 <= omega[-1]:
            p2 = float(np.interp(math.log(2.0 * w180), np.log(omega), phase))
            tau = -math.radians(p2 + 180.0) / (2.0 * w180)
    candidates = [x for x in (wphase, wgain) if x is not None]
    return Bandwidth(omega_180_radps=w180, omega_bw_phase_radps=wphase, omega_bw_gain_radps=wgain,
                     omega_bw_radps=min(candidates) if candidates else None, phase_delay_s=tau)


def _response(evidence, axis, attitude, rate, surface):
    path = (evidence.pilot_paths or {}).get(axis)
    if path is None or surface not in path.inputs or attitude not in path.states:
        return None
    return path_bandwidth(path, attitude, rate, surface)


def path_bandwidth(path, attitude, rate, surface):
    """:func:`attitude_bandwidth` of a pilot path's attitude/surface over :data:`FREQUENCIES_RADPS`,
    once per path (bandwidth, dropback and OLOP read the same one): callers must not modify it."""
    from fcs_design.qualities.pilot_paths import FREQUENCIES_RADPS

    w = FREQUENCIES_RADPS
    return path.memo(("bandwidth", attitude, rate, surface), lambda: attitude_bandwidth(
        w, path.response(attitude, surface, w), path.response(rate, surface, w)))


class PitchBandwidth(Criterion):
    name, title, axis = "pitch_bandwidth", "Pitch-attitude bandwidth and phase delay", "longitudinal"
    source = "MIL-STD-1797A 4.2.1.2 (bandwidth, Hoh); Level 1 boxes as commonly reproduced, Level 2 unverified"
    needs = frozenset({"pilot_paths"})
    gating = False
    remedy = ("a pitch-rate damper leaves the short period's frequency about where it was: pitch feedback of "
              "alpha and design.pitch_bandwidth: {designed: true} pose it (as seed_fighter_combat_full does)")

    def applies(self, spec):
        return spec.category in BANDWIDTH_BOUNDS

    def evaluate(self, evidence, spec):
        bw = _response(evidence, "longitudinal", "theta", "q", "elevator")
        if bw is None:
            return None
        return grade_bandwidth(self.name, bw, BANDWIDTH_BOUNDS[spec.category])

    def values(self, evidence, grade):
        return dict(_response(evidence, "longitudinal", "theta", "q", "elevator") or {})


def grade_bandwidth(name, bw, bounds):
    w_min, tau_max = bounds
    notes = ["omega_BW is the lesser of the phase and gain bandwidths"]
    checks = [check_min("omega_bw_radps", bw["omega_bw_radps"], w_min, " rad/s")]
    tau = bw["phase_delay_s"]
    if tau is None:
        notes.append("no -180 deg crossing (or 2 omega_180 beyond the frequencies computed): "
                     "phase delay taken as 0")
        tau = 0.0
    checks.append(check_max("phase_delay_s", tau, tau_max, " s"))
    return mode_grade(name, checks, notes)


class RollBandwidth(Criterion):
    name, title, axis = "roll_bandwidth", "Roll-attitude bandwidth and phase delay", "lateral"
    source = "MIL-STD-1797A 4.5.1.x (roll-attitude bandwidth): boundaries not found, reported only"
    needs = frozenset({"pilot_paths"})
    gating = False

    def evaluate(self, evidence, spec):
        bw = _response(evidence, "lateral", "phi", "p", "aileron")
        if bw is None:
            return None
        return mode_grade(self.name, [], [f"omega_BW = {_fmt(bw['omega_bw_radps'])} rad/s, tau_p = "
                                          f"{_fmt(bw['phase_delay_s'])} s; no boundary found: not graded"])

    def values(self, evidence, grade):
        return dict(_response(evidence, "lateral", "phi", "p", "aileron") or {})


def _fmt(x):
    return "n/a" if x is None else f"{x:.4g}"
