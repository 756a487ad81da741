"""Notch (s² + 2ζ_z ω s + ω²)/(s² + 2ζ ω s + ω²): removes one frequency from a signal.

The use: keep a structural mode (or a sensor's resonance) out of one law's path, e.g.
``{kind: notch, law: K_q, frequency_radps: 60, depth_db: 20, damping_ratio: 0.5}``.
``frequency_radps`` is ω, ``damping_ratio`` ζ sets its width (the poles' damping) and
``depth_db`` its attenuation at ω: |H(jω)| = ζ_z/ζ = 10^(−depth/20). Unit gain at 0
and at high frequency. JSBSim: ``<second_order_filter>``
(c1 s² + c2 s + c3)/(c4 s² + c5 s + c6) with c1 = 1, c2 = 2ζ_z ω, c3 = ω², c4 = 1,
c5 = 2ζ ω, c6 = ω².

>>> import numpy as np
>>> A, B, C, D = Notch("q", frequency_radps=30.0, depth_db=20.0, damping_ratio=0.5).statespace()
>>> H = complex((C @ np.linalg.solve(30j * np.eye(2) - A, B) + D)[0, 0])
>>> round(abs(H), 12)
0.1
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from fcs_design.laws.elements.base import MeasurementElement, jsbsim_filter, register_element

__all__ = ["Notch", "NOTCH_FREQUENCY_MAX_RADPS", "NOTCH_DEPTH_MAX_DB", "NOTCH_DAMPING_MAX"]

NOTCH_FREQUENCY_MAX_RADPS = 1000.0    # a Hz-for-rad/s slip on a fast mode is still refused
NOTCH_DEPTH_MAX_DB = 80.0             # deeper than any real notch; 0 dB would be no notch
NOTCH_DAMPING_MAX = 5.0


@register_element
@dataclass(frozen=True)
class Notch(MeasurementElement):
    """A notch at ``frequency_radps``, ``depth_db`` deep, width set by ``damping_ratio``."""

    signal: str
    frequency_radps: float
    depth_db: float
    damping_ratio: float
    law: str | None = None

    kind: ClassVar[str] = "notch"
    state_prefix: ClassVar[str] = "notch"
    parameters: ClassVar[tuple] = ("frequency_radps", "depth_db", "damping_ratio")

    @property
    def zero_damping_ratio(self):
        """ζ_z = ζ 10^(−depth/20): the numerator's damping."""
        return self.damping_ratio * 10.0 ** (-self.depth_db / 20.0)

    def coefficients(self):
        """(numerator, denominator) coefficients of s², s, 1."""
        w = self.frequency_radps
        return ((1.0, 2.0 * self.zero_damping_ratio * w, w * w), (1.0, 2.0 * self.damping_ratio * w, w * w))

    def statespace(self):
        # H = 1 + (n1 − d1) s/(s² + d1 s + d2): controllable canonical form, x = (z, ż)
        (_, n1, _), (_, d1, d2) = self.coefficients()
        return (np.array([[0.0, 1.0], [-d2, -d1]]), np.array([[0.0], [1.0]]), np.array([[0.0, n1 - d1]]),
                np.ones((1, 1)))

    def jsbsim(self, channel, source, axis, output=None):
        numerator, denominator = self.coefficients()
        return jsbsim_filter(channel, "second_order_filter", f"SAS {axis} {self.where} notch", source,
                             (*numerator, *denominator), output or f"fcs/sas/{self.tag}-notched")

    @classmethod
    def parse(cls, f, signal, law):
        w = f.number("frequency_radps", low=0.0, low_inclusive=False, high=NOTCH_FREQUENCY_MAX_RADPS, unit="rad/s")
        depth = f.number("depth_db", low=0.0, low_inclusive=False, high=NOTCH_DEPTH_MAX_DB, unit="dB")
        zeta = f.number("damping_ratio", low=0.0, low_inclusive=False, high=NOTCH_DAMPING_MAX)
        return cls(signal, w, depth, zeta, law=law)

    def describe(self):
        return (f"{self.where} notch at {self.frequency_radps:g} rad/s, {self.depth_db:g} dB deep, "
                f"width ζ {self.damping_ratio:g}")
