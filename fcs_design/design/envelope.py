"""The design points' neighbours and the points checked between them, over altitude x Mach.

Design points are grouped into rows of equal altitude (:func:`fcs_design.design.schedule.group_rows`).

*Neighbours* (the smoothness penalty's graph, :func:`neighbour_pairs`): along a row,
each point and the next in Mach; between two neighbouring rows, each point and the
point of the other row nearest to it in Mach (both ways). With one point per
altitude (the seed's three conditions) the graph is the chain in altitude order.

*Points checked between them* (:func:`midpoints`), where the schedule interpolates:

``mach``      along a row, halfway between neighbouring Mach points;
``altitude``  halfway between two neighbouring rows, at every Mach point of either row
              inside the Mach range both rows cover (where the tables need no
              Mach extrapolation at either altitude);
``cell``      halfway between two rows and halfway between neighbouring Mach points of
              that same union, the cells' centres.

Where two neighbouring rows cover no common Mach range (e.g. one point per row at
different Mach), the ``altitude`` points are the midpoints of the rows' neighbour edges.

Examples
--------
>>> neighbour_pairs([5000.0, 8000.0, 14000.0], [0.8, 0.8, 1.4])
((0, 1), (1, 2))
>>> [(p.kind, p.altitude_m, p.mach) for p in midpoints([0.0, 0.0, 1000.0, 1000.0], [0.6, 0.8, 0.7, 0.9])]
[('mach', 0.0, 0.7), ('altitude', 500.0, 0.7), ('altitude', 500.0, 0.8), ('cell', 500.0, 0.75), ('mach', 1000.0, 0.8)]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fcs_design.design.schedule import group_rows

__all__ = ["Midpoint", "neighbour_pairs", "midpoints"]

_ROUND = 9   # digits a midpoint's coordinates are rounded to, so that duplicates merge


@dataclass(frozen=True)
class Midpoint:
    """A point checked between design points.

    Attributes
    ----------
    name : str
    kind : str
        ``mach``, ``altitude`` or ``cell`` (see the module).
    altitude_m : float
    mach : float
    between : tuple of str
        Names of the design points (or rows) it lies between.
    """

    name: str
    kind: str
    altitude_m: float
    mach: float
    between: tuple = ()


def _sorted_rows(altitude_m, mach):
    return [sorted(row, key=lambda i: (float(mach[i]), i)) for row in group_rows(altitude_m)]


def _nearest(row, m, mach):
    return min(row, key=lambda j: (abs(float(mach[j]) - m), float(mach[j])))


def _nearest_in(row, mach):
    """``m -> _nearest(row, m, mach)`` by bisection (``row`` sorted by Mach): a row of N points
    searched for each of the next row's N made two long rows quadratic."""
    import bisect

    machs = [float(mach[j]) for j in row]

    def nearest(m):
        p = bisect.bisect_left(machs, m)
        best = None
        if p > 0:
            left = bisect.bisect_left(machs, machs[p - 1])       # the first of equal Mach numbers, as min() takes
            best = left
        if p < len(machs) and (best is None or (abs(machs[p] - m), machs[p]) < (abs(machs[best] - m), machs[best])):
            best = p
        return row[best]

    return nearest


def neighbour_pairs(altitude_m, mach):
    """Index pairs (i < j) of neighbouring design points (see the module), sorted."""
    rows = _sorted_rows(altitude_m, mach)
    pairs = set()
    for row in rows:
        pairs.update(zip(row[:-1], row[1:]))
    for lower, upper in zip(rows[:-1], rows[1:]):
        for a, b in ((lower, upper), (upper, lower)):
            nearest = _nearest_in(b, mach)
            for i in a:
                pairs.add((i, nearest(float(mach[i]))))
    return tuple(sorted({(min(i, j), max(i, j)) for i, j in pairs if i != j}))


def _name(kind, h, m):
    return f"{kind}_H{h / 1000.0:g}_M{m:g}"


def midpoints(altitude_m, mach, names=None):
    """The points checked between the design points (see the module), in row order."""
    names = names or [f"#{i}" for i in range(len(mach))]
    rows = _sorted_rows(altitude_m, mach)
    out, seen = [], set()

    def add(kind, h, m, between):
        h, m = round(float(h), _ROUND), round(float(m), _ROUND)
        if (h, m) not in seen:
            seen.add((h, m))
            out.append(Midpoint(_name(kind, h, m), kind, h, m, tuple(between)))

    for r, row in enumerate(rows):
        for i, j in zip(row[:-1], row[1:]):
            if float(mach[j]) > float(mach[i]):
                add("mach", altitude_m[i], 0.5 * (mach[i] + mach[j]), (names[i], names[j]))
        if r + 1 == len(rows):
            continue
        upper = rows[r + 1]
        h = 0.5 * (float(altitude_m[row[0]]) + float(altitude_m[upper[0]]))
        rows_named = (f"{float(altitude_m[row[0]]):g} m", f"{float(altitude_m[upper[0]]):g} m")
        lo = max(float(mach[row[0]]), float(mach[upper[0]]))
        hi = min(float(mach[row[-1]]), float(mach[upper[-1]]))
        union = sorted({float(mach[i]) for i in row + upper if lo <= float(mach[i]) <= hi})
        if not union:
            for i, j in neighbour_pairs(altitude_m, mach):
                if (i in row and j in upper) or (j in row and i in upper):
                    add("altitude", h, 0.5 * (mach[i] + mach[j]), (names[i], names[j]))
            continue
        for m in union:
            add("altitude", h, m, rows_named)
        for a, b in zip(union[:-1], union[1:]):
            add("cell", h, 0.5 * (a + b), rows_named)
    return out


def as_arrays(points):
    """(altitude_m, mach) arrays of anything with those attributes."""
    return np.array([p.altitude_m for p in points]), np.array([p.mach for p in points])
