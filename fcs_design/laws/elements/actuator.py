"""First-order actuator ωa/(s + ωa), and what every actuator shares: its limits.

Position and rate limits are not part of the linear loop; they are kept for time
responses and exports. JSBSim: ``<actuator>`` with ``<lag>`` ωa, ``<rate_limit>``
and ``<clipto>``.

>>> FirstOrderActuator("elevator", 20.0).state_names("elevator")
('actuator_elevator',)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from fcs_design.laws.elements.base import CommandElement, register_element, sub_element, xml_number

__all__ = ["ActuatorElement", "FirstOrderActuator", "BANDWIDTH_MAX_RADPS", "POSITION_LIMIT_MAX_DEG",
           "RATE_LIMIT_MAX_DEGPS"]

# Bounds: wide enough for any real actuator, tight enough that a unit slip is refused.
BANDWIDTH_MAX_RADPS = 1000.0
POSITION_LIMIT_MAX_DEG = 90.0
RATE_LIMIT_MAX_DEGPS = 2000.0


def _deg(x):
    return None if x is None else round(math.degrees(x), 9)


class ActuatorElement(CommandElement):
    """A surface's actuator: ``surface``, ``position_limit_rad``, ``rate_limit_radps`` and its dynamics.

    Every actuator answers ``bandwidth_radps`` (first order) and
    ``natural_frequency_radps`` / ``damping_ratio`` (second order), None where not its kind.
    """

    state_prefix: ClassVar[str] = "actuator"
    bandwidth_radps = None
    natural_frequency_radps = None
    damping_ratio = None

    def dynamics_record(self):
        raise NotImplementedError

    def record(self):
        """Its ``loop.actuators.<surface>`` entry, in the problem file's units."""
        rec = self.dynamics_record()
        if self.position_limit_rad is not None:
            rec["position_limit_deg"] = _deg(self.position_limit_rad)
        if self.rate_limit_radps is not None:
            rec["rate_limit_degps"] = _deg(self.rate_limit_radps)
        return rec

    def jsbsim_dynamics(self, channel, axis, source):
        """Components before JSBSim's ``<actuator>`` (none for a first-order one); returns its input."""
        return source

    def jsbsim_actuator(self, component):
        """The children of JSBSim's ``<actuator>`` this actuator sets: its lag, its limits."""
        if self.rate_limit_radps is not None:
            sub_element(component, "rate_limit", xml_number(self.rate_limit_radps))
        if self.position_limit_rad is not None:
            clip = sub_element(component, "clipto")
            sub_element(clip, "min", xml_number(-self.position_limit_rad))
            sub_element(clip, "max", xml_number(self.position_limit_rad))

    @staticmethod
    def parse_limits(a):
        """(position limit rad, rate limit rad/s) from an actuator's Fields, degrees in the file."""
        pos = a.number("position_limit_deg", default=None, low=0.0, low_inclusive=False,
                       high=POSITION_LIMIT_MAX_DEG, unit="deg")
        rate = a.number("rate_limit_degps", default=None, low=0.0, low_inclusive=False,
                        high=RATE_LIMIT_MAX_DEGPS, unit="deg/s")
        return None if pos is None else math.radians(pos), None if rate is None else math.radians(rate)

    def describe(self):
        rec = self.record()
        limits = ", ".join(x for x in (f"±{rec['position_limit_deg']:g}°" if "position_limit_deg" in rec else "",
                                       f"±{rec['rate_limit_degps']:g}°/s" if "rate_limit_degps" in rec else "") if x)
        return f"{self.surface} actuator: {self.dynamics_text()}{'; limits ' + limits if limits else ''}"


@register_element
@dataclass(frozen=True)
class FirstOrderActuator(ActuatorElement):
    """ωa/(s + ωa) from the command to the deflection."""

    surface: str
    bandwidth_radps: float
    position_limit_rad: float | None = None
    rate_limit_radps: float | None = None

    kind: ClassVar[str] = "first_order_actuator"
    keys: ClassVar[tuple] = ("bandwidth_radps",)

    def statespace(self):
        w = self.bandwidth_radps
        return np.array([[-w]]), np.array([[w]]), np.array([[1.0]]), np.zeros((1, 1))

    def state_names(self, where=None):
        return (f"actuator_{self.surface}",)

    def dynamics_record(self):
        return {"bandwidth_radps": self.bandwidth_radps}

    def dynamics_text(self):
        return f"first order, {self.bandwidth_radps:g} rad/s"

    def jsbsim_actuator(self, component):
        sub_element(component, "lag", xml_number(self.bandwidth_radps))
        super().jsbsim_actuator(component)

    @classmethod
    def parse(cls, a, surface):
        wa = a.number("bandwidth_radps", low=0.0, low_inclusive=False, high=BANDWIDTH_MAX_RADPS, unit="rad/s")
        return cls(surface, wa, *cls.parse_limits(a))
