"""OLOP: the open-loop onset point of every rate-limited actuator (Duda's rate-limit PIO criterion).

Duda (*Prediction of pilot-in-the-loop oscillations due to rate saturation*, Journal of
Guidance, Control and Dynamics 20(3), 1997): with the pilot closing the attitude loop as
a pure gain, the **onset frequency** ω_onset is the lowest frequency at which the rate
limiter's input, for a full-stick sinusoid, reaches the rate limit; the **OLOP** is the
open-loop frequency response of the loop broken at the rate limiter (pilot, laws,
airframe, the other elements closed) at ω_onset, read on a Nichols chart (gain [dB],
phase [deg]). An OLOP far above the chart's −180 deg region warns of a PIO when the
actuator saturates in rate.

Here, for each first-order actuator with a rate limit (the rate limiter's input is
ωa (u − δ), u = pilot + K·signal): the pilot's gain makes the pilot-aircraft attitude
loop (θ for the elevator, φ for the aileron) cross over at the attitude's bandwidth
ω_BW (:mod:`fcs_design.qualities.criteria.bandwidth`); the rudder has no attitude loop,
its OLOP is read with the pilot out of the loop (the yaw damper's loop alone) and a
full-pedal input. A loop whose rate limiter input never reaches the limit below
300 rad/s has no onset point (said).

Duda's Nichols-chart boundary **was not found** in the sources searched: the OLOP of
each actuator is computed and reported (results.json and the report), with no Level;
the criterion does not gate.
"""

from __future__ import annotations

import math

import numpy as np

from fcs_design.qualities.criteria.base import Criterion
from fcs_design.qualities.flying_qualities import mode_grade

__all__ = ["OpenLoopOnsetPoint", "olop", "ATTITUDE"]

ATTITUDE = {"elevator": ("longitudinal", "theta", "q"), "aileron": ("lateral", "phi", "p"),
            "rudder": ("lateral", None, None)}


def _tf(A, b, c, d, w):
    from fcs_design.qualities.pilot_paths import frequency_response

    return frequency_response(A, b, c, d, w)


def olop(path, surface, rate_limit_radps, full_deflection_rad, pilot_gain, attitude, w):
    """(ω_onset [rad/s] or None, OLOP gain [dB], OLOP phase [deg]) of ``surface``'s rate limiter.

    ``path`` is the axis's closed loop (laws closed) per pilot input; the pilot adds
    ``pilot_gain`` × (command − attitude) to the surface (``attitude`` None: no pilot loop).
    """
    i = path.states.index(f"actuator_{surface}")
    b = np.asarray(path.inputs[surface], dtype=float)
    A = np.array(path.A, dtype=float)
    if attitude is not None and pilot_gain:
        c_att = np.zeros(len(path.states))
        c_att[path.states.index(attitude)] = 1.0
        A = A - pilot_gain * np.outer(b, c_att)              # the pilot closes the attitude loop
    # rate limiter input e = row i of the loop (ωa (u − δ)): from a full-stick sinusoid at the stick
    Fe = _tf(A, b, A[i], b[i], w)
    reach = np.flatnonzero(np.abs(Fe) * full_deflection_rad >= rate_limit_radps)
    if reach.size == 0:
        return None, None, None
    k = int(reach[0])
    if k == 0:
        w_on = float(w[0])
    else:
        g0, g1 = np.abs(Fe[k - 1]) * full_deflection_rad, np.abs(Fe[k]) * full_deflection_rad
        lw0, lw1 = math.log(w[k - 1]), math.log(w[k])
        w_on = math.exp(lw0 + (lw1 - lw0) * (rate_limit_radps - g0) / (g1 - g0))
    # the loop broken at the rate limiter's output r (δ' = r): e = row i with δ' replaced by r
    Ar = A.copy()
    Ar[i] = 0.0
    br = np.zeros(len(path.states))
    br[i] = 1.0
    G = _tf(Ar, br, A[i], 0.0, np.array([w_on]))[0]
    L = -G                                                  # negative-feedback convention: e = −L r
    return w_on, 20.0 * math.log10(abs(L)), math.degrees(math.atan2(L.imag, L.real)) % 360.0 - 360.0


class OpenLoopOnsetPoint(Criterion):
    name, title, axis = "olop", "OLOP (rate-limit onset, Duda)", None
    source = "Duda (1997) open-loop onset point; its Nichols boundary not found: reported only"
    needs = frozenset({"pilot_paths"})
    gating = False

    def measure(self, evidence, elements):
        from fcs_design.qualities.authority import pilot_command_rad
        from fcs_design.qualities.criteria.bandwidth import path_bandwidth
        from fcs_design.qualities.pilot_paths import FREQUENCIES_RADPS

        out = {}
        for surface, (axis, attitude, rate) in ATTITUDE.items():
            path = (evidence.pilot_paths or {}).get(axis)
            a = None if elements is None else elements.actuator(surface)
            if path is None or a is None or a.rate_limit_radps is None or a.natural_frequency_radps is not None \
                    or f"actuator_{surface}" not in path.states:
                continue
            w = FREQUENCIES_RADPS
            gain = 0.0
            if attitude is not None:
                G = path.response(attitude, surface, w)
                bw = path_bandwidth(path, attitude, rate, surface)["omega_bw_radps"]
                if bw is None:
                    continue
                at = complex(np.interp(math.log(bw), np.log(w), G.real) + 1j * np.interp(math.log(bw), np.log(w), G.imag))
                gain = 1.0 / abs(at) * (1.0 if _negative_feedback_sign(path, surface, attitude) > 0 else -1.0)
            w_on, g_db, ph = olop(path, surface, a.rate_limit_radps, pilot_command_rad(surface, elements), gain,
                                  attitude, w)
            out[f"{surface}.onset_frequency_radps"] = w_on
            out[f"{surface}.olop_gain_db"] = g_db
            out[f"{surface}.olop_phase_deg"] = ph
            out[f"{surface}.pilot_gain"] = gain
        return out

    def _values(self, evidence):
        paths = evidence.pilot_paths or {}
        first = next(iter(paths.values()))
        return first.memo("olop", lambda: self.measure(evidence, first.elements))

    def evaluate(self, evidence, spec):
        if not evidence.pilot_paths:
            return None
        return grade_olop(self._values(evidence))

    def values(self, evidence, grade):
        return dict(self._values(evidence)) if evidence.pilot_paths else {}


def _negative_feedback_sign(path, surface, attitude):
    """+1 where a positive surface command raises the attitude (the pilot then feeds back −attitude)."""
    t = np.array([0.0, 0.5])
    x = path.step(surface, 1.0, t)
    return 1.0 if x[-1, path.states.index(attitude)] >= 0 else -1.0


def grade_olop(values):
    surfaces = sorted({k.split(".")[0] for k in values})
    if not surfaces:
        return mode_grade("olop", [], ["no first-order actuator with a rate limit in the loop: no onset point"])
    notes = []
    for s in surfaces:
        w = values.get(f"{s}.onset_frequency_radps")
        if w is None:
            notes.append(f"{s}: the rate limit is not reached by a full-stick sinusoid below 300 rad/s: no onset")
        else:
            notes.append(f"{s}: onset {w:.3g} rad/s, OLOP {values[f'{s}.olop_gain_db']:.3g} dB at "
                         f"{values[f'{s}.olop_phase_deg']:.4g} deg")
    notes.append("Duda's boundary not found: reported, not graded")
    return mode_grade("olop", [], notes)
