"""Integrator 1/s on a measured signal or one law's path: the law then feeds back ∫y.

Its pole is at the origin, so a closed loop with one is never in the airframe's
modal form; it is for integral laws, and a designer must move that pole left.
JSBSim: ``<integrator>`` with c1 = 1 (trapezoidal).

>>> Integrator("q", law="K_q").state_names()
('integrator_K_q',)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from fcs_design.laws.elements.base import MeasurementElement, jsbsim_filter, register_element

__all__ = ["Integrator"]


@register_element
@dataclass(frozen=True)
class Integrator(MeasurementElement):
    """1/s."""

    signal: str
    law: str | None = None

    kind: ClassVar[str] = "integrator"
    state_prefix: ClassVar[str] = "integrator"
    parameters: ClassVar[tuple] = ()

    def statespace(self):
        return np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1))

    def jsbsim(self, channel, source, axis, output=None):
        return jsbsim_filter(channel, "integrator", f"SAS {axis} {self.where} integrator", source, (1.0,),
                             output or f"fcs/sas/{self.tag}-integral")

    def describe(self):
        return f"{self.where} integrator 1/s"
