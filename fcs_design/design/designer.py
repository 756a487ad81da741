"""The designer interface: plants and targets in, gains and a solver report out.

A designer is anything with a ``name`` and a ``design(plants, targets, config,
relaxed=False, fallback=False)`` method returning a :class:`DesignResult`. The pole-matching CasADi
designer (:mod:`fcs_design.design.pole_matching`) is one; others plug in beside it.
No designer's word is a Level 1 claim: :mod:`fcs_design.design.verify` decides.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Protocol

import numpy as np

__all__ = ["Designer", "AxisPlants", "Plants", "DesignResult", "CommandDesign", "BandwidthDesign"]


@dataclass(frozen=True)
class AxisPlants:
    """One axis's closed-loop structures over N conditions (see :mod:`fcs_design.laws.closed_loop`).

    Attributes
    ----------
    axis : str
    loops : tuple of Interconnection
        One per condition, all with the same states.
    open_loop_modes : tuple
        Per condition, the open loop's identified modes of this axis
        (:class:`~fcs_design.qualities.modes.LongitudinalModes` / ``LateralModes``, or None):
        what a designer may start from. The initial guess is the designer's own.
    """

    axis: str
    loops: tuple
    open_loop_modes: tuple

    @property
    def states(self):
        return self.loops[0].states

    @property
    def gains(self):
        return self.loops[0].gains

    @property
    def A(self):
        """(N, n, n) augmented open loops."""
        return np.stack([loop.A for loop in self.loops])

    def command(self, surface):
        """(N, n) columns of a surface's command."""
        return np.stack([loop.command[surface] for loop in self.loops])

    def signal(self, gain):
        """(N, n) rows of a gain's measured signal."""
        return np.stack([loop.signal[gain] for loop in self.loops])

    def element_poles(self):
        """(N, n − n_airframe) open-loop poles of the loop elements."""
        return np.array([loop.element_poles for loop in self.loops])

    def take(self, order):
        return AxisPlants(self.axis, tuple(self.loops[i] for i in order),
                          tuple(self.open_loop_modes[i] for i in order))


@dataclass(frozen=True)
class CommandDesign:
    """A command gain to design with the dampers: full stick on ``surface`` must bank ``bank_rad``
    by ``time_s`` (per plant) in the linear closed-loop response (MIL-F-8785C 3.3.4).

    Attributes
    ----------
    surface : str
        The surface the command gain drives (the aileron).
    full_deflection_rad : float
        Full stick's surface command at a command gain of 1 [rad].
    bank_rad : float
        The requirement's bank angle [rad].
    time_s : numpy.ndarray (N,)
        Per plant, the time by which the linear response must reach it [s]: the Level 1
        time less the design margin, tightened where the saturating simulation was slower.
    initial : float
        The initial guess of the gain (the problem's ``command.gain``).
    limits : tuple of float
        [low, high] of the gain.
    """

    surface: str
    full_deflection_rad: float
    bank_rad: float
    time_s: np.ndarray
    initial: float = 1.0
    limits: tuple = (0.5, 4.0)

    @property
    def key(self):
        """What the design problem's structure depends on (the times are parameters)."""
        return (self.surface, self.limits)

    def take(self, order):
        return CommandDesign(self.surface, self.full_deflection_rad, self.bank_rad,
                             np.asarray(self.time_s)[np.asarray(order)], self.initial, self.limits)


@dataclass(frozen=True)
class TightenedTargets:
    """Per-plant design targets moved where a check failed (the bank oscillation's Dutch-roll
    damping): requirement name -> (N,) target, posed instead of the common target."""

    targets: tuple = ()            # ((requirement name, (N,) array), ...)

    def take(self, order):
        order = np.asarray(order)
        return TightenedTargets(tuple((name, np.asarray(v)[order]) for name, v in self.targets))


@dataclass(frozen=True)
class BandwidthDesign:
    """The pitch-attitude phase bandwidth to pose (MIL-STD-1797A 4.2.1.2): the phase of σ·θ/δe
    at ``omega_radps`` above −135 deg (:mod:`fcs_design.design.bandwidth_constraints`).

    Attributes
    ----------
    surface, attitude, rate : str
        The pilot's surface (elevator), the attitude (theta) and the rate that orients it (q).
    omega_radps : numpy.ndarray (N,)
        Per plant, the frequency at which the phase is posed [rad/s]: the Level 1 bandwidth
        plus the design margin, raised where the independent check fell short.
    sign : numpy.ndarray (N,)
        σ = ±1 per plant: the orientation the check reads (the rate's sign at 0.3 rad/s).
    path_factor : numpy.ndarray (N,) complex or None
        The pilot-side factor at ω (command gain, prefilter); None: 1.
    """

    surface: str
    attitude: str
    rate: str
    omega_radps: np.ndarray
    sign: np.ndarray
    path_factor: np.ndarray | None = None

    @property
    def key(self):
        """What the design problem's structure depends on (the numbers are parameters)."""
        return (self.surface, self.attitude)

    def take(self, order):
        order = np.asarray(order)
        return BandwidthDesign(self.surface, self.attitude, self.rate, np.asarray(self.omega_radps)[order],
                               np.asarray(self.sign)[order],
                               None if self.path_factor is None else np.asarray(self.path_factor)[order])


@dataclass(frozen=True)
class Plants:
    """What a designer designs for: N conditions' loops, stacked (SI, canonical states).

    Attributes
    ----------
    names : tuple of str
    dynamic_pressure_pa, mach, altitude_m : numpy.ndarray (N,)
    n_alpha_g_per_rad : numpy.ndarray (N,) or None
    longitudinal, lateral : AxisPlants or None
        None where no gain of that axis is designed.
    group : tuple of int or None
        For a robust design: the condition each plant flies the gains of. The first
        conditions are the nominal plants themselves (group[k] = k); the others are
        perturbed copies. None: every plant is a condition of its own.
    surface_limits_rad : tuple of (surface, limit)
        The position limits the problem's actuators declare [rad] (the same at every
        condition); designers that weight the surfaces by their travel read them.
    """

    names: tuple
    dynamic_pressure_pa: np.ndarray
    mach: np.ndarray
    altitude_m: np.ndarray
    n_alpha_g_per_rad: np.ndarray | None
    longitudinal: AxisPlants | None = None
    lateral: AxisPlants | None = None
    group: tuple | None = None
    surface_limits_rad: tuple = ()
    command: CommandDesign | None = None      # a command gain designed with the dampers (roll performance)
    bandwidth: BandwidthDesign | None = None  # the pitch-attitude phase bandwidth posed (MIL-STD-1797A 4.2.1.2)
    tightened: TightenedTargets | None = None  # per-plant targets tightened by a check's rounds

    @property
    def size(self):
        return len(self.names)

    def axis(self, name):
        return getattr(self, name)

    def take(self, order):
        """The same plants in another condition order."""
        values = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if v is None:
                values[f.name] = None
            elif f.name in ("group", "surface_limits_rad"):
                values[f.name] = v          # indices of conditions: the caller renumbers them
            elif isinstance(v, (AxisPlants, CommandDesign, BandwidthDesign, TightenedTargets)):
                values[f.name] = v.take(order)
            elif isinstance(v, tuple):
                values[f.name] = tuple(v[i] for i in order)
            else:
                values[f.name] = np.asarray(v)[order]
        return Plants(**values)


@dataclass(frozen=True)
class DesignResult:
    """What a designer returned (not a Level 1 claim: see :mod:`fcs_design.design.verify`).

    Attributes
    ----------
    designer : str
    schedule, objective : str
    relaxed : bool
    gains : dict
        gain -> numpy array (N,) [rad per rad/s or rad/rad], per condition.
    coefficients : dict
        The schedule's designed coefficients: per_condition {}, fixed {gain: k},
        qbar {gain: (k0, k1)} with ``qbar_ref_pa``.
    success : bool
    summary : str
        One line on how the solver ended, e.g. "IPOPT Solve_Succeeded in 26 iterations".
    build_time_s, solve_time_s : float
    violations : tuple of (condition, requirement, amount)
        For a relaxed solve: the normalised violation of each requirement not met.
    report : dict
        Solver-specific fields (status, iterations, problem size, ...), JSON-ready.
    compensators : tuple
        Dynamic compensators the design adds to the problem's loop (see
        :mod:`fcs_design.laws.elements.state_space`); empty for gain designers.
    """

    designer: str
    schedule: str
    objective: str
    relaxed: bool
    gains: dict
    coefficients: dict
    qbar_ref_pa: float
    success: bool
    summary: str
    build_time_s: float
    solve_time_s: float
    violations: tuple = ()
    report: dict = field(default_factory=dict)
    # dynamic compensators (laws.elements.state_space.StateSpace, one per axis, scheduled over the
    # conditions) the design adds to the loop: the LQG/LTR designer's; the check closes them too
    compensators: tuple = ()
    # surface -> (N,) command gains designed with the dampers ({}: none designed); per condition
    # with a per_condition schedule, one constant with a fixed or qbar one
    command_gains: dict = field(default_factory=dict)
    # surface -> (N, 2) [T_lead, T_lag] [s] of the pilot's prefilter set by the design run
    # ({}: none designed; fcs_design.design.prefilter)
    prefilters: dict = field(default_factory=dict)


class Designer(Protocol):
    """A gain designer."""

    name: str

    def design(self, plants: Plants, targets, config, relaxed: bool = False, fallback: bool = False) -> DesignResult:
        """Design the gains of every condition at once; ``relaxed`` asks for the least violation;
        ``fallback``: the caller keeps a design to fall back on, so a failure may be taken as final
        (no costly retry)."""
