"""A dynamic compensator ẋc = A xc + B y + Bp δp, u = C xc + D y + Dp δp on one axis, scheduled over conditions.

A compensator is the loop-element protocol's multi-input, multi-output element: it reads
the measured signals of the laws it names (each after that law's own measurement path:
sensor lag, washout, filters) and adds its outputs to the commands of the surfaces it
names, like the laws' gains do (``surface += Σ K y + (C xc + D y)``). An observer-based
compensator is also told the pilot's surface commands δp of ``pilot`` (the estimator's
known input: without it the pilot's command is a disturbance to the estimator, which a
loop recovered at the plant input rejects): ``Bp`` into its states and, where its fast
modes were residualised, ``Dp`` straight to its surfaces. The LQG/LTR designer
(:mod:`fcs_design.design.lqg_ltr`) produces one per axis. Its matrices differ per
condition: :class:`StateSpace` holds one matrix set per design condition (``points``)
and :meth:`StateSpace.at` gives the element of one condition, which is what
:func:`fcs_design.laws.closed_loop.build` places (after the loop's other elements,
disconnected in the open loop, closed by the loop: see ``Interconnection.coupling``).

JSBSim has no state-space component, so :meth:`StateSpace.jsbsim` realises it from
JSBSim components: per compensator state a ``<summer>`` of gained signals (the other
states and the inputs, each coefficient a ``<pure_gain>`` or a ``<scheduled_gain>``
tabulated over ``aero/qbar-psf`` like the laws' gains; the pilot's commands among them) feeding an ``<integrator>``
(JSBSim's integrator is trapezoidal, ``c1`` = 1), and per output a summer of
``C xc + D y``. The summers read the integrators' outputs of the previous frame, so the
realisation is explicit: a compensator pole p needs |p| dt well below 1 (the designer
bounds its poles, ``max_pole_radps``).

Examples
--------
>>> import numpy as np
>>> k = StateSpace("longitudinal", ("K_q",), ("elevator",),
...                (("C1", ((-2.0,),), ((1.0,),), ((3.0,),), ((0.5,),)),))
>>> A, B, C, D = k.at("C1").statespace()
>>> s = 1j
>>> H = complex((C @ np.linalg.solve(s * np.eye(1) - A, B) + D)[0, 0])
>>> abs(H - (0.5 + 3.0 / (s + 2.0))) < 1e-12
True
>>> k.state_names()
('compensator_lon_1',)
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from fcs_design.laws.elements.base import LoopElement, register_element, sub_element, xml_number

__all__ = ["StateSpace", "matrices_tuple"]

_SHORT = {"longitudinal": "lon", "lateral": "lat"}


def matrices_tuple(M):
    """A matrix as nested tuples of floats (hashable, as frozen elements need)."""
    return tuple(tuple(float(x) for x in row) for row in np.atleast_2d(np.asarray(M, dtype=float)))


@register_element
@dataclass(frozen=True)
class StateSpace(LoopElement):
    """ẋc = A xc + B y, u = C xc + D y: inputs the signals of ``inputs`` (law names), outputs ``outputs`` (surfaces).

    Attributes
    ----------
    axis : str
        ``longitudinal`` or ``lateral``.
    inputs : tuple of str
        The laws whose measured signals it reads, in the order of B's and D's columns.
    outputs : tuple of str
        The surfaces it commands, in the order of C's and D's rows.
    points : tuple of (condition, A, B, C, D) or (condition, A, B, C, D, Bp, Dp)
        One matrix set per design condition (SI: rad, rad/s), matrices as nested tuples;
        Bp and Dp (columns: ``pilot``) where it reads the pilot's commands.
    pilot : tuple of str
        The surfaces whose pilot's command [rad, after the command gain] it reads (none: the
        measured signals only).
    """

    axis: str
    inputs: tuple
    outputs: tuple
    points: tuple
    pilot: tuple = ()

    kind: ClassVar[str] = "state_space"
    placement: ClassVar[str] = "compensator"
    state_prefix: ClassVar[str] = "compensator"

    @property
    def conditions(self):
        return tuple(p[0] for p in self.points)

    def at(self, condition):
        """The element of one condition (a single point); itself if it holds only that one."""
        for point in self.points:
            if point[0] == condition:
                return self if len(self.points) == 1 else replace(self, points=(point,))
        raise KeyError(f"the {self.axis} compensator has no matrices for condition {condition!r} "
                       f"(it has {', '.join(self.conditions)})")

    def statespace(self):
        if len(self.points) != 1:
            raise ValueError(f"the {self.axis} compensator is scheduled over {len(self.points)} conditions: "
                             "take one condition's with .at(name) (LoopElements.at) before building a loop")
        return self.matrices()[:4]

    def matrices(self, point=None):
        """(A, B, C, D, Bp, Dp) of one point (the single one by default); Bp, Dp empty without ``pilot``."""
        _, A, B, C, D, *pilot = point or self.points[0]
        n, m, p, k = len(A), len(self.inputs), len(self.outputs), len(self.pilot)
        Bp, Dp = pilot if pilot else ((), ())
        return (np.array(A, dtype=float).reshape(n, n), np.array(B, dtype=float).reshape(n, m),
                np.array(C, dtype=float).reshape(p, n), np.array(D, dtype=float).reshape(p, m),
                np.array(Bp, dtype=float).reshape(n, k), np.array(Dp, dtype=float).reshape(p, k))

    def pilot_matrices(self):
        """(Bp, Dp) of the single point: the pilot's commands into its states and its surfaces."""
        if len(self.points) != 1:
            raise ValueError(f"the {self.axis} compensator is scheduled over {len(self.points)} conditions: "
                             "take one condition's with .at(name) first")
        return self.matrices()[4:]

    @property
    def order(self):
        return len(self.points[0][1])

    def poles(self):
        A = np.array(self.points[0][1], dtype=float).reshape(self.order, self.order)
        return np.linalg.eigvals(A) if A.size else np.zeros(0, dtype=complex)

    def state_names(self, where=None):
        return tuple(f"compensator_{_SHORT.get(self.axis, self.axis)}_{i + 1}" for i in range(self.order))

    @property
    def where(self):
        return self.axis

    def record(self):
        """Its entry of gains.json / results.json: the matrices of every condition (SI)."""
        names = ("A", "B", "C", "D", "B_pilot", "D_pilot")
        return {"kind": self.kind, "axis": self.axis, "inputs": list(self.inputs), "outputs": list(self.outputs),
                "order": self.order, **({"pilot_inputs": list(self.pilot)} if self.pilot else {}),
                "conditions": {point[0]: {k: [list(r) for r in M] for k, M in zip(names, point[1:])}
                               for point in self.points}}

    def describe(self):
        told = f" and the pilot's {', '.join(self.pilot)} commands" if self.pilot else ""
        return (f"{self.axis} dynamic compensator of order {self.order}: reads "
                f"{', '.join(self.inputs)}'s signals{told}, commands {', '.join(self.outputs)}")

    def jsbsim(self, channel, sources, outputs, coefficient, pilot_sources=None):
        """Write the components computing it into ``channel``.

        Parameters
        ----------
        sources : dict
            input law -> the property holding its measured signal (after its path).
        pilot_sources : dict
            surface of ``pilot`` -> the property holding the pilot's command on it [rad].
        outputs : dict
            surface -> the property to write that output to [rad].
        coefficient : callable
            (parent, name, source, values, output) -> writes ``output = value · source`` with
            ``values`` (one per condition, in ``points`` order) as a constant or a schedule.
        """
        tag = _SHORT.get(self.axis, self.axis)
        n = self.order
        stack = [self.matrices(point) for point in self.points]
        state = [f"fcs/sas/compensator-{tag}-x{i + 1}" for i in range(n)]
        inputs = [sources[g] for g in self.inputs]
        pilots = [(pilot_sources or {})[s] for s in self.pilot]

        def summed(name, terms, output):
            """output = Σ coefficient · source over the terms whose coefficients are not all zero."""
            parts = []
            for label, source, values in terms:
                if any(v != 0.0 for v in values):
                    part = f"{output}-{label}"
                    coefficient(channel, f"{name} {label}", source, values, part)
                    parts.append(part)
            summer = sub_element(channel, "summer", name=name)
            for part in parts:
                sub_element(summer, "input", part)
            if not parts:                      # a summer needs an input: add nothing
                sub_element(summer, "bias", xml_number(0.0))
            sub_element(summer, "output", output)
            return output

        for i in range(n):
            terms = [(f"x{j + 1}", state[j], [float(M[0][i, j]) for M in stack]) for j in range(n)]
            terms += [(f"y{k + 1}", inputs[k], [float(M[1][i, k]) for M in stack]) for k in range(len(inputs))]
            terms += [(f"pilot{k + 1}", pilots[k], [float(M[4][i, k]) for M in stack]) for k in range(len(pilots))]
            rate = summed(f"SAS {self.axis} compensator x{i + 1} rate", terms,
                          f"fcs/sas/compensator-{tag}-x{i + 1}-rate")
            integrator = sub_element(channel, "integrator", name=f"SAS {self.axis} compensator x{i + 1}")
            sub_element(integrator, "input", rate)
            sub_element(integrator, "c1", xml_number(1.0))
            sub_element(integrator, "output", state[i])
        for r, surface in enumerate(self.outputs):
            terms = [(f"x{j + 1}", state[j], [float(M[2][r, j]) for M in stack]) for j in range(n)]
            terms += [(f"y{k + 1}", inputs[k], [float(M[3][r, k]) for M in stack]) for k in range(len(inputs))]
            terms += [(f"pilot{k + 1}", pilots[k], [float(M[5][r, k]) for M in stack]) for k in range(len(pilots))]
            summed(f"SAS {self.axis} compensator {surface} output", terms, outputs[surface])
        return outputs
