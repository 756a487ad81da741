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
    i, b, A = _pilot_closed(path, surface, pilot_gain, attitude)
    # rate limiter input e = row i of the loop (ωa (u − δ)): from a full-stick sinusoid at the stick
    w_on = _onset(_tf(A, b, A[i], b[i], w), w, full_deflection_rad, rate_limit_radps)
    if w_on is None:
        return None, None, None
    Ar, br = _broken(A, i)
    return (w_on, *_olop_point(_tf(Ar, br, A[i], 0.0, np.array([w_on]))[0]))


def olop_many(jobs, w):
    """:func:`olop` of many ``(path, surface, rate_limit_radps, full_deflection_rad, pilot_gain,
    attitude)`` at once: the eigen-decompositions and frequency responses of all the loops of one
    size in stacked numpy calls (LAPACK matrix by matrix, the same numbers as :func:`olop`'s bit
    for bit: ``tests/test_pilot_paths_batched.py``); a loop with ill-conditioned eigenvectors
    takes :func:`olop`'s per-frequency solves."""
    closed = [_pilot_closed(p, s, g, att) for p, s, _, _, g, att in jobs]
    Fe = _tf_many([(A, b, A[i], b[i]) for i, b, A in closed], lambda k: w)
    onsets = [_onset(Fe[k], w, job[3], job[2]) for k, job in enumerate(jobs)]
    hit = [k for k, w_on in enumerate(onsets) if w_on is not None]
    broken = [(*_broken(closed[k][2], closed[k][0]), closed[k][2][closed[k][0]], 0.0) for k in hit]
    G = _tf_many(broken, lambda j: np.array([onsets[hit[j]]]))
    out = [(None, None, None)] * len(jobs)
    for j, k in enumerate(hit):
        out[k] = (onsets[k], *_olop_point(G[j][0]))
    return out


def _tf_many(systems, omega_of):
    """[c (jωI − A)⁻¹ b + d over omega_of(k)] of many (A, b, c, d), as :func:`_tf` computes each."""
    from fcs_design.qualities.pilot_paths import eig_stack

    out = [None] * len(systems)
    by_size = {}
    for k, (A, _, _, _) in enumerate(systems):
        by_size.setdefault(A.shape[0], []).append(k)
    for ks in by_size.values():
        try:
            modes = eig_stack(np.stack([systems[k][0] for k in ks]))
        except np.linalg.LinAlgError:
            modes = None
        if modes is None:
            for k in ks:
                out[k] = _tf(*systems[k], omega_of(k))
            continue
        lam = np.stack([m[0].astype(complex) for m in modes])
        V = np.stack([m[1].astype(complex) for m in modes])
        well = [m[2] for m in modes]
        good = [j for j in range(len(ks)) if well[j]]
        for j in range(len(ks)):
            if not well[j]:
                k = ks[j]
                out[k] = _tf(*systems[k], omega_of(k))
        if not good:
            continue
        Vg, lg = V[good], lam[good]
        b = np.stack([np.asarray(systems[ks[j]][1], dtype=complex) for j in good])
        c = np.stack([np.asarray(systems[ks[j]][2], dtype=complex) for j in good])
        z = np.linalg.solve(Vg, b[..., None])[..., 0]
        r = (c[:, None, :] @ Vg)[:, 0, :] * z
        wk = np.stack([np.asarray(omega_of(ks[j]), dtype=float) for j in good])
        G = (r[:, None, :] / (1j * wk[:, :, None] - lg[:, None, :])).sum(axis=2)
        for jj, j in enumerate(good):
            out[ks[j]] = G[jj] + systems[ks[j]][3]
    return out


def _pilot_closed(path, surface, pilot_gain, attitude):
    """(row i of the actuator, the pilot's column b, the loop with the pilot's attitude loop closed)."""
    i = path.states.index(f"actuator_{surface}")
    b = np.asarray(path.inputs[surface], dtype=float)
    A = np.array(path.A, dtype=float)
    if attitude is not None and pilot_gain:
        c_att = np.zeros(len(path.states))
        c_att[path.states.index(attitude)] = 1.0
        A = A - pilot_gain * np.outer(b, c_att)              # the pilot closes the attitude loop
    return i, b, A


def _onset(Fe, w, full_deflection_rad, rate_limit_radps):
    """The first frequency (log-interpolated) at which the full-stick rate-limiter input reaches the limit."""
    reach = np.flatnonzero(np.abs(Fe) * full_deflection_rad >= rate_limit_radps)
    if reach.size == 0:
        return None
    k = int(reach[0])
    if k == 0:
        return float(w[0])
    g0, g1 = np.abs(Fe[k - 1]) * full_deflection_rad, np.abs(Fe[k]) * full_deflection_rad
    lw0, lw1 = math.log(w[k - 1]), math.log(w[k])
    return math.exp(lw0 + (lw1 - lw0) * (rate_limit_radps - g0) / (g1 - g0))


def _broken(A, i):
    """The loop broken at the rate limiter's output r (δ' = r): e = row i with δ' replaced by r."""
    Ar = A.copy()
    Ar[i] = 0.0
    br = np.zeros(A.shape[0])
    br[i] = 1.0
    return Ar, br


def _olop_point(G):
    L = -G                                                  # negative-feedback convention: e = −L r
    return 20.0 * math.log10(abs(L)), math.degrees(math.atan2(L.imag, L.real)) % 360.0 - 360.0


class OpenLoopOnsetPoint(Criterion):
    name, title, axis = "olop", "OLOP (rate-limit onset, Duda)", None
    source = "Duda (1997) open-loop onset point; its Nichols boundary not found: reported only"
    needs = frozenset({"pilot_paths"})
    gating = False

    def measure(self, evidence, elements):
        from fcs_design.qualities.pilot_paths import FREQUENCIES_RADPS

        jobs = _jobs(evidence.pilot_paths or {}, elements)
        return _record([(surface, olop(*job, FREQUENCIES_RADPS), job[4]) for surface, job in jobs])

    def measure_many(self, path_sets):
        """:meth:`measure` of many conditions' pilot paths ({axis: PilotPath} each), batched
        (:func:`olop_many`), kept in each condition's first path as :meth:`measure` would be."""
        from fcs_design.qualities.pilot_paths import FREQUENCIES_RADPS

        todo = [(paths, _jobs(paths, next(iter(paths.values())).elements)) for paths in path_sets
                if paths and "olop" not in next(iter(paths.values())).cache]
        flat = [job for _, jobs in todo for _, job in jobs]
        results = iter(olop_many(flat, FREQUENCIES_RADPS))
        for paths, jobs in todo:
            next(iter(paths.values())).cache["olop"] = _record([(surface, next(results), job[4])
                                                                for surface, job in jobs])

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


def _jobs(paths, elements):
    """[(surface, (path, surface, rate limit, full deflection, pilot gain, attitude))]: the OLOPs to compute."""
    from fcs_design.qualities.authority import pilot_command_rad
    from fcs_design.qualities.criteria.bandwidth import path_bandwidth
    from fcs_design.qualities.pilot_paths import FREQUENCIES_RADPS

    jobs = []
    for surface, (axis, attitude, rate) in ATTITUDE.items():
        path = paths.get(axis)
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
        # full stick as the pilot's side declares it (path.inputs already carry the command gain)
        full = pilot_command_rad(surface, elements, pilot=path.pilot)
        jobs.append((surface, (path, surface, a.rate_limit_radps, full, gain, attitude)))
    return jobs


def _record(results):
    out = {}
    for surface, (w_on, g_db, ph), gain in results:
        out[f"{surface}.onset_frequency_radps"] = w_on
        out[f"{surface}.olop_gain_db"] = g_db
        out[f"{surface}.olop_phase_deg"] = ph
        out[f"{surface}.pilot_gain"] = gain
    return out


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
