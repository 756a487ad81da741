"""Trimming and flying the generated aircraft in JSBSim.

The world JSBSim flies in is made the linear model's: the planet of the generated
aircraft folder (flat, non-rotating, constant g of our atmosphere model) and, at
each condition, JSBSim's standard atmosphere shifted (``atmosphere/delta-T``,
``atmosphere/P-sl-psf``) so that its speed of sound and density at the condition's
altitude are ours; then Mach and q̄ are ours too. What is left is JSBSim's own
physics: full nonlinear six-degree-of-freedom equations, density varying with
altitude, the tables' variation with Mach and altitude along the flight.

Units: JSBSim's properties are read in its units and converted here, once; every
:class:`Trim` and :class:`TimeHistory` field is SI and radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fcs_design.sim.aircraft_xml import CONDITION, PLANET_FILE, SAS_ENGAGE, SURFACE_POSITION, TEST_INPUT

# JSBSim's integrator codes are declared with the JSBSim source
from fcs_design.sources.jsbsim_source import _INTEGRATOR_PROPS, INTEGRATORS

__all__ = ["INTEGRATORS", "Maneuver", "MANEUVERS", "Trim", "TimeHistory", "open_fdm", "set_condition",
           "trim", "fly"]

_FT = 0.3048
_SLUG_FT3 = 515.378818
_R_JSBSIM = 1716.557 * _FT * _FT / (5.0 / 9.0)     # JSBSim's gas constant, ft lbf/(slug R) -> J/(kg K)
_GAMMA = 1.4


# recorded column -> (JSBSim property, factor to SI)
_RECORD = {
    "alpha_rad": ("aero/alpha-rad", 1.0), "beta_rad": ("aero/beta-rad", 1.0),
    "p_radps": ("velocities/p-aero-rad_sec", 1.0), "q_radps": ("velocities/q-aero-rad_sec", 1.0),
    "r_radps": ("velocities/r-aero-rad_sec", 1.0),
    "phi_rad": ("attitude/phi-rad", 1.0), "theta_rad": ("attitude/theta-rad", 1.0),
    "airspeed_mps": ("velocities/vt-fps", _FT), "altitude_m": ("position/h-sl-ft", _FT),
    "elevator_rad": (SURFACE_POSITION["elevator"], 1.0), "aileron_rad": (SURFACE_POSITION["aileron"], 1.0),
    "rudder_rad": (SURFACE_POSITION["rudder"], 1.0),
    "sas_elevator_rad": ("fcs/elevator-sas-rad", 1.0), "sas_aileron_rad": ("fcs/aileron-sas-rad", 1.0),
    "sas_rudder_rad": ("fcs/rudder-sas-rad", 1.0),
}


@dataclass(frozen=True)
class Maneuver:
    """A test input on one surface: piecewise-constant segments after ``start_s``.

    ``segments`` are (duration [s], deflection [rad]); after the last one the input is 0
    (or, for a step, held at its last value: give a last segment lasting to the end).
    """

    name: str
    surface: str
    start_s: float
    segments: tuple
    duration_s: float

    @property
    def input_end_s(self):
        return self.start_s + sum(d for d, _ in self.segments)

    def value(self, t):
        if t < self.start_s:
            return 0.0
        edge = self.start_s
        for duration, amplitude in self.segments:
            edge += duration
            if t < edge:
                return amplitude
        return 0.0


_DEG = math.pi / 180.0
MANEUVERS = {
    "elevator_pulse": Maneuver("elevator_pulse", "elevator", 0.5, ((0.25, 1.0 * _DEG),), 6.5),
    "aileron_step": Maneuver("aileron_step", "aileron", 0.5, ((1.0e9, 0.5 * _DEG),), 3.0),
    "rudder_doublet": Maneuver("rudder_doublet", "rudder", 0.5, ((0.5, 1.0 * _DEG), (0.5, -1.0 * _DEG)), 12.0),
}


@dataclass(frozen=True)
class Trim:
    """JSBSim's trim at one condition (SI, rad)."""

    alpha_rad: float
    elevator_rad: float
    aileron_rad: float
    rudder_rad: float
    beta_rad: float
    throttle: float
    thrust_n: float
    airspeed_mps: float
    dynamic_pressure_pa: float
    density_kgpm3: float
    gravity_mps2: float
    residuals: dict = field(default_factory=dict)   # udot, wdot [m/s^2], qdot [rad/s^2]


@dataclass(frozen=True)
class TimeHistory:
    """One flight: time and recorded columns (SI, rad), the test input, and whether the SAS was on."""

    condition: str
    maneuver: str
    sas: bool
    dt_s: float
    time_s: np.ndarray
    columns: dict
    test_input_rad: np.ndarray


def open_fdm(aircraft_path, name, dt_s, integrator=None):
    """A JSBSim executive with the generated aircraft loaded on our planet.

    Parameters
    ----------
    aircraft_path : str or Path
        The folder holding ``<name>/<name>.xml``.
    name : str
    dt_s : float
        Integration step [s].
    integrator : str, optional
        A key of :data:`INTEGRATORS` for all four integrators; JSBSim's defaults otherwise.
    """
    import jsbsim

    jsbsim.FGJSBBase().debug_lvl = 0
    aircraft_path = Path(aircraft_path).resolve()
    fdm = jsbsim.FGFDMExec(str(aircraft_path.parent), None)
    fdm.set_debug_level(0)
    if not fdm.load_planet(str(aircraft_path / name / PLANET_FILE), False):
        raise RuntimeError(f"JSBSim could not load the planet {aircraft_path / name / PLANET_FILE}")
    fdm.set_aircraft_path(str(aircraft_path))
    fdm.set_engine_path(str(aircraft_path))
    fdm.set_systems_path(str(aircraft_path))
    # before the model: JSBSim's filters and actuator lags take their discrete coefficients
    # from the step at load time, and keep them when the step changes afterwards (a 1 s
    # washout loaded at 120 Hz and flown at 1 kHz decays ten times too fast)
    fdm.set_dt(dt_s)
    if not fdm.load_model(name):
        raise RuntimeError(f"JSBSim could not load aircraft {name} from {aircraft_path}")
    fdm["simulation/gravity-model"] = 0          # spherical GM/r^2: our constant g on the flat planet
    fdm.set_dt(dt_s)
    if integrator is not None:
        for prop in _INTEGRATOR_PROPS:
            fdm[prop] = INTEGRATORS[integrator]
    return fdm


def set_condition(fdm, flown, condition, sas):
    """Initial conditions at a condition, with JSBSim's atmosphere matched to ours there.

    ``flown`` is the :class:`~fcs_design.sim.aircraft_xml.FlownCondition`, ``condition``
    the problem's :class:`~fcs_design.io.problem.FlightCondition`.
    """
    fdm[CONDITION] = flown.index
    fdm[SAS_ENGAGE] = 1.0 if sas else 0.0
    for prop in TEST_INPUT.values():
        fdm[prop] = 0.0
    fdm["ic/h-sl-ft"] = condition.altitude_m / _FT
    fdm["ic/mach"] = condition.mach
    fdm["ic/gamma-deg"] = 0.0
    fdm["ic/psi-true-deg"] = 0.0
    fdm["ic/beta-deg"] = 0.0
    fdm["ic/phi-deg"] = 0.0
    target_t = condition.speed_of_sound_mps ** 2 / (_GAMMA * _R_JSBSIM) * 1.8    # [R]
    for _ in range(8):
        fdm.run_ic()
        t_now = fdm["atmosphere/T-R"]
        rho_now = fdm["atmosphere/rho-slugs_ft3"] * _SLUG_FT3
        if abs(t_now - target_t) < 1e-9 * target_t and abs(rho_now / condition.density_kgpm3 - 1.0) < 1e-10:
            break
        fdm["atmosphere/delta-T"] = fdm["atmosphere/delta-T"] + (target_t - t_now)
        fdm["atmosphere/P-sl-psf"] = fdm["atmosphere/P-sl-psf"] * condition.density_kgpm3 / rho_now
    fdm["ic/mach"] = condition.mach
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1


def trim(fdm):
    """JSBSim's full trim (``do_trim(1)``) from the current initial conditions.

    Raises
    ------
    RuntimeError
        When JSBSim's trim does not converge.
    """
    from fcs_design.laws.elements.second_order_actuator import TRIMMING_PROPERTY

    bypass = fdm.get_property_manager().hasNode(TRIMMING_PROPERTY)    # second-order filters to pass through
    if bypass:
        fdm[TRIMMING_PROPERTY] = 1.0
    try:
        fdm.do_trim(1)
    except Exception as exc:   # JSBSim raises its own TrimFailureException
        raise RuntimeError(f"JSBSim trim failed: {exc}") from None
    finally:
        if bypass:
            fdm[TRIMMING_PROPERTY] = 0.0
    return Trim(
        alpha_rad=fdm["aero/alpha-rad"], elevator_rad=fdm[SURFACE_POSITION["elevator"]],
        aileron_rad=fdm[SURFACE_POSITION["aileron"]], rudder_rad=fdm[SURFACE_POSITION["rudder"]],
        beta_rad=fdm["aero/beta-rad"], throttle=fdm["fcs/throttle-cmd-norm"],
        thrust_n=fdm["propulsion/engine/thrust-lbs"] * 4.4482216152605,
        airspeed_mps=fdm["velocities/vt-fps"] * _FT, dynamic_pressure_pa=fdm["aero/qbar-psf"] * 47.88025898,
        density_kgpm3=fdm["atmosphere/rho-slugs_ft3"] * _SLUG_FT3,
        gravity_mps2=fdm["accelerations/gravity-ft_sec2"] * _FT,
        residuals={"udot_mps2": fdm["accelerations/udot-ft_sec2"] * _FT,
                   "wdot_mps2": fdm["accelerations/wdot-ft_sec2"] * _FT,
                   "qdot_radps2": fdm["accelerations/qdot-rad_sec2"]})


def fly(fdm, maneuver, condition_name, sas):
    """Fly one maneuver from the trimmed state; returns a :class:`TimeHistory`."""
    dt = fdm.get_delta_t()
    steps = int(round(maneuver.duration_s / dt))
    names = list(_RECORD)
    props = [_RECORD[n][0] for n in names]
    factors = np.array([_RECORD[n][1] for n in names])
    data = np.empty((steps + 1, len(names)))
    time = np.empty(steps + 1)
    u = np.empty(steps + 1)
    prop_in = TEST_INPUT[maneuver.surface]
    t0 = fdm.get_sim_time()
    for k in range(steps + 1):
        t = k * dt
        time[k] = t
        data[k] = [fdm[p] for p in props]
        u[k] = fdm[prop_in]
        if k == steps:
            break
        fdm[prop_in] = maneuver.value(t + 0.5 * dt)   # the input held over the coming step
        fdm.run()
    if abs(fdm.get_sim_time() - t0 - steps * dt) > 1e-6:
        raise RuntimeError("JSBSim did not advance as many steps as asked")
    columns = {n: data[:, i] * factors[i] for i, n in enumerate(names)}
    return TimeHistory(condition_name, maneuver.name, sas, dt, time, columns, u)
