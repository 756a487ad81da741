"""The aircraft: geometry, mass, inertia, drag polar and derivative tables.

An aircraft file (YAML) holds::

    name: seed_fighter
    source: where the numbers come from
    geometry: {wing_area_m2: 23.0, span_m: 7.15, mean_chord_m: 4.002}
    mass: {mass_kg: 6000.0, Ix_kgm2: 4312.0, Iy_kgm2: 45374.0, Iz_kgm2: 48216.0, Ixz_kgm2: 0.0}
    drag_polar: {CD0: 0.012, k: 0.07}          # CD = CD0 + k CL^2
    tables: {angle_unit: deg, longitudinal: longitudinal.csv, lateral: lateral.csv}

Paths are relative to the aircraft file's own folder.
"""

from __future__ import annotations

from dataclasses import dataclass

from fcs_design.plant.aero_tables import AeroTable, load_table
from fcs_design.fields import Fields, load_yaml

__all__ = ["Aircraft", "load_aircraft"]

# Bounds well beyond any aircraft flown (An-225: 640 t, 905 m^2, 88 m span; a B747's
# largest inertia is about 7e7 kg m^2), so that only unit or typing errors are refused.
MASS_MAX_KG = 2.0e6
AREA_MAX_M2 = 5000.0
LENGTH_MAX_M = 200.0
INERTIA_MAX_KGM2 = 1.0e10


@dataclass(frozen=True)
class Aircraft:
    """Rigid-aircraft data in SI units (kg, m, kg·m²)."""

    name: str
    source: str
    wing_area_m2: float
    span_m: float
    mean_chord_m: float
    mass_kg: float
    Ix_kgm2: float
    Iy_kgm2: float
    Iz_kgm2: float
    Ixz_kgm2: float
    drag_cd0: float
    drag_k: float
    longitudinal_table: AeroTable | None
    lateral_table: AeroTable | None
    path: str = ""


def load_aircraft(path):
    """Load an aircraft file and its tables.

    Parameters
    ----------
    path : str or pathlib.Path
        The aircraft YAML file.

    Returns
    -------
    Aircraft

    Raises
    ------
    InputError
        For a missing or malformed file, an unknown key, a non-positive dimension or
        mass, an inertia matrix that is not positive definite, or a bad table.

    Examples
    --------
    >>> ac = load_aircraft("data/seed_fighter/aircraft.yaml")
    >>> ac.wing_area_m2, ac.mass_kg, ac.lateral_table.altitudes_km[-1]
    (23.0, 6000.0, 8.0)
    """
    top = Fields(load_yaml(path, "aircraft file"), path, "",
                 ("name", "source", "geometry", "mass", "drag_polar", "tables"))
    geometry = top.mapping("geometry", ("wing_area_m2", "span_m", "mean_chord_m"))
    mass = top.mapping("mass", ("mass_kg", "Ix_kgm2", "Iy_kgm2", "Iz_kgm2", "Ixz_kgm2"))
    polar = top.mapping("drag_polar", ("CD0", "k"))
    tables = top.mapping("tables", ("angle_unit", "longitudinal", "lateral"))
    positive = dict(low=0.0, low_inclusive=False)
    inertia = dict(low=0.0, low_inclusive=False, high=INERTIA_MAX_KGM2, unit="kg m^2")
    ixx = mass.number("Ix_kgm2", **inertia)
    izz = mass.number("Iz_kgm2", **inertia)
    ixz = mass.number("Ixz_kgm2", default=0.0, low=-INERTIA_MAX_KGM2, high=INERTIA_MAX_KGM2, unit="kg m^2")
    if ixz * ixz >= ixx * izz:
        raise mass.error("Ixz_kgm2", f"expected Ixz^2 < Ix Iz = {ixx * izz:g} (a positive-definite "
                                     f"inertia), got Ixz = {ixz:g}")
    angle_unit = tables.string("angle_unit", choices=("deg", "rad"))

    def table(kind):
        file = tables.path_(kind, default=None)
        return None if file is None else load_table(file, kind, angle_unit)

    return Aircraft(
        name=top.string("name"),
        source=top.string("source", default=""),
        wing_area_m2=geometry.number("wing_area_m2", **positive, high=AREA_MAX_M2, unit="m^2"),
        span_m=geometry.number("span_m", **positive, high=LENGTH_MAX_M, unit="m"),
        mean_chord_m=geometry.number("mean_chord_m", **positive, high=LENGTH_MAX_M, unit="m"),
        mass_kg=mass.number("mass_kg", **positive, high=MASS_MAX_KG, unit="kg"),
        Ix_kgm2=ixx,
        Iy_kgm2=mass.number("Iy_kgm2", **inertia),
        Iz_kgm2=izz,
        Ixz_kgm2=ixz,
        drag_cd0=polar.number("CD0", low=0.0, high=1.0),
        drag_k=polar.number("k", low=0.0, high=1.0),
        longitudinal_table=table("longitudinal"),
        lateral_table=table("lateral"),
        path=str(path),
    )
