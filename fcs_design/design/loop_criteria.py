"""The criteria graded on a closed loop's margins and equivalent systems, for solve and check alike.

The modal criteria are graded with the modes (:mod:`fcs_design.design.verify`); the
criteria that read the loop-at-a-time stability margins or the MIL-STD-1797A equivalent
systems are graded here, once those are computed. The equivalent systems are fitted in
the pipeline (never by the report), for real loops only (an ideal loop is of the
airframe's order: its modes are its equivalent system), and for the first
``max_conditions`` conditions (the ``equivalent_systems`` criterion's option).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["LoopCriteria", "grade_loop_criteria"]


@dataclass(frozen=True)
class LoopCriteria:
    """The loop criteria of every condition.

    Attributes
    ----------
    grades : dict
        condition -> {criterion: ModeGrade}, for the criteria that read margins or
        equivalent systems.
    equivalents : dict
        condition -> its equivalent systems (fitted conditions only).
    equivalents_fitted : tuple of str
        The conditions that have equivalent systems.
    equivalents_max_conditions : int or None
        The cap in force (None: the loops are ideal, none are fitted).
    margins_ok : bool
        Every gating margin criterion met everywhere (what ``ready`` reads).
    """

    grades: dict
    equivalents: dict
    equivalents_fitted: tuple
    equivalents_max_conditions: int | None
    margins_ok: bool


def _equivalents(problem, checks):
    from fcs_design.qualities.criteria import registered_criterion, selected
    from fcs_design.qualities.equivalent_systems import condition_equivalents

    spec = problem.flying_qualities
    if problem.loop.ideal or not any(c.name == "equivalent_systems" for c in selected(spec)):
        return {}, None
    limit = registered_criterion("equivalent_systems").max_conditions(spec)
    return {c.name: condition_equivalents(c.closed_loop, spec) for c in checks[:limit]}, limit


def grade_loop_criteria(problem, checks, margins):
    """Grade the margin and equivalent-system criteria of every checked condition.

    Parameters
    ----------
    problem : fcs_design.io.problem.Problem
    checks : tuple of fcs_design.design.verify.ConditionCheck
    margins : dict
        condition -> {loop: LoopMargins}.
    """
    from fcs_design.qualities.criteria import Evidence, grade_evidence, registered_criterion

    spec = problem.flying_qualities
    equivalents, limit = _equivalents(problem, checks)
    grades, ok = {}, True
    for c in checks:
        modal = c.closed_loop
        evidence = Evidence(modal.longitudinal_modes, modal.lateral_modes,
                            None if modal.longitudinal is None else modal.longitudinal.n_alpha_g_per_rad,
                            modal.longitudinal, modal.lateral, margins.get(c.name), equivalents.get(c.name))
        graded = {}
        for need in ("margins", "equivalent_systems"):
            graded.update(grade_evidence(evidence, spec, need))
        grades[c.name] = graded
        ok = ok and all(g.level == 1 for name, g in graded.items()
                        if registered_criterion(name).gating and "margins" in registered_criterion(name).needs)
    return LoopCriteria(grades, equivalents, tuple(equivalents), limit, ok)
