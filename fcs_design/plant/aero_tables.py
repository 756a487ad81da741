"""Aerodynamic-derivative tables over altitude and Mach.

A table is a CSV file with one row per (altitude, Mach) point: columns ``H_km`` and
``Mach`` and one column per derivative. Each altitude has its own Mach grid.
Angle derivatives (w.r.t. α, β, δe, δa, δr) are stored per degree or per radian as
the aircraft file declares; they are converted to per radian on load, so that
everything downstream is per radian. Rate derivatives (Cmq, Clp, Cmα̇, Clβ̇, ...) are per
radian of the non-dimensional rate (q c̄/2V, p b/2V, r b/2V) in every table.

Lookup interpolates linearly in Mach on the grids of the two altitudes that
bracket the condition, then linearly in altitude. Outside the data, the
extrapolation policy decides:

``linear``  continue the slope of the nearest two breakpoints (Mach, then altitude);
``clamp``   hold the value at the nearest breakpoint;
``error``   refuse.

Every lookup reports how far it went outside the data and which derivatives came
out with a sign different from their nearest tabulated value.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fcs_design.errors import InputError, excerpt

__all__ = [
    "EXTRAPOLATION_POLICIES",
    "LONGITUDINAL_COLUMNS",
    "LATERAL_COLUMNS",
    "AeroTable",
    "TableLookup",
    "Extrapolation",
    "load_table",
]

EXTRAPOLATION_POLICIES = ("linear", "clamp", "error")

# derivative -> True if it is taken with respect to an angle (so per degree in
# tables declared in degrees); rate and dimensionless derivatives are False.
LONGITUDINAL_COLUMNS = {
    "CL_alpha": True, "Cm_CL": False, "Cm_de": True, "CL_de": True,
    "Cm_q": False, "Cm_alphadot": False, "Cm_alpha": True, "Cm0": False,
}
LATERAL_COLUMNS = {
    "CY_beta": True, "Cl_beta": True, "Cn_beta": True,
    "CY_dr": True, "Cl_dr": True, "Cn_dr": True, "Cl_da": True,
    "Cl_p": False, "Cn_r": False, "Cn_p": False, "Cl_r": False,
}
# Derivatives a table may add; absent ones are zero, as the founding report assumes.
# Cl_betadot and Cn_betadot are taken with respect to the non-dimensional rate
# β̇ b/2V, as Cm_alphadot is to α̇ c̄/2V, so they are per radian like it.
OPTIONAL_COLUMNS = {
    "longitudinal": {"CL_q": False, "CD_de": True, "CL_u": False,
                     "CD_u": False, "Cm_u": False},
    "lateral": {"CY_da": True, "Cn_da": True, "CY_p": False, "CY_r": False,
                "Cl_betadot": False, "Cn_betadot": False},
}
_REQUIRED = {"longitudinal": LONGITUDINAL_COLUMNS, "lateral": LATERAL_COLUMNS}


@dataclass(frozen=True)
class Extrapolation:
    """How far one lookup went outside a table's data.

    Attributes
    ----------
    table : str
        ``longitudinal`` or ``lateral``.
    policy : str
        The extrapolation policy applied.
    mach_beyond : float
        Largest distance in Mach outside the Mach grid of an altitude used (0 inside).
    altitude_beyond_km : float
        Distance in km outside the table's altitude range (0 inside).
    sign_changes : tuple of str
        Derivatives whose value has a sign different from their nearest tabulated value.
    """

    table: str
    policy: str
    mach_beyond: float
    altitude_beyond_km: float
    sign_changes: tuple = ()

    @property
    def extrapolated(self):
        """True when the lookup left the table's data in Mach or altitude."""
        return self.mach_beyond > 0.0 or self.altitude_beyond_km > 0.0

    def describe(self):
        """One line for a warning, e.g. ``lateral table: 0.135 Mach and 6.00 km beyond its data``."""
        parts = []
        if self.mach_beyond > 0:
            parts.append(f"{self.mach_beyond:.3f} Mach")
        if self.altitude_beyond_km > 0:
            parts.append(f"{self.altitude_beyond_km:.2f} km")
        text = f"{self.table} table extrapolated ({self.policy}) {' and '.join(parts)} beyond its data"
        if self.sign_changes:
            text += "; sign differs from nearest tabulated value for " + ", ".join(self.sign_changes)
        return text


@dataclass(frozen=True)
class TableLookup:
    """Derivatives at one point (per radian) and the extrapolation it needed."""

    values: dict
    extrapolation: Extrapolation


@dataclass(frozen=True)
class AeroTable:
    """One derivative table, per radian.

    Attributes
    ----------
    kind : str
        ``longitudinal`` or ``lateral``.
    path : str
        File it was loaded from.
    altitudes_km : tuple of float
        Tabulated altitudes, strictly increasing.
    mach : tuple of numpy.ndarray
        Mach grid of each altitude, strictly increasing.
    data : dict
        Derivative name -> tuple (one array per altitude) of values per radian.
    """

    kind: str
    path: str
    altitudes_km: tuple
    mach: tuple
    data: dict

    @property
    def mach_range(self):
        """(lowest, highest) tabulated Mach over all altitudes."""
        return (min(m[0] for m in self.mach), max(m[-1] for m in self.mach))

    def lookup(self, altitude_m, mach, policy="linear"):
        """Derivatives at (altitude, Mach).

        Parameters
        ----------
        altitude_m : float
            Altitude [m].
        mach : float
            Mach number.
        policy : {"linear", "clamp", "error"}
            What to do outside the data.

        Returns
        -------
        TableLookup

        Raises
        ------
        ValueError
            Under ``policy="error"`` when the point lies outside the data, naming the
            valid range.
        """
        h_km = altitude_m / 1000.0
        alts = np.asarray(self.altitudes_km)
        j0, j1, h_beyond = _bracket(alts, h_km)
        used = (j0, j1)
        # at a tabulated altitude the other row has weight zero: its Mach range is not used
        weighted = tuple(j for j in used if not (h_km == alts[j1 if j == j0 else j0]))
        mach_beyond = max(_outside(self.mach[j][0], self.mach[j][-1], mach) for j in weighted)
        if policy == "error" and (h_beyond > 0 or mach_beyond > 0):
            lo, hi = self.mach[weighted[0]], self.mach[weighted[-1]]
            raise ValueError(
                f"{self.kind} table covers altitude {alts[0]:g}-{alts[-1]:g} km and, there, "
                f"Mach {max(lo[0], hi[0]):g}-{min(lo[-1], hi[-1]):g}; got {h_km:g} km, Mach {mach:g} "
                "(extrapolation: error)")
        values = {}
        for name, per_alt in self.data.items():
            at_alt = [_interp1(self.mach[j], per_alt[j], mach, policy) for j in used]
            values[name] = float(_interp_pair(alts[j0], alts[j1], at_alt[0], at_alt[1], h_km, policy))
        extrapolation = Extrapolation(
            table=self.kind, policy=policy, mach_beyond=round(float(mach_beyond), 12),
            altitude_beyond_km=round(float(h_beyond), 12),
            sign_changes=self._sign_changes(values, h_km, mach))
        return TableLookup(values=values, extrapolation=extrapolation)

    def _sign_changes(self, values, h_km, mach):
        j = int(np.argmin(np.abs(np.asarray(self.altitudes_km) - h_km)))
        i = int(np.argmin(np.abs(self.mach[j] - mach)))
        return tuple(name for name, value in values.items()
                     if value * self.data[name][j][i] < 0.0)


def _outside(lo, hi, x):
    return max(lo - x, x - hi, 0.0)


def _bracket(grid, x):
    """Indices of the two breakpoints to use for x, and how far x lies outside."""
    if x <= grid[0]:
        return 0, 1, grid[0] - x
    if x >= grid[-1]:
        return len(grid) - 2, len(grid) - 1, x - grid[-1]
    i = int(np.searchsorted(grid, x)) - 1
    return i, i + 1, 0.0


def _interp_pair(x0, x1, y0, y1, x, policy):
    if policy == "clamp":
        x = min(max(x, x0), x1) if x0 <= x1 else x
    return y0 + (y1 - y0) * (x - x0) / (x1 - x0)


def _interp1(grid, values, x, policy):
    i0, i1, _ = _bracket(grid, x)
    if policy == "clamp":
        x = min(max(x, grid[0]), grid[-1])
    return _interp_pair(grid[i0], grid[i1], values[i0], values[i1], x, policy)


def load_table(path, kind, angle_unit="deg"):
    """Load and validate one derivative table.

    Parameters
    ----------
    path : str or pathlib.Path
        CSV file with columns ``H_km``, ``Mach`` and the derivatives.
    kind : {"longitudinal", "lateral"}
        Which derivatives are required.
    angle_unit : {"deg", "rad"}
        Unit of the angle derivatives in the file; converted to per radian.

    Returns
    -------
    AeroTable

    Raises
    ------
    InputError
        Naming the file and the offending column or row: missing file, missing or
        unknown column, a value that is not a finite number, Mach not strictly
        increasing within an altitude, fewer than two Mach points at an altitude,
        fewer than two altitudes.

    Examples
    --------
    >>> table = load_table("data/seed_fighter/lateral.csv", "lateral")
    >>> table.altitudes_km
    (0.0, 3.0, 5.0, 8.0)
    >>> round(table.lookup(5000.0, 0.8).values["Cl_da"], 5)   # -0.001096 per degree
    -0.0628
    """
    path = Path(path)
    required = _REQUIRED[kind]
    known = {**required, **OPTIONAL_COLUMNS[kind]}
    scale = {"deg": 180.0 / math.pi, "rad": 1.0}[angle_unit]
    from fcs_design.fields import read_input

    text = read_input(path, f"{kind} table")          # bounded, regular file, a UTF-8 BOM allowed
    try:
        reader = csv.reader(io.StringIO(text, newline=""))
        header = [h.strip() for h in next(reader, [])]
        rows = [row for row in reader if any(cell.strip() for cell in row)]
    except csv.Error as exc:
        raise InputError(f"not a readable CSV file: {exc}", file=path) from None
    duplicates = sorted({h for h in header if header.count(h) > 1})
    if duplicates:
        raise InputError(f"duplicate column {excerpt(duplicates[0], 40)} in the header", file=path)
    for name in ("H_km", "Mach", *required):
        if name not in header:
            raise InputError(f"missing column '{name}'; a {kind} table needs H_km, Mach, "
                             + ", ".join(required), file=path)
    for name in header:
        if name not in known and name not in ("H_km", "Mach"):
            raise InputError(f"unknown column {excerpt(name, 40)}; expected H_km, Mach and "
                             + ", ".join(known), file=path)
    numbers = np.empty((len(rows), len(header)))
    for r, row in enumerate(rows, start=2):
        if len(row) != len(header):
            raise InputError(f"expected {len(header)} values, got {len(row)}", file=path, field=f"row {r}")
        for c, cell in enumerate(row):
            try:
                value = float(cell)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                raise InputError(f"expected a finite number, got {excerpt(cell.strip())}",
                                 file=path, field=f"row {r}, column {header[c]}")
            numbers[r - 2, c] = value
    col = {name: numbers[:, i] for i, name in enumerate(header)}
    altitudes = sorted(set(col["H_km"].tolist()))
    if len(altitudes) < 2:
        raise InputError(f"expected at least 2 altitudes, got {len(altitudes)}", file=path, field="H_km")
    mach_grids, data = [], {name: [] for name in header if name not in ("H_km", "Mach")}
    for h in altitudes:
        idx = np.flatnonzero(col["H_km"] == h)
        mach = col["Mach"][idx]
        if len(mach) < 2:
            raise InputError(f"expected at least 2 Mach points at H_km = {h:g}, got {len(mach)}",
                             file=path, field="Mach")
        if np.any(np.diff(idx) != 1) or np.any(np.diff(mach) <= 0):
            raise InputError(f"expected Mach strictly increasing within H_km = {h:g} "
                             f"(rows of one altitude together), got {excerpt(mach.tolist())}", file=path,
                             field="Mach")
        if mach[0] <= 0:
            raise InputError(f"expected Mach > 0, got {mach[0]:g}", file=path, field="Mach")
        mach_grids.append(mach)
        for name in data:
            data[name].append(col[name][idx] * (scale if known[name] else 1.0))
    return AeroTable(kind=kind, path=str(path), altitudes_km=tuple(float(a) for a in altitudes),
                     mach=tuple(mach_grids), data={k: tuple(v) for k, v in data.items()})
