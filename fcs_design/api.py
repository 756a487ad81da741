"""The public API: load a problem, analyze it, solve it, write what it produced.

Everything the commands do is here for a script or a notebook, with results that
show themselves (a short ``repr``, the modes table as Markdown in a notebook):

>>> import fcs_design as fd
>>> problem = fd.load_problem("problems/seed_fighter.yaml")
>>> design = fd.solve(problem)
>>> design.all_level1
True
>>> round(design.closed_loop["C1"].dutch_roll.damping_ratio, 3)
0.209
>>> sys = design.to_statespace("C1", "lateral")
>>> sys.state_labels, sys.input_labels
(['beta', 'phi', 'p', 'r'], ['aileron_command', 'rudder_command'])
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["load_problem", "analyze", "solve", "write_outputs", "Analysis", "Design"]


def load_problem(source, base_dir=None, bounds=None):
    """A validated problem from a YAML file or from a mapping built in code.

    See :func:`fcs_design.io.problem.load_problem`; bad input raises
    :class:`fcs_design.errors.InputError` naming file, field and valid range.
    ``bounds``: a :class:`fcs_design.io.bounds.Bounds` (default: its defaults).
    """
    from fcs_design.io.problem import load_problem as _load

    return _load(source, base_dir=base_dir, bounds=bounds)


@dataclass(frozen=True)
class Analysis:
    """The open loop of every condition: models, modes, MIL-F-8785C grades.

    Attributes
    ----------
    problem : fcs_design.io.problem.Problem
    result : fcs_design.qualities.analysis.ProblemAnalysis
    """

    problem: object
    result: object

    @property
    def open_loop(self):
        """condition -> modes and grades (``.short_period``, ``.dutch_roll``, ``.grade``, ...)."""
        return {c.name: c.open_loop for c in self.result.conditions}

    @property
    def all_level1(self):
        """Whether every condition's open loop is already Level 1."""
        return all(c.open_loop.grade.level == 1 for c in self.result.conditions)

    @property
    def warnings(self):
        return list(self.result.warnings)

    @property
    def record(self):
        """What ``results.json`` holds."""
        from fcs_design.io.results import analysis_record

        return analysis_record(self.result)

    def to_statespace(self, condition, axis):
        """The open loop of one condition and axis as a :class:`control.StateSpace`."""
        model = getattr(_condition(self.result, condition).open_loop, _axis(axis))
        if model is None:
            raise KeyError(f"condition {condition!r} has no {axis} model")
        return model.to_statespace()

    def __repr__(self):
        levels = ", ".join(f"{c.name} L{_level(c.open_loop.grade.level)}" for c in self.result.conditions)
        return f"<Analysis {self.problem.name}: open loop {levels}>"

    def _repr_markdown_(self):
        from fcs_design.report.render import modes_markdown

        return modes_markdown(self.record["conditions"], ("open_loop",))


@dataclass(frozen=True)
class Design:
    """A designed, independently checked gain set.

    Attributes
    ----------
    problem : fcs_design.io.problem.Problem
    outcome : fcs_design.design.run.SolveOutcome
    """

    problem: object
    outcome: object

    @property
    def all_level1(self):
        """Every condition Level 1 by the independent closed-loop check (and nothing else)."""
        return self.outcome.all_level1

    @property
    def ready(self):
        """Level 1 everywhere and >= 6 dB / 45 deg on every loop: what ``solve``'s exit code says."""
        return self.outcome.ready

    @property
    def margins(self):
        """condition -> {loop: LoopMargins} (fcs_design.qualities.margins)."""
        return dict(self.outcome.margins or {})

    @property
    def gains(self):
        """condition -> {gain: value} [rad per rad/s, rad/rad]."""
        return {c.name: dict(c.gains) for c in self.outcome.checks}

    @property
    def closed_loop(self):
        """condition -> closed-loop modes and grades, by the independent check."""
        return {c.name: c.closed_loop for c in self.outcome.checks}

    @property
    def open_loop(self):
        return {c.name: c.open_loop for c in self.outcome.analysis.conditions}

    @property
    def diagnosis(self):
        return list(self.outcome.diagnosis)

    @property
    def timings(self):
        """Seconds spent in each phase: models, build, solve, verify."""
        return self.outcome.timings

    @property
    def record(self):
        """What ``results.json`` holds."""
        from fcs_design.io.results import solve_record

        return solve_record(self.outcome)

    def to_statespace(self, condition, axis):
        """The closed loop of one condition and axis as a :class:`control.StateSpace`.

        States are named (airframe first, then actuators and filters); inputs are the
        pilot's surface commands (``elevator_command``, ...); outputs are the states.
        """
        from fcs_design.design.verify import interconnection

        model = getattr(_condition(self.outcome.analysis, condition).open_loop, _axis(axis))
        if model is None:
            raise KeyError(f"condition {condition!r} has no {axis} model")
        gains = self.gains[condition]
        return interconnection(model, gains, self.problem.loop).to_statespace(gains)

    def __repr__(self):
        verdict = "Level 1 everywhere" if self.all_level1 else "NOT Level 1 everywhere"
        gains = "; ".join(f"{c}: " + ", ".join(f"{g} {v:.4g}" for g, v in gs.items())
                          for c, gs in self.gains.items())
        return f"<Design {self.problem.name}: {verdict} ({self.outcome.design.summary}); {gains}>"

    def _repr_markdown_(self):
        from fcs_design.report.render import modes_markdown

        return modes_markdown(self.record["conditions"], ("open_loop", "closed_loop"))


def _axis(axis):
    if axis not in ("longitudinal", "lateral"):
        raise ValueError(f"expected axis 'longitudinal' or 'lateral', got {_short(axis)}")
    return axis


def _short(value):
    from fcs_design.errors import excerpt

    return excerpt(value)


def _problem(problem, caller, bounds=None):
    """A Problem, loaded first when given as a path; anything else is a TypeError saying what was expected."""
    import os

    from fcs_design.io.problem import Problem

    if isinstance(problem, (str, os.PathLike)):
        return load_problem(problem, bounds=bounds)
    if not isinstance(problem, Problem):
        raise TypeError(f"{caller}: expected a problem (fd.load_problem(...)) or a problem file path, got "
                        f"{type(problem).__name__}")
    return problem


def _condition(analysis, name):
    if not isinstance(name, str):
        raise TypeError(f"expected a condition name (str), got {type(name).__name__}")
    for c in analysis.conditions:
        if c.name == name:
            return c
    raise KeyError(f"no condition named {name!r}; conditions: {', '.join(c.name for c in analysis.conditions)}")


def _level(level):
    from fcs_design.qualities.flying_qualities import WORSE_THAN_LEVEL_3

    return ">3" if level == WORSE_THAN_LEVEL_3 else str(level)


def analyze(problem, bounds=None):
    """The open-loop analysis of every condition: an :class:`Analysis`.

    ``problem``: a loaded problem, or a problem file path (loaded first).
    ``bounds``: the most work it may ask for (:class:`fcs_design.io.bounds.Bounds`),
    checked before any work; past one, an InputError names it.
    """
    from fcs_design.io.bounds import check_work
    from fcs_design.qualities.analysis import analyze_problem

    problem = _problem(problem, "analyze", bounds)
    check_work(problem, bounds, responses=False)
    return Analysis(problem, analyze_problem(problem))


def solve(problem, designer=None, bounds=None):
    """Design the gains of every condition at once and check them independently: a :class:`Design`.

    ``problem``: a loaded problem, or a problem file path (loaded first).
    ``designer``: any :class:`fcs_design.design.designer.Designer`, or the name of a
    registered one (:mod:`fcs_design.design.designers`); default: the problem's
    ``design.designer`` (the CasADi pole-matching designer). ``bounds``: as :func:`analyze`'s.
    """
    from fcs_design.design.run import solve_problem
    from fcs_design.io.bounds import check_work

    problem = _problem(problem, "solve", bounds)
    check_work(problem, bounds)
    if designer is not None and not isinstance(designer, str) and not callable(getattr(designer, "design", None)):
        raise TypeError(f"solve: expected a designer (an object with a design(plants, targets, config) method, or "
                        f"the name of a registered one), got {type(designer).__name__}")
    return Design(problem, solve_problem(problem, designer=designer))


def write_outputs(result, folder, with_report=True):
    """Write what an :class:`Analysis` or a :class:`Design` produced into ``folder``, as ``analyze``/``solve`` do.

    Gain files are written only for a design that is Level 1 everywhere. Returns the
    paths written.
    """
    import os

    from fcs_design.io.outputs import write_all
    from fcs_design.report.render import analysis_files, solve_files

    if not isinstance(folder, (str, os.PathLike)):
        raise TypeError(f"write_outputs: expected a folder path (str or pathlib.Path), got {type(folder).__name__}")
    if isinstance(result, Design):
        files = solve_files(result.outcome, result.record, with_report=with_report)
    elif isinstance(result, Analysis):
        files = analysis_files(result.result, result.record)
    else:
        raise TypeError(f"expected an Analysis or a Design, got {type(result).__name__}")
    return write_all(folder, files)
