"""The gain schedule: the designed gains as the export computes them, between the design points too.

:class:`GainSchedule` holds a design's gains per condition (or the coefficients of a
``fixed`` / ``qbar`` schedule); :func:`schedule_function` evaluates it anywhere, exactly
as the exported tables do; :func:`check_exportable` says where a schedule cannot be
tabulated. The writers of gains.json, gains.csv and the JSBSim file
(:mod:`fcs_design.io.export`) and the checks between design points
(:mod:`fcs_design.design.between`) read this one definition.

The altitude x Mach schedule:

A flight computer measures altitude and Mach, so a per-condition design with
``interpolation: altitude_mach`` is scheduled on them. The design points are ragged
(each altitude has its own Mach points, as the aerodynamic tables do), so the
schedule is defined as:

1. the design points are grouped into *rows* of equal altitude;
2. along a row, each gain is linear in Mach between that row's own points and held
   (clamped) beyond its first and last point;
3. between two rows, each gain is linear in altitude between the two rows' values
   at the same Mach; below the lowest row and above the highest it is held.

This is exactly what a JSBSim 2-D ``<table>`` computes (bilinear, clamped at its
edges) when its rows are the design altitudes, its columns the union of every row's
Mach points, and each row is filled at the columns it lacks by step 2: between two
neighbouring columns no row has a breakpoint, so each row's piecewise-linear curve
is linear there and JSBSim's linear interpolation reproduces it, and the clamping
agrees beyond the ends. :func:`fcs_design.io.export.jsbsim_system` writes that grid
from :meth:`AltitudeMachSchedule.grid`; the check between the design points
evaluates :meth:`AltitudeMachSchedule.gains`: one definition for both.

Examples
--------
>>> s = AltitudeMachSchedule.from_points([(0.0, 0.6, {"K_q": 0.1}), (0.0, 0.8, {"K_q": 0.3}),
...                                       (1000.0, 0.7, {"K_q": 0.5})], ("K_q",))
>>> round(s.gains(0.0, 0.7)["K_q"], 12), s.gains(0.0, 2.0)["K_q"], round(s.gains(500.0, 0.6)["K_q"], 12)
(0.2, 0.3, 0.3)
>>> s.grid()[1]
(0.6, 0.7, 0.8)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fcs_design.laws.registry import LAWS

__all__ = ["SAME_BREAKPOINT", "SCHEDULES", "group_rows", "AltitudeMachSchedule", "ScheduledCondition", "GainSchedule",
           "schedule_function", "check_exportable", "command_name", "with_command_gains"]

SCHEDULES = ("per_condition", "fixed", "qbar")

# Two altitudes (or Mach numbers) closer than this, relative (absolute near zero),
# are one breakpoint: JSBSim tables need strictly increasing breakpoints.
SAME_BREAKPOINT = 1e-6


def _same(a, b):
    return abs(a - b) <= SAME_BREAKPOINT * max(abs(a), abs(b), 1.0)


def group_rows(altitude_m):
    """Indices of the points grouped by equal altitude, rows in increasing altitude.

    >>> group_rows([8000.0, 0.0, 8000.0, 3000.0])
    [[1], [3], [0, 2]]
    """
    order = sorted(range(len(altitude_m)), key=lambda i: (float(altitude_m[i]), i))
    rows = []
    for i in order:
        if rows and _same(float(altitude_m[i]), float(altitude_m[rows[-1][0]])):
            rows[-1].append(i)
        else:
            rows.append([i])
    return rows


@dataclass(frozen=True)
class AltitudeMachSchedule:
    """Gains over (altitude, Mach), defined by ragged design rows (see the module).

    Attributes
    ----------
    gain_names : tuple of str
    altitudes_m : tuple of float
        The rows' altitudes, increasing [m].
    machs : tuple of tuple of float
        Each row's Mach points, increasing.
    values : dict
        gain -> tuple (per row) of tuples (per Mach point) [rad per rad/s or rad/rad].
    """

    gain_names: tuple
    altitudes_m: tuple
    machs: tuple
    values: dict

    @classmethod
    def from_points(cls, points, gain_names):
        """From (altitude_m, mach, gains) triples; equal points must carry equal gains.

        Raises
        ------
        ValueError
            When two points at one altitude and Mach have different gains.
        """
        points = list(points)
        rows = group_rows([p[0] for p in points])
        altitudes, machs, values = [], [], {g: [] for g in gain_names}
        for row in rows:
            members = sorted(row, key=lambda i: (float(points[i][1]), i))
            kept = []
            for i in members:
                if kept and _same(float(points[i][1]), float(points[kept[-1]][1])):
                    for g in gain_names:
                        if not math.isclose(points[i][2][g], points[kept[-1]][2][g], rel_tol=1e-9, abs_tol=1e-12):
                            raise ValueError(f"two design points at altitude {points[i][0]:g} m and Mach "
                                             f"{points[i][1]:g} have different {g}")
                    continue
                kept.append(i)
            altitudes.append(float(points[row[0]][0]))
            machs.append(tuple(float(points[i][1]) for i in kept))
            for g in gain_names:
                values[g].append(tuple(float(points[i][2][g]) for i in kept))
        return cls(tuple(gain_names), tuple(altitudes), tuple(machs),
                   {g: tuple(v) for g, v in values.items()})

    def _row(self, r, gain, mach):
        # np.interp holds the end values beyond the row's first and last point
        return float(np.interp(mach, self.machs[r], self.values[gain][r]))

    def gain(self, gain, altitude_m, mach):
        """One gain at (altitude [m], Mach)."""
        h = self.altitudes_m
        if altitude_m <= h[0] or len(h) == 1:
            return self._row(0, gain, mach)
        if altitude_m >= h[-1]:
            return self._row(len(h) - 1, gain, mach)
        r = int(np.searchsorted(h, altitude_m, side="right")) - 1
        t = (altitude_m - h[r]) / (h[r + 1] - h[r])
        return (1.0 - t) * self._row(r, gain, mach) + t * self._row(r + 1, gain, mach)

    def gains(self, altitude_m, mach):
        """Every gain at (altitude [m], Mach): {gain: value}."""
        return {g: self.gain(g, float(altitude_m), float(mach)) for g in self.gain_names}

    def grid(self):
        """(altitudes_m, machs, {gain: rows of values}): the JSBSim table computing this schedule.

        The columns are the union of every row's Mach points; each row is filled at
        the others' points by its own interpolation (step 2 of the module).
        """
        union = []
        for m in sorted(m for row in self.machs for m in row):
            if not union or not _same(m, union[-1]):
                union.append(m)
        table = {g: tuple(tuple(self._row(r, g, m) for m in union) for r in range(len(self.altitudes_m)))
                 for g in self.gain_names}
        return self.altitudes_m, tuple(union), table


# Two q̄ (or altitudes, Mach numbers) closer than this, relative, are one
# breakpoint: JSBSim tables need strictly increasing breakpoints.
_SAME_BREAKPOINT = 1e-6
# q̄ closer than this, relative, cannot be two breakpoints of a table over q̄ (a few
# units of round-off of the pascal -> psf conversion, the rest written in full by repr).
_DISTINCT_QBAR = 1e-12
# Conditions sharing a q̄ with different gains are scheduled on altitude x Mach while that
# table has at most this many cells per condition (a full grid has one, ragged rows a few),
# or at most _MAX_CELLS_ANYWAY; beyond, they keep their own q̄ breakpoints (see _tables)
_MAX_CELLS_PER_CONDITION = 16
_MAX_CELLS_ANYWAY = 4096
# Gains at one breakpoint, or a condition's gains against the law's
# coefficients, agree when within this: far above round-off, far below any
# difference that matters to a damper.
_SAME_GAIN = dict(rel_tol=1e-9, abs_tol=1e-12)


@dataclass(frozen=True)
class ScheduledCondition:
    """One flight condition and the gains designed for it.

    Attributes
    ----------
    name : str
    altitude_m : float
        Geometric altitude above sea level [m].
    mach : float
    dynamic_pressure_pa : float
        q̄ [Pa].
    gains : dict
        gain name -> value [rad per rad/s or rad/rad], e.g. ``{"K_q": 0.21}``.
    command_gains : dict or None
        surface -> the command gain K_c of its pilot command path [rad/rad]
        (:mod:`fcs_design.laws.command`); None: no command path.
    prefilters : dict or None
        surface -> (T_lead, T_lag) [s] of the prefilter on its pilot command,
        (T_lead s + 1)/(T_lag s + 1) (:mod:`fcs_design.design.prefilter`); None: none.
    """

    name: str
    altitude_m: float
    mach: float
    dynamic_pressure_pa: float
    gains: dict
    command_gains: dict | None = None
    prefilters: dict | None = None


@dataclass(frozen=True)
class GainSchedule:
    """The designed gains of one problem, ready to export.

    Attributes
    ----------
    problem : str
        Name of the source problem.
    schedule : str
        ``per_condition``, ``fixed`` or ``qbar``.
    gain_names : tuple of str
        Gains designed (names in :data:`~fcs_design.laws.registry.LAWS`).
    conditions : tuple of ScheduledCondition
        In the problem's order.
    coefficients : dict
        fixed {gain: k}; qbar {gain: (k0, k1)}; per_condition {}.
    qbar_ref_pa : float
        q̄_ref of the qbar schedule K = k0 + k1 q̄_ref/q̄ [Pa].
    interpolation : str
        How a per_condition schedule interpolates between its conditions: ``qbar``
        or ``altitude_mach`` (see :func:`schedule_function`).
    loop : fcs_design.laws.closed_loop.LoopElements or None
        The actuators, filters and delay the gains were designed with: written beside
        each condition's gains and as JSBSim components. None writes neither.
    """

    problem: str
    schedule: str
    gain_names: tuple
    conditions: tuple
    coefficients: dict
    qbar_ref_pa: float
    interpolation: str = "qbar"
    loop: object = None        # fcs_design.laws.closed_loop.LoopElements; None: ideal loops, not recorded
    aircraft: object = None    # ExportAircraft: the problem's own aircraft text and signals; None: the generic text
    pilot: object = None       # fcs_design.laws.command.PilotSide: the command paths; None or empty: none

    @property
    def command_surfaces(self):
        """The surfaces with a pilot command path (a command gain per condition), in the pilot side's order."""
        if self.pilot is None or not self.pilot.declared:
            return ()
        return tuple(a.surface for a in self.pilot.axes)

    def command_gain(self, condition, surface):
        """A condition's command gain of ``surface`` (the pilot side's fixed gain where none was designed)."""
        given = condition.command_gains or {}
        return float(given[surface]) if surface in given else self.pilot.command_gain(surface)

    @property
    def prefilter_surfaces(self):
        """The command surfaces whose pilot command goes through a prefilter at every condition."""
        return tuple(s for s in self.command_surfaces
                     if self.conditions and all(s in (c.prefilters or {}) for c in self.conditions))



def command_name(surface):
    """The name a surface's command gain takes beside the feedback gains (tables, gains.csv)."""
    return f"Kc_{surface}"


def prefilter_names(surface):
    """The names a surface's prefilter time constants take beside the gains (tables, gains.csv) [s]."""
    return (f"Tlead_{surface}", f"Tlag_{surface}")


def with_command_gains(schedule):
    """(the schedule with each condition's command gains among its gains, as :func:`command_name`,
    and its prefilters' time constants, as :func:`prefilter_names`; those names): one table then
    schedules the feedback gains, the command gains and the prefilters alike."""
    import dataclasses

    surfaces = schedule.command_surfaces
    if not surfaces:
        return schedule, ()
    filtered = schedule.prefilter_surfaces
    extra = tuple(n for s in filtered for n in prefilter_names(s))
    conditions = tuple(dataclasses.replace(c, gains={**c.gains, **{command_name(s): schedule.command_gain(c, s)
                                                                    for s in surfaces},
                                                     **{n: float(v) for s in filtered
                                                        for n, v in zip(prefilter_names(s), c.prefilters[s])}})
                       for c in schedule.conditions)
    return dataclasses.replace(schedule, conditions=conditions), tuple(command_name(s) for s in surfaces) + extra


def _law(gain):
    return LAWS[gain].law


def _finite(value, what):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: expected a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{what}: expected a finite number, got {x!r}")
    return x


def _columns(schedule):
    """The schedule's gains in export order, after checking the whole schedule."""
    if schedule.schedule not in SCHEDULES:
        raise ValueError(f"schedule: expected one of {', '.join(SCHEDULES)}, got {schedule.schedule!r}")
    names = tuple(schedule.gain_names)
    unknown = [g for g in names if g not in LAWS]
    if unknown or not names or len(set(names)) != len(names):
        raise ValueError(f"gain_names: expected distinct gains among {', '.join(LAWS)}, "
                         f"got {names!r}")
    if not schedule.conditions:
        raise ValueError("conditions: expected at least one condition, got none")
    for i, c in enumerate(schedule.conditions):
        where = f"conditions[{i}] ({c.name})"
        _finite(c.altitude_m, f"{where}.altitude_m")
        _finite(c.mach, f"{where}.mach")
        if not _finite(c.dynamic_pressure_pa, f"{where}.dynamic_pressure_pa") > 0.0:
            raise ValueError(f"{where}.dynamic_pressure_pa: expected > 0, got {c.dynamic_pressure_pa!r}")
        for g in names:
            if g not in c.gains:
                raise ValueError(f"{where}.gains: missing {g}")
            _finite(c.gains[g], f"{where}.gains.{g}")
    for g in names:
        for i, c in enumerate(schedule.conditions):
            expected = _law_value(schedule, g, float(c.dynamic_pressure_pa))
            if expected is not None and not math.isclose(float(c.gains[g]), expected, **_SAME_GAIN):
                raise ValueError(f"conditions[{i}] ({c.name}).gains.{g}: the {schedule.schedule} schedule's "
                                 f"coefficients give {expected!r}, the condition says {c.gains[g]!r}")
    return tuple(g for g in LAWS if g in names)   # registry order: the dampers first


def _coefficient(schedule, gain):
    """fixed: k; qbar: (k0, k1); per_condition: None."""
    if schedule.schedule == "per_condition":
        return None
    if gain not in schedule.coefficients:
        raise ValueError(f"coefficients: the {schedule.schedule} schedule has no coefficient for {gain}")
    value = schedule.coefficients[gain]
    if schedule.schedule == "fixed":
        return _finite(value, f"coefficients.{gain}")
    try:
        k0, k1 = value
    except (TypeError, ValueError):
        raise ValueError(f"coefficients.{gain}: expected (k0, k1), got {value!r}") from None
    return _finite(k0, f"coefficients.{gain}[0]"), _finite(k1, f"coefficients.{gain}[1]")


def _qbar_ref(schedule):
    ref = _finite(schedule.qbar_ref_pa, "qbar_ref_pa")
    if not ref > 0.0:
        raise ValueError(f"qbar_ref_pa: expected > 0, got {ref!r}")
    return ref


def _law_value(schedule, gain, qbar_pa):
    """The gain the schedule's coefficients give at q̄, or None for per_condition."""
    k = _coefficient(schedule, gain)
    if schedule.schedule == "fixed":
        return k
    if schedule.schedule == "qbar":
        return k[0] + k[1] * (_qbar_ref(schedule) / qbar_pa)
    return None



def _group(values, tolerance=_SAME_BREAKPOINT):
    """Indices of ``values`` grouped into breakpoints, in increasing order of value."""
    order = sorted(range(len(values)), key=lambda i: values[i])
    groups = []
    for i in order:
        if groups and values[i] - values[groups[-1][0]] <= tolerance * max(abs(values[groups[-1][0]]), 1.0):
            groups[-1].append(i)
        else:
            groups.append([i])
    return groups


def _conflict(conditions, members, names):
    """The first pair of ``members`` whose gains differ, or None."""
    first = conditions[members[0]]
    for i in members[1:]:
        for g in names:
            if not math.isclose(float(conditions[i].gains[g]), float(first.gains[g]), **_SAME_GAIN):
                return first, conditions[i]
    return None


@dataclass(frozen=True)
class _Table:
    """Gain tables for every gain: 1-D over q̄, altitude or Mach, or 2-D over altitude x Mach."""

    kind: str              # "qbar", "altitude", "mach" or "altitude_mach"
    rows: tuple            # breakpoints: q̄ [Pa], altitude [m] or Mach
    columns: tuple         # Mach breakpoints of a 2-D table, else ()
    values: dict           # gain -> tuple of rows (tuple of columns for 2-D)
    labels: tuple          # condition names at each breakpoint, for the comments
    shared: str = ""       # why altitude x Mach when not asked: the conditions that share a q̄
    schedule: object = None  # the AltitudeMachSchedule it computes
    split: str = ""        # q̄ table: conditions within the merge tolerance kept as two breakpoints


def _tables(schedule, names):
    conditions = schedule.conditions
    if schedule.interpolation == "altitude_mach":
        return _altitude_mach_table(schedule, names, "")
    qbar = [float(c.dynamic_pressure_pa) for c in conditions]
    groups = _group(qbar)
    conflicts = [pair for pair in (_conflict(conditions, m, names) for m in groups) if pair]
    split = ""
    if conflicts and _altitude_mach_cells(conditions) > max(_MAX_CELLS_PER_CONDITION * len(conditions),
                                                           _MAX_CELLS_ANYWAY):
        # scattered conditions (each at its own altitude and Mach) would need an N x N altitude
        # x Mach table (two of ~1000 Halton points closer than 1e-6 in q̄ made it: 12 s at
        # 1000 conditions, 167 s at 2000, issue 24): the conditions that only the merge
        # tolerance made one keep their own q̄ breakpoints where a table can tell them apart
        # (written at full precision), and the file says so
        groups = [[members[i] for i in part] for members in groups
                  for part in (_group([qbar[i] for i in members], _DISTINCT_QBAR)
                               if _conflict(conditions, members, names) else [range(len(members))])]
        a, b = conflicts[0]
        split, conflicts = f"{a.name} and {b.name}", [p for p in (_conflict(conditions, m, names) for m in groups) if p]
    if not conflicts:
        # a merged breakpoint takes the q̄ and gains of its first condition in problem order
        firsts = [min(m) for m in groups]
        return _Table(kind="qbar", rows=tuple(qbar[i] for i in firsts), columns=(),
                      values={g: tuple(float(conditions[i].gains[g]) for i in firsts) for g in names},
                      labels=tuple("+".join(conditions[i].name for i in sorted(m)) for m in groups), split=split)
    a, b = conflicts[0]
    return _altitude_mach_table(schedule, names, f"{a.name} and {b.name}")


def _altitude_mach_cells(conditions):
    """Cells of the altitude x Mach table of these conditions: design altitudes x distinct Mach numbers."""
    return (len(group_rows([float(c.altitude_m) for c in conditions]))
            * len(_group([float(c.mach) for c in conditions])))


def _altitude_mach_table(schedule, names, shared):
    """The JSBSim table computing :class:`~fcs_design.design.schedule.AltitudeMachSchedule` exactly."""

    conditions = schedule.conditions
    try:
        s = AltitudeMachSchedule.from_points(
            [(float(c.altitude_m), float(c.mach), {g: float(c.gains[g]) for g in names}) for c in conditions], names)
    except ValueError as exc:
        why = (f"conditions {shared} share q̄ with different gains, which a table over q̄ cannot hold; and "
               if shared else "")
        raise ValueError(f"{why}{exc}, which no altitude x Mach table can hold") from None
    altitudes, machs, values = s.grid()
    labels = tuple(c.name for c in sorted(conditions, key=lambda c: (float(c.altitude_m), float(c.mach))))
    if len(altitudes) > 1 and len(machs) > 1:
        return _Table("altitude_mach", altitudes, machs, values, labels, shared, s)
    if len(altitudes) > 1:      # one Mach number: the rows are constants
        return _Table("altitude", altitudes, (), {g: tuple(r[0] for r in v) for g, v in values.items()},
                      labels, shared, s)
    return _Table("mach", machs, (), {g: v[0] for g, v in values.items()}, labels, shared, s)


def schedule_function(schedule):
    """The gains the exported JSBSim file computes, as a function of the flight condition.

    Parameters
    ----------
    schedule : GainSchedule

    Returns
    -------
    callable
        ``f(altitude_m, mach, dynamic_pressure_pa) -> {gain: value}``, the same
        interpolation (and clamping) as :func:`jsbsim_system`'s tables or laws.

    Examples
    --------
    >>> c1 = ScheduledCondition("C1", 5000.0, 0.8, 24190.0, {"K_q": 0.2})
    >>> c2 = ScheduledCondition("C2", 8000.0, 0.8, 15940.0, {"K_q": 0.3})
    >>> s = GainSchedule("demo", "per_condition", ("K_q",), (c1, c2), {}, 1.0, "altitude_mach")
    >>> round(schedule_function(s)(6500.0, 1.2, 0.0)["K_q"], 12)
    0.25
    """
    names = _columns(schedule)
    kind = schedule.schedule
    if kind != "per_condition":
        return lambda altitude_m, mach, qbar_pa: {
            g: _law_value(schedule, g, min(max(qbar_pa, min(c.dynamic_pressure_pa for c in schedule.conditions)),
                                           max(c.dynamic_pressure_pa for c in schedule.conditions)))
            for g in names}
    table = _tables(schedule, names)
    if table.kind == "qbar":
        import numpy as np

        return lambda altitude_m, mach, qbar_pa: {g: float(np.interp(qbar_pa, table.rows, table.values[g]))
                                                  for g in names}
    return lambda altitude_m, mach, qbar_pa: table.schedule.gains(altitude_m, mach)


def check_exportable(schedule, conditions):
    """Refuse, before any design, conditions whose gains the JSBSim export could not schedule.

    A ``per_condition`` design gives each condition its own gains. The export schedules
    them over q̄, or, when conditions share a q̄ (or ``interpolation: altitude_mach``
    asks for it), over altitude x Mach (:mod:`fcs_design.design.schedule`, ragged rows
    allowed): only two conditions at one altitude and Mach cannot be held, as they
    would get two gain sets at one point. ``fixed`` and ``qbar`` gains are functions
    of q̄ alone and always export.

    Parameters
    ----------
    schedule : str
        ``per_condition``, ``fixed`` or ``qbar``.
    conditions : sequence
        Objects with ``name``, ``altitude_m``, ``mach`` and ``dynamic_pressure_pa``.

    Raises
    ------
    ValueError
        Naming the conditions and why no table can hold their gains.

    Examples
    --------
    >>> a = ScheduledCondition("A", 5000.0, 0.8, 24190.0, {})
    >>> b = ScheduledCondition("B", 7000.0, 0.91767, 24190.0, {})
    >>> check_exportable("per_condition", [a, b])      # one q̄, ragged: over altitude x Mach
    >>> check_exportable("per_condition", [a, ScheduledCondition("A2", 5000.0, 0.8, 24190.0, {})])
    Traceback (most recent call last):
    ...
    ValueError: conditions A and A2 are at the same altitude (5000 m) and Mach (0.8), so a per_condition design would give them two gain sets at one point, which no table over q̄ or altitude x Mach can hold
    """
    if schedule != "per_condition":
        return
    conditions = tuple(conditions)
    for row in _group([float(c.altitude_m) for c in conditions]):
        for members in _group([float(conditions[i].mach) for i in row]):
            if len(members) > 1:
                x, y = (conditions[row[i]] for i in sorted(members)[:2])
                raise ValueError(f"conditions {x.name} and {y.name} are at the same altitude ({float(x.altitude_m):g} m) "
                                 f"and Mach ({float(x.mach):g}), so a per_condition design would give them two gain "
                                 "sets at one point, which no table over q̄ or altitude x Mach can hold")
