"""Second-order actuator ω²/(s² + 2ζω s + ω²) from the command to the deflection.

States: the deflection and its rate (``actuator_<surface>``, ``actuator_<surface>_rate``),
so that time responses limit both. JSBSim's ``<actuator>`` has a first-order lag only:
the export writes a ``<second_order_filter>`` ω²/(s² + 2ζω s + ω²) before an
``<actuator>`` holding the limits.

>>> a = SecondOrderActuator("rudder", 40.0, 0.7)
>>> a.state_names("rudder"), a.bandwidth_radps is None
(('actuator_rudder', 'actuator_rudder_rate'), True)
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from fcs_design.laws.elements.actuator import BANDWIDTH_MAX_RADPS, ActuatorElement
from fcs_design.laws.elements.base import jsbsim_filter, register_element, sub_element

__all__ = ["SecondOrderActuator", "DAMPING_MAX"]

DAMPING_MAX = 5.0


@register_element
@dataclass(frozen=True)
class SecondOrderActuator(ActuatorElement):
    """ω²/(s² + 2ζω s + ω²)."""

    surface: str
    natural_frequency_radps: float
    damping_ratio: float
    position_limit_rad: float | None = None
    rate_limit_radps: float | None = None

    kind: ClassVar[str] = "second_order_actuator"
    keys: ClassVar[tuple] = ("natural_frequency_radps", "damping_ratio")

    def statespace(self):
        w, z = self.natural_frequency_radps, self.damping_ratio
        return (np.array([[0.0, 1.0], [-w * w, -2.0 * z * w]]), np.array([[0.0], [w * w]]),
                np.array([[1.0, 0.0]]), np.zeros((1, 1)))

    def state_names(self, where=None):
        base = f"actuator_{self.surface}"
        return base, f"{base}_rate"

    def dynamics_record(self):
        return {"natural_frequency_radps": self.natural_frequency_radps, "damping_ratio": self.damping_ratio}

    def dynamics_text(self):
        return f"second order, ωn {self.natural_frequency_radps:g} rad/s, ζ {self.damping_ratio:g}"

    def jsbsim_dynamics(self, channel, axis, source):
        return second_order_component(channel, f"SAS {axis} {self.surface} actuator dynamics", source,
                                      f"fcs/sas/{self.surface}-dynamics-rad", self.natural_frequency_radps,
                                      self.damping_ratio)

    @classmethod
    def parse(cls, a, surface):
        wn = a.number("natural_frequency_radps", low=0.0, low_inclusive=False, high=BANDWIDTH_MAX_RADPS,
                      unit="rad/s")
        zeta = a.number("damping_ratio", low=0.0, low_inclusive=False, high=DAMPING_MAX)
        return cls(surface, wn, zeta, *cls.parse_limits(a))


# JSBSim's trim runs the flight control system at every iteration, and its filters keep stepping
# there (its <actuator> passes its input through while trimming, a <second_order_filter> does not):
# the trim's control gradients then see the filter's lag and the full trim fails to converge. The
# filter's gain at zero frequency is 1, so bypassing it while trimming leaves the trimmed state
# exact; the filter follows its input through the trim's iterations meanwhile. The property is
# declared 0 (the filter in the loop); whoever trims sets it to 1 for the trim and back to 0
# (fcs_design.sim.flight.trim does).
TRIMMING_PROPERTY = "fcs/sas/trimming"


def second_order_component(channel, name, source, output, w, z):
    """A JSBSim ``<second_order_filter>`` w²/(s² + 2ζw s + w²) from ``source`` to ``output``, bypassed
    while :data:`TRIMMING_PROPERTY` is 1 (declare it with :func:`declare_trimming`); returns ``output``."""
    filtered = f"{output.removesuffix('-rad')}-filtered-rad"
    jsbsim_filter(channel, "second_order_filter", name, source, (0.0, 0.0, w * w, 1.0, 2.0 * z * w, w * w),
                  filtered)
    bypass = sub_element(channel, "switch", name=f"{name} bypass while trimming")
    sub_element(bypass, "default", value=source)
    sub_element(bypass, "test", f"{TRIMMING_PROPERTY} EQ 0", logic="AND", value=filtered)
    sub_element(bypass, "output", output)
    return output


def declare_trimming(parent):
    """Declare :data:`TRIMMING_PROPERTY` (0) in ``parent`` (a ``<system>`` or ``<flight_control>``) once."""
    if TRIMMING_PROPERTY not in [p.text for p in parent.findall("property")]:
        declared = ET.Element("property", value="0")
        declared.text = TRIMMING_PROPERTY
        parent.insert(len(parent.findall("property")), declared)
