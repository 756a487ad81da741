"""The handling-qualities criteria: one registry, one module per criterion.

:mod:`fcs_design.qualities.criteria.base` says what a criterion declares. The built-in
ones, in registry (and report) order:

========================  ==============================================================
``short_period``          ζsp, CAP and ωsp (MIL-F-8785C 3.2.2.1.1-2)
``phugoid``               ζp, time to double (3.2.1.2)
``roll_subsidence``       T_R (3.3.1.2 Table VII)
``dutch_roll``            ζd, ζd·ωd with the φ/β rule, ωd (3.3.1.1 Table VI)
``spiral``                time to double (3.3.1.3 Table VIII)
``roll_spiral``           ζRS·ωRS of a coupled oscillation (3.3.1.4)
``stability_margins``     6 dB / 45 deg on every loop (MIL-F-9490D 3.1.3.6)
``equivalent_systems``    LOES, equivalent delay and MUAD (MIL-STD-1797A)
``roll_performance``      time to bank, full stick with the limits (3.3.4 Table IXa)
``roll_ratchet``          Class IV: 1/T_R <= 10 rad/s (a chosen rule, not gating)
``pitch_bandwidth``       ω_BW and τ_p of θ per pilot input (MIL-STD-1797A 4.2.1.2)
``roll_bandwidth``        ω_BW and τ_p of φ per pilot input (reported only)
``pitch_dropback``        Gibson's dropback, q_m/q_ss and phase rate
``roll_rate_oscillation`` p_osc/p_av against ψβ (3.3.2.2)
``bank_oscillation``      φ_osc/φ_av against ψβ (3.3.2.3)
``sideslip_excursion``    Δβ/k (3.3.2.4, reported only)
``olop``                  open-loop onset point per rate-limited actuator (Duda, reported only)
``stick_force_per_g``     Fs/n of the augmented aircraft (3.2.2.2.1 Table V, reported only)
``roll_stick_force``      the roll-control force the 3.3.4 roll needs (Table X, reported only)
========================  ==============================================================

A user's own criterion is a :class:`Criterion` subclass registered with
:func:`register_criterion`; it is then graded in ``analyze``, the design's check,
``check``, results.json and the report, and posed in the design when it declares
:meth:`Criterion.requirements`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from fcs_design.errors import InputError
from fcs_design.qualities.criteria.base import (EVIDENCE, Criterion, DesignRequirement, Evidence, register_criterion,
                                                registered, registered_criterion, selected, selection,
                                                unregister_criterion)
from fcs_design.qualities.criteria.dutch_roll import DutchRoll
from fcs_design.qualities.criteria.equivalent_systems import EquivalentSystems
from fcs_design.qualities.criteria.olop import OpenLoopOnsetPoint
from fcs_design.qualities.criteria.phugoid import Phugoid
from fcs_design.qualities.criteria.bandwidth import PitchBandwidth, RollBandwidth
from fcs_design.qualities.criteria.dropback import PitchDropback
from fcs_design.qualities.criteria.lateral_response import BankOscillation, RollRateOscillation, SideslipExcursion
from fcs_design.qualities.criteria.roll_performance import RollPerformance
from fcs_design.qualities.criteria.roll_sensitivity import RollRatchetGuard
from fcs_design.qualities.criteria.roll_mode import RollMode
from fcs_design.qualities.criteria.roll_spiral import RollSpiral
from fcs_design.qualities.criteria.short_period import ShortPeriod
from fcs_design.qualities.criteria.spiral import Spiral
from fcs_design.qualities.criteria.stability_margins import StabilityMargins
from fcs_design.qualities.criteria.stick_force import RollStickForce, StickForcePerG
from fcs_design.qualities.flying_qualities import LEVELS, WORSE_THAN_LEVEL_3, level_bounds

__all__ = ["EVIDENCE", "Evidence", "Criterion", "DesignRequirement", "register_criterion", "unregister_criterion",
           "registered", "registered_criterion", "selected", "selection", "ConditionGrade", "grade_condition",
           "grade_longitudinal", "grade_lateral", "grade_evidence", "MODAL"]

for _criterion in (ShortPeriod(), Phugoid(), RollMode(), DutchRoll(), Spiral(), RollSpiral(), StabilityMargins(),
                   EquivalentSystems()):
    register_criterion(_criterion)
# the criteria written for augmented aircraft (issue 19): graded on the pilot's input as the loop delivers it
for _criterion in (RollPerformance(), RollRatchetGuard(), PitchBandwidth(), RollBandwidth(), PitchDropback(),
                   RollRateOscillation(), BankOscillation(), SideslipExcursion(), OpenLoopOnsetPoint(),
                   StickForcePerG(), RollStickForce()):
    register_criterion(_criterion)

# the modes of MIL-F-8785C's modal checklist, in report order
MODAL = ("short_period", "phugoid", "roll_subsidence", "dutch_roll", "spiral", "roll_spiral")


@dataclass(frozen=True, eq=False)
class ConditionGrade(Mapping):
    """The grades of one flight condition: a mapping criterion name -> grade, and the Level.

    The modal criteria are also attributes (``grade.dutch_roll``); a criterion registered
    but with nothing to grade here (no coupled roll-spiral) reads as None.

    Attributes
    ----------
    grades : dict
        criterion name -> :class:`~fcs_design.qualities.flying_qualities.ModeGrade`, in registry order.
    level : int or None
        Worst level over the graded gating criteria and what they cannot see (an
        unidentified mode, a root growing faster than a spiral may); None if none was graded.
    """

    grades: dict
    level: int | None

    def __getitem__(self, name):
        return self.grades[name]

    def __iter__(self):
        return iter(self.grades)

    def __len__(self):
        return len(self.grades)

    def __getattr__(self, name):
        if name.startswith("_") or name == "grades":
            raise AttributeError(name)
        if name in self.grades:
            return self.grades[name]
        if name in MODAL or any(c.name == name for c in registered()):
            return None
        raise AttributeError(f"no criterion named {name!r}")


def _check_n_alpha(n_alpha):
    if n_alpha is None:
        return None
    n_alpha = float(n_alpha)
    if not (math.isfinite(n_alpha) and n_alpha > 0):
        raise InputError(f"expected n_alpha_g_per_rad > 0, got {n_alpha!r}")
    return n_alpha


def grade_longitudinal(modes, n_alpha_g_per_rad, spec):
    """``(short_period, phugoid)`` grades; a mode absent or not identified has level None.

    Raises
    ------
    InputError
        If ``n_alpha_g_per_rad`` is given and not a positive finite number.
    """
    evidence = Evidence(longitudinal_modes=modes, n_alpha_g_per_rad=_check_n_alpha(n_alpha_g_per_rad))
    return tuple(registered_criterion(n).evaluate(evidence, spec) for n in ("short_period", "phugoid"))


def grade_lateral(modes, spec):
    """``(roll_subsidence, dutch_roll, spiral, roll_spiral)`` grades.

    ``roll_spiral`` is None unless the roll and spiral roots have coupled into one
    oscillation; then it carries the grade (3.3.1.4) and the roll and spiral grades have
    level None with a note saying so.
    """
    evidence = Evidence(lateral_modes=modes)
    return tuple(registered_criterion(n).evaluate(evidence, spec)
                 for n in ("roll_subsidence", "dutch_roll", "spiral", "roll_spiral"))


def grade_condition(longitudinal, lateral, n_alpha_g_per_rad, spec, models=(None, None)):
    """Grade one flight condition on every selected criterion that reads its modes.

    Parameters
    ----------
    longitudinal, lateral : LongitudinalModes / LateralModes or None
        Either axis may be None (absent): its grades then have level None and a note.
    n_alpha_g_per_rad : float or None
        n/α [g/rad] for CAP.
    spec : FlyingQualitiesSpec
    models : (LinearModel or None, LinearModel or None)
        The state spaces the modes are of, for criteria that read them.

    Returns
    -------
    ConditionGrade
    """
    evidence = Evidence(longitudinal, lateral, _check_n_alpha(n_alpha_g_per_rad), *models)
    grades = {}
    for criterion in selected(spec, "modes"):
        if set(criterion.needs) <= {"modes"}:
            grade = criterion.evaluate(evidence, spec)
            if grade is not None:
                grades[criterion.name] = grade
    gating = [registered_criterion(n).gates(spec) for n in grades]
    levels = [g.level for g, gate in zip(grades.values(), gating) if gate and g.level is not None]
    floor = _unassessed_level(longitudinal, lateral, spec)
    # No gating modal criterion selected (a problem grading margins or roll performance only): the
    # level is what the grades cannot see (unstable roots), never None for want of a mode to grade.
    # Where a gating criterion is selected but none could be graded (modes not identified), None.
    return ConditionGrade(grades, max(levels + [floor]) if levels or not any(gating) else None)


def grade_evidence(evidence, spec, need):
    """The grades of the selected criteria that read ``need`` (e.g. ``margins``), on ``evidence``.

    Returns {criterion name: grade}; a criterion with nothing to grade is left out.
    """
    grades = {}
    for criterion in selected(spec, need):
        grade = criterion.evaluate(evidence, spec)
        if grade is not None:
            grades[criterion.name] = grade
    return grades


def _unassessed_level(longitudinal, lateral, spec):
    """The best level a condition can have given what the mode grades cannot see.

    A mode of a given axis that is not identified cannot be shown to meet anything: worse
    than Level 3. A root growing faster than a spiral may at Level L (by the spiral's
    time to double) limits the condition to the next level, whichever mode it belongs
    to, so that no unstable root the specification does not allow passes unseen.
    """
    level = 1
    if longitudinal is not None and (longitudinal.short_period is None or longitudinal.phugoid is None):
        level = WORSE_THAN_LEVEL_3
    if lateral is not None and lateral.dutch_roll is None:
        level = WORSE_THAN_LEVEL_3
    if lateral is not None and lateral.roll_spiral is None and (lateral.roll_subsidence is None
                                                                or lateral.spiral is None):
        level = WORSE_THAN_LEVEL_3
    roots = [complex(v) for modes in (longitudinal, lateral) if modes is not None
             for v in tuple(modes.eigenvalues) + tuple(modes.ignored_eigenvalues)]
    growth = max((v.real for v in roots), default=-math.inf)
    if growth > 0.0:
        t2_min = [level_bounds(spec, L).spiral_time_to_double_min_s for L in LEVELS]
        allowed = [L for L, t2 in zip(LEVELS, t2_min) if t2 is None or growth <= math.log(2.0) / t2]
        level = max(level, allowed[0] if allowed else WORSE_THAN_LEVEL_3)
    return level
