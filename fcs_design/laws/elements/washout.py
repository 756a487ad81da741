"""Washout s/(s + 1/τ): passes changes of a fed-back signal, removes its steady value.

Its root is slow (1/τ, about the airframe's spiral and roll): it declares
``own_real_factor`` so that the pole-matching designer gives it a real factor of its
own, kept slower than the roll root. JSBSim: ``<washout_filter>`` s/(s + c1), c1 = 1/τ.

>>> [round(x, 3) for x in Washout("r", 2.0).pole_rates()]
[0.5]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from fcs_design.laws.elements.base import MeasurementElement, jsbsim_filter, register_element

__all__ = ["Washout", "TIME_CONSTANT_MAX_S"]

TIME_CONSTANT_MAX_S = 100.0


@register_element
@dataclass(frozen=True)
class Washout(MeasurementElement):
    """s/(s + 1/τ) on a fed-back signal (or on one law's path)."""

    signal: str
    time_constant_s: float
    law: str | None = None

    kind: ClassVar[str] = "washout"
    state_prefix: ClassVar[str] = "washout"
    own_real_factor: ClassVar[bool] = True
    parameters: ClassVar[tuple] = ("time_constant_s",)

    def statespace(self):
        a = 1.0 / self.time_constant_s     # z' = −a z + a y, output y − z
        return np.array([[-a]]), np.array([[a]]), np.array([[-1.0]]), np.ones((1, 1))

    def pole_rates(self):
        return (1.0 / self.time_constant_s,)

    def jsbsim(self, channel, source, axis, output=None):
        return jsbsim_filter(channel, "washout_filter", f"SAS {axis} {self.where} washout", source,
                             (1.0 / self.time_constant_s,), output or f"fcs/sas/{self.tag}-washed")

    @classmethod
    def parse(cls, f, signal, law):
        tau = f.number("time_constant_s", low=0.0, low_inclusive=False, high=TIME_CONSTANT_MAX_S, unit="s")
        return cls(signal, tau, law=law)

    def describe(self):
        return f"{self.where} washout s/(s + 1/τ), τ = {self.time_constant_s:g} s"
