"""Lead-lag (T_lead s + 1)/(T_lag s + 1) on a measured signal or one law's path.

A lead (T_lead > T_lag) adds phase near 1/√(T_lead T_lag); a lag the opposite. Its
one pole is −1/T_lag. JSBSim: ``<lead_lag_filter>`` (c1 s + c2)/(c3 s + c4) with
c1 = T_lead, c2 = 1, c3 = T_lag, c4 = 1.

>>> import numpy as np
>>> A, B, C, D = LeadLag("q", lead_s=0.2, lag_s=0.05).statespace()
>>> s = 1j * 10.0
>>> H = complex((C @ np.linalg.solve(s * np.eye(1) - A, B) + D)[0, 0])
>>> abs(H - (0.2 * s + 1) / (0.05 * s + 1)) < 1e-12
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from fcs_design.laws.elements.base import MeasurementElement, jsbsim_filter, register_element

__all__ = ["LeadLag", "LEAD_LAG_MAX_S"]

LEAD_LAG_MAX_S = 10.0     # time constants; a unit slip (ms for s) is refused


@register_element
@dataclass(frozen=True)
class LeadLag(MeasurementElement):
    """(T_lead s + 1)/(T_lag s + 1)."""

    signal: str
    lead_s: float
    lag_s: float
    law: str | None = None

    kind: ClassVar[str] = "lead_lag"
    state_prefix: ClassVar[str] = "leadlag"
    parameters: ClassVar[tuple] = ("lead_s", "lag_s")

    def statespace(self):
        # (a s + 1)/(b s + 1) = a/b + (1 − a/b)/(b s + 1)
        a, b = self.lead_s, self.lag_s
        return (np.array([[-1.0 / b]]), np.array([[1.0 / b]]), np.array([[1.0 - a / b]]),
                np.array([[a / b]]))

    def jsbsim(self, channel, source, axis, output=None):
        return jsbsim_filter(channel, "lead_lag_filter", f"SAS {axis} {self.where} lead-lag", source,
                             (self.lead_s, 1.0, self.lag_s, 1.0), output or f"fcs/sas/{self.tag}-leadlag")

    @classmethod
    def parse(cls, f, signal, law):
        lead = f.number("lead_s", low=0.0, high=LEAD_LAG_MAX_S, unit="s")
        lag = f.number("lag_s", low=0.0, low_inclusive=False, high=LEAD_LAG_MAX_S, unit="s")
        return cls(signal, lead, lag, law=law)

    def describe(self):
        return f"{self.where} lead-lag ({self.lead_s:g} s + 1)/({self.lag_s:g} s + 1)"
