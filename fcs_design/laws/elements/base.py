"""What every loop element is, and the one registry of element kinds.

A loop element is a linear, fixed-parameter SISO block between the laws and the
airframe. It sits on a **command path** (one surface's command to its deflection:
transport delay, actuator) or on a **measurement path** (one law's signal to its
gain: sensor lag, washout, lead-lag, notch, integrator). A measurement element sits on
a signal (every law reading it) or on one law (``law="K_q"``: that path only). A
**compensator** (``placement = "compensator"``: the dynamic state-space compensator of
:mod:`.state_space`) reads several laws' measured signals and commands several surfaces.

Each kind is one class, registered once with :func:`register_element`; everything
else reads the class:

* :meth:`LoopElement.statespace` -- (A, B, C, D), SI, from its input to its output;
  :func:`fcs_design.laws.closed_loop.build` places it in the closed loop;
* :meth:`LoopElement.poles` and the flag :attr:`LoopElement.own_real_factor` -- what a
  designer needs (the pole-matching designer gives a washout's slow root a real factor
  of its own, kept slower than the roll root);
* :meth:`LoopElement.jsbsim` -- the JSBSim components that compute it;
* :meth:`LoopElement.record` / :meth:`LoopElement.parse` -- its entry of a problem
  file's ``loop.filters`` list (and of gains.json, results.json), in the file's units;
* :meth:`LoopElement.describe` -- its line in the report and the fly summary.

Examples
--------
>>> sorted(k for k, cls in ELEMENT_KINDS.items() if cls.placement == "measurement")[:3]
['integrator', 'lag', 'lead_lag']
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import fields
from typing import ClassVar

import numpy as np

__all__ = ["LoopElement", "MeasurementElement", "CommandElement", "ELEMENT_KINDS", "register_element",
           "unregister_element", "element_kind", "filter_kinds", "xml_number", "sub_element", "jsbsim_filter"]

# kind -> class: the one registry of element kinds (filled by register_element)
ELEMENT_KINDS = {}


def register_element(cls):
    """Class decorator: make ``cls`` (a :class:`LoopElement` subclass with a unique
    ``kind``) known to the parser, the closed loop, the designer, the exports and the report."""
    if not (isinstance(cls, type) and issubclass(cls, LoopElement)):
        raise TypeError(f"{cls!r}: a loop element kind must subclass LoopElement")
    kind = getattr(cls, "kind", None)
    if not isinstance(kind, str) or not kind.isidentifier():
        raise ValueError(f"{cls.__name__}.kind: expected an identifier, got {kind!r}")
    if kind in ELEMENT_KINDS and ELEMENT_KINDS[kind] is not cls:
        raise ValueError(f"loop element kind {kind!r} is already registered ({ELEMENT_KINDS[kind].__name__})")
    if cls.placement not in ("command", "measurement", "compensator"):
        raise ValueError(f"{cls.__name__}.placement: expected 'command', 'measurement' or 'compensator', "
                         f"got {cls.placement!r}")
    ELEMENT_KINDS[kind] = cls
    return cls


def unregister_element(kind):
    """Forget a kind registered by :func:`register_element` (a test's or an example's own)."""
    ELEMENT_KINDS.pop(kind, None)


def element_kind(kind):
    """The registered class of ``kind`` (KeyError naming the known kinds)."""
    try:
        return ELEMENT_KINDS[kind]
    except KeyError:
        raise KeyError(f"unknown loop element kind {kind!r}; known: {', '.join(ELEMENT_KINDS)}") from None


def filter_kinds():
    """The kinds a problem file's ``loop.filters`` list may hold (measurement elements), in registry order."""
    return tuple(k for k, cls in ELEMENT_KINDS.items() if cls.placement == "measurement")


def xml_number(x):
    """A number as the exports write it (round-trips exactly)."""
    return repr(float(x))


def sub_element(parent, tag, text=None, **attributes):
    element = ET.SubElement(parent, tag, attributes)
    if text is not None:
        element.text = text
    return element


def jsbsim_filter(channel, tag, name, source, coefficients, output):
    """A JSBSim filter component ``<tag>`` (``lag_filter``, ``washout_filter``, ``lead_lag_filter``,
    ``second_order_filter``, ``integrator``) from ``source`` to ``output`` with its coefficients
    ``c1``, ``c2``, ... in order; returns ``output``."""
    c = sub_element(channel, tag, name=name)
    sub_element(c, "input", source)
    for k, value in enumerate(coefficients, start=1):
        sub_element(c, f"c{k}", xml_number(value))
    sub_element(c, "output", output)
    return output


class LoopElement:
    """Base of every element kind (subclasses are frozen dataclasses).

    Class attributes a kind sets: ``kind`` (its name in problem files), ``placement``
    (``command`` or ``measurement``), ``state_prefix`` (its states are named
    ``<prefix>_<where>``), ``own_real_factor`` (its real roots are slow filter roots a
    designer keeps apart from the airframe's: a washout's).
    """

    kind: ClassVar[str] = ""
    placement: ClassVar[str] = ""
    state_prefix: ClassVar[str] = ""
    own_real_factor: ClassVar[bool] = False

    def statespace(self):
        """(A, B, C, D) numpy arrays from the element's input to its output (SI)."""
        raise NotImplementedError

    @property
    def order(self):
        return self.statespace()[0].shape[0]

    def poles(self):
        """The element's own open-loop poles (complex array)."""
        A = self.statespace()[0]
        return np.linalg.eigvals(A) if A.size else np.zeros(0, dtype=complex)

    def pole_rates(self):
        """Decay rate [1/s] of each pole, −Re(p)."""
        return tuple(float(-p.real) for p in self.poles())

    def state_names(self, where):
        """Its states' names on the path ``where`` (a surface or a law's target)."""
        base = f"{self.state_prefix or self.kind}_{where}"
        return (base,) + tuple(f"{base}_{i + 1}" for i in range(1, self.order))

    def describe(self):
        """One line for the report: what it is and its parameters."""
        values = ", ".join(f"{f.name} {getattr(self, f.name):g}" for f in fields(self)
                           if isinstance(getattr(self, f.name), float))
        return f"{self.kind.replace('_', ' ')} on {self.where}: {values}"


class MeasurementElement(LoopElement):
    """An element on a measurement path: on ``signal`` (every law reading it) or on one ``law``.

    Subclasses are frozen dataclasses whose first field is ``signal`` and whose last is
    ``law: str | None = None``; ``parameters`` names their other fields (SI, the
    problem file's names) and :meth:`parse` reads them.
    """

    placement: ClassVar[str] = "measurement"
    parameters: ClassVar[tuple] = ()

    @property
    def where(self):
        """The law it sits on, else its signal."""
        return self.law if self.law is not None else self.signal

    def applies_to(self, gain, signal):
        """Whether the path of law ``gain`` (measuring ``signal``) passes through it."""
        return self.law == gain if self.law is not None else self.signal == signal

    def state_names(self, where=None):
        return LoopElement.state_names(self, self.where)

    @property
    def tag(self):
        """``where`` as a JSBSim property name part (lower case, no underscores)."""
        return self.where.lower().replace("_", "-")

    def jsbsim(self, channel, source, axis, output):
        """Write the components computing it from ``source`` into ``channel``; return
        the property holding its output (``output`` unless the kind names its own)."""
        raise NotImplementedError

    def record(self):
        """Its ``loop.filters`` entry (JSON-ready; :meth:`parse` reads it back)."""
        rec = {"kind": self.kind}
        rec.update({"law": self.law} if self.law is not None else {"signal": self.signal})
        rec.update({name: float(getattr(self, name)) for name in self.parameters})
        return rec

    @classmethod
    def parse(cls, f, signal, law):
        """The element from a ``loop.filters`` entry (a Fields of ``parameters``), checked.

        The default reads every parameter as a number > 0; kinds override it for
        their own ranges.
        """
        values = {name: f.number(name, low=0.0, low_inclusive=False) for name in cls.parameters}
        return cls(signal, **values, law=law)


class CommandElement(LoopElement):
    """An element on a surface's command path (actuators, transport delay)."""

    placement: ClassVar[str] = "command"
