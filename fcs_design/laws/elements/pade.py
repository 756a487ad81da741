"""Transport delay e^{−sτ} of every surface command, as its [n/n] Padé approximant.

The linear design model uses the approximant; the margins use the exact delay
whatever the order. JSBSim: the ``<actuator>``'s ``<delay type="time">`` (rounded to
whole frames by JSBSim).

>>> d = PadeDelay(0.03, 2)
>>> d.state_names("rudder")
('delay_rudder_0', 'delay_rudder_1')
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial
from typing import ClassVar

import numpy as np

from fcs_design.laws.elements.base import CommandElement, register_element, sub_element, xml_number

__all__ = ["PadeDelay", "pade", "DELAY_MAX_S", "PADE_ORDER_MAX"]

DELAY_MAX_S = 1.0
PADE_ORDER_MAX = 6


def pade(delay_s, order):
    """(A, B, C, D) of the [order/order] Padé approximant of e^{−s τ}."""
    n = order
    # numerator/denominator coefficients of s^k, highest power first
    coef = [factorial(2 * n - k) * factorial(n) / (factorial(2 * n) * factorial(k) * factorial(n - k))
            for k in range(n + 1)]
    den = np.array([c * delay_s ** k for k, c in enumerate(coef)])[::-1]
    num = np.array([c * (-delay_s) ** k for k, c in enumerate(coef)])[::-1]
    num, den = num / den[0], den / den[0]
    # controllable canonical form of num/den (same degree: D = num[0])
    A = np.zeros((n, n))
    A[0, :] = -den[1:]
    A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    B[0, 0] = 1.0
    D = np.array([[num[0]]])
    C = (num[1:] - num[0] * den[1:]).reshape(1, n)
    return A, B, C, D


@register_element
@dataclass(frozen=True)
class PadeDelay(CommandElement):
    """The delay ``delay_s`` of a command, order ``order`` in the linear loop."""

    delay_s: float
    order: int = 1

    kind: ClassVar[str] = "pade_delay"

    def statespace(self):
        return pade(float(self.delay_s), self.order)

    def state_names(self, where):
        return tuple(f"delay_{where}_{i}" for i in range(self.order))

    def jsbsim_actuator(self, component):
        """The exact delay, as the ``<actuator>``'s own."""
        sub_element(component, "delay", xml_number(self.delay_s), type="time")

    def describe(self):
        return f"transport delay {self.delay_s:g} s (Padé order {self.order} in the design, exact in the margins)"
