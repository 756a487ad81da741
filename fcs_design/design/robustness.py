"""Robustness of given gains to the derivative errors: the independent check on every perturbed plant.

The perturbed plants are :mod:`fcs_design.plant.perturbation`'s (tables scaled by
factors in 1 ± fraction, models rebuilt); :func:`robustness` grades given gains on each
with the independent check (:func:`fcs_design.design.verify.check_condition`) and
reports, per condition, the fraction still Level 1 and the worst plant.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

from fcs_design.plant.perturbation import PerturbationSpec, _require_tables, perturbation_factors, perturbed_problem

__all__ = ["WorstPlant", "ConditionRobustness", "robustness"]


@dataclass(frozen=True)
class WorstPlant:
    """The perturbed plant that did worst at one condition.

    Attributes
    ----------
    factors : dict
        derivative -> scale factor (1 + δ) applied.
    level : int or None
        Its closed-loop level by the independent check (4 = worse than Level 3).
    level1 : bool
        Whether the independent check finds it Level 1.
    requirement : str
        The limiting requirement: ``mode.parameter`` with the smallest margin.
    margin : float
        That requirement's normalised margin to its Level 1 bound (< 0 outside).
    failures : tuple of str
        The check's failure lines for this plant.
    """

    factors: dict
    level: int | None
    level1: bool
    requirement: str
    margin: float
    failures: tuple


@dataclass(frozen=True)
class ConditionRobustness:
    """How a condition's gains fare on its perturbed plants.

    Attributes
    ----------
    name : str
    method : str
        ``vertices`` or ``monte_carlo``.
    fraction : float
        The perturbation's relative half-width.
    samples : int
        Number of perturbed plants graded.
    seed : int or None
        Monte Carlo seed (None for vertices).
    fraction_level1 : float
        Fraction of the perturbed plants Level 1 by the independent check.
    worst : WorstPlant
    """

    name: str
    method: str
    fraction: float
    samples: int
    seed: int | None
    fraction_level1: float
    worst: WorstPlant

    @property
    def n_level1(self):
        return int(round(self.fraction_level1 * self.samples))


def _limiting(check):
    """(``mode.parameter``, margin) of the smallest Level 1 margin in a check's grade."""
    grade = check.closed_loop.grade
    best = ("none", math.inf)
    for mode in grade.values():
        for c in mode.checks:
            if c.margin < best[1]:
                best = (f"{mode.mode}.{c.parameter}", float(c.margin))
    return best


def _severity(check):
    level = check.closed_loop.grade.level
    return (not check.level1, 5 if level is None else level, -_limiting(check)[1])


def _progress(iterable, total, description):
    from tqdm import tqdm

    return tqdm(iterable, total=total, desc=description, disable=not sys.stderr.isatty(), leave=False)


def robustness(problem, gains_by_condition, spec=PerturbationSpec(), conditions=None, elements=None):
    """Fraction of perturbed plants Level 1 by the independent check, per condition.

    Parameters
    ----------
    problem : fcs_design.io.problem.Problem
    gains_by_condition : dict
        condition name -> {gain: value}, as :func:`fcs_design.design.verify.check_design` takes.
    spec : PerturbationSpec
    conditions : iterable of str, optional
        Names of the conditions to assess (all by default).
    elements : fcs_design.laws.closed_loop.LoopElements, optional
        Actuators, washout, sensors and delay of the loop (ideal loops by default).

    Returns
    -------
    tuple of ConditionRobustness

    Raises
    ------
    InputError
        When a condition brings its own state_space model (nothing to perturb).
    ValueError
        When a derivative named in ``spec`` is not a table column.
    """
    from fcs_design.design.verify import check_condition
    from fcs_design.laws.closed_loop import IDEAL
    from fcs_design.plant.models import build_models

    elements = IDEAL if elements is None else elements

    wanted = None if conditions is None else set(conditions)
    chosen = [c for c in problem.conditions if wanted is None or c.name in wanted]
    for cspec in chosen:
        _require_tables(problem, cspec)
    factors = perturbation_factors(spec)
    # the perturbed problems are the same for every condition: build them once
    problems = [perturbed_problem(problem, dict(zip(spec.derivatives, map(float, row)))) for row in factors]
    out = []
    fq = problem.flying_qualities
    for cspec in chosen:
        gains = gains_by_condition[cspec.name]
        worst, n_level1 = None, 0
        for row, p in _progress(zip(factors, problems), len(problems), f"robustness {cspec.name}"):
            lon, lat, *_ = build_models(p, cspec)
            check = check_condition(cspec.name, lon, lat, gains, fq, elements)
            n_level1 += check.level1
            if worst is None or _severity(check) > _severity(worst[1]):
                worst = (row, check)
        row, check = worst
        requirement, margin = _limiting(check)
        out.append(ConditionRobustness(
            name=cspec.name, method=spec.method, fraction=spec.fraction, samples=len(problems),
            seed=spec.seed if spec.method == "monte_carlo" else None,
            fraction_level1=n_level1 / len(problems),
            worst=WorstPlant(factors=dict(zip(spec.derivatives, map(float, row))),
                             level=check.closed_loop.grade.level, level1=check.level1,
                             requirement=requirement, margin=margin, failures=check.failures)))
    return tuple(out)
