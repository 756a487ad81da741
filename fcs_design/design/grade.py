"""Grading a given gain set: the independent check, margins and responses, no design.

:func:`check_gains` closes the problem's loops (its plants and loop elements) with
gains from elsewhere -- exported by ``solve``, written by hand, designed for another
model -- and says what :func:`~fcs_design.design.run.solve_problem` would say of its own
design: modes and levels by :mod:`fcs_design.design.verify`, loop-at-a-time margins by
:mod:`fcs_design.qualities.margins`, saturating responses by
:mod:`fcs_design.qualities.time_response`. Gains of an axis a condition does not model
are dropped there (and listed), so a lateral-only problem is graded on its lateral laws.
"""

from __future__ import annotations

from dataclasses import dataclass

from fcs_design.errors import InputError
from fcs_design.laws.registry import LAWS

__all__ = ["CheckOutcome", "check_gains"]


@dataclass(frozen=True)
class CheckOutcome:
    """The verdict on a given gain set.

    ``ready`` (Level 1 everywhere and every margin met) is what the exit code says.
    """

    problem: object
    analysis: object
    gains: dict            # condition -> {gain: value} actually closed
    dropped: tuple         # (condition, gain) of gains whose axis the condition does not model
    checks: tuple          # fcs_design.design.verify.ConditionCheck
    all_level1: bool
    margins: dict
    margins_ok: bool
    responses: dict
    diagnosis: tuple
    loop_criteria: object = None   # design.loop_criteria.LoopCriteria
    saturated: tuple = ()      # lines: a closed-loop surface a manoeuvre holds on a limit (time_response)
    command_gains: dict = None     # condition -> {surface: K_c}: the pilot's command path flown ({}: none)

    @property
    def ready(self):
        return self.all_level1 and self.margins_ok and self.criteria_ok and not self.saturated

    @property
    def criteria_ok(self):
        """Every gating loop criterion beyond the margins (roll performance) Level 1 everywhere."""
        return self.loop_criteria is None or self.loop_criteria.criteria_ok


def check_gains(problem, gains_by_condition, analysis=None, gains_file=None, command_gains=None, prefilters=None):
    """Grade ``gains_by_condition`` ({condition: {gain: value}}) on ``problem``.

    ``command_gains`` ({condition: {surface: K_c}}, from a solve's gains.json) is the pilot's
    command path; without it, the problem's ``pilot:`` section's fixed gains (1 without one).
    ``prefilters`` ({condition: {surface: (T_lead, T_lag)}}, from a solve's gains.json): the pilot's
    prefilters in the pilot paths; without them, the problem's fixed ones (none where designed).

    Raises
    ------
    InputError
        When a gain feeds back a state or drives a surface its condition's model lacks.
    """
    from fcs_design.design.verify import check_design
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.qualities.margins import margin_diagnosis
    from fcs_design.qualities.time_response import saturation_lines

    analysis = analysis or analyze_problem(problem)
    gains, dropped = {}, []
    for c in analysis.conditions:
        kept = {}
        for g, v in gains_by_condition[c.name].items():
            model = getattr(c.open_loop, LAWS[g].axis)
            if model is None:
                dropped.append((c.name, g))
                continue
            law = LAWS[g]
            if law.signal not in model.states or law.surface not in model.inputs:
                raise InputError(f"{g} feeds {law.signal} to {law.surface}, but condition '{c.name}' has a "
                                 f"{law.axis} model with states {list(model.states)} and inputs "
                                 f"{list(model.inputs)}", file=gains_file, field=g)
            kept[g] = v
        gains[c.name] = kept
    from fcs_design.design.loop_criteria import finish_loop_checks, start_loop_work

    pilot = getattr(problem, "pilot", None)
    if command_gains is None and pilot is not None and pilot.declared:
        command_gains = {c.name: {a.surface: a.command_gain for a in pilot.axes} for c in analysis.conditions}
    command_gains = command_gains or {}
    if prefilters is None and pilot is not None and pilot.declared:
        fixed = {a.surface: a.prefilter for a in pilot.axes if isinstance(a.prefilter, tuple)}
        prefilters = {c.name: fixed for c in analysis.conditions} if fixed else None
    # the manoeuvres and the margins read the gains only: a forked worker's at envelope scale, begun
    # before the check; the pilot paths' blocks are then shared with a second one
    work = start_loop_work(problem, analysis, gains, command_gains, prefilters)
    try:
        checks = check_design(analysis, gains, problem.flying_qualities, problem.loop)
    except BaseException:
        work.close()
        raise
    all_level1 = all(c.level1 for c in checks)
    criteria, margins, responses = finish_loop_checks(work, problem, checks, analysis, command_gains, prefilters)
    ok = criteria.margins_ok
    diagnosis = [line for c in checks for line in c.failures]
    if not ok:
        head = "the modes meet Level 1 but" if all_level1 else "besides the modes,"
        diagnosis += [f"{head} the stability margins are not met (a stable closed loop, >= 6 dB and 45 deg, "
                      "MIL-F-9490D, and a disk margin >= 0.665):"]
        diagnosis += list(margin_diagnosis(margins))
    if criteria.failures:
        diagnosis += ["the pilot's criteria are not all Level 1:"] + list(criteria.failures)
    saturated = tuple(line for _, line in saturation_lines(responses))
    return CheckOutcome(problem, analysis, gains, tuple(dropped), checks, all_level1, margins, ok,
                        responses, tuple(diagnosis) + saturated, criteria, saturated, command_gains)
