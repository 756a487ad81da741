"""The criteria graded on a closed loop's margins and equivalent systems, for solve and check alike.

The modal criteria are graded with the modes (:mod:`fcs_design.design.verify`); the
criteria that read the loop-at-a-time stability margins or the MIL-STD-1797A equivalent
systems are graded here, once those are computed. The equivalent systems are fitted in
the pipeline (never by the report), for real loops only (an ideal loop is of the
airframe's order: its modes are its equivalent system), and for the first
``max_conditions`` conditions (the ``equivalent_systems`` criterion's option).

The criteria written for augmented aircraft (issue 19) are graded here too, on the
pilot's input as the loop delivers it: the full-stick manoeuvres of
:mod:`fcs_design.qualities.authority` (flown with the actuators' limits, every condition,
open and closed loop; results.json's ``authority`` record) and the closed loops per
pilot input of :mod:`fcs_design.qualities.pilot_paths` (bandwidth, dropback). A gating
criterion among them that is not Level 1 somewhere makes the design not ``ready``
(``criteria_ok``), with a diagnosis line.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["LoopCriteria", "LoopGrading", "grade_loop_criteria", "start_loop_work", "finish_loop_checks"]

_PATH_BLOCK = 64        # conditions whose pilot paths are built and primed at once: the stacked temporaries stay ~20 MB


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
    values : dict
        condition -> {criterion: {value name: number}} (the criteria's extra values).
    authority : dict
        The full-stick manoeuvres flown (:func:`fcs_design.qualities.authority.condition_authority`).
    criteria_ok : bool
        Every other gating loop criterion (roll performance) Level 1 everywhere.
    failures : tuple of str
        One line per gating loop criterion (beyond the margins) not Level 1 at a condition.
    unverified : tuple of str
        One line per criterion that would gate but is not Level 1 on bounds it could not verify
        for this spec (roll performance for Class IV): reported as warnings, not gating.
    """

    grades: dict
    equivalents: dict
    equivalents_fitted: tuple
    equivalents_max_conditions: int | None
    margins_ok: bool
    values: dict = None
    authority: dict = None
    criteria_ok: bool = True
    failures: tuple = ()
    unverified: tuple = ()      # lines: criteria not Level 1 on bounds that could not be verified (not gating)


def _equivalents(problem, checks):
    from fcs_design.qualities.criteria import registered_criterion, selected

    spec = problem.flying_qualities
    if problem.loop.ideal or not any(c.name == "equivalent_systems" for c in selected(spec)):
        return {}, None
    from fcs_design.qualities.equivalent_systems import condition_equivalents    # after: ideal loops need none
    limit = registered_criterion("equivalent_systems").max_conditions(spec)
    return {c.name: condition_equivalents(c.closed_loop, spec) for c in checks[:limit]}, limit


def _needs_beyond_modes(spec):
    from fcs_design.qualities.criteria import selected

    return {n for c in selected(spec) for n in c.needs} - {"modes"}


def _flown(problem, analysis, gains, needs, command_gains=None, prefilters=None):
    from fcs_design.qualities.authority import condition_authority

    if analysis is None or "authority" not in needs:
        return {}
    return condition_authority(analysis, gains, problem.loop, command_gains=command_gains or None,
                               pilot=getattr(problem, "pilot", None), prefilters=prefilters or None)


def start_loop_work(problem, analysis, gains, command_gains=None, prefilters=None):
    """The loop checks' work that reads the gains only, not the check's modes: the full-stick
    manoeuvres (``"authority"``), the shipped manoeuvres (``"responses"``) and the stability
    margins (``"margins"``), a :class:`fcs_design.forked.Pending` (a forked worker's at envelope
    scale, so that it can start before the independent check: :func:`finish_loop_checks`)."""
    from fcs_design import forked
    from fcs_design.qualities.margins import design_margins
    from fcs_design.qualities.time_response import condition_responses

    needs = _needs_beyond_modes(problem.flying_qualities)
    return forked.start({"authority": lambda: _flown(problem, analysis, gains, needs, command_gains, prefilters),
                         "responses": lambda: condition_responses(analysis, gains, problem.loop,
                                                                  command_gains=command_gains or None,
                                                                  prefilters=prefilters or None),
                         "margins": lambda: design_margins(analysis, gains, problem.loop)}, len(gains))


def finish_loop_checks(work, problem, checks, analysis, command_gains=None, prefilters=None):
    """(:class:`LoopCriteria`, margins, responses) of the checked conditions, with the work
    :func:`start_loop_work` started on their gains (closed here).

    The equivalent systems are fitted here meanwhile; once the manoeuvres are flown, a second
    worker is forked (with them and the check in hand) to grade the pilot paths' blocks from
    the back while this process grades them from the front (:class:`LoopGrading`)."""
    from fcs_design import forked

    grading = LoopGrading(problem, checks, analysis, command_gains, prefilters)
    helpers, got = [], {}

    def flown():
        grading._flown = work.get("authority")
        helpers.append(forked.start({"pilot_paths": grading.worker_share}, len(checks)))
        return grading._flown

    def margins():
        if "margins" not in got:
            got["margins"] = work.get("margins")
        return got["margins"]

    try:
        criteria = grading.grade(margins, flown=flown, helped=lambda: helpers[0].get("pilot_paths"))
        return criteria, margins(), work.get("responses")
    finally:
        for h in helpers:
            h.close()
        work.close()


def _failure(name, condition, grade):
    from fcs_design.qualities.criteria import registered_criterion

    c = registered_criterion(name)
    worst = min(grade.checks, key=lambda k: k.margin) if grade.checks else None
    what = "" if worst is None else (f": {worst.parameter} = "
                                     + ("n/a" if worst.value is None else f"{worst.value:.4g}")
                                     + f", Level 1 needs {worst.level1_bound}")
    return f"{condition}: {c.title} ({c.source}) Level {grade.level}{what}"


# the evidence of the criteria written for augmented aircraft (issue 19): each has an entry per condition
_COCKPIT = frozenset({"authority", "pilot_paths"})


def _not_graded(criterion, why):
    from fcs_design.qualities.flying_qualities import mode_grade

    return mode_grade(criterion.name, [], [f"not graded: {why}"])


def _inapplicable(spec):
    """{name: level-None grade} of the selected cockpit criteria that do not apply to this class,
    category and flight phase (bandwidth in Category B, the roll-ratchet guard outside Class IV),
    so that results.json and the report say so rather than leave them out."""
    from fcs_design.qualities.criteria import selection

    where = f"Class {spec.aircraft_class}, Category {spec.category}" + (
        f", Flight Phase {spec.flight_phase}" if getattr(spec, "flight_phase", None) else "")
    return {c.name: _not_graded(c, f"does not apply to {where} ({c.source})")
            for c in selection(spec) if set(c.needs) & _COCKPIT and not c.applies(spec)}


def _trim_speed(condition):
    """(U0 [m/s], g [m/s^2]) of a condition's trim, or (None, None) (a user's model without one)."""
    trim = None if condition is None else getattr(condition, "condition", None)
    return (None, None) if trim is None else (trim.airspeed_mps, trim.gravity_mps2)


def grade_loop_criteria(problem, checks, margins, analysis=None, command_gains=None, prefilters=None, flown=None):
    """Grade the loop criteria (margins, equivalent systems, the pilot's) of every checked condition.

    Parameters
    ----------
    problem : fcs_design.io.problem.Problem
    checks : tuple of fcs_design.design.verify.ConditionCheck
    margins : dict
        condition -> {loop: LoopMargins}.
    analysis : fcs_design.qualities.analysis.ProblemAnalysis, optional
        The open-loop analysis the checks closed: without it the criteria that read the
        pilot's manoeuvres and paths have no evidence and are not graded.
    command_gains : dict, optional
        condition -> {surface: K_c}: the command path the pilot flies through (default 1).
    prefilters : dict, optional
        condition -> {surface: (T_lead, T_lag)}: the pilot's prefilters in the pilot paths (default none).
    flown : callable, optional
        Returns the full-stick manoeuvres flown (what :meth:`LoopGrading.authority` gives), asked for once the
        equivalent systems are fitted (a forked worker may be flying them meanwhile: :mod:`fcs_design.forked`).
    """
    return LoopGrading(problem, checks, analysis, command_gains, prefilters).grade(margins, flown)


class _Blocks:
    """The blocks of conditions still to grade, claimed one at a time: this process from the
    front, a forked worker (which inherits the shared counters at the fork) from the back."""

    def __init__(self, n, shared=True):
        import threading

        if not shared:      # no worker will be forked (fcs_design.forked.start): nothing to share
            self.bounds, self.lock = [0, n], threading.Lock()
            return
        import multiprocessing

        try:
            self.bounds = multiprocessing.RawArray("i", [0, n])     # [next from the front, end of the unclaimed]
            self.lock = multiprocessing.Lock()
        except (OSError, ImportError):      # no shared semaphores here: nor a worker (forked.start runs it here)
            self.bounds, self.lock = [0, n], threading.Lock()

    def claim(self, front):
        """The next block's index, or None when every block is claimed."""
        if not self.lock.acquire(timeout=10.0):     # a worker killed inside the lock: the rest is this process's
            return None if not front else self._take_front()
        try:
            return self._take_front() if front else self._take_back()
        finally:
            self.lock.release()

    def _take_front(self):
        lo, hi = self.bounds
        if lo >= hi:
            return None
        self.bounds[0] = lo + 1
        return lo

    def _take_back(self):
        lo, hi = self.bounds
        if lo >= hi:
            return None
        self.bounds[1] = hi - 1
        return hi - 1


class LoopGrading:
    """The loop criteria of every checked condition, graded here and, at envelope scale, by a forked worker too.

    The criteria that read the pilot's paths or manoeuvres only (not the margins, not the
    equivalent systems) are graded :data:`_PATH_BLOCK` conditions at a time, each block
    by whichever process claims it: this process from the first block on (:meth:`grade`),
    a forked worker (:meth:`worker_share`, after :meth:`authority` and whatever else it was
    given) from the last block back, until they meet; the margins' and equivalent systems'
    criteria are graded here. Every block is graded with the same code on the same inputs
    wherever it is, so the grades are those of one process grading them all (which it does
    where there is no worker, or where the worker failed).
    """

    def __init__(self, problem, checks, analysis=None, command_gains=None, prefilters=None):
        from fcs_design import forked
        from fcs_design.qualities.criteria import selected

        self.problem, self.checks, self.analysis = problem, tuple(checks), analysis
        self.command_gains, self.prefilters = command_gains, prefilters
        spec = problem.flying_qualities
        self.needs = _needs_beyond_modes(spec)
        self.chosen = [c for c in selected(spec) if set(c.needs) - {"modes"}]
        # graded in the blocks (wherever they are graded): what reads neither margins nor equivalent systems
        self.in_blocks = [c for c in self.chosen if not set(c.needs) & {"margins", "equivalent_systems"}]
        self.conditions = {} if analysis is None else {c.name: c for c in analysis.conditions}
        self.blocks = _Blocks(-(-len(self.checks) // _PATH_BLOCK),
                              shared=len(self.checks) >= forked.PARALLEL_MIN_CONDITIONS)
        self._flown = None

    def authority(self):
        """The full-stick manoeuvres flown (empty where no selected criterion reads them), once per process."""
        if self._flown is None:
            self._flown = _flown(self.problem, self.analysis, {c.name: c.gains for c in self.checks}, self.needs,
                                 self.command_gains, self.prefilters)
        return self._flown

    def worker_share(self):
        """{block: its grades} of the blocks claimed from the back (a forked worker's part)."""
        authority = self.authority()
        out = {}
        while (b := self.blocks.claim(front=False)) is not None:
            out[b] = self._block(b, authority)
        return out

    def _evidence(self, c, authority, margins=None, equivalents=None, paths=None):
        from fcs_design.qualities.authority import authority_record
        from fcs_design.qualities.criteria import Evidence

        modal = c.closed_loop
        return Evidence(modal.longitudinal_modes, modal.lateral_modes,
                        None if modal.longitudinal is None else modal.longitudinal.n_alpha_g_per_rad,
                        modal.longitudinal, modal.lateral, margins, equivalents,
                        authority_record(authority, c.name) if authority else None, paths,
                        getattr(self.problem, "pilot", None), *_trim_speed(self.conditions.get(c.name)))

    def _block(self, b, authority):
        """{condition: [(criterion, grade, values)]} of block b's conditions, for the criteria graded in blocks."""
        from fcs_design.qualities.pilot_paths import pilot_paths, prime_paths

        problem, command_gains, prefilters = self.problem, self.command_gains, self.prefilters
        rows = self.checks[b * _PATH_BLOCK:(b + 1) * _PATH_BLOCK]
        block = {}
        if "pilot_paths" in self.needs:
            # the pilot paths of a block of conditions built and primed together (batched numpy), then dropped
            block = {d.name: pilot_paths(self.conditions[d.name], d.gains, problem.loop,
                                         (command_gains or {}).get(d.name), (prefilters or {}).get(d.name),
                                         problem.pilot)
                     for d in rows if d.name in self.conditions}
            prime_paths([p for ps in block.values() for p in ps.values()])
            for criterion in self.chosen:
                if hasattr(criterion, "measure_many"):       # criteria that batch over conditions (OLOP)
                    criterion.measure_many(list(block.values()))
        return {c.name: _graded(self.in_blocks, self._evidence(c, authority, paths=block.pop(c.name, None)),
                                self.problem.flying_qualities) for c in rows}

    def grade(self, margins, flown=None, helped=None):
        """The :class:`LoopCriteria`; ``margins`` (condition -> {loop: LoopMargins}, or a callable returning
        them, asked for once the blocks are graded), ``flown`` returns the manoeuvres (default
        :meth:`authority`), ``helped`` the worker's :meth:`worker_share` (default none: every block graded here)."""
        from fcs_design.qualities.criteria import registered_criterion

        spec = self.problem.flying_qualities
        equivalents, limit = _equivalents(self.problem, self.checks)
        authority = flown() if flown is not None else self.authority()
        done = {}
        while (b := self.blocks.claim(front=True)) is not None:
            done[b] = self._block(b, authority)
        theirs = helped() if helped is not None else {}
        for b in range(-(-len(self.checks) // _PATH_BLOCK)):
            if b not in done:       # the worker's (or, where it failed, graded here now)
                done[b] = theirs[b] if b in theirs else self._block(b, authority)
        in_blocks = {name: g for part in done.values() for name, g in part.items()}
        margins = margins() if callable(margins) else margins
        here = [c for c in self.chosen if c not in self.in_blocks]
        inapplicable = _inapplicable(spec)
        grades, values, ok, failures, unverified = {}, {}, True, [], []
        for c in self.checks:
            evidence = self._evidence(c, authority, margins.get(c.name), equivalents.get(c.name)) if here else None
            by_name = {name: (g, v) for name, g, v in
                       _graded(here, evidence, spec) + in_blocks[c.name]}
            graded, extra = dict(inapplicable), {}
            for criterion in self.chosen:       # in the criteria's order, wherever each was graded
                if criterion.name not in by_name:
                    continue
                grade, v = by_name[criterion.name]
                graded[criterion.name] = grade
                if v:
                    extra[criterion.name] = v
            grades[c.name], values[c.name] = graded, extra
            ok = ok and all(g.level == 1 for name, g in graded.items()
                            if registered_criterion(name).gates(spec) and "margins" in registered_criterion(name).needs)
            short = [(name, g) for name, g in graded.items() if "margins" not in registered_criterion(name).needs
                     and g.level is not None and g.level != 1]
            failures += [_failure(name, c.name, g) for name, g in short if registered_criterion(name).gates(spec)]
            # a criterion below Level 1 that does not gate here (its bounds for this spec, or its
            # boundaries at all, could not be verified: bandwidth, dropback, 3.3.2.2-3.3.2.3): said, not gating
            unverified += [_failure(name, c.name, g) + ": its bounds are unverified, so it does not gate"
                           + (f" ({registered_criterion(name).remedy})" if registered_criterion(name).remedy else "")
                           for name, g in short if not registered_criterion(name).gates(spec)]
        return LoopCriteria(grades, equivalents, tuple(equivalents), limit, ok, values, authority, not failures,
                            tuple(failures), tuple(unverified))


def _graded(criteria, evidence, spec):
    """[(criterion, grade, values or None)] of ``criteria`` on one condition's evidence."""
    out = []
    for criterion in criteria:
        grade = criterion.evaluate(evidence, spec) if all(evidence.has(n) for n in criterion.needs) else None
        if grade is None and not set(criterion.needs) & _COCKPIT:
            continue            # the margins and equivalent systems say their own absence
        if grade is None:       # said, not left out: every selected cockpit criterion has an entry per condition
            out.append((criterion.name, _not_graded(criterion, "its evidence is not there at this condition "
                                                    f"(it reads {', '.join(sorted(criterion.needs))}: e.g. an axis "
                                                    "not modelled, or a surface the loop does not command)"), None))
            continue
        out.append((criterion.name, grade, criterion.graded_values(evidence, grade, spec)))
    return out
