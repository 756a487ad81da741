"""The ``pilot:`` section of a problem file (see :mod:`fcs_design.laws.command`).

::

    pilot:
      roll:  {full_deflection_deg: 20.0, stick_force_gradient_n_per_deg: 2.0,
              command: {designed: true, gain: 1.0, gain_limits: [0.5, 4.0]}}
      pitch: {full_deflection_deg: 25.0, command: {gain: 1.0}}
      yaw:   {}                  # full pedal = the rudder's position limit, command gain 1

Degrees stop here. Each bad value is one line naming the file, field and valid range.

Examples
--------
>>> from fcs_design.fields import Fields
>>> f = Fields({"pilot": {"roll": {"full_deflection_deg": 20.0, "command": {"designed": True}}}},
...            "p.yaml", "", ("pilot",))
>>> side = parse_pilot(f.mapping("pilot", PILOT_KEYS))
>>> a = side.of("aileron"); round(a.full_deflection_rad, 6), a.designed, a.command_gain_limits
(0.349066, True, (0.5, 4.0))
"""

from __future__ import annotations

import math

from fcs_design.laws.command import COMMAND_GAIN_MAX, CONTROLLERS, DESIGNED_AXES, SURFACE_OF_AXIS, PilotAxis, PilotSide
from fcs_design.laws.elements.actuator import POSITION_LIMIT_MAX_DEG

__all__ = ["PILOT_KEYS", "parse_pilot", "pilot_record"]

PILOT_KEYS = tuple(SURFACE_OF_AXIS)                   # pitch, roll, yaw
_AXIS_KEYS = ("full_deflection_deg", "stick_force_gradient_n_per_deg", "controller", "limit_load_factor_g", "command",
              "prefilter")
# n_L [g]: beyond 1 (Table V divides by n_L - 1), at most 15 (anything past a fighter's ~9 g is a slip)
LIMIT_LOAD_FACTOR_MAX_G = 15.0
_PREFILTER_KEYS = ("designed", "lead_s", "lag_s")
PREFILTER_MAX_S = 10.0       # a prefilter time constant beyond this is a unit slip (ms for s)
_COMMAND_KEYS = ("gain", "designed", "gain_limits")
# N per degree of surface command: a fighter's lateral stick is ~1-3 N/deg, anything past 1000 is a unit slip
FORCE_GRADIENT_MAX = 1000.0


def parse_pilot(f):
    """PilotSide from the ``pilot`` mapping (a :class:`~fcs_design.fields.Fields`)."""
    return PilotSide(tuple(_axis(f.mapping(axis, _AXIS_KEYS), axis) for axis in PILOT_KEYS if f.has(axis)))


def _axis(f, axis):
    full = f.number("full_deflection_deg", default=None, low=0.0, low_inclusive=False,
                    high=POSITION_LIMIT_MAX_DEG, unit="deg")
    force = f.number("stick_force_gradient_n_per_deg", default=None, low=0.0, low_inclusive=False,
                     high=FORCE_GRADIENT_MAX, unit="N/deg")
    controller = f.string("controller", default=None, choices=CONTROLLERS)
    if controller is not None and axis == "yaw":
        raise f.error("controller", "expected no controller on yaw (the pedals): centerstick or wheel on pitch or "
                                    "roll only")
    n_l = f.number("limit_load_factor_g", default=None, low=1.0, low_inclusive=False, high=LIMIT_LOAD_FACTOR_MAX_G,
                   unit="g")
    if n_l is not None and axis != "pitch":
        raise f.error("limit_load_factor_g", "expected on pitch only (n_L of MIL-F-8785C Table V, stick force per g)")
    gain, designed, limits = 1.0, axis in DESIGNED_AXES, (0.5, 4.0)
    if f.has("command"):
        c = f.mapping("command", _COMMAND_KEYS)
        designed = c.raw("designed", default=designed)
        if not isinstance(designed, bool):
            raise c.error("designed", "expected true or false")
        if designed and axis not in DESIGNED_AXES:
            raise c.error("designed", f"expected false: only the {', '.join(DESIGNED_AXES)} command gain is "
                                      "designed (its roll performance is posed); give a fixed gain instead")
        if c.has("gain_limits"):
            limits = _limits(c)
        gain = c.number("gain", default=1.0 if not designed else min(max(1.0, limits[0]), limits[1]),
                        low=-COMMAND_GAIN_MAX, high=COMMAND_GAIN_MAX)
        if gain == 0.0:
            raise c.error("gain", "expected a non-zero gain (0 would disconnect the stick)")
        if designed and not limits[0] <= gain <= limits[1]:
            raise c.error("gain", f"expected within gain_limits [{limits[0]:g}, {limits[1]:g}] "
                                  f"(the designer's initial guess), got {gain:g}")
    prefilter = _prefilter(f.mapping("prefilter", _PREFILTER_KEYS), axis) if f.has("prefilter") else None
    if prefilter is not None and designed and axis in DESIGNED_AXES:
        # the posed roll performance (pole matching's linear φ(T)) does not carry a prefilter
        raise f.error("prefilter", f"expected no prefilter with a designed {axis} command gain (the roll performance "
                                   "posed in the design does not carry it): give command: {designed: false, gain: K}")
    return PilotAxis(axis, SURFACE_OF_AXIS[axis], None if full is None else math.radians(full), force,
                     float(gain), bool(designed), limits, prefilter, controller, n_l)


def _prefilter(f, axis):
    """``prefilter: {designed: true}`` (pitch only: set per condition for Gibson's dropback) or
    ``{lead_s: T_lead, lag_s: T_lag}``, (T_lead s + 1)/(T_lag s + 1), fixed, on any axis."""
    designed = f.raw("designed", default=False)
    if not isinstance(designed, bool):
        raise f.error("designed", "expected true or false")
    if designed and axis != "pitch":
        raise f.error("designed", f"expected false: only the pitch prefilter is designed (for Gibson's dropback); "
                                  f"give the {axis} one fixed {{lead_s, lag_s}}")
    if designed:
        if f.has("lead_s") or f.has("lag_s"):
            raise f.error("lead_s", "expected no time constants with designed: true (the design sets them)")
        return "designed"
    lead = f.number("lead_s", low=0.0, high=PREFILTER_MAX_S, unit="s")
    lag = f.number("lag_s", low=0.0, low_inclusive=False, high=PREFILTER_MAX_S, unit="s")
    return (float(lead), float(lag))


def _limits(c):
    value = c.raw("gain_limits")
    where = "gain_limits"
    if not isinstance(value, list) or len(value) != 2:
        raise c.error(where, "expected [low, high], two numbers with 0 < low < high <= "
                             f"{COMMAND_GAIN_MAX:g}")
    from fcs_design.fields import real_number

    low, high = (real_number(v) for v in value)
    if low is None or high is None or not 0.0 < low < high <= COMMAND_GAIN_MAX:
        raise c.error(where, f"expected [low, high] with 0 < low < high <= {COMMAND_GAIN_MAX:g}, got {value!r}"[:200])
    return (float(low), float(high))


def pilot_record(side):
    """The pilot's side in the problem file's names (degrees), for results.json and gains.json."""
    out = {}
    for a in side.axes:
        out[a.axis] = {"surface": a.surface,
                       "full_deflection_deg": None if a.full_deflection_rad is None
                       else round(math.degrees(a.full_deflection_rad), 9),
                       "stick_force_gradient_n_per_deg": a.stick_force_gradient_n_per_deg,
                       "command": {"designed": a.designed, "gain": a.command_gain,
                                   "gain_limits": list(a.command_gain_limits)}}
        for key in ("controller", "limit_load_factor_g"):      # only where declared: records unchanged otherwise
            if getattr(a, key) is not None:
                out[a.axis][key] = getattr(a, key)
        if a.prefilter is not None:
            out[a.axis]["prefilter"] = ({"designed": True} if a.prefilter == "designed" else
                                        {"lead_s": a.prefilter[0], "lag_s": a.prefilter[1]})
    return out
