"""Lateral dynamic response: MIL-F-8785C 3.3.2.2 p_osc/p_av, 3.3.2.3 φ_osc/φ_av, 3.3.2.4 Δβ/k, against ψβ.

Read from the closed loop per pilot input (:mod:`fcs_design.qualities.pilot_paths`,
exact linear responses: "small inputs", 3.3.2.2.1), with the pedals free (the yaw
damper acting, no pilot rudder):

* p_osc/p_av: after a step aileron command, from the roll rate's successive extrema
  p1, p2, p3 (maximum, minimum, maximum): (p1 + p3 − 2 p2)/(p1 + p3 + 2 p2) for ζd <= 0.2,
  (p1 − p2)/(p1 + p2) above (the definitions of 6.2.6 as transcribed); 0 where the roll
  rate has no extremum (no visible oscillation);
* φ_osc/φ_av: the same on the bank angle after an impulse aileron command (where the
  model's φ' = p, the bank angle's impulse response is the roll rate's step response, so
  the two ratios are equal; only their boundaries' phasing in ψβ differs);
* ψβ [deg, in (−360, 0]]: the phase, as a lag, of the Dutch-roll cycle at which the
  sideslip of a step roll command to the right is maximum positive — read from the
  Dutch-roll component of β's step response, c e^{λt} + conj., as −((−∠c) mod 360 deg)
  (the damping's small shift of the peak ignored);
* Δβ/k [deg]: the largest sideslip change within 2 s or half a Dutch-roll period,
  whichever is greater, over k = the bank reached at the roll-performance requirement's
  time (3.3.4) over the bank that requirement asks (linear: independent of the input's size).

Boundaries: the figures of 3.3.2.2.1 and 3.3.2.3 (numbered Figures 4 and 5 in the copy
read), as piecewise-linear vertices **read off the figures by a third party** (their ψβ
vertices good to about ±10 deg): Categories A and C take the lower curve at Level 1 and
the middle one at Level 2, Category B the middle one at Level 1 and the upper one at
Level 2; no bound at Level 3. The Δβ/k figure of 3.3.2.4 **was not found**: Δβ/k and
ψβ are computed and reported, not graded. Not verified against the specification: none
of the three gates ``ready``.
"""

from __future__ import annotations

import math

import numpy as np

from fcs_design.qualities.criteria._tables import check_max
from fcs_design.qualities.criteria.base import Criterion
from fcs_design.qualities.flying_qualities import mode_grade

__all__ = ["RollRateOscillation", "BankOscillation", "SideslipExcursion", "oscillation_ratio", "psi_beta_deg",
           "P_OSC_CURVES", "PHI_OSC_CURVES", "lateral_measures", "oscillation_bound"]

# curve -> (ψβ [deg], limit) vertices, ψβ ascending
P_OSC_CURVES = {
    "lower": ((-360, 0.05), (-270, 0.25), (-180, 0.25), (-130, 0.05), (0, 0.05)),
    "middle": ((-360, 0.10), (-270, 0.60), (-200, 0.60), (-120, 0.10), (0, 0.10)),
    "upper": ((-360, 0.20), (-290, 1.00), (-200, 1.00), (-110, 0.20), (0, 0.20)),
}
PHI_OSC_CURVES = {
    "lower": ((-360, 0.05), (-265, 0.05), (-195, 0.25), (-105, 0.25), (-35, 0.05), (0, 0.05)),
    "middle": ((-360, 0.10), (-255, 0.10), (-175, 0.60), (-105, 0.60), (-25, 0.10), (0, 0.10)),
    "upper": ((-360, 0.20), (-245, 0.20), (-175, 1.00), (-85, 1.00), (-15, 0.20), (0, 0.20)),
}
_LEVEL_CURVES = {"A": ("lower", "middle"), "C": ("lower", "middle"), "B": ("middle", "upper")}
_DT_S = 0.01


def oscillation_bound(curves, category, psi_beta):
    """(Level 1, Level 2, Level 3) maxima of the ratio at ``psi_beta`` [deg] for the category."""
    out = []
    for name in _LEVEL_CURVES[category]:
        x, y = zip(*curves[name])
        out.append(float(np.interp(psi_beta, x, y)))
    return tuple(out) + (None,)


def _extrema(t, y):
    """Values at the successive interior extrema of ``y`` (parabolic refinement)."""
    dy = np.diff(y)
    idx = np.flatnonzero(np.sign(dy[:-1]) * np.sign(dy[1:]) < 0) + 1
    vals = []
    for k in idx:
        y0, y1, y2 = y[k - 1], y[k], y[k + 1]
        den = y0 - 2 * y1 + y2
        vals.append(y1 - 0.125 * (y2 - y0) ** 2 / den if den != 0 else y1)
    return vals


def oscillation_ratio(t, y, zeta_d):
    """x_osc/x_av from the first three extrema of ``y`` (oriented positive), 6.2.6; 0 without extrema."""
    ext = _extrema(t, y)
    if len(ext) < 2:
        return 0.0
    if zeta_d is not None and zeta_d <= 0.2 and len(ext) >= 3:
        p1, p2, p3 = ext[:3]
        return (p1 + p3 - 2 * p2) / (p1 + p3 + 2 * p2)
    p1, p2 = ext[:2]
    return (p1 - p2) / (p1 + p2)


def psi_beta_deg(path, surface, dutch_roll_root, sign=1.0):
    """ψβ [deg] of the Dutch-roll component of β's step response to ``surface`` (oriented by ``sign``)."""
    lam, V, Vi = path.modal()
    i = int(np.argmin(np.abs(lam - dutch_roll_root)))
    z = Vi @ path.inputs[surface].astype(complex)
    c = sign * V[path.states.index("beta"), i] * z[i] / lam[i]
    if lam[i].imag < 0:
        c = np.conj(c)
    return -((-math.degrees(np.angle(c))) % 360.0)


def lateral_measures(evidence, spec):
    """{p_osc_over_p_av, phi_osc_over_phi_av, psi_beta_deg, delta_beta_over_k_deg, ...} or None."""
    path = (evidence.pilot_paths or {}).get("lateral")
    if path is None:
        return None
    m = path.memo(("lateral_response", spec.aircraft_class, spec.category, spec.flight_phase),
                  lambda: _lateral_measures(evidence, spec))
    return None if m is None else dict(m)


def _lateral_measures(evidence, spec):
    from fcs_design.qualities.criteria.roll_performance import roll_requirement

    path = (evidence.pilot_paths or {}).get("lateral")
    modes = evidence.lateral_modes
    if path is None or modes is None or modes.dutch_roll is None or "aileron" not in path.inputs \
            or not {"p", "phi", "beta"} <= set(path.states) or not path.stable:
        return None
    dr = modes.dutch_roll
    root = next((complex(e) for e in dr.eigenvalues if complex(e).imag > 0), None)
    if root is None:
        return None
    period = 2.0 * math.pi / root.imag
    t = np.arange(0.0, max(3.0 * period, 6.0) + _DT_S / 2, _DT_S)
    step = path.step("aileron", 1.0, t)
    p = step[:, path.states.index("p")]
    sign = 1.0 if p[-1] >= 0 else -1.0             # a roll to the right
    phi_imp = sign * path.impulse("aileron", t)[:, path.states.index("phi")]
    out = {"p_osc_over_p_av": oscillation_ratio(t, sign * p, dr.damping_ratio),
           "phi_osc_over_phi_av": oscillation_ratio(t, phi_imp, dr.damping_ratio),
           "psi_beta_deg": psi_beta_deg(path, "aileron", root, sign)}
    req = roll_requirement(spec)
    if req is not None:
        bank, times, _ = req
        phi_t = abs(float(np.interp(times[0], t, step[:, path.states.index("phi")])))
        window = max(2.0, 0.5 * period)
        beta = step[:, path.states.index("beta")][t <= window]
        if phi_t > 0:
            k = math.degrees(phi_t) / bank
            out["delta_beta_over_k_deg"] = math.degrees(float(np.max(np.abs(beta)))) / k
    return out


class _Oscillation(Criterion):
    axis = "lateral"
    needs = frozenset({"modes", "pilot_paths"})
    gating = False
    key, curves = "", {}

    def applies(self, spec):
        return spec.category in _LEVEL_CURVES

    def evaluate(self, evidence, spec):
        if evidence.pilot_paths is None or "lateral" not in evidence.pilot_paths:
            return None
        m = lateral_measures(evidence, spec)
        if m is None:
            return mode_grade(self.name, [], ["no stable closed loop with an identified Dutch roll: not graded"])
        bounds = oscillation_bound(self.curves, spec.category, m["psi_beta_deg"])
        return mode_grade(self.name, [check_max(self.key, m[self.key], bounds)],
                          [f"psi_beta = {m['psi_beta_deg']:.4g} deg; boundary vertices read off the figure by a "
                           "third party (+-10 deg in psi_beta): unverified"])

    def graded_values(self, evidence, grade, spec):
        return lateral_measures(evidence, spec) or {}


class RollRateOscillation(_Oscillation):
    name, title = "roll_rate_oscillation", "Roll-rate oscillation p_osc/p_av"
    source = "MIL-F-8785C 3.3.2.2, 3.3.2.2.1 figure (vertices read by a third party, unverified)"
    key, curves = "p_osc_over_p_av", P_OSC_CURVES


class BankOscillation(_Oscillation):
    name, title = "bank_oscillation", "Bank-angle oscillation phi_osc/phi_av"
    source = "MIL-F-8785C 3.3.2.3 figure (vertices read by a third party, unverified)"
    key, curves = "phi_osc_over_phi_av", PHI_OSC_CURVES


class SideslipExcursion(Criterion):
    name, title, axis = "sideslip_excursion", "Sideslip excursion delta_beta/k", "lateral"
    source = "MIL-F-8785C 3.3.2.4: its figure not found, reported only"
    needs = frozenset({"modes", "pilot_paths"})
    gating = False

    def evaluate(self, evidence, spec):
        if evidence.pilot_paths is None or "lateral" not in evidence.pilot_paths:
            return None
        m = lateral_measures(evidence, spec)
        if m is None or "delta_beta_over_k_deg" not in m:
            return mode_grade(self.name, [], ["no delta_beta/k (no closed loop, Dutch roll or roll requirement)"])
        return mode_grade(self.name, [], [f"delta_beta/k = {m['delta_beta_over_k_deg']:.4g} deg at psi_beta = "
                                          f"{m['psi_beta_deg']:.4g} deg; the 3.3.2.4 figure was not found: not graded"])

    def graded_values(self, evidence, grade, spec):
        return lateral_measures(evidence, spec) or {}
