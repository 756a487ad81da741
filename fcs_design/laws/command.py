"""The pilot's side of the loop: full deflection, stick-force gradient and command path per axis.

The problem file's ``pilot:`` section (:mod:`fcs_design.io.pilot_config`) declares, per
axis (``pitch``, ``roll``, ``yaw``):

* ``full_deflection_deg``: the surface command of full stick (or pedal) at a command
  gain of 1 (default: the surface's position limit, else 20 deg; see
  :func:`fcs_design.qualities.authority.pilot_command_rad`);
* ``stick_force_gradient_n_per_deg``: optional, the stick force per degree of that
  command [N/deg], graded by the stick-force criteria
  (:mod:`fcs_design.qualities.criteria.stick_force`), with ``controller``
  (``centerstick``, the default, or ``wheel``) and, for pitch, ``limit_load_factor_g``
  (n_L of MIL-F-8785C Table V; default by class);
* the command path: the stick reaches the surface through a command gain K_c,
  ``surface command = K_c * stick + sum(K * signal)`` (the feedback laws of
  :mod:`fcs_design.laws.registry`). ``command_gain`` fixes it (default 1); with
  ``designed: true`` (roll only) the designer chooses it per condition, jointly with
  the dampers, within ``command_gain_limits``, so that full stick meets MIL-F-8785C 3.3.4's
  roll performance (:mod:`fcs_design.design.pole_matching`).

A problem without a ``pilot:`` section has no command path: the stick is the surface
command (K_c = 1), as before the command path existed.

Examples
--------
>>> side = PilotSide((PilotAxis("roll", "aileron", None, None, 1.0, True, (0.5, 4.0)),))
>>> side.of("aileron").designed, side.command_gain("elevator"), side.designed_surface
(True, 1.0, 'aileron')
"""

from __future__ import annotations

from dataclasses import dataclass

from fcs_design.laws.registry import LOOPS

__all__ = ["PilotAxis", "PilotSide", "NO_PILOT", "COMMAND_GAIN_MAX", "DESIGNED_AXES", "CONTROLLERS"]

# the cockpit controllers MIL-F-8785C's force tables distinguish (Table V, Table X)
CONTROLLERS = ("centerstick", "wheel")

# A command gain beyond this is not a gearing but a unit slip (deg for rad, a missing 1/57.3).
COMMAND_GAIN_MAX = 20.0
# The axes whose command gain the designer can choose: the roll, whose requirement (time
# to bank with full stick) is posed through the linear response. Pitch and yaw have no
# posed requirement of the pilot's (bandwidth and dropback are checked only): fixed gains.
DESIGNED_AXES = ("roll",)


@dataclass(frozen=True)
class PilotAxis:
    """One axis's pilot side (SI and radians; degrees stop at the parser)."""

    axis: str                                  # pitch | roll | yaw (laws.registry.LOOPS)
    surface: str
    full_deflection_rad: float | None          # None: the surface's position limit, else 20 deg
    stick_force_gradient_n_per_deg: float | None
    command_gain: float = 1.0                  # the fixed gain, or the designer's initial guess
    designed: bool = False
    command_gain_limits: tuple = (0.5, 4.0)    # [low, high] when designed
    # the stick's (or pedals') prefilter (T_lead s + 1)/(T_lag s + 1) before the command gain: None, a
    # fixed (T_lead, T_lag) [s], or "designed" (pitch only: per condition, for Gibson's dropback: design.run)
    prefilter: object = None
    # the cockpit controller for the stick-force criteria (MIL-F-8785C Tables V and X): None reads as
    # "centerstick"; and the limit load factor n_L [g] of Table V (None: the class's default)
    controller: str | None = None
    limit_load_factor_g: float | None = None


@dataclass(frozen=True)
class PilotSide:
    """Every declared axis's :class:`PilotAxis` (empty: no command path)."""

    axes: tuple = ()

    def of(self, surface):
        """The axis of ``surface``, or None."""
        return next((a for a in self.axes if a.surface == surface), None)

    def command_gain(self, surface):
        """The fixed (or initial) command gain of ``surface`` (1 without a declared axis)."""
        a = self.of(surface)
        return 1.0 if a is None else float(a.command_gain)

    def prefilter(self, surface):
        """The prefilter of ``surface``'s pilot command: None, (T_lead, T_lag) [s] or ``"designed"``."""
        a = self.of(surface)
        return None if a is None else a.prefilter

    @property
    def designed_surface(self):
        """The surface whose command gain is designed, or None."""
        return next((a.surface for a in self.axes if a.designed), None)

    @property
    def declared(self):
        return bool(self.axes)


NO_PILOT = PilotSide()
SURFACE_OF_AXIS = {axis: surface for axis, (_, surface) in LOOPS.items()}
