"""Loop elements: one module per kind, one registry of kinds (:mod:`.base`).

Importing this package registers the kinds shipped with fcs-design; a user's own kind
is a :class:`MeasurementElement` (or :class:`CommandElement`) subclass decorated with
:func:`register_element` -- see the README's "Real loops" section.
"""

from fcs_design.laws.elements.base import (ELEMENT_KINDS, CommandElement, LoopElement, MeasurementElement,
                                           element_kind, filter_kinds, register_element,
                                           unregister_element)
from fcs_design.laws.elements.lag import SensorLag
from fcs_design.laws.elements.washout import Washout
from fcs_design.laws.elements.lead_lag import LeadLag
from fcs_design.laws.elements.notch import Notch
from fcs_design.laws.elements.integrator import Integrator
from fcs_design.laws.elements.actuator import ActuatorElement, FirstOrderActuator
from fcs_design.laws.elements.second_order_actuator import SecondOrderActuator
from fcs_design.laws.elements.pade import PadeDelay, pade
from fcs_design.laws.elements.state_space import StateSpace

__all__ = ["ELEMENT_KINDS", "LoopElement", "MeasurementElement", "CommandElement", "register_element",
           "unregister_element",
           "element_kind", "filter_kinds", "SensorLag", "Washout", "LeadLag", "Notch", "Integrator",
           "ActuatorElement", "FirstOrderActuator", "SecondOrderActuator", "PadeDelay", "pade", "StateSpace"]
