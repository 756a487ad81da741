"""Gibson's pitch-attitude dropback, pitch-rate overshoot and phase rate.

Gibson (*Development of a design methodology for handling qualities excellence in fly by
wire aircraft*, 1999; MIL-STD-1797A Appendix A 4.2.1.2 discussion): a pitch-stick step
held until the pitch rate is steady, then released. Read from the linear closed loop
per pilot input (:mod:`fcs_design.qualities.pilot_paths`, exact zero-order-hold
integration), the stick held :data:`HOLD_S` and released, the attitude followed for as
long again:

* q_m/q_ss: the peak pitch rate during the hold over the rate at release;
* DB/q_ss [s]: the attitude dropback over q_ss — the attitude at release less its final
  value (positive: it drops back; negative: it goes on rising, sluggish). For a pitch
  rate q/δ = K (s + 1/Tθ2)/(s² + 2ζω s + ω²) this is Tθ2 − 2ζ/ω exactly (Gibson's
  formula, tested); the drop from the attitude's peak after release, which includes the
  overshoot past the release attitude, is reported beside it (``peak_dropback_over_qss_s``);
* phase rate [deg/Hz]: the slope of θ/δe's phase at ω180.

Boundaries applied (Level 1 = Gibson's "satisfactory" region for fine tracking):
0 <= DB/q_ss <= 0.25 s and q_m/q_ss <= 3.0; Level 2 DB/q_ss <= 0.5 s, q_m/q_ss <= 4.0
(outside: Level 3). Phase rate Level 1 <= 100 deg/Hz, Level 2 <= 200 deg/Hz. These are
the boundaries as commonly reproduced from Gibson; the original figures were **not
found** in the sources searched: **unverified**, and the criterion **does not gate**.
The response is the short-term one Gibson reads: flown at constant speed (the speed
state held at trim, so no phugoid), the stick held 6 s and the attitude followed 6 s more (said in the values).
"""

from __future__ import annotations

import math

import numpy as np

from fcs_design.qualities.criteria._tables import check_max
from fcs_design.qualities.criteria.base import Criterion
from fcs_design.qualities.flying_qualities import Check, mode_grade

__all__ = ["PitchDropback", "dropback", "path_dropback", "phase_rate_degphz", "HOLD_S", "DROPBACK_MAX_S", "OVERSHOOT_MAX",
           "PHASE_RATE_MAX_DEGPHZ"]

HOLD_S = 6.0
DT_S = 0.01
DROPBACK_MAX_S = (0.25, 0.5, None)
OVERSHOOT_MAX = (3.0, 4.0, None)
PHASE_RATE_MAX_DEGPHZ = (100.0, 200.0, None)


def dropback(time_s, q, theta, release_s):
    """{q_m/q_ss, DB/q_ss [s]} of a held-and-released step response (rates and attitudes in rad)."""
    t, q, theta = (np.asarray(x, dtype=float) for x in (time_s, q, theta))
    r = int(np.searchsorted(t, release_s - 1e-12))
    if r >= len(t) - 1:
        return None
    q_ss = float(q[r])                      # the states at the release instant (continuous)
    if not (np.isfinite(q_ss) and abs(q_ss) > 1e-12):
        return None
    s = math.copysign(1.0, q_ss)
    held, after = s * q[:r + 1], s * theta[r:]
    final = float(after[-1])
    db = float(after[0]) - final
    return {"qm_over_qss": float(np.max(held)) / abs(q_ss), "dropback_over_qss_s": db / abs(q_ss),
            "peak_dropback_over_qss_s": (float(np.max(after)) - final) / abs(q_ss),
            "q_ss_radps": q_ss}


def path_dropback(path):
    """:func:`dropback` of a pilot path's (:class:`~fcs_design.qualities.pilot_paths.PilotPath`)
    elevator step, held :data:`HOLD_S` at constant speed (u held at trim) and released, or None."""
    t = np.arange(0.0, 2.0 * HOLD_S + DT_S / 2, DT_S)
    short = path.held(("u",))
    x = short.step("elevator", 1.0, t, release_s=HOLD_S)
    return dropback(t, x[:, short.states.index("q")], x[:, short.states.index("theta")], HOLD_S)


def phase_rate_degphz(omega, G, w180):
    """d(phase)/d(frequency) at ω180 [deg/Hz], positive for a phase that falls."""
    from fcs_design.qualities.criteria.bandwidth import _phase_deg

    if w180 is None:
        return None
    phase = _phase_deg(omega, G)
    f = omega / (2.0 * math.pi)
    slope = np.gradient(phase, f)
    return float(-np.interp(w180, omega, slope))


class PitchDropback(Criterion):
    name, title, axis = "pitch_dropback", "Pitch dropback, rate overshoot, phase rate (Gibson)", "longitudinal"
    source = "Gibson (1999) dropback and phase-rate boundaries (MIL-STD-1797A App. A 4.2.1.2): unverified"
    needs = frozenset({"pilot_paths"})
    gating = False
    remedy = ("the incidence lag 1/T_theta2 of a pitch-rate response sets it; a pitch-stick prefilter "
              "(pilot.pitch.prefilter: {designed: true}) cancels it (as seed_fighter_combat_full does)")

    def _measure(self, evidence):
        path = (evidence.pilot_paths or {}).get("longitudinal")
        if path is None:
            return None
        return path.memo("dropback", lambda: self._compute(evidence))

    def _compute(self, evidence):
        from fcs_design.qualities.criteria.bandwidth import path_bandwidth
        from fcs_design.qualities.pilot_paths import FREQUENCIES_RADPS

        path = (evidence.pilot_paths or {}).get("longitudinal")
        if path is None or not {"q", "theta"} <= set(path.states) or "elevator" not in path.inputs:
            return None
        # Gibson's dropback is a short-term measure: flown at constant speed (u held at trim)
        m = path_dropback(path)
        w = FREQUENCIES_RADPS
        G, Gq = path.response("theta", "elevator", w), path.response("q", "elevator", w)
        bw = path_bandwidth(path, "theta", "q", "elevator")
        if m is None:
            m = {}
        m["phase_rate_degphz"] = phase_rate_degphz(w, G * (-1.0 if Gq[np.searchsorted(w, 0.3)].real < 0 else 1.0),
                                                   bw["omega_180_radps"])
        m["hold_s"] = HOLD_S
        return m

    def evaluate(self, evidence, spec):
        if (evidence.pilot_paths or {}).get("longitudinal") is None:
            return None
        m = self._measure(evidence)
        if m is None or "dropback_over_qss_s" not in m:
            return mode_grade(self.name, [], ["no steady pitch rate at release: not graded"])
        return grade_dropback(self.name, m)

    def values(self, evidence, grade):
        return dict(self._measure(evidence) or {})


def grade_dropback(name, m):
    db = m["dropback_over_qss_s"]
    checks = [check_max("dropback_over_qss_s", db, DROPBACK_MAX_S, " s")]
    if db < 0.0:        # sluggish: below the satisfactory region's floor of 0
        checks.append(Check("dropback_floor_s", db, 2, "dropback_over_qss_s >= 0 s", db / DROPBACK_MAX_S[0], 0.0, None))
    checks.append(check_max("qm_over_qss", m["qm_over_qss"], OVERSHOOT_MAX))
    notes = []
    if m.get("phase_rate_degphz") is not None:
        checks.append(check_max("phase_rate_degphz", m["phase_rate_degphz"], PHASE_RATE_MAX_DEGPHZ, " deg/Hz"))
    else:
        notes.append("no -180 deg crossing of theta/delta_e: phase rate not graded")
    return mode_grade(name, checks, notes)
