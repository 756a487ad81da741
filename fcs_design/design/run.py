"""The design run: open-loop analysis, one optimisation over all conditions, independent check.

Its phases are public and timed, each a function: :func:`~fcs_design.qualities.analysis.analyze_problem`
(the models), :func:`build_plants` (the closed-loop structures), a designer's
``design`` (build and solve), :func:`~fcs_design.design.verify.check_design` (the
independent check); :func:`solve_problem` runs them in order.

If the design does not reach Level 1 everywhere by the independent check, a relaxed
problem (slacks on every bound, minimising the total violation) says which
requirement fails where and by how much, and its gains show the best level reached.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from dataclasses import dataclass

import numpy as np

from fcs_design.design.designer import AxisPlants, Plants
from fcs_design.design.targets import design_targets
from fcs_design.design.verify import check_design
from fcs_design.errors import InputError
from fcs_design.laws.closed_loop import build
from fcs_design.laws.registry import LAWS
from fcs_design.qualities.analysis import analyze_problem
from fcs_design.qualities.flying_qualities import WORSE_THAN_LEVEL_3, level_bounds

__all__ = ["SolveOutcome", "Timings", "build_plants", "per_condition", "solve_problem",
           "modelled_axes_only"]


@dataclass(frozen=True)
class Timings:
    """Wall-clock time of each phase of a solve [s]."""

    models_s: float
    build_s: float
    solve_s: float
    verify_s: float


@dataclass(frozen=True)
class SolveOutcome:
    """Everything a solve produced.

    ``checks`` and ``all_level1`` come from :mod:`fcs_design.design.verify` only.
    ``design`` is the designer's result of the gains reported: the Level 1 design, or
    the relaxed one when Level 1 was not reached (then ``first_attempt`` is the failed one).
    """

    analysis: object
    config: object
    targets: object
    design: object
    first_attempt: object
    checks: tuple
    all_level1: bool
    diagnosis: tuple
    plants: Plants | None = None
    timings: Timings | None = None
    warnings: tuple = ()           # Level 1 holds, but the design margin or a gain limit says otherwise
    robustness: tuple = ()         # design.robustness.ConditionRobustness on fresh samples (design.robust)
    certificates: tuple = ()       # design.certificate.AxisCertificate per condition and axis (design.robust)
    margins: dict | None = None    # condition -> {loop: LoopMargins} (fcs_design.qualities.margins)
    margins_ok: bool = True        # >= 6 dB and 45 deg on every loop (MIL-F-9490D)
    responses: dict | None = None  # manoeuvre -> open/closed-loop responses (fcs_design.qualities.time_response)
    loop_criteria: object = None   # design.loop_criteria.LoopCriteria: margin and equivalent-system criteria

    saturated: tuple = ()          # lines: a closed-loop surface a manoeuvre holds on a limit (time_response)

    @property
    def ready(self):
        """Level 1 by the independent check, the stability margins and the gating loop criteria met, and no
        surface held on a limit: the exit code."""
        return self.all_level1 and self.margins_ok and self.criteria_ok and not self.saturated

    # cached: the export and the record read them once per condition (a property rebuilding the
    # whole table at each read made the output step quadratic: 8.5 s at 3000 conditions)
    @functools.cached_property
    def command_gains(self):
        """condition -> {surface: K_c} of every declared pilot axis ({} without a ``pilot:`` section):
        the designed gain where the designer chose it, else the problem's fixed one."""
        return _command_gains(self.analysis, self.design, [c.name for c in self.checks])

    @functools.cached_property
    def prefilters(self):
        """condition -> {surface: (T_lead, T_lag) [s]} of every pilot prefilter ({} without one): the
        designed one where the design run set it, else the problem's fixed one."""
        return _prefilters(self.analysis, self.design, [c.name for c in self.checks])

    @property
    def criteria_ok(self):
        """Every gating loop criterion beyond the margins (roll performance) Level 1 everywhere."""
        return self.loop_criteria is None or self.loop_criteria.criteria_ok
    between: tuple = ()        # design.between.BetweenCheck: the points checked between design points
    added: tuple = ()          # names of the design points added where a point between failed
    total_time_s: float | None = None   # wall-clock time of the whole solve, every round [s]
    phase_times_s: tuple = ()   # (phase, seconds) of solve_problem: design and check, loop checks, robustness, ...


def _pilot_design(analysis, design, attribute):
    """(the problem's declared pilot side, the design's ``attribute`` {surface: per-condition values}),
    or (None, {}) without a ``pilot:`` section."""
    pilot = getattr(analysis.problem, "pilot", None)
    if pilot is None or not pilot.declared:
        return None, {}
    return pilot, getattr(design, attribute, None) or {}


def _command_gains(analysis, design, names):
    """:attr:`SolveOutcome.command_gains` of a design at the conditions ``names`` (in the check's order)."""
    pilot, designed = _pilot_design(analysis, design, "command_gains")
    if pilot is None:
        return {}
    return {name: {a.surface: (float(designed[a.surface][i]) if a.surface in designed else a.command_gain)
                   for a in pilot.axes} for i, name in enumerate(names)}


def _prefilters(analysis, design, names):
    """:attr:`SolveOutcome.prefilters` of a design at the conditions ``names`` (in the check's order)."""
    pilot, designed = _pilot_design(analysis, design, "prefilters")
    if pilot is None:
        return {}
    out = {}
    for i, name in enumerate(names):
        row = {}
        for a in pilot.axes:
            if a.surface in designed and i < len(designed[a.surface]):
                row[a.surface] = tuple(float(x) for x in designed[a.surface][i])
            elif isinstance(a.prefilter, tuple):
                row[a.surface] = a.prefilter
        if row:
            out[name] = row
    return out


def build_plants(analysis, config, elements=None):
    """Every condition's closed-loop structure, stacked for a designer.

    Parameters
    ----------
    analysis : fcs_design.qualities.analysis.ProblemAnalysis
    config : fcs_design.design.config.DesignConfig
    elements : fcs_design.laws.closed_loop.LoopElements, optional
        Default: the problem's own ``loop``.

    Raises
    ------
    InputError
        When a condition lacks a model of an axis whose gains are designed, or a model
        lacks the surface or the state a law needs.
    """
    problem = analysis.problem
    elements = problem.loop if elements is None else elements
    axes = {}
    for axis in ("longitudinal", "lateral"):
        gains = config.gains_of(axis)
        if not gains:
            continue
        loops, modes = [], []
        for c in analysis.conditions:
            model = getattr(c.open_loop, axis)
            where = f"{c.spec.field_path}.state_space.{axis}"
            if model is None:
                raise InputError(f"the design feeds back {', '.join(gains)} but condition '{c.name}' has no "
                                 f"{axis} model", file=problem.path, field=c.spec.field_path)
            surfaces = tuple(dict.fromkeys(LAWS[g].surface for g in gains))
            missing = [s for s in surfaces if s not in model.inputs]
            if missing:
                raise InputError(f"the designer needs inputs named {', '.join(surfaces)}, got "
                                 f"{list(model.inputs)}", file=problem.path, field=f"{where}.inputs")
            if axis == "longitudinal" and not model.n_alpha_g_per_rad:
                raise InputError("the design grades CAP and needs n_alpha (g/rad)", file=problem.path,
                                 field=f"{where}.n_alpha")
            loops.append(build(model, gains, elements))
            modes.append(getattr(c.open_loop, "longitudinal_modes" if axis == "longitudinal" else "lateral_modes"))
        axes[axis] = AxisPlants(axis, tuple(loops), tuple(modes))
    conditions = analysis.conditions
    lon_models = [c.open_loop.longitudinal for c in conditions]
    n_alpha = (np.array([m.n_alpha_g_per_rad for m in lon_models], dtype=float)
               if "longitudinal" in axes else None)
    return Plants(names=tuple(c.name for c in conditions),
                  dynamic_pressure_pa=np.array([c.condition.dynamic_pressure_pa for c in conditions]),
                  mach=np.array([c.condition.mach for c in conditions]),
                  altitude_m=np.array([c.condition.altitude_m for c in conditions]),
                  n_alpha_g_per_rad=n_alpha,
                  surface_limits_rad=tuple((a.surface, float(a.position_limit_rad)) for a in elements.actuators
                                           if a.position_limit_rad), **axes)


def robust_plants(problem, analysis, config, elements=None):
    """The conditions' plants followed by every condition's perturbed plants (``design.robust``).

    Each perturbed plant is the condition's models rebuilt from tables whose derivatives
    are scaled (:mod:`fcs_design.plant.perturbation`), flying its condition's gains.
    """
    from fcs_design.plant.perturbation import perturbed_models
    from fcs_design.qualities.analysis import ConditionAnalysis, ProblemAnalysis, analyze_models

    spec = config.robust.design_spec()
    extra, group = [], list(range(len(analysis.conditions)))
    for k, c in enumerate(analysis.conditions):
        for i, (_, lon, lat) in enumerate(perturbed_models(problem, c.spec, spec)):
            cspec = dataclasses.replace(c.spec, name=f"{c.name}~{i + 1}")
            extra.append(ConditionAnalysis(cspec, c.extrapolation, c.approximations,
                                           analyze_models(lon, lat, problem.flying_qualities)))
            group.append(k)
    augmented = ProblemAnalysis(problem, tuple(analysis.conditions) + tuple(extra))
    return dataclasses.replace(build_plants(augmented, config, elements), group=tuple(group))


def per_condition(result, names):
    """A design result's gains as {condition: {gain: value}}."""
    return {name: {g: float(v[i]) for g, v in result.gains.items()} for i, name in enumerate(names)}


def _designer(designer, config, problem):
    """The designer to run: the one given (an object, or a registry name), else the problem's ``design.designer``.

    Returns (designer, warnings, config): a designer that cannot pose the stability margins
    has them checked only, and says so; a designer named in place of the file's reads its
    own section of the file (``config.designer_sections``), not the file's designer's.
    """
    from fcs_design.design.designers import designer_entry, make_designer

    if designer is not None and not isinstance(designer, str):
        return designer, (), config
    if isinstance(designer, str) and designer_entry(designer).name != config.designer:
        config = dataclasses.replace(config, designer=designer_entry(designer).name,
                                     designer_settings=dict(config.designer_sections.get(designer, ())))
    made, entry = make_designer(config, problem.path)
    warnings = ()
    if config.margins_designed and "margins" not in entry.capabilities:
        warnings = (f"the {entry.name} designer cannot pose the stability margins: they are checked, "
                    "not designed for",)
    return made, warnings, config


def solve_problem(problem, analysis=None, designer=None):
    """Design and independently check the gains of a problem (see :func:`_solve`); with
    ``design.robust``, the gains are then graded on fresh perturbed plants."""
    t0 = time.perf_counter()
    try:
        outcome = _solve(problem, analysis, designer)
        t1 = time.perf_counter()
        outcome = _with_loop_checks(outcome, outcome.analysis.problem)     # a designer's compensators included
    finally:
        _discard_early()    # a worker started for gains that were not the outcome's
    t2 = time.perf_counter()
    phases = (("design and check", t1 - t0), ("margins and responses", t2 - t1))
    robust = outcome.config.robust
    if robust is None:
        return dataclasses.replace(outcome, phase_times_s=phases)
    from fcs_design.design.robustness import robustness

    gains = {c.name: c.gains for c in outcome.checks}
    from fcs_design.design.certificate import certificates

    fresh = robustness(problem, gains, robust.check_spec(), elements=problem.loop, vertices=robust.check_vertices,
                       command_gains=outcome.command_gains)
    t3 = time.perf_counter()
    certified = certificates(problem, outcome.checks, robust, problem.loop)
    t4 = time.perf_counter()
    phases += (("robustness", t3 - t2), ("certificate", t4 - t3))
    return dataclasses.replace(outcome, robustness=tuple(fresh), certificates=certified, phase_times_s=phases)


def _solve(problem, analysis=None, designer=None):
    """Design and independently check the gains of a problem.

    With ``design.interpolation: altitude_mach`` Level 1 is also checked between the
    design points, and failing points are added as design points
    (:func:`fcs_design.design.between.refine`); the outcome's conditions then
    include them.

    Parameters
    ----------
    problem : fcs_design.io.problem.Problem
    analysis : fcs_design.qualities.analysis.ProblemAnalysis, optional
        The open-loop analysis, if already done.
    designer : fcs_design.design.designer.Designer, optional
        Default: :class:`~fcs_design.design.pole_matching.PoleMatching`.

    Returns
    -------
    SolveOutcome
    """
    import dataclasses

    t0 = time.perf_counter()
    outcome = _solve_once(problem, analysis, designer)
    if problem.design.interpolation == "altitude_mach":
        from fcs_design.design.between import refine

        outcome = refine(problem, outcome, _solve_once, designer)
    return dataclasses.replace(outcome, total_time_s=time.perf_counter() - t0)


def _solve_once(problem, analysis=None, designer=None):
    t0 = time.perf_counter()
    analysis = analysis or analyze_problem(problem)
    config = modelled_axes_only(problem.design, analysis)
    spec = problem.flying_qualities
    targets = design_targets(level_bounds(spec, 1), config.margin, config.roll_time_constant_min_s, spec)
    plants = (robust_plants(problem, analysis, config) if config.robust is not None
              else build_plants(analysis, config))
    plants = dataclasses.replace(plants, command=command_design(problem, config, plants),
                                 bandwidth=bandwidth_design(problem, config, plants))
    models_s = time.perf_counter() - t0
    designer, cannot, config = _designer(designer, config, problem)
    first, fallback, plants = _design_posing_bandwidth(designer, plants, targets, config)
    problem, analysis = with_compensators(problem, analysis, first)   # the rounds fly what was designed
    note = first.report.get("pitch_bandwidth")
    first, plants = _with_roll_performance(problem, analysis, designer, plants, targets, config, first)
    if note and "pitch_bandwidth" not in first.report:      # a re-solve of the roll rounds keeps the note
        first = dataclasses.replace(first, report=dict(first.report, pitch_bandwidth=note))
    first, plants = _with_bank_oscillation(problem, analysis, designer, plants, targets, config, first)
    first, plants = _with_pitch_command_path(problem, analysis, designer, plants, targets, config, first)
    first, plants = _roll_performance_again(problem, analysis, designer, plants, targets, config, first)
    fallback = cannot + fallback + _round_warnings(first, targets)
    t1 = time.perf_counter()
    names = tuple(c.name for c in analysis.conditions)
    gains = per_condition(first, names)
    # the loop checks' gain-only work started now, in a forked worker at envelope scale, in case these
    # gains pass (used by _with_loop_checks only if they are the outcome's)
    _start_early(analysis, first, names, gains)
    checks = check_design(analysis, gains, spec, problem.loop)
    verify_s = time.perf_counter() - t1
    timings = Timings(models_s, first.build_time_s, first.solve_time_s, verify_s)
    fallback = fallback + _not_posed(first, targets)
    if first.success and all(c.level1 for c in checks):
        return SolveOutcome(analysis, config, targets, first, None, checks, True, (), plants, timings,
                            fallback + _limit_warnings(checks, config))
    _discard_early()        # not these gains after all
    relaxed = designer.design(plants, targets, config, relaxed=True)
    checks = check_design(analysis, per_condition(relaxed, names), spec, problem.loop)
    all_level1 = all(c.level1 for c in checks)   # the relaxed design may still make it
    if all_level1:
        # Level 1 holds by the independent check: what failed was the margin, not Level 1
        warnings = tuple(f"{name}: design margin not kept: {targets.requirements[requirement].label} short of its "
                         f"design target by {amount:.3g} (normalised by its Level 1 bound); Level 1 holds by "
                         f"the independent check" for name, requirement, amount in relaxed.violations)
        if first.success:
            warnings = ("the optimiser reported success but the independent eigenvalue check disagrees; "
                        "the relaxed design's gains, which it passes, are reported",) + warnings
        warnings += fallback + _limit_warnings(checks, config)
        return SolveOutcome(analysis, config, targets, relaxed, first, checks, True, (), plants, timings, warnings)
    diagnosis = []
    if not first.success:
        diagnosis.append(f"the Level 1 design problem ({config.schedule} schedule) has no solution: "
                         f"{first.summary}")
    elif _poses_nothing(first, targets):
        diagnosis.append(f"the {first.designer} designer poses none of the Level 1 bounds: the independent "
                         "eigenvalue check finds its gains short of Level 1")
    else:
        diagnosis.append("the optimiser reported success but the independent eigenvalue check disagrees")
    for name, requirement, amount in relaxed.violations:
        label = targets.requirements[requirement].label
        diagnosis.append(f"{name}: {label} violated by {amount:.3g} (normalised by its Level 1 bound, "
                         f"design margin {config.margin:g} included)")
    for c in checks:
        diagnosis.extend(c.failures)
        level = c.closed_loop.grade.level
        diagnosis.append(f"{c.name}: best level reached {'worse than 3' if level == WORSE_THAN_LEVEL_3 else level}")
    return SolveOutcome(analysis, config, targets, relaxed, first, checks, False, tuple(diagnosis),
                        plants, timings, _not_posed(first, targets) + _limit_warnings(checks, config))


def with_compensators(problem, analysis, result):
    """(problem, analysis) whose loop holds the dynamic compensators a design adds (LQG/LTR), else as given.

    Everything after the design (check, margins, responses, exports, report) reads the
    loop from ``analysis.problem``, so the compensator is closed wherever the laws are.
    """
    if not getattr(result, "compensators", ()):
        return problem, analysis
    loop = dataclasses.replace(problem.loop, compensators=tuple(result.compensators))
    problem = dataclasses.replace(problem, loop=loop)
    return problem, dataclasses.replace(analysis, problem=problem)


# Re-solves of the command gain with a tightened design time where the saturating
# simulation banks slower than the design target (the exchange method's count)
ROLL_ROUNDS = 4
# the flown time may exceed the design target by this fraction before a re-solve
ROLL_TOLERANCE = 0.002


def command_design(problem, config, plants):
    """The command gain to design with the dampers (:class:`~fcs_design.design.designer.CommandDesign`),
    or None: a ``pilot:`` axis asking for it, a roll-performance table for the spec, the
    lateral axis designed.

    The requirement is MIL-F-8785C 3.3.4's (:func:`~fcs_design.qualities.criteria.roll_performance.roll_requirement`):
    full stick banks the table's angle by its Level 1 time, less the design margin."""
    from fcs_design.design.designer import CommandDesign
    from fcs_design.qualities.authority import pilot_command_rad
    from fcs_design.qualities.criteria.roll_performance import roll_requirement

    pilot = getattr(problem, "pilot", None)
    surface = None if pilot is None else pilot.designed_surface
    if surface is None or plants.lateral is None or surface not in plants.lateral.loops[0].command:
        return None
    requirement = roll_requirement(problem.flying_qualities)
    if requirement is None:
        return None
    bank_deg, times, _ = requirement
    axis = pilot.of(surface)
    return CommandDesign(surface, pilot_command_rad(surface, problem.loop, pilot=pilot), np.radians(bank_deg),
                         np.full(plants.size, times[0] * (1.0 - config.margin)), axis.command_gain,
                         tuple(axis.command_gain_limits))


def flown_time_to_bank(problem, analysis, names, gains, command_gains, bank_deg):
    """condition -> the time [s] full stick banks ``bank_deg`` in the saturating simulation (None: never)."""
    from fcs_design.qualities.authority import AUTHORITY_MANOEUVRES, condition_authority, time_to_bank_s

    roll = tuple(m for m in AUTHORITY_MANOEUVRES if m.name == "full_stick_roll")
    # timed as each block is flown (only the first few histories are kept)
    flown = condition_authority(analysis, gains, problem.loop, roll, command_gains=command_gains,
                                pilot=problem.pilot, per_row=lambda r, k: time_to_bank_s(r.time_s, r.states["phi"][k],
                                                                                         bank_deg))["full_stick_roll"]
    return dict(zip(flown["conditions"], flown["records"]["closed_loop"]))


def _with_roll_performance(problem, analysis, designer, plants, targets, config, first):
    """The design whose full-stick roll, flown with the limits, meets the design time.

    The designer poses the roll performance through the linear response; the check is
    the saturating simulation of :mod:`fcs_design.qualities.authority`. Where a
    condition's flown time exceeds the design target, its design time is tightened by
    their ratio and the whole design re-solved (at most :data:`ROLL_ROUNDS` times), as
    the stability margins' exchange method re-solves with the points it found. The
    rounds are recorded in the design's report (``roll_performance``).
    """
    command = plants.command
    if command is None or not first.command_gains or not first.success:
        return first, plants
    names = tuple(c.name for c in analysis.conditions)
    goal = float(command.time_s[0])
    bank_deg = float(np.degrees(command.bank_rad))
    group = np.arange(plants.size) if plants.group is None else np.asarray(plants.group)
    times = np.array(command.time_s, dtype=float)
    rounds, history = 0, []
    while True:
        gains = per_condition(first, names)
        kc = {n: {command.surface: float(first.command_gains[command.surface][i])} for i, n in enumerate(names)}
        flown = flown_time_to_bank(problem, analysis, names, gains, kc, bank_deg)
        history.append({"design_time_s": {n: round(float(times[i]), 6) for i, n in enumerate(names)},
                        "command_gain": {n: round(kc[n][command.surface], 6) for n in names},
                        "flown_time_s": {n: None if flown[n] is None else round(flown[n], 6) for n in names}})
        slow = [i for i, n in enumerate(names) if flown[n] is None or flown[n] > goal * (1.0 + ROLL_TOLERANCE)]
        if not slow or rounds == ROLL_ROUNDS:
            break
        for i in slow:
            times[group == i] = _tightened(history, names[i], goal)   # a condition's perturbed plants alike
        plants = dataclasses.replace(plants, command=dataclasses.replace(command, time_s=times.copy()))
        again, _ = _design_with_margins(designer, plants, targets, config, fallback=True)   # a failure keeps the last
        rounds += 1
        if not again.success:
            history.append({"failed": again.summary})
            break
        first = dataclasses.replace(again, build_time_s=first.build_time_s + again.build_time_s,
                                    solve_time_s=first.solve_time_s + again.solve_time_s)
    record = {"designed": "posed: full stick's linear closed-loop response banks the angle by the design time "
                          "(the command gain designed with the dampers); checked: the saturating simulation",
              "surface": command.surface, "bank_deg": bank_deg, "design_time_s": round(goal, 6),
              "rounds": rounds, "history": history}
    return dataclasses.replace(first, report=dict(first.report, roll_performance=record)), plants


def _tightened(history, name, goal):
    """The next design time of one condition: a secant step on (design time, flown time) toward
    the goal, from the ratio goal / flown at the first round; kept within [0.5, 1] of the last."""
    t1, f1 = history[-1]["design_time_s"][name], history[-1]["flown_time_s"][name]
    if f1 is None:
        return 0.8 * t1
    step = t1 * goal / f1
    if len(history) > 1 and history[-2]["flown_time_s"].get(name) is not None:
        t0, f0 = history[-2]["design_time_s"][name], history[-2]["flown_time_s"][name]
        if abs(f1 - f0) > 1e-9 and abs(t1 - t0) > 1e-9 and (f1 - f0) / (t1 - t0) > 0.05:
            step = t1 - (f1 - goal) * (t1 - t0) / (f1 - f0)
    return float(min(max(step, 0.5 * t1), t1))


# --- pitch-attitude bandwidth posed (MIL-STD-1797A 4.2.1.2), checked, re-solved where short -------

# Re-solves with a raised design frequency where the checked bandwidth falls short (the
# exchange method's count, as for the roll performance)
BANDWIDTH_ROUNDS = 4
# the design frequency is raised at most to this multiple of the Level 1 bandwidth
BANDWIDTH_CEILING = 3.0


def bandwidth_design(problem, config, plants):
    """The pitch bandwidth to pose (:class:`~fcs_design.design.designer.BandwidthDesign`), or None:
    ``design.pitch_bandwidth.designed``, the ``pitch_bandwidth`` criterion graded for the spec with a
    boundary for its category, and an elevator, θ and q in the designed longitudinal loops.

    The design frequency is the Level 1 bandwidth plus the design margin, ω_BW,min (1 + margin)."""
    from fcs_design.design.bandwidth_constraints import orientation
    from fcs_design.design.designer import BandwidthDesign

    goal = pitch_bandwidth_goal(problem)
    lon = plants.longitudinal
    if not config.bandwidth_designed or goal is None or lon is None:
        return None
    loop = lon.loops[0]
    if "elevator" not in loop.command or not {"theta", "q"} <= set(loop.states):
        return None
    sign = np.array([orientation(lp, {}, "elevator", "q") for lp in lon.loops])
    omega = np.full(plants.size, goal * (1.0 + config.margin))
    return BandwidthDesign("elevator", "theta", "q", omega, sign, _pitch_path_factor(problem, plants.size, omega))


def pitch_bandwidth_goal(problem):
    """The Level 1 ω_BW minimum [rad/s] for the spec, or None (not graded, or no boundary for the category)."""
    from fcs_design.qualities.criteria import selected
    from fcs_design.qualities.criteria.bandwidth import BANDWIDTH_BOUNDS

    spec = problem.flying_qualities
    if not any(c.name == "pitch_bandwidth" for c in selected(spec)) or spec.category not in BANDWIDTH_BOUNDS:
        return None
    return float(BANDWIDTH_BOUNDS[spec.category][0][0])


def _pitch_path_factor(problem, size, omega):
    """The pilot-side factor of θ/δe at ω: the elevator's fixed command gain (a positive one changes no
    phase) times a fixed prefilter's response (a designed one is set in the rounds)."""
    pilot = getattr(problem, "pilot", None)
    kc = 1.0 if pilot is None else pilot.command_gain("elevator")
    fixed = None if pilot is None else pilot.prefilter("elevator")
    return kc * _prefilter_at(fixed if isinstance(fixed, tuple) else None, np.asarray(omega, dtype=float)) \
        * np.ones(size, dtype=complex)


def _design_posing_bandwidth(designer, plants, targets, config):
    """The design with the pitch bandwidth posed, or without it where that has no solution
    (the criterion is then checked only, and a warning says so): (design, warnings, plants)."""
    # posing the bandwidth, a failure falls back on the design without it (below)
    first, fallback = _design_with_margins(designer, plants, targets, config, fallback=plants.bandwidth is not None)
    if plants.bandwidth is None or first.success:
        return first, fallback, plants
    alone = dataclasses.replace(plants, bandwidth=None)
    again, more = _design_with_margins(designer, alone, targets, config)
    if not again.success:
        return first, fallback, plants
    note = {"designed": "checked only: the design problem posing it has no solution", "failed": first.summary}
    return (dataclasses.replace(again, report=dict(again.report, pitch_bandwidth=note)),
            fallback + more + (f"the design with the pitch-attitude bandwidth posed has no solution ({first.summary}): "
                               "designed without it, the bandwidth checked only",), alone)


def checked_pitch_bandwidth(problem, analysis, gains, command_gains, prefilters=None):
    """condition -> the independent check's {omega_bw_radps, omega_bw_phase_radps, omega_bw_gain_radps,
    phase_delay_s, ...} of θ per pilot input (:func:`~fcs_design.qualities.criteria.bandwidth.attitude_bandwidth`
    on the closed loop :func:`~fcs_design.qualities.pilot_paths.pilot_paths` builds, prefilters included)."""
    from fcs_design.qualities.criteria.bandwidth import attitude_bandwidth
    from fcs_design.qualities.pilot_paths import FREQUENCIES_RADPS, pilot_paths

    out = {}
    for c in analysis.conditions:
        path = pilot_paths(c, gains[c.name], problem.loop, command_gains.get(c.name),
                           (prefilters or {}).get(c.name))["longitudinal"]
        w = FREQUENCIES_RADPS
        out[c.name] = attitude_bandwidth(w, path.response("theta", "elevator", w), path.response("q", "elevator", w))
    return out


def _design_command_gains(problem, design, names):
    """condition -> {surface: K_c}: the designed command gains, else the problem's fixed ones."""
    pilot = getattr(problem, "pilot", None)
    if pilot is None or not pilot.declared:
        return {}
    designed = design.command_gains or {}
    return {n: {a.surface: (float(designed[a.surface][i]) if a.surface in designed else a.command_gain)
                for a in pilot.axes} for i, n in enumerate(names)}


def _designed_prefilters(problem, analysis, gains, command_gains, goal_s):
    """condition -> (T_lead, T_lag) of the pitch prefilter by :func:`~fcs_design.design.prefilter.prefilter_for_dropback`
    on each condition's pilot path (None where the rule has nothing to cancel)."""
    from fcs_design.design.prefilter import prefilter_for_dropback
    from fcs_design.qualities.pilot_paths import pilot_paths

    return {c.name: prefilter_for_dropback(pilot_paths(c, gains[c.name], problem.loop,
                                                       command_gains.get(c.name))["longitudinal"], goal_s)
            for c in analysis.conditions}


def _prefilter_at(prefilter, omega):
    """(T_lead jω + 1)/(T_lag jω + 1) (1 for None)."""
    if prefilter is None:
        return 1.0 + 0.0j
    lead, lag = prefilter
    return (1j * omega * lead + 1.0) / (1j * omega * lag + 1.0)


def raised_frequency(omega, reached, goal, margin):
    """The next design frequency [rad/s] of a condition whose checked ω_BW ``reached`` (None: no
    crossing) fell short of ``goal``: raised by goal (1 + margin)/reached, between 1.05 and 1.5 times,
    and at most :data:`BANDWIDTH_CEILING` x goal.

    >>> round(raised_frequency(7.15, 6.0, 6.5, 0.10), 6)       # 7.15 x 7.15 / 6.0
    8.520417
    >>> round(raised_frequency(7.15, 7.0, 6.5, 0.10), 6), round(raised_frequency(7.15, None, 6.5, 0.10), 6)
    (7.5075, 10.725)
    >>> raised_frequency(19.0, 3.0, 6.5, 0.10)                 # the ceiling, 3 x 6.5
    19.5
    """
    step = float(np.clip(goal * (1.0 + margin) / (reached or 0.5 * goal), 1.05, 1.5))
    return min(omega * step, BANDWIDTH_CEILING * goal)


def _with_pitch_command_path(problem, analysis, designer, plants, targets, config, first):
    """The design whose pitch command path meets the pitch bandwidth and Gibson's dropback, by rounds.

    Each round: the designed prefilter (``pilot.pitch.prefilter.designed``) is set by its rule on
    the last design's loops (:mod:`fcs_design.design.prefilter`); the bandwidth is checked on the
    whole frequency response of θ per pilot input, prefilter included, whose ω_BW is the lesser
    of the phase and gain bandwidths. Where the bandwidth is posed (``design.pitch_bandwidth.designed``)
    and a condition falls short, the design is re-solved with the prefilter's factor at ω_req in
    the posed phase, and, where that factor had already been posed, with ω_req raised by the
    shortfall's ratio (times 1 + margin); σ is read again from the last design. At most
    :data:`BANDWIDTH_ROUNDS` re-solves. The rounds go in the design's report
    (``pitch_bandwidth``, ``pitch_dropback``).
    """
    from fcs_design.design.bandwidth_constraints import orientation
    from fcs_design.design.prefilter import dropback_goal_s

    dropback_goal = dropback_goal_s(config.margin)
    bw = plants.bandwidth
    pilot = getattr(problem, "pilot", None)
    designed_prefilter = pilot is not None and pilot.prefilter("elevator") == "designed"
    fallback = bw is None and "failed" in (first.report.get("pitch_bandwidth") or {})
    if (bw is None and not designed_prefilter and not fallback) or not first.success:
        return first, plants
    posed = bw is not None and bool(first.report.get("pitch_bandwidth_posed"))
    names = tuple(c.name for c in analysis.conditions)
    goal = pitch_bandwidth_goal(problem)
    group = np.arange(plants.size) if plants.group is None else np.asarray(plants.group)
    omega = None if bw is None else np.array(bw.omega_radps, dtype=float)
    rounds, history, prefilters = 0, [], {}
    while True:
        gains = per_condition(first, names)
        kc = _design_command_gains(problem, first, names)
        if designed_prefilter:
            prefilters = _designed_prefilters(problem, analysis, gains, kc, dropback_goal)
        given = {n: {"elevator": f} for n, f in prefilters.items() if f is not None} or None
        entry = {}
        if designed_prefilter:
            entry["prefilter_s"] = {n: None if f is None else [round(f[0], 6), round(f[1], 6)]
                                    for n, f in prefilters.items()}
        short = []
        if goal is not None:
            checked = checked_pitch_bandwidth(problem, analysis, gains, kc, given)
            if omega is not None:
                entry["design_frequency_radps"] = {n: round(float(omega[i]), 6) for i, n in enumerate(names)}
            entry.update({"omega_bw_radps": {n: _round(checked[n]["omega_bw_radps"]) for n in names},
                          "omega_bw_phase_radps": {n: _round(checked[n]["omega_bw_phase_radps"]) for n in names},
                          "omega_bw_gain_radps": {n: _round(checked[n]["omega_bw_gain_radps"]) for n in names}})
            short = [i for i, n in enumerate(names)
                     if checked[n]["omega_bw_radps"] is None or checked[n]["omega_bw_radps"] < goal]
        history.append(entry)
        if not posed or not short or rounds == BANDWIDTH_ROUNDS:
            break
        kc_pitch = np.array([kc.get(n, {}).get("elevator", 1.0) for n in names])
        factor = np.array([kc_pitch[group[k]] * _prefilter_at(prefilters.get(names[group[k]]), omega[k])
                           for k in range(plants.size)])
        old = np.ones(plants.size, dtype=complex) if bw.path_factor is None else np.asarray(bw.path_factor)
        moved = np.abs(factor - old) > 1e-3 * np.abs(factor)
        raised = False
        for i in short:
            if np.any(moved[group == i]):
                raised = True                 # the prefilter's factor is posed first, ω_req kept
                continue
            new = raised_frequency(float(omega[i]), checked[names[i]]["omega_bw_radps"], goal, config.margin)
            raised = raised or new > omega[i]
            omega[group == i] = new
        if not raised:
            break
        factor = np.array([kc_pitch[group[k]] * _prefilter_at(prefilters.get(names[group[k]]), omega[k])
                           for k in range(plants.size)])
        plant_gains = {g: np.asarray(v)[group] for g, v in first.gains.items()}
        sign = np.array([orientation(lp, {g: float(v[k]) for g, v in plant_gains.items()}, bw.surface, bw.rate)
                         for k, lp in enumerate(plants.longitudinal.loops)])
        bw = dataclasses.replace(bw, omega_radps=omega.copy(), sign=sign, path_factor=factor)
        plants = dataclasses.replace(plants, bandwidth=bw)
        again, _ = _design_with_margins(designer, plants, targets, config, fallback=True)   # a failure keeps the last
        rounds += 1
        if not again.success:
            history.append({"failed": again.summary})
            break
        first = _resolved(first, again)
    report = dict(first.report)
    if fallback:      # posing it had no solution: the check's figures of the design without it, the best reached
        report["pitch_bandwidth"] = dict(report["pitch_bandwidth"], goal_radps=goal, rounds=0, history=history)
    if bw is not None:
        report["pitch_bandwidth"] = {
            "designed": ("posed: the phase of theta per pilot input (prefilter included) at the design frequency "
                         "above -135 deg, through the closed loop's multi-affine characteristic polynomial; checked: "
                         "the phase and gain bandwidths and tau_p of the whole frequency response") if posed else
                        f"checked only: the {first.designer} designer cannot pose it",
            "goal_radps": goal, "rounds": rounds, "history": history}
    out = first
    if designed_prefilter:
        rows = [prefilters.get(n) for n in names]
        report["pitch_dropback"] = {
            "designed": ("set per condition: a prefilter (T_lead s + 1)/(T_lag s + 1) on the pitch stick, T_lag = "
                         "T_theta2 (cancelling the incidence zero), T_lead = T_theta2 - DB0 + DB_goal refined by "
                         f"the secant method on the measured dropback (DB_goal {dropback_goal:g} s); checked: the "
                         "held-and-released step of the loop per pilot input"),
            "goal_s": dropback_goal,
            "prefilter_s": {n: None if f is None else {"lead_s": round(f[0], 9), "lag_s": round(f[1], 9)}
                            for n, f in zip(names, rows)}}
        if all(f is not None for f in rows):
            out = dataclasses.replace(out, prefilters={"elevator": np.array(rows, dtype=float)})
    return dataclasses.replace(out, report=report), plants


def _resolved(first, again):
    """A re-solve's design, with the times of both and the earlier rounds' records (roll performance, ...)."""
    return dataclasses.replace(again, build_time_s=first.build_time_s + again.build_time_s,
                               solve_time_s=first.solve_time_s + again.solve_time_s,
                               report={**first.report, **again.report})


# --- MIL-F-8785C 3.3.2.2 / 3.3.2.3: the Dutch-roll damping tightened where the oscillation fails ---

BANK_ROUNDS = 3
_OSCILLATIONS = ("roll_rate_oscillation", "bank_oscillation")
DAMPING_CEILING = 0.9        # the tightened ζd target stays below this


def _oscillation_grades(problem, analysis, first, names):
    """condition -> {criterion: ModeGrade} of the roll-rate and bank oscillations of the design (its
    independent modal check and the lateral pilot path), and the checks."""
    from fcs_design.qualities.criteria import Evidence, selected
    from fcs_design.qualities.pilot_paths import pilot_paths

    spec = problem.flying_qualities
    chosen = [c for c in selected(spec) if c.name in _OSCILLATIONS]
    gains = per_condition(first, names)
    checks = check_design(analysis, gains, spec, problem.loop)
    kc = _design_command_gains(problem, first, names)
    out = {}
    for c, check in zip(analysis.conditions, checks):
        modal = check.closed_loop
        paths = {"lateral": pilot_paths(c, gains[c.name], problem.loop, kc.get(c.name))["lateral"]}
        evidence = Evidence(modal.longitudinal_modes, modal.lateral_modes, None, modal.longitudinal,
                            modal.lateral, None, None, None, paths)
        out[c.name] = {k.name: k.evaluate(evidence, spec) for k in chosen}
    return out, checks


def tightened_damping(zeta, ratio, goal):
    """The next ζd target where an oscillation ratio ``ratio`` should come down to ``goal``.

    For a second-order mode the ratio of successive extrema falls as e^{−π x}, x = ζ/√(1 − ζ²)
    (the logarithmic decrement over half a cycle): x moves by ln(ratio/goal)/π. At least 0.01
    up, at most :data:`DAMPING_CEILING`.

    >>> round(tightened_damping(0.44, 0.0844, 0.0844), 6)     # already at the goal: the least step
    0.45
    >>> z = tightened_damping(0.3, 2 * 0.1, 0.1)
    >>> import math; x0 = 0.3 / math.sqrt(1 - 0.09); round(z / math.sqrt(1 - z * z) - x0, 6) == round(math.log(2) / math.pi, 6)
    True
    """
    x = zeta / np.sqrt(1.0 - zeta**2) + np.log(max(ratio, 1e-12) / goal) / np.pi
    new = x / np.sqrt(1.0 + x * x)
    return float(min(max(new, zeta + 0.01), DAMPING_CEILING))


def _with_bank_oscillation(problem, analysis, designer, plants, targets, config, first):
    """The design whose roll-rate and bank oscillations (MIL-F-8785C 3.3.2.2, 3.3.2.3) are Level 1, by rounds.

    Checked only (a ratio of a time response's extrema is not smooth in the gains). Where a
    condition fails, its Dutch-roll damping target is moved and the design re-solved, at most
    :data:`BANK_ROUNDS` times, with ``design.lateral_response.designed``: first raised
    (:func:`tightened_damping`, toward the boundary less the design margin); where that made
    the ratio's shortfall worse (a yaw damper that raises ζd also moves ψβ, and with it the
    boundary: measured on seed_fighter_combat_full's C2), lowered instead to the Level 1 bound
    plus 1 % (the design margin given up on ζd for the bank oscillation, said in the record),
    with the roll mode made as fast as the roll-ratchet guard's design ceiling allows (98 % of it):
    the roll damper lowers the Dutch roll's |φ/β|, and the oscillation seen in roll with it.
    The rounds go in the design's report (``bank_oscillation``).
    """
    from fcs_design.design.designer import TightenedTargets

    if (not config.lateral_response_designed or not first.success or plants.lateral is None
            or "dutch_roll_damping_min" not in targets.requirements):
        return first, plants
    names = tuple(c.name for c in analysis.conditions)
    group = np.arange(plants.size) if plants.group is None else np.asarray(plants.group)
    floor = np.full(plants.size, float(targets.dutch_roll_damping_min))
    least = float(targets.level1.dutch_roll_damping_min) * 1.01
    # the roll mode's rate: its design floor (T_R maximum), raised toward the ratchet ceiling where lowered
    roll = np.full(plants.size, 1.0 / float(targets.roll_time_constant_max_s))
    ceiling = targets.requirements["roll_ratchet"].target(targets) if "roll_ratchet" in targets.requirements else None
    rounds, history, best, lowered = 0, [], {}, set()
    while True:
        grades, checks = _oscillation_grades(problem, analysis, first, names)
        entry = {"dutch_roll_damping_target": {n: round(float(floor[group == i].max()), 6) for i, n in enumerate(names)},
                 "roll_rate_target_per_s": {n: round(float(roll[group == i].max()), 6) for i, n in enumerate(names)}}
        failing = {}
        for i, n in enumerate(names):
            lat = checks[i].closed_loop.lateral_modes
            dr = lat.dutch_roll if lat else None
            entry.setdefault("zeta_d", {})[n] = None if dr is None else round(float(dr.damping_ratio), 6)
            short = 0.0
            for name, g in grades[n].items():
                worst = min(g.checks, key=lambda k: k.margin) if g and g.checks else None
                entry.setdefault(name, {})[n] = None if worst is None else round(float(worst.value), 6)
                if worst is not None and g.level != 1 and dr is not None and worst.level1_max:
                    short = max(short, -worst.margin)
                    goal = worst.level1_max * (1.0 - config.margin)
                    failing[i] = max(failing.get(i, 0.0), tightened_damping(float(dr.damping_ratio),
                                                                             float(worst.value), goal))
            if i in failing:
                previous = best.get(i)
                if previous is not None and short > previous and i not in lowered:
                    failing[i] = least                       # raising made it worse: give up the margin instead
                    lowered.add(i)
                elif i in lowered:
                    failing.pop(i)                           # both directions tried: the best is reported
                best[i] = short if previous is None else min(previous, short)
        history.append(entry)
        if not failing or rounds == BANK_ROUNDS:
            break
        for i, z in failing.items():
            floor[group == i] = z
            if i in lowered and ceiling is not None:
                roll[group == i] = max(float(roll[group == i].max()), 0.98 * ceiling)
        moved = (("dutch_roll_damping_min", floor.copy()),)
        if lowered and ceiling is not None:
            moved += (("roll_time_constant_max", roll.copy()),)
        plants = dataclasses.replace(plants, tightened=TightenedTargets(moved))
        again, _ = _design_with_margins(designer, plants, targets, config, fallback=True)   # a failure keeps the last
        rounds += 1
        if not again.success:
            history.append({"failed": again.summary})
            break
        first = _resolved(first, again)
    still = []
    for i, n in enumerate(names):
        for name, g in grades[n].items():
            worst = min(g.checks, key=lambda k: k.margin) if g and g.checks else None
            if worst is not None and g.level != 1 and worst.level1_max:
                still.append({"condition": n, "criterion": name, "value": round(float(worst.value), 6),
                              "level1_max": round(float(worst.level1_max), 6), "level": g.level,
                              "short_by": round(float(-worst.margin), 6)})
    record = {"designed": "checked, re-solved: the Dutch-roll damping target moved where the oscillation ratio "
                          "is above its Level 1 boundary (raised; lowered to the Level 1 bound + 1 % where raising "
                          "made it worse, with the roll mode as fast as the roll-ratchet guard allows)",
              "rounds": rounds, "lowered_to_level1_bound": [names[i] for i in sorted(lowered)], "history": history,
              "not_met": still}
    report = dict(first.report, bank_oscillation=record, roll_rate_oscillation=record)
    return dataclasses.replace(first, report=report), plants


def _roll_performance_again(problem, analysis, designer, plants, targets, config, first):
    """The roll performance flown (and re-solved for) again where the cockpit rounds re-solved the design:
    their re-solves keep the tightened design times, but the flown time is the check's. The roll
    record's rounds and history go on from the first pass; the cockpit records and prefilters stay."""
    report = first.report or {}
    resolved = any((report.get(k) or {}).get("rounds") for k in ("bank_oscillation", "pitch_bandwidth"))
    old = report.get("roll_performance")
    if not resolved or old is None:
        return first, plants
    again, plants = _with_roll_performance(problem, analysis, designer, plants, targets, config, first)
    new = again.report.get("roll_performance") or old
    merged = dict(new, rounds=old["rounds"] + new["rounds"], history=old["history"] + new["history"])
    return dataclasses.replace(again, prefilters=first.prefilters,
                               report={**report, **again.report, "roll_performance": merged}), plants


def _round_warnings(design, targets):
    """Lines from the cockpit criteria's rounds: a Dutch-roll damping margin given up for the bank
    oscillation, and each criterion still short of Level 1 after them (by how much, the best reached, why)."""
    lines = []
    record = (design.report or {}).get("bank_oscillation") or {}
    names = record.get("lowered_to_level1_bound") or []
    if names:
        bound = targets.level1.dutch_roll_damping_min
        lines.append(f"{', '.join(names)}: the Dutch-roll damping's design margin given up for the bank oscillation "
                     f"(MIL-F-8785C 3.3.2.3): zeta_d designed at {1.01 * bound:.4g}, 1 % inside its Level 1 bound "
                     f"{bound:.4g}, where raising it made phi_osc/phi_av worse, and the roll mode made as fast as "
                     "the roll-ratchet guard allows")
    for m in record.get("not_met") or []:
        lines.append(f"{m['condition']}: {m['criterion']} not Level 1 after {record['rounds']} re-solves: "
                     f"{m['value']:.4g} against its Level 1 maximum {m['level1_max']:.4g} (short by {m['short_by']:.3g} "
                     f"of it; Level {m['level']}), the best reached by moving the Dutch-roll damping (raising zeta_d also "
                     "moves psi_beta and its boundary) and the roll mode up to the roll-ratchet guard")
    bw = (design.report or {}).get("pitch_bandwidth") or {}
    last = (bw.get("history") or [{}])[-1] if bw else {}
    for n, w in (last.get("omega_bw_radps") or {}).items():
        if bw.get("goal_radps") and (w is None or w < bw["goal_radps"]):
            why = ("posing it has no solution with these laws and limits (e.g. q fed back alone): the design "
                   "without it" if "failed" in bw else "the best reached with the laws and limits given")
            lines.append(f"{n}: pitch_bandwidth not Level 1 after {bw['rounds']} re-solves: omega_BW "
                         f"{'none' if w is None else f'{w:.4g}'} rad/s against {bw['goal_radps']:g} rad/s ({why})")
    return tuple(lines)


def _round(x, digits=6):
    return None if x is None else round(float(x), digits)


def _design_with_margins(designer, plants, targets, config, fallback=False):
    """The design with the stability-margin disks, or without them where they admit no solution.

    The disks (:mod:`fcs_design.design.margin_constraints`) are sufficient, not
    necessary: a loop can keep 6 dB and 45 deg yet enter its disk. Where the problem
    with them has no solution, the modes are designed alone and the exact margins,
    checked afterwards as always, decide whether the design is ready. Returns the
    design and the warning lines that say so. ``fallback``: the caller keeps a design to fall
    back on if this one fails (a round's re-solve, a posed criterion that may be out of reach).
    """
    first = designer.design(plants, targets, config, fallback=fallback)
    if first.success or not config.margins_designed or not first.report.get("margin_points"):
        # no disk was posed (the first solve failed before the exchange added any, or the
        # designer poses none): the design without them would be the same problem again
        return first, ()
    alone = designer.design(plants, targets, dataclasses.replace(config, margins_designed=False), fallback=fallback)
    if not alone.success:
        return first, ()
    return alone, (f"the design with the stability-margin disks has no solution ({first.summary}): the modes "
                   "were designed without them, and the margins are checked, not designed",)


def _with_loop_checks(outcome, problem):
    """The outcome with its gains' margins (a diagnosis line per shortfall) and saturating responses.

    A design whose modes are Level 1 but whose margins are not is not ready: its
    diagnosis says why, and ``ready`` (the exit code) is False.
    """
    from fcs_design.qualities.margins import margin_diagnosis
    from fcs_design.qualities.time_response import saturation_lines

    from fcs_design.design.loop_criteria import finish_loop_checks, start_loop_work

    gains = {c.name: c.gains for c in outcome.checks}
    commands = outcome.command_gains
    # the manoeuvres (full stick, then the shipped ones) and the margins are a forked worker's at
    # envelope scale, started before the check where these gains were checked (_start_early)
    prefilters = outcome.prefilters or None
    work = _taken_early(outcome.analysis, problem, gains, commands, prefilters)
    if work is None:
        work = start_loop_work(problem, outcome.analysis, gains, commands, prefilters)
    criteria, margins, responses = finish_loop_checks(work, problem, outcome.checks, outcome.analysis, commands,
                                                      prefilters)
    ok = criteria.margins_ok
    head = "the modes meet Level 1 but" if outcome.all_level1 else "besides the modes,"
    lines = () if ok else ((f"{head} the stability margins are not met (a stable closed loop, >= 6 dB and 45 deg, "
                            "MIL-F-9490D, and a disk margin >= 0.665):",)
                           + margin_diagnosis(margins))
    if criteria.failures:
        lines += ("the pilot's criteria are not all Level 1:",) + criteria.failures
    saturated = tuple(line for _, line in saturation_lines(responses))
    return dataclasses.replace(outcome, diagnosis=tuple(outcome.diagnosis) + lines + saturated, margins=margins,
                               margins_ok=ok, responses=responses, loop_criteria=criteria, saturated=saturated,
                               warnings=tuple(outcome.warnings) + criteria.unverified)


_EARLY = {}     # "work": (analysis, problem, gains, command gains, prefilters, Pending) started before a check


def _start_early(analysis, design, names, gains):
    """The loop checks' gain-only work (:func:`~fcs_design.design.loop_criteria.start_loop_work`) on
    these gains, started before their check so that a forked worker flies them meanwhile; used by
    :func:`_with_loop_checks` if the outcome's checks carry the same gains, else closed."""
    from fcs_design.design.loop_criteria import start_loop_work

    _discard_early()
    problem = analysis.problem
    commands = _command_gains(analysis, design, names)
    prefilters = _prefilters(analysis, design, names) or None
    work = start_loop_work(problem, analysis, gains, commands, prefilters)
    if work.pool is None:       # no worker (a small problem): the loop checks do it as before
        work.close()
        return
    _EARLY["work"] = (analysis, problem, gains, commands, prefilters, work)


def _taken_early(analysis, problem, gains, commands, prefilters):
    """The work :func:`_start_early` started, if on these very inputs (else closed), or None."""
    early = _EARLY.pop("work", None)
    if early is None:
        return None
    a, p, g, c, f, work = early
    if a is analysis and p is problem and g == gains and c == commands and f == prefilters:
        return work
    work.close()
    return None


def _discard_early():
    early = _EARLY.pop("work", None)
    if early is not None:
        early[-1].close()


def modelled_axes_only(config, analysis):
    """The design without the laws of an axis that no condition models (a lateral-only problem).

    An axis modelled at some conditions but not at others still fails in
    :func:`build_plants`, naming the condition.
    """
    modelled = {axis for axis in ("longitudinal", "lateral")
                if any(getattr(c.open_loop, axis) is not None for c in analysis.conditions)}
    kept = tuple(g for g in config.gains if LAWS[g].axis in modelled)
    return config if kept == tuple(config.gains) else dataclasses.replace(config, gains=kept)


def _poses_nothing(result, targets):
    """Whether a designer left every design requirement to the check (an LQR, an eigenstructure assignment)."""
    left = set(result.report.get("not_posed", ()))
    return bool(left) and all(name in left for name, r in targets.requirements.items() if r.target(targets) is not None)


def _not_posed(result, targets):
    """One line per design requirement the designer could not pose (its criterion is checked only)."""
    return tuple(f"the {result.designer} designer cannot pose {targets.requirements[name].label} "
                 f"({targets.requirements[name].quantity}): its criterion is checked, not designed for"
                 for name in result.report.get("not_posed", ()))


def _limit_warnings(checks, config, tolerance=1e-6):
    """One line per condition and gain sitting on one of its limits."""
    lines = []
    for c in checks:
        for g, value in c.gains.items():
            low, high = config.limit(g)
            span = max(high - low, 1e-12)
            for bound, side in ((low, "lower"), (high, "upper")):
                if abs(value - bound) <= tolerance * span:
                    lines.append(f"{c.name}: {g} = {value:.6g} sits on its {side} limit {bound:g} "
                                 f"(limits [{low:g}, {high:g}])")
    return tuple(lines)
