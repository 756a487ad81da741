"""A flight condition of a problem, as the plant sees it: trim state, atmosphere, and the user's own model.

Declared below the input layer so that the design (conditions between the design points)
and the JSBSim import build them without reading a problem file.
"""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["FlightCondition", "UserStateSpace", "ConditionSpec", "flight_condition"]


@dataclass(frozen=True)
class FlightCondition:
    """Trim flight condition: straight and level, α0 = θ0 = 0, at (altitude, Mach)."""

    name: str
    altitude_m: float
    mach: float
    airspeed_mps: float
    density_kgpm3: float
    dynamic_pressure_pa: float
    temperature_K: float
    pressure_Pa: float
    speed_of_sound_mps: float
    gravity_mps2: float


@dataclass(frozen=True)
class UserStateSpace:
    """One axis of a model brought by the user, already in canonical form."""

    axis: str
    model: object              # fcs_design.plant.state_space_input.CanonicalModel
    n_alpha_g_per_rad: float | None = None
    n_alpha_basis: str | None = None   # "given", "constant_speed_zero" or None


@dataclass(frozen=True)
class ConditionSpec:
    """One flight condition of a problem, as given."""

    name: str
    condition: FlightCondition
    state_space: dict = field(default_factory=dict)   # axis -> UserStateSpace
    field_path: str = ""


def flight_condition(name, altitude_m, mach, model):
    """Trim condition at (altitude, Mach) in the given atmosphere model.

    Examples
    --------
    >>> from fcs_design.plant.atmosphere import REPORT
    >>> c = flight_condition("C1", 5000.0, 0.8, REPORT)
    >>> round(c.airspeed_mps, 2), round(c.density_kgpm3, 2)
    (256.4, 0.74)
    """
    state = model.state(altitude_m)
    speed = mach * state.speed_of_sound_mps
    return FlightCondition(
        name=name, altitude_m=float(altitude_m), mach=float(mach), airspeed_mps=speed,
        density_kgpm3=state.density_kgpm3, dynamic_pressure_pa=0.5 * state.density_kgpm3 * speed**2,
        temperature_K=state.temperature_K, pressure_Pa=state.pressure_Pa,
        speed_of_sound_mps=state.speed_of_sound_mps, gravity_mps2=state.gravity_mps2)
