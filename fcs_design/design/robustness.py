"""Robustness of given gains to the derivative errors: the independent check on every perturbed plant.

The perturbed plants are :mod:`fcs_design.plant.perturbation`'s (tables scaled by
factors in 1 ± fraction, models rebuilt). :func:`robustness` grades given gains, per
condition, on

* every vertex of the derivative box (2^k plants for k derivatives, 512 for the nine
  defaults), where the worst case of a requirement monotone in each derivative lies, and
* the random samples inside it (seeded Monte Carlo), where a requirement that is not
  monotone may be worst;

each plant by the independent check (the closed loop's modes re-identified and graded,
:func:`fcs_design.design.verify`) and by the loop-at-a-time stability margins of its own
closed loops (:func:`fcs_design.qualities.margins.many_loop_margins`); further per-plant
criteria join through :data:`PLANT_EVALUATORS`; the full-stick roll of MIL-F-8785C 3.3.4
(roll performance) is flown on every plant of a set as one batch (:func:`_roll_performance`). It reports the fraction Level 1 with margins met and the worst
plant of each set, with its margins.

Batched: a condition's plants are closed, eigen-decomposed and followed along their root
loci as one stack, and all their broken loops go through one margin evaluation; only the
identification and grading of each plant's modes is per plant.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

from fcs_design.plant.perturbation import (MAX_CHECK_VERTICES, PerturbationSpec, _require_tables, perturbation_factors,
                                           perturbed_problem, vertex_factors)

__all__ = ["WorstPlant", "PlantSet", "ConditionRobustness", "robustness", "check_plants", "PLANT_EVALUATORS"]

# name -> callable(longitudinal, lateral, gains, elements, spec) -> (met: bool, margin: float, line: str or None),
# evaluated on every perturbed plant (vertices and samples). The hook for criteria that are not
# modal (roll performance flown with the actuators' limits): a plant that does not meet one is not
# counted Level 1 and its line joins the plant's failures.
PLANT_EVALUATORS: dict = {}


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
        The check's failure lines for this plant (its margins' and evaluators' included).
    margins : dict or None
        loop -> :class:`fcs_design.qualities.margins.LoopMargins` of this plant's closed loops.
    margins_ok : bool
        Whether every loop of this plant is closed-loop stable with its margins met.
    """

    factors: dict
    level: int | None
    level1: bool
    requirement: str
    margin: float
    failures: tuple
    margins: dict | None = None
    margins_ok: bool = True


@dataclass(frozen=True)
class PlantSet:
    """How a condition's gains fare on one set of perturbed plants (the vertices, or the samples).

    Attributes
    ----------
    method : str
        ``vertices`` or ``monte_carlo``.
    samples : int
    fraction_level1 : float
        Fraction Level 1 by the independent check (the modes).
    fraction_margins_ok : float
        Fraction whose loops are closed-loop stable with their margins met.
    fraction_all : float
        Fraction with both (and every :data:`PLANT_EVALUATORS` criterion met).
    worst : WorstPlant
    worst_margins : dict
        Over the set, per loop, the smallest disk margin, the smallest |phase margin| [deg],
        the smallest gain-increase margin [dB] (None: none had a crossover) and the number of
        plants whose closed loop is unstable.
    roll_performance : dict or None
        The full-stick roll (MIL-F-8785C 3.3.4) flown on every plant of the set with the
        actuators' limits (:func:`_roll_performance`); None where the criterion is not
        selected, has no table for the class, or the lateral axis is not modelled.
    """

    method: str
    samples: int
    fraction_level1: float
    fraction_margins_ok: float
    fraction_all: float
    worst: WorstPlant
    worst_margins: dict
    roll_performance: dict | None = None


@dataclass(frozen=True)
class ConditionRobustness:
    """How a condition's gains fare on its perturbed plants.

    Attributes
    ----------
    name : str
    method : str
        ``vertices`` or ``monte_carlo``: the set the fields below describe (the samples' set
        when both were evaluated, as before vertices were added).
    fraction : float
        The perturbation's relative half-width.
    samples : int
        Number of perturbed plants graded in that set.
    seed : int or None
        Monte Carlo seed (None for vertices).
    fraction_level1 : float
        Fraction of that set's plants Level 1 by the independent check.
    worst : WorstPlant
    vertices : PlantSet or None
        Every vertex of the box (None: not evaluated, more than
        :data:`fcs_design.plant.perturbation.MAX_CHECK_VERTICES`).
    sampled : PlantSet or None
        The random samples (or the vertex set when the spec itself is by vertices).
    elapsed_s : float
        Wall time of this condition's evaluation.
    """

    name: str
    method: str
    fraction: float
    samples: int
    seed: int | None
    fraction_level1: float
    worst: WorstPlant
    vertices: PlantSet | None = None
    sampled: PlantSet | None = None
    elapsed_s: float = 0.0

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


def check_plants(name, plants, gains, spec, elements):
    """The independent check of one condition's gains on many plants, batched.

    ``plants`` is a sequence of (longitudinal, lateral) models of one condition (the same
    state layout). Each axis's closed loops are built, stacked, eigen-decomposed and followed
    along their root loci from the open loop as one batch (as
    :func:`fcs_design.design.verify.check_design` does over conditions); each plant's modes
    are then identified and graded. Gives what
    :func:`fcs_design.design.verify.check_condition` gives plant by plant.
    """
    from fcs_design.design.verify import _verdict, closed_and_open
    from fcs_design.qualities.analysis import analyze_models
    from fcs_design.qualities.flying_qualities import level_bounds
    from fcs_design.qualities.modes import eigen_decompositions, follow_root_loci

    closed = []
    for k in range(2):
        pairs = [closed_and_open(p[k], gains, elements.at(name)) for p in plants]
        models = [m for m, _ in pairs]
        if any(m is None for m in models) or len({m.A.shape for m in models}) != 1:
            closed.append([(m, None, A0) for m, A0 in pairs])
            continue
        stack = np.stack([m.A for m in models])
        eigen = eigen_decompositions(stack)
        loci = follow_root_loci(np.stack([A0 for _, A0 in pairs]), stack, eigen)
        closed.append(list(zip(models, eigen, loci)))
    bounds = level_bounds(spec, 1)
    return [_verdict(name, analyze_models(lon, lat, spec, (le, ae), (l0, a0)), gains, spec, bounds)
            for (lon, le, l0), (lat, ae, a0) in zip(*closed)]


def _plant_margins(plants, gains, elements):
    """Per plant, {loop: LoopMargins} of its closed loops, every plant's loops in one batch."""
    from fcs_design.qualities.margins import _broken_loops, many_loop_margins

    loops = [(i,) + item for i, p in enumerate(plants) for item in _broken_loops(p, gains, elements)]
    found = many_loop_margins([(A, B, C) for *_, A, B, C in loops], [(n, s) for _, n, s, *_ in loops],
                              float(elements.delay_s))
    out = [{} for _ in plants]
    for (i, name, *_), m in zip(loops, found):
        out[i][name] = m
    return out


def _worst_margins(margins):
    """Per loop over a set of plants: the smallest disk, |phase| and gain-increase margins, the unstable count."""
    out = {}
    for loops in margins:
        for loop, m in loops.items():
            w = out.setdefault(loop, {"disk_margin_min": math.inf, "phase_margin_min_deg": None,
                                      "gain_increase_margin_min_db": None, "closed_loop_unstable_plants": 0})
            w["disk_margin_min"] = min(w["disk_margin_min"], m.disk_margin)
            if m.phase_margin_deg is not None:
                pm = abs(m.phase_margin_deg)
                w["phase_margin_min_deg"] = pm if w["phase_margin_min_deg"] is None else min(w["phase_margin_min_deg"], pm)
            if m.gain_increase_margin_db is not None:
                g = m.gain_increase_margin_db
                w["gain_increase_margin_min_db"] = g if w["gain_increase_margin_min_db"] is None \
                    else min(w["gain_increase_margin_min_db"], g)
            w["closed_loop_unstable_plants"] += not m.closed_loop_stable
    return out


def _grade_set(method, derivatives, factors, plants, cspec, gains, spec, elements, command=None):
    """A :class:`PlantSet` of one condition's plants (rows of ``factors``)."""
    elements = elements.at(cspec.name)          # a dynamic compensator's matrices of this condition
    checks = check_plants(cspec.name, plants, gains, spec, elements)
    margins = _plant_margins(plants, gains, elements)
    extra = [[fn(lon, lat, gains, elements, spec) for fn in PLANT_EVALUATORS.values()] for lon, lat in plants]
    roll, roll_met, roll_lines = _roll_performance(plants, gains, spec, elements, derivatives, factors, cspec.name,
                                                   command)
    ok_margins = [all(m.ok for m in loops.values()) for loops in margins]
    ok_extra = [all(met for met, _, _ in e) and ok for e, ok in zip(extra, roll_met)]
    ok_all = [c.level1 and a and b for c, a, b in zip(checks, ok_margins, ok_extra)]

    def severity(i):
        return (not ok_all[i],) + _severity(checks[i]) + (not ok_margins[i],)

    i = max(range(len(checks)), key=severity)
    check = checks[i]
    requirement, margin = _limiting(check)
    failures = tuple(check.failures) + tuple(f"{cspec.name}: {line}" for m in margins[i].values() for line in m.failures) \
        + tuple(f"{cspec.name}: {line}" for met, _, line in extra[i] if not met and line) + roll_lines[i]
    worst = WorstPlant(factors=dict(zip(derivatives, map(float, factors[i]))), level=check.closed_loop.grade.level,
                       level1=check.level1, requirement=requirement, margin=margin, failures=failures,
                       margins=margins[i], margins_ok=ok_margins[i])
    n = len(checks)
    return PlantSet(method=method, samples=n, fraction_level1=sum(c.level1 for c in checks) / n,
                    fraction_margins_ok=sum(ok_margins) / n, fraction_all=sum(ok_all) / n, worst=worst,
                    worst_margins=_worst_margins(margins), roll_performance=roll)


def _roll_performance(plants, gains, spec, elements, derivatives, factors, name, command=None):
    """The full-stick roll of MIL-F-8785C 3.3.4 on every plant, as one batch.

    Returns (summary dict or None, per plant whether it meets Level 1 where the criterion gates
    (True where it does not gate: an unverified row is reported, not counted), per plant its
    failure lines). The summary gives the bank angle and Level 1 time of the row applied, the
    fraction of plants within it, and the slowest plant (its time, Level and factors).
    """
    from fcs_design.qualities.authority import full_stick_roll_on_plants
    from fcs_design.qualities.criteria import registered_criterion, selected
    from fcs_design.qualities.criteria.roll_performance import grade_roll_performance, roll_requirement

    n = len(plants)
    unchanged = (None, [True] * n, [()] * n)
    if "roll_performance" not in {c.name for c in selected(spec, "authority")}:
        return unchanged
    requirement = roll_requirement(spec)
    laterals = [lat for _, lat in plants]
    if requirement is None or any(lat is None or "phi" not in lat.states or "aileron" not in lat.inputs
                                  for lat in laterals):
        return unchanged
    bank, times, note = requirement
    # command: (the condition's aileron command gain, the pilot side) of a command path, else none
    kc, pilot = command if command is not None else (1.0, None)
    roll, flown = full_stick_roll_on_plants(laterals, gains, elements, bank, kc, pilot)
    command_deg = round(math.degrees(roll.amplitude_rad), 6)
    grades = [grade_roll_performance({"surface": roll.surface, "command_deg": command_deg, "duration_s": roll.end_s,
                                      "closed_loop": {"time_to_bank_s": {f"{bank:g}": t}}}, spec) for t in flown]
    gating = registered_criterion("roll_performance").gates(spec)
    level1 = [g.level == 1 for g in grades]
    i = max(range(n), key=lambda k: math.inf if flown[k] is None else flown[k])
    summary = {"bank_deg": bank, "level1_time_s": times[0], "gating": gating, "note": note,
               "command_deg": command_deg, "fraction_level1": sum(level1) / n,
               "worst": {"time_s": flown[i], "level": grades[i].level,
                         "factors": dict(zip(derivatives, map(float, factors[i])))}}
    lines = [() if ok or not gating else
             (f"{name}: roll performance {'not reached' if t is None else f'{t:.3f} s'} to {bank:g} deg with full "
              f"stick (Level 1 needs {times[0]:g} s)",) for ok, t in zip(level1, flown)]
    return summary, (level1 if gating else [True] * n), lines


def _models(problem, cspec, derivatives, factors):
    from fcs_design.plant.models import build_models

    out = []
    for row in factors:
        lon, lat, *_ = build_models(perturbed_problem(problem, dict(zip(derivatives, map(float, row)))), cspec)
        out.append((lon, lat))
    return out


def robustness(problem, gains_by_condition, spec=PerturbationSpec(), conditions=None, elements=None, vertices=False,
               command_gains=None):
    """Per condition, how the gains fare on every vertex of the derivative box and on the samples.

    Parameters
    ----------
    problem : fcs_design.io.problem.Problem
    gains_by_condition : dict
        condition name -> {gain: value}, as :func:`fcs_design.design.verify.check_design` takes.
    spec : PerturbationSpec
        The sampled set (its ``method`` decides: the random samples, or the vertices).
    conditions : iterable of str, optional
        Names of the conditions to assess (all by default).
    elements : fcs_design.laws.closed_loop.LoopElements, optional
        Actuators, washout, sensors and delay of the loop (ideal loops by default).
    vertices : bool
        Also evaluate every vertex of the box (2^k plants; skipped, with ``vertices`` None,
        beyond :data:`fcs_design.plant.perturbation.MAX_CHECK_VERTICES`).

    Returns
    -------
    tuple of ConditionRobustness
        ``fraction_level1``, ``samples`` and ``worst`` describe ``spec``'s set (the modal check,
        as before); ``sampled`` and ``vertices`` add the margins.

    Raises
    ------
    InputError
        When a condition brings its own state_space model (nothing to perturb).
    ValueError
        When a derivative named in ``spec`` is not a table column.
    """
    import time

    from fcs_design.laws.closed_loop import IDEAL

    elements = IDEAL if elements is None else elements
    wanted = None if conditions is None else set(conditions)
    chosen = [c for c in problem.conditions if wanted is None or c.name in wanted]
    for cspec in chosen:
        _require_tables(problem, cspec)
    factors = perturbation_factors(spec)
    corners = None
    if vertices and spec.method != "vertices" and 2 ** len(spec.derivatives) <= MAX_CHECK_VERTICES:
        corners = vertex_factors(spec.derivatives, spec.fraction)
    fq = problem.flying_qualities
    out = []
    for cspec in _progress(chosen, len(chosen), "robustness"):
        t0 = time.perf_counter()
        gains = gains_by_condition[cspec.name]
        command = None
        if command_gains and cspec.name in command_gains:
            command = (float(command_gains[cspec.name].get("aileron", 1.0)), getattr(problem, "pilot", None))
        sampled = _grade_set(spec.method, spec.derivatives, factors,
                             _models(problem, cspec, spec.derivatives, factors), cspec, gains, fq, elements, command)
        at_vertices = sampled if spec.method == "vertices" else None
        if corners is not None:
            at_vertices = _grade_set("vertices", spec.derivatives, corners,
                                     _models(problem, cspec, spec.derivatives, corners), cspec, gains, fq, elements,
                                     command)
        # fraction_level1 keeps its meaning (the modal check on the sampled set); the worst plant is
        # the modal check's unless a plant fails only its margins (then that one: it is worse)
        out.append(ConditionRobustness(
            name=cspec.name, method=spec.method, fraction=spec.fraction, samples=sampled.samples,
            seed=spec.seed if spec.method == "monte_carlo" else None,
            fraction_level1=sampled.fraction_level1, worst=sampled.worst,
            vertices=at_vertices, sampled=sampled, elapsed_s=time.perf_counter() - t0))
    return tuple(out)

