"""Level 1 between the design points: the schedule's own gains checked where it interpolates.

With ``design.interpolation: altitude_mach`` the gains between design points are those
the exported JSBSim tables compute (:func:`fcs_design.io.export.schedule_function`, the
one definition of :mod:`fcs_design.design.schedule`). At each point of
:func:`fcs_design.design.envelope.midpoints` the linear models are built from the tables
at that altitude and Mach, the scheduled gains closed around them and the closed loop
checked by :func:`fcs_design.design.verify.check_condition`, the same independent check
as at the design points.

:func:`refine` adds the failing points as design points and solves again, worst first,
until every checked point is Level 1 or ``design.max_added_points`` have been added; a
failing point at an altitude no design row has brings that altitude's row of points.
"""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass

from fcs_design.design.envelope import Midpoint, midpoints
from fcs_design.design.verify import check_condition
from fcs_design.errors import InputError
from fcs_design.laws.registry import in_order
from fcs_design.qualities.analysis import analyze_models, build_models
from fcs_design.qualities.flying_qualities import WORSE_THAN_LEVEL_3

__all__ = ["BetweenCheck", "export_schedule", "check_between", "refine", "worst"]



@dataclass(frozen=True)
class BetweenCheck:
    """The verdict at one point between design points.

    Attributes
    ----------
    point : fcs_design.design.envelope.Midpoint
    dynamic_pressure_pa : float
    gains : dict
        The scheduled gains there, as the export computes them.
    open_loop : fcs_design.qualities.analysis.ModalAnalysis
    check : fcs_design.design.verify.ConditionCheck
        The independent closed-loop verdict.
    extrapolated : bool
        Whether a table lookup there went outside the data.
    """

    point: Midpoint
    dynamic_pressure_pa: float
    gains: dict
    open_loop: object
    check: object
    extrapolated: bool

    @property
    def level1(self):
        return self.check.level1

    @property
    def level(self):
        level = self.check.closed_loop.grade.level
        return WORSE_THAN_LEVEL_3 if level is None else level

    @property
    def margin(self):
        """Smallest check margin over the closed loop's graded modes (None if none)."""
        margins = [g.margin for g in self.check.closed_loop.grade.values() if g.margin is not None]
        return min(margins) if margins else None


def _severity(b):
    """Sort key, worst first: not Level 1, worse level, smaller margin."""
    return (b.level1, -b.level, b.margin if b.margin is not None else float("-inf"))


def worst(checks):
    """The worst of the checked points (None for none)."""
    return min(checks, key=_severity) if checks else None


def export_schedule(outcome):
    """The outcome's gains as the :class:`~fcs_design.design.schedule.GainSchedule` the export writes."""
    from fcs_design.design.schedule import GainSchedule, ScheduledCondition

    names = in_order(outcome.config.gains)
    conditions = tuple(ScheduledCondition(c.name, c.condition.altitude_m, c.condition.mach,
                                          c.condition.dynamic_pressure_pa, {g: float(check.gains[g]) for g in names},
                                          outcome.command_gains.get(check.name), outcome.prefilters.get(check.name))
                       for c, check in zip(outcome.analysis.conditions, outcome.checks))
    d = outcome.design
    return GainSchedule(outcome.analysis.problem.name, d.schedule, names, conditions, dict(d.coefficients),
                        d.qbar_ref_pa, outcome.config.interpolation,
                        pilot=getattr(outcome.analysis.problem, "pilot", None))


def _progress(items, description):
    """A tqdm bar on a terminal, the plain items otherwise."""
    if not sys.stderr.isatty():
        return items
    from tqdm import tqdm

    return tqdm(items, desc=description, leave=False, file=sys.stderr)


def _status(line):
    """A line on a terminal only (quiet when stderr is not one, like the bars)."""
    if sys.stderr.isatty():
        print(line, file=sys.stderr)


def _spec(problem, name, altitude_m, mach, where):
    from fcs_design.plant.conditions import ConditionSpec, flight_condition
    from fcs_design.plant import atmosphere as atm

    fc = flight_condition(name, altitude_m, mach, atm.get_model(problem.atmosphere))
    return ConditionSpec(name=name, condition=fc, field_path=where)


def _require_tables(problem):
    if problem.aircraft is None or any(c.state_space for c in problem.conditions):
        raise InputError("interpolation altitude_mach checks Level 1 between the design points and needs "
                         "the aircraft's tables there: give an aircraft file and no state_space blocks",
                         file=problem.path, field="design.interpolation")


def check_between(problem, outcome, description="checking between design points"):
    """Every midpoint of the outcome's design points, checked with the scheduled gains."""
    _require_tables(problem)
    conditions = outcome.analysis.conditions
    points = midpoints([c.condition.altitude_m for c in conditions], [c.condition.mach for c in conditions],
                       [c.name for c in conditions])
    from fcs_design.design.schedule import schedule_function

    gains_at = schedule_function(export_schedule(outcome))     # what fcs_jsbsim.xml computes
    spec = problem.flying_qualities
    out = []
    for p in _progress(points, description):
        cspec = _spec(problem, p.name, p.altitude_m, p.mach, f"between.{p.name}")
        lon, lat, _, extrapolation, _ = build_models(problem, cspec)
        gains = gains_at(p.altitude_m, p.mach, cspec.condition.dynamic_pressure_pa)
        out.append(BetweenCheck(p, cspec.condition.dynamic_pressure_pa, gains, analyze_models(lon, lat, spec),
                                check_condition(p.name, lon, lat, gains, spec, problem.loop),
                                any(e.extrapolated for e in extrapolation)))
    return tuple(out)


def _to_add(failing, between, outcome):
    """The points to add, worst first: the failing ones, and with one at a new altitude the row there.

    A point at an altitude no design row has would make a row of one point, whose gain
    the schedule would hold over every Mach number at that altitude; so the points
    checked between the two rows at that altitude (``altitude`` kind) come with it.
    """
    from fcs_design.design.schedule import group_rows

    altitudes = [c.condition.altitude_m for c in outcome.analysis.conditions]
    rows = [altitudes[r[0]] for r in group_rows(altitudes)]

    def new_row(h):
        return all(group_rows([h, a]) != [[0, 1]] for a in rows)

    chosen = [b.point for b in failing]
    for b in failing:
        if new_row(b.point.altitude_m):
            chosen += [c.point for c in between if c.point.kind == "altitude"
                       and group_rows([c.point.altitude_m, b.point.altitude_m]) == [[0, 1]]]
    return list(dict.fromkeys(chosen))


def refine(problem, outcome, solve_once, designer=None):
    """Check between the design points; add the failing ones as design points and solve again.

    Parameters
    ----------
    problem : fcs_design.io.problem.Problem
    outcome : fcs_design.design.run.SolveOutcome
        The solve of ``problem``'s own conditions.
    solve_once : callable
        ``solve_once(problem, analysis, designer) -> SolveOutcome``.

    Returns
    -------
    SolveOutcome
        The last solve, with ``between`` (the last round's checks), ``added`` (the
        names of the design points added, in order) and ``all_level1`` true only
        when every design point and every checked point is Level 1.
    """
    limit = problem.design.max_added_points
    added, round_ = [], 1
    while True:
        between = check_between(problem, outcome, f"round {round_}: {len(outcome.analysis.conditions)} design "
                                                  "points, checking between them")
        failing = sorted((b for b in between if not b.level1), key=_severity)
        room = limit - len(added)
        if not outcome.all_level1 or not failing or room <= 0:
            break
        new = tuple(_spec(problem, f"added_{p.name}", p.altitude_m, p.mach, f"design points added.{p.name}")
                    for p in _to_add(failing, between, outcome)[:room])
        added += [c.name for c in new]
        problem = dataclasses.replace(problem, conditions=problem.conditions + new)
        _status(f"round {round_ + 1}: {len(failing)} points between failed, designing again with "
                f"{len(problem.conditions)} design points")
        outcome = solve_once(problem, None, designer)
        round_ += 1
    diagnosis = list(outcome.diagnosis)
    for b in failing:
        diagnosis.extend(f"between design points: {line}" for line in b.check.failures or
                         (f"{b.point.name}: closed loop Level {b.level}",))
    if failing and outcome.all_level1:
        diagnosis.append(f"{len(failing)} of {len(between)} points between the design points are not Level 1 "
                         f"after adding {len(added)} design points (limit design.max_added_points = {limit})")
    return dataclasses.replace(outcome, between=between, added=tuple(added),
                               all_level1=outcome.all_level1 and not failing, diagnosis=tuple(diagnosis))
