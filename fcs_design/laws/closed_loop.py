"""The closed-loop builder: an airframe model and named loop elements, one state space.

The airframe ẋ = A x + B δ (one axis, canonical states first) is joined to

* per surface, the command path: an optional transport delay (Padé) and an optional
  actuator (first order ωa/(s + ωa), or second order ω²/(s² + 2ζω s + ω²)), from the
  surface command u to the deflection δ;
* per law, the measurement path: its signal's optional first-order sensor lag and
  washout s/(s + 1/τ), then the filters (notch, lead-lag, integrator, any registered
  kind) on that signal or on that law alone;

Every element is one class of :mod:`fcs_design.laws.elements` giving its own state
space; the paths are the series of their elements, in order.
* the control laws of :mod:`fcs_design.laws.registry`: u_surface = u_pilot + Σ K y.

Every element is linear with fixed parameters and every gain multiplies one signal
into one surface command, so the closed loop is affine in the gains::

    A_cl(K) = A0 + Σ_g K_g b_s(g) c_gᵀ

with A0 the augmented open loop (all gains zero), b_s the column through which the
command of surface s enters, c_g the row that measures the signal of gain g. The
designer evaluates this with CasADi symbols for K, the independent check with
numbers; both read the same :class:`Interconnection`, the single description of the
loop. Element states come after the airframe states and are named after their
element (``actuator_elevator``, ``washout_r``, ``notch_K_q``, ...); what each state
belongs to is :attr:`Interconnection.parts`, never read from its name.

Examples
--------
>>> import numpy as np

from fcs_design.lru import LRU
>>> from fcs_design.plant.linear_model import LinearModel
>>> A = np.array([[-1.0, 1.0], [-10.0, -1.0]]); B = np.array([[0.0], [-20.0]])
>>> m = LinearModel("longitudinal", ("alpha", "q"), ("elevator",), A, B)
>>> loop = build(m, ("K_q",), LoopElements(actuators=(Actuator("elevator", bandwidth_radps=20.0),)))
>>> loop.states
('alpha', 'q', 'actuator_elevator')
>>> np.round(np.linalg.eigvals(loop.matrix({"K_q": 0.0})), 6).tolist()  # airframe and actuator
[(-1+3.162278j), (-1-3.162278j), (-20+0j)]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fcs_design.laws.elements import (ELEMENT_KINDS, FirstOrderActuator, LoopElement, MeasurementElement,
                                      PadeDelay, SecondOrderActuator, SensorLag, Washout, pade)
from fcs_design.laws.registry import LAWS
from fcs_design.lru import LRU

__all__ = ["Actuator", "Washout", "SensorLag", "LoopElements", "Interconnection", "ElementSlot", "build", "IDEAL",
           "pade", "ELEMENT_KINDS"]


def Actuator(surface, bandwidth_radps=None, natural_frequency_radps=None, damping_ratio=None,
             position_limit_rad=None, rate_limit_radps=None):
    """A surface actuator: first order ωa/(s + ωa) unless a natural frequency is given.

    Returns a :class:`~fcs_design.laws.elements.FirstOrderActuator` or a
    :class:`~fcs_design.laws.elements.SecondOrderActuator`.
    """
    if natural_frequency_radps is not None:
        return SecondOrderActuator(surface, natural_frequency_radps, damping_ratio, position_limit_rad,
                                   rate_limit_radps)
    return FirstOrderActuator(surface, bandwidth_radps, position_limit_rad, rate_limit_radps)


@dataclass(frozen=True)
class LoopElements:
    """Everything between the laws and the airframe; empty means ideal loops.

    ``actuators``, ``washouts``, ``sensor_lags``, ``delay_s`` and ``pade_order`` are the
    problem file's historical keys; ``filters`` holds any measurement element of the
    registry (:mod:`fcs_design.laws.elements`), on a signal or on one law. A law's
    measurement path is its signal's sensor lag, then its washout, then the filters
    that apply to it in the order given; a surface's command path is the delay, then
    its actuator.
    """

    actuators: tuple = ()      # ActuatorElement, one per surface at most
    washouts: tuple = ()       # Washout
    sensor_lags: tuple = ()    # SensorLag
    delay_s: float = 0.0       # transport delay of every command (Padé in the linear loop)
    # First order by default: its pole at −2/τ is far above the airframe modes, while a
    # second-order approximant's four extra states per lateral loop make the pole-matching
    # design ill-conditioned (measured: seed_fighter_full with 30 ms of delay is Level 1
    # and ready with order 1; with order 2 IPOPT stops at its iteration limit). The margins
    # use the exact delay whatever the order.
    pade_order: int = 1
    filters: tuple = ()        # MeasurementElement, in path order
    # StateSpace compensators (laws.elements.state_space), one per axis at most: a design's
    # (the LQG/LTR designer's), never a problem file's; scheduled over the conditions
    compensators: tuple = ()

    def compensator(self, axis):
        return next((c for c in self.compensators if c.axis == axis), None)

    def at(self, condition):
        """The elements of one condition: each compensator with that condition's matrices
        (itself when it has no compensator, as every problem file's loop)."""
        if not self.compensators:
            return self
        import dataclasses

        return dataclasses.replace(self, compensators=tuple(c.at(condition) for c in self.compensators))

    def actuator(self, surface):
        return next((a for a in self.actuators if a.surface == surface), None)

    def washout(self, signal):
        return next((w for w in self.washouts if w.signal == signal), None)

    def sensor_lag(self, signal):
        return next((s for s in self.sensor_lags if s.signal == signal and s.lag_s > 0.0), None)

    @property
    def delay(self):
        """The command delay as an element, or None."""
        return PadeDelay(float(self.delay_s), self.pade_order) if self.delay_s > 0.0 else None

    def command_path(self, surface):
        """The elements from ``surface``'s command to its deflection, in order."""
        return tuple(e for e in (self.delay, self.actuator(surface)) if e is not None)

    def measurement_path(self, gain):
        """The elements from law ``gain``'s signal to its gain, in order."""
        signal = LAWS[gain].signal
        first = tuple(e for e in (self.sensor_lag(signal), self.washout(signal)) if e is not None)
        return first + tuple(f for f in self.filters if f.applies_to(gain, signal))

    @property
    def ideal(self):
        return not (self.actuators or self.washouts or self.sensor_lags or self.filters or self.delay_s > 0.0
                    or self.compensators)


IDEAL = LoopElements()


def _series(first, second):
    """(A, B, C, D) of ``second`` after ``first`` (SISO blocks; None is a unit gain)."""
    if first is None:
        return second
    if second is None:
        return first
    A1, B1, C1, D1 = first
    A2, B2, C2, D2 = second
    A = np.block([[A1, np.zeros((A1.shape[0], A2.shape[0]))], [B2 @ C1, A2]])
    return A, np.vstack([B1, B2 @ D1]), np.hstack([D2 @ C1, C2]), D2 @ D1


@dataclass(frozen=True)
class Interconnection:
    """One axis's loop at one condition: A_cl(K) = A + Σ_g K_g command[surface(g)] signal[g]ᵀ.

    Attributes
    ----------
    axis : str
    states : tuple of str
        Airframe states first (``n_airframe`` of them), then the elements' states.
    n_airframe : int
    gains : tuple of str
        The laws closed, in the order given to :func:`build`.
    A : numpy.ndarray (n, n)
        The augmented open loop (every gain zero).
    command : dict
        surface -> (n,) column through which that surface's command enters.
    signal : dict
        gain -> (n,) row measuring that gain's signal (after sensor and filters).
    surfaces : tuple of str
        Surfaces of the airframe model, in its input order.
    element_poles : numpy.ndarray
        Open-loop poles of the elements alone (actuators, filters, Padé).
    airframe_B : numpy.ndarray (n_airframe, surfaces)
        The airframe's own control derivatives.
    parts : tuple of ElementSlot
        Every element placed, with its path and its states (command paths first).
    """

    axis: str
    states: tuple
    n_airframe: int
    gains: tuple
    A: np.ndarray
    command: dict
    signal: dict
    surfaces: tuple
    element_poles: np.ndarray
    airframe_B: np.ndarray
    parts: tuple = ()
    # a dynamic compensator (elements.state_space): its states come last, disconnected in A
    # (the open loop), closed by ``coupling`` (added by matrix() whatever the gains);
    # ``compensator_rows`` is its command to each surface it drives as a row on the states
    coupling: np.ndarray | None = None
    compensator_rows: tuple = ()          # (surface, (n,) row)
    # the pilot's command per surface where it is not ``command`` alone: a compensator told the
    # pilot's commands (its Bp rows, and its Dp feedthrough through the surfaces' columns);
    # ``pilot_feedthrough`` its Dp as (surface driven, pilot's surface, coefficient)
    pilot: dict | None = None
    pilot_feedthrough: tuple = ()

    def own_factor_rates(self):
        """Open-loop decay rates [1/s] of the elements' roots that want a real factor of their
        own (:attr:`~fcs_design.laws.elements.LoopElement.own_real_factor`: washouts), one per state."""
        return tuple(r for slot in self.parts if slot.element.own_real_factor for r in slot.element.pole_rates())

    def control_derivative(self, gain):
        """The airframe's derivative of the gain's signal rate by its surface (e.g. Mδe for K_q)."""
        law = LAWS[gain]
        return float(self.airframe_B[self.states.index(law.signal), self.surfaces.index(law.surface)])

    def damping_sign(self, gain):
        """+1 or −1: the sign of a gain that adds damping to its own mode; 0 where it has none."""
        if LAWS[gain].damps is None:
            return 0
        return -int(np.sign(self.control_derivative(gain)))

    def disengaged(self):
        """The loop with its dynamic compensator's command not applied (the SAS off): the
        compensator's states stay, driven by nothing, so the states match the engaged loop's."""
        if self.coupling is None:
            return self
        import dataclasses

        return dataclasses.replace(self, coupling=None, compensator_rows=(), pilot=None, pilot_feedthrough=())

    def term(self, gain):
        """The constant matrix that multiplies K_gain in A_cl."""
        return np.outer(self.command[LAWS[gain].surface], self.signal[gain])

    def _term(self, gain):
        """:meth:`term`, made once per loop and gain (read only: A_cl is asked for a dozen times per condition)."""
        terms = self.__dict__.setdefault("_terms", {})      # beside the frozen fields, not one of them
        t = terms.get(gain)
        if t is None:
            t = terms[gain] = self.term(gain)
            t.flags.writeable = False
        return t

    def matrix(self, gains):
        """A_cl for numeric gains (a mapping gain -> value; missing gains are zero), the compensator closed."""
        A = self.A.copy() if self.coupling is None else self.A + self.coupling
        for g in self.gains:
            A += float(gains.get(g, 0.0)) * self._term(g)
        return A

    def pilot_column(self, surface):
        """(n,) column of the pilot's command on ``surface``: its command column, and a compensator's
        rows where the compensator is told the pilot's commands."""
        return self.command[surface] if self.pilot is None or surface not in self.pilot else self.pilot[surface]

    def input_matrix(self):
        """(n, surfaces) columns of the pilot's surface commands."""
        return np.column_stack([self.pilot_column(s) for s in self.surfaces])

    def feedback(self, gains):
        """The laws as a full state feedback: K (surfaces × states) with A_cl = A + input_matrix() K."""
        if self.coupling is not None:
            raise ValueError("a loop with a dynamic compensator is no state feedback of the loop's states")
        K = np.zeros((len(self.surfaces), len(self.states)))
        for g in self.gains:
            K[self.surfaces.index(LAWS[g].surface)] += float(gains.get(g, 0.0)) * self.signal[g]
        return K

    def broken_loop(self, gains, surface):
        """(A, B, C) of the loop broken at ``surface``'s command, the other loops closed.

        L(s) = C (sI − A)⁻¹ B is the return ratio in the negative-feedback sense
        (the closed loop is 1/(1 + L)): the laws add K y, so L = −Σ K_g y_g / u.
        """
        others = {g: v for g, v in gains.items() if g in self.gains and LAWS[g].surface != surface}
        own = [g for g in self.gains if LAWS[g].surface == surface]
        C = -sum(float(gains.get(g, 0.0)) * self.signal[g] for g in own) if own else np.zeros(len(self.states))
        A = self.matrix(others)
        for s, row in self.compensator_rows:       # the compensator's command to this surface is broken too
            if s == surface:
                A = A - np.outer(self.command[surface], row)
                C = C - row
        return A, self.command[surface].reshape(-1, 1), np.reshape(C, (1, -1))

    def to_statespace(self, gains, outputs=None):
        """The closed loop as a :class:`control.StateSpace`, inputs the pilot's surface commands."""
        import control

        outputs = list(outputs or self.states)
        C = np.array([[1.0 if s == o else 0.0 for s in self.states] for o in outputs])
        return control.ss(self.matrix(gains), self.input_matrix(), C, np.zeros((len(outputs), len(self.surfaces))),
                          states=list(self.states), inputs=[f"{s}_command" for s in self.surfaces],
                          outputs=outputs)


def build(model, gains, elements=IDEAL):
    """Interconnect one axis's airframe ``model`` with ``elements`` and the laws ``gains``.

    Parameters
    ----------
    model : fcs_design.plant.linear_model.LinearModel
        Canonical states; inputs named after surfaces.
    gains : sequence of str
        Laws of :data:`~fcs_design.laws.registry.LAWS` to close (those of other axes
        are ignored).
    elements : LoopElements

    Returns
    -------
    Interconnection
    """
    gains = tuple(g for g in gains if LAWS[g].axis == model.axis)
    for g in gains:
        law = LAWS[g]
        if law.signal not in model.states or law.surface not in model.inputs:
            raise ValueError(f"{g} feeds {law.signal} to {law.surface}; the {model.axis} model has states "
                             f"{list(model.states)} and inputs {list(model.inputs)}")
    na = model.A.shape[0]
    compensator = elements.compensator(model.axis)
    if elements.compensators:                    # the layout is the loop's without them
        import dataclasses

        elements = dataclasses.replace(elements, compensators=())
    layout = _layout(tuple(model.states), tuple(model.inputs), na, gains, elements)
    n = len(layout.states)
    A = layout.A.copy()
    A[:na, :na] = model.A
    command = {}
    for j, surface in enumerate(model.inputs):
        b_air = model.B[:, j]
        path, o, k = layout.paths[surface]
        col = np.zeros(n)
        if path is None:                          # ideal: the command is the deflection
            col[:na] = b_air
        else:
            Ap, Bp, Cp, Dp = path
            A[:na, o:o + k] += np.outer(b_air, Cp[0])
            col[:na] = b_air * Dp[0, 0]
            col[o:o + k] = Bp[:, 0]
        command[surface] = col
    signal = {g: row.copy() for g, row in layout.signal.items()}
    element_poles = layout.element_poles.copy()
    loop = Interconnection(axis=model.axis, states=layout.states, n_airframe=na, gains=gains, A=A,
                           command=command, signal=signal, surfaces=tuple(model.inputs),
                           element_poles=element_poles, airframe_B=np.array(model.B, dtype=float),
                           parts=layout.parts)
    return loop if compensator is None else _with_compensator(loop, compensator)


def _with_compensator(loop, compensator):
    """The loop with a dynamic compensator's states appended: open in ``A``, closed by ``coupling``.

    The compensator ẋc = Ac xc + Bc y + Bp δp, u = Cc xc + Dc y + Dp δp reads y = the measured
    rows of its input laws (and, where it has ``pilot`` surfaces, the pilot's commands δp on
    them: the pilot's columns gain its Bp rows and, through Dp, its surfaces' columns) and adds
    u to its surfaces' commands. The open loop (``A``) holds Ac alone,
    so the check follows each root from the airframe's, the elements' or the compensator's
    own pole as the coupling grows from 0 to 1, as it follows the laws' gains.
    """
    missing = [g for g in compensator.inputs if g not in loop.gains]
    if missing or any(s not in loop.surfaces for s in compensator.outputs):
        raise ValueError(f"the {loop.axis} compensator reads {list(compensator.inputs)} and drives "
                         f"{list(compensator.outputs)}; the loop closes {list(loop.gains)} on {list(loop.surfaces)}")
    Ac, Bc, Cc, Dc = compensator.statespace()
    n, k = len(loop.states), Ac.shape[0]
    pad = lambda v: np.concatenate([v, np.zeros(k)])  # noqa: E731
    A = np.zeros((n + k, n + k))
    A[:n, :n] = loop.A
    A[n:, n:] = Ac
    Y = np.array([loop.signal[g] for g in compensator.inputs]).reshape(len(compensator.inputs), n)
    command = {s: pad(c) for s, c in loop.command.items()}
    coupling = np.zeros((n + k, n + k))
    coupling[n:, :n] = Bc @ Y
    rows = []
    for r, surface in enumerate(compensator.outputs):
        row = np.concatenate([Dc[r] @ Y, Cc[r]])
        coupling += np.outer(command[surface], row)
        rows.append((surface, row))
    pilot, through = None, ()
    if compensator.pilot:
        Bp, Dp = compensator.pilot_matrices()
        pilot = {s: command[s].copy() for s in loop.surfaces}
        for j, s in enumerate(compensator.pilot):
            if s not in pilot:
                raise ValueError(f"the {loop.axis} compensator reads the pilot's {s} command; the loop's "
                                 f"surfaces are {list(loop.surfaces)}")
            pilot[s][n:] += Bp[:, j]
            for r, driven in enumerate(compensator.outputs):
                pilot[s] = pilot[s] + Dp[r, j] * command[driven]
                through += ((driven, s, float(Dp[r, j])),)
    states = tuple(loop.states) + tuple(compensator.state_names())
    slot = ElementSlot(compensator, ("c", loop.axis), n, k)
    return Interconnection(axis=loop.axis, states=states, n_airframe=loop.n_airframe, gains=loop.gains, A=A,
                           command=command, signal={g: pad(v) for g, v in loop.signal.items()},
                           surfaces=loop.surfaces,
                           element_poles=np.concatenate([loop.element_poles, compensator.poles()]),
                           airframe_B=loop.airframe_B, parts=tuple(loop.parts) + (slot,), coupling=coupling,
                           compensator_rows=tuple(rows), pilot=pilot, pilot_feedthrough=through)


@dataclass(frozen=True)
class ElementSlot:
    """One element placed in a loop: on ``path`` (``("u", surface)`` or ``("y", gain)``),
    its states ``first .. first + size − 1``."""

    element: LoopElement
    path: tuple
    first: int
    size: int


@dataclass(frozen=True)
class _Layout:
    """What a loop's matrices owe to its elements and laws alone, not to the airframe's numbers."""

    states: tuple
    A: np.ndarray          # the element rows (every airframe row zero)
    paths: dict            # surface -> ((A, B, C, D) or None, offset, size)
    signal: dict           # gain -> measured row
    element_poles: np.ndarray
    parts: tuple           # ElementSlot


# One layout per (airframe states, surfaces, laws, elements): a check of thousands of
# conditions builds each of them once. Bounded; entries are never mutated (build copies).
# the layout depends only on names and the (frozen) elements: every condition of a problem
# shares one; bounded, least recently used evicted
_LAYOUTS = LRU(256)


def _layout(model_states, inputs, na, gains, elements):
    key = (model_states, inputs, na, gains, elements)
    try:
        hit = _LAYOUTS.get(key)
    except TypeError:                      # elements holding something unhashable: not cached
        return _make_layout(model_states, inputs, na, gains, elements)
    if hit is None:
        hit = _make_layout(model_states, inputs, na, gains, elements)
        _LAYOUTS.put(key, hit)
    return hit


def _chain(chain, where):
    """The series (A, B, C, D) of ``chain`` (None if empty) and its elements' state names."""
    path, names = None, []
    for element in chain:
        path = _series(path, element.statespace())
        names.append(tuple(element.state_names(where)))
    return path, names


def _make_layout(model_states, inputs, na, gains, elements):
    """The loop's states and its element rows (the airframe's rows are filled by :func:`build`).

    Command paths come first (per surface, in the model's input order), then measurement
    paths (per law, in the order given); each path's states in its elements' order.
    """
    paths = {("u", s): (elements.command_path(s),) + _chain(elements.command_path(s), s) for s in inputs}
    for g in gains:
        chain = elements.measurement_path(g)
        for e in chain:
            if not isinstance(e, MeasurementElement):
                raise ValueError(f"{e!r} is not a measurement element: it cannot sit on {g}'s signal")
        paths[("y", g)] = (chain,) + _chain(chain, LAWS[g].signal)
    states, offsets, parts, seen = list(model_states), {}, [], set(model_states)
    for key, (chain, _, names) in paths.items():
        offsets[key] = len(states)
        for element, own in zip(chain, names):
            own = _unique(own, seen)
            parts.append(ElementSlot(element, key, len(states), len(own)))
            states += own
    n = len(states)
    A = np.zeros((n, n))
    placed = {}
    for surface in inputs:
        _, path, _ = paths[("u", surface)]
        o, k = offsets[("u", surface)], 0 if path is None else path[0].shape[0]
        if path is not None:
            A[o:o + k, o:o + k] = path[0]
        placed[surface] = (path, o, k)
    signal = {}
    for g in gains:
        raw = np.zeros(n)
        raw[model_states.index(LAWS[g].signal)] = 1.0
        _, path, _ = paths[("y", g)]
        if path is None:
            signal[g] = raw
            continue
        Af, Bf, Cf, Df = path
        o, k = offsets[("y", g)], Af.shape[0]
        A[o:o + k, o:o + k] = Af
        A[o:o + k, :] += np.outer(Bf[:, 0], raw)
        row = Df[0, 0] * raw
        row[o:o + k] += Cf[0]
        signal[g] = row
    element_poles = np.linalg.eigvals(A[na:, na:]) if n > na else np.zeros(0, dtype=complex)
    for array in (A, element_poles, *signal.values()):
        array.flags.writeable = False
    return _Layout(tuple(states), A, placed, signal, element_poles, tuple(parts))


def _unique(names, seen):
    """An element's state ``names``, or ``name@2``, ``name@3``... for the second, third element
    of a kind on one path (two notches on one law)."""
    out, k = tuple(names), 1
    while any(n in seen for n in out):
        k += 1
        out = tuple(f"{n}@{k}" for n in names)
    seen.update(out)
    return out
