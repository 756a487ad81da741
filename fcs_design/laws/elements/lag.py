"""First-order lag 1/(τ s + 1): a sensor's (or a filter's) lag on a measured signal.

JSBSim: ``<lag_filter>`` c1/(s + c1), c1 = 1/τ.

>>> SensorLag("q", 0.05).statespace()[0].tolist()
[[-20.0]]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from fcs_design.laws.elements.base import MeasurementElement, jsbsim_filter, register_element

__all__ = ["SensorLag", "LAG_MAX_S"]

LAG_MAX_S = 5.0      # a unit slip (ms for s) is refused


@register_element
@dataclass(frozen=True)
class SensorLag(MeasurementElement):
    """A first-order lag 1/(τ s + 1) on a measured signal (or on one law's path)."""

    signal: str
    lag_s: float
    law: str | None = None

    kind: ClassVar[str] = "lag"
    state_prefix: ClassVar[str] = "sensor"
    parameters: ClassVar[tuple] = ("lag_s",)

    def statespace(self):
        a = 1.0 / self.lag_s
        return np.array([[-a]]), np.array([[a]]), np.array([[1.0]]), np.zeros((1, 1))

    def jsbsim(self, channel, source, axis, output=None):
        return jsbsim_filter(channel, "lag_filter", f"SAS {axis} {self.where} sensor", source,
                             (1.0 / self.lag_s,), output or f"fcs/sas/{self.tag}-sensed")

    @classmethod
    def parse(cls, f, signal, law):
        return cls(signal, f.number("lag_s", low=0.0, low_inclusive=False, high=LAG_MAX_S, unit="s"), law=law)

    def describe(self):
        return f"{self.where} sensor lag {self.lag_s:g} s"
