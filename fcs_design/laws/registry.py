"""The control laws, declared once.

Every feedback the toolkit can design is one :class:`Law`: the gain's name, the loop
it closes, the surface it drives, the signal it feeds back and everything the rest of
the package needs to say about it (units, labels, the JSBSim property it reads, its
default limits and the mode whose damping it adds). Design, verification, exports,
results, report and figures read :data:`LAWS`; adding a gain is one entry here.

Each law is proportional feedback added to the pilot's command, in the aircraft
tables' surface sign convention (surfaces in rad, rates in rad/s, angles in rad)::

    elevator += K_q q (+ K_alpha α)      pitch damper
    aileron  += K_p p                    roll augmentation
    rudder   += K_r r (+ K_beta β)       yaw damper
    elevator += K_theta (θ − θc)         pitch-attitude hold (an outer loop)
    aileron  += K_phi (φ − φc)           bank-angle hold (an outer loop)

Examples
--------
>>> LAWS["K_q"].law
'elevator += K_q * q'
>>> [law.gain for law in laws_of_loop("yaw")]
['K_r', 'K_beta']
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Law", "LOOPS", "LAWS", "SURFACE_COMMANDS", "laws_of_loop", "in_order"]

# loop -> (axis, surface it drives)
LOOPS = {"pitch": ("longitudinal", "elevator"), "roll": ("lateral", "aileron"), "yaw": ("lateral", "rudder")}

# surface -> JSBSim property the exported system writes its command to [rad]
SURFACE_COMMANDS = {
    "elevator": "fcs/sas/elevator-cmd-rad",
    "aileron": "fcs/sas/aileron-cmd-rad",
    "rudder": "fcs/sas/rudder-cmd-rad",
}

_RATE_UNIT = "rad per rad/s"
_ANGLE_UNIT = "rad/rad"


@dataclass(frozen=True)
class Law:
    """One feedback: ``surface += gain * signal``.

    Attributes
    ----------
    gain : str
        Its name in problem files, results and exports, e.g. ``K_q``.
    loop : str
        ``pitch``, ``roll`` or ``yaw`` (see :data:`LOOPS`).
    signal : str
        The canonical state fed back (``q``, ``alpha``, ``p``, ``phi``, ``r``, ``beta``).
    signal_unit, gain_unit : str
        Units of the signal and of the gain (SI, radians).
    symbol : str
        Matplotlib label of the gain.
    jsbsim_signal : str
        The JSBSim property holding the signal (aero, i.e. air-relative, rates:
        the linear models' p, q, r are perturbations relative to the air mass).
    limits : tuple of float
        Default (min, max) of the gain. Wide enough for any damper of a
        conventional aircraft; a surface at 1 rad per rad/s already saturates
        for ordinary disturbances.
    damps : str or None
        The mode whose damping this feedback adds with the right sign (the sign
        rule); None for a stiffness (angle) feedback.
    outer : bool
        An autopilot's outer loop (θ, φ: the attitude the pilot's reference commands,
        ``surface += K (signal − reference)``; :mod:`fcs_design.qualities.command_tracking`).
        Listed in a problem's records only where the problem closes it.
    """

    gain: str
    loop: str
    signal: str
    signal_unit: str
    gain_unit: str
    symbol: str
    jsbsim_signal: str
    limits: tuple
    damps: str | None = None
    outer: bool = False

    @property
    def axis(self):
        return LOOPS[self.loop][0]

    @property
    def surface(self):
        return LOOPS[self.loop][1]

    @property
    def law(self):
        return f"{self.surface} += {self.gain} * {self.signal}"


# Export order: the three dampers first, then the angle feedbacks.
LAWS = {law.gain: law for law in (
    Law("K_q", "pitch", "q", "rad/s", _RATE_UNIT, r"$K_q$", "velocities/q-aero-rad_sec", (-2.0, 2.0),
        "short_period"),
    Law("K_r", "yaw", "r", "rad/s", _RATE_UNIT, r"$K_r$", "velocities/r-aero-rad_sec", (-2.0, 2.0),
        "dutch_roll"),
    Law("K_p", "roll", "p", "rad/s", _RATE_UNIT, r"$K_p$", "velocities/p-aero-rad_sec", (-2.0, 2.0),
        "roll_subsidence"),
    Law("K_alpha", "pitch", "alpha", "rad", _ANGLE_UNIT, r"$K_\alpha$", "aero/alpha-rad", (-5.0, 5.0)),
    Law("K_beta", "yaw", "beta", "rad", _ANGLE_UNIT, r"$K_\beta$", "aero/beta-rad", (-5.0, 5.0)),
    # the textbook's autopilot examples (pitch-attitude hold, coordinated turn): outer loops
    Law("K_theta", "pitch", "theta", "rad", _ANGLE_UNIT, r"$K_\theta$", "attitude/theta-rad", (-5.0, 5.0),
        outer=True),
    Law("K_phi", "roll", "phi", "rad", _ANGLE_UNIT, r"$K_\phi$", "attitude/phi-rad", (-5.0, 5.0), outer=True),
)}


def laws_of_loop(loop):
    """The laws that close ``loop``, in registry order."""
    return [law for law in LAWS.values() if law.loop == loop]


def in_order(gains):
    """``gains`` (names) in registry order, unknown names dropped."""
    chosen = set(gains)
    return tuple(g for g in LAWS if g in chosen)
