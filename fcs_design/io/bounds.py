"""How much work a problem may ask for, stated and checked before any work is done.

A problem file of a few megabytes can still ask for hours of computing and more memory
than the machine has (10^5 conditions fit in 4 MiB). Each bound below is checked
right after the problem is read, before any model is built, and a problem past one is
refused as bad input (exit code 2) with one line naming the bound, the count the
problem asks for, and the command-line option (or :class:`Bounds` field in the API)
that raises it, for a user who means it and has the machine for it.

The defaults are what was measured to run in under 4 GiB and a few minutes
(``benchmarks/bench_bounds.py``, ideal loops, a full altitude x Mach grid, no report):
4000 conditions took 2.6 GiB and 3 min on a loaded 2-core machine (1000: 0.73 GiB,
31 s; 2000: 1.3 GiB, 68 s). Memory grows by about 0.7 MiB per condition, most of it
the time responses (every sample of every state is kept for the figures), so 10^4
conditions would need about 7 GiB: that is what --max-conditions and
--max-response-samples are raised for, on a machine that has it.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from fcs_design.errors import InputError

__all__ = ["Bounds", "DEFAULT_BOUNDS", "check_condition_count", "check_work", "response_samples",
           "RESPONSE_STEP_S"]

# The time responses are integrated at a step of at most 0.02 s (qualities.time_response):
# the least number of samples a manoeuvre of end_s seconds takes is end_s / 0.02.
RESPONSE_STEP_S = 0.02


@dataclass(frozen=True)
class Bounds:
    """The most work a problem may ask for (each a count, each raised by its option).

    Attributes
    ----------
    max_conditions : int
        Conditions (design points) of a problem (``--max-conditions``).
    max_robust_design_plants : int
        Plants the robust design optimises at once: conditions x (1 + samples, or the
        2^k vertices) (``--max-robust-design-plants``).
    max_robust_check_plants : int
        Fresh plants the robustness check grades: conditions x check_samples
        (``--max-robust-check-plants``).
    max_envelope_points : int
        Points an ``altitude_mach`` design works on: design points, the most it may add
        (``max_added_points``) and the midpoints checked between them
        (``--max-envelope-points``).
    max_response_samples : int
        Time-response samples: conditions x manoeuvres x time steps at the coarsest step
        (0.02 s), open and closed loop (``--max-response-samples``). A loop faster than
        20 rad/s is flown at a finer step (down to 0.2 ms), known only once the gains
        are: this counts the least the responses take.
    """

    max_conditions: int = 4_000
    max_robust_design_plants: int = 2_000
    max_robust_check_plants: int = 200_000
    max_envelope_points: int = 20_000
    max_response_samples: int = 30_000_000


DEFAULT_BOUNDS = Bounds()


def option(name):
    """The command-line option that raises the bound ``name``."""
    return "--" + name.replace("_", "-")


def _refuse(problem_path, name, what, count, bounds, field):
    limit = getattr(bounds, name)
    raise InputError(f"{what}: {count}, more than the bound of {limit} (raise it with {option(name)} N, or "
                     f"Bounds({name}=N) in the API, if the machine has the memory and time)",
                     file=problem_path, field=field)


def check_condition_count(count, path, bounds=None):
    """Refuse a problem of more conditions than the bound, before any condition is read."""
    bounds = bounds or DEFAULT_BOUNDS
    if count > bounds.max_conditions:
        _refuse(path, "max_conditions", "the number of conditions", count, bounds, "conditions")


def response_samples(problem):
    """The least number of time-response samples a solve or a check takes (see :class:`Bounds`)."""
    from fcs_design.qualities.time_response import MANOEUVRES

    per_condition = sum(int(round(m.end_s / RESPONSE_STEP_S)) + 1 for m in MANOEUVRES)
    return 2 * len(problem.conditions) * per_condition        # open and closed loop


def check_work(problem, bounds=None, responses=True):
    """Refuse a problem asking for more work than ``bounds`` allows, before any work.

    Parameters
    ----------
    problem : fcs_design.io.problem.Problem
    bounds : Bounds, optional
        Default :data:`DEFAULT_BOUNDS`.
    responses : bool
        Whether the command flies the time responses (solve, check, fly do; analyze does not).

    Raises
    ------
    InputError
        Naming the bound, the count asked for and the option that raises it.
    """
    bounds = bounds or DEFAULT_BOUNDS
    n = len(problem.conditions)
    check_condition_count(n, problem.path, bounds)
    design = problem.design
    robust = getattr(design, "robust", None)
    if robust is not None:
        per = 2 ** len(robust.derivatives) if robust.vertices else robust.samples
        if n * (1 + per) > bounds.max_robust_design_plants:
            _refuse(problem.path, "max_robust_design_plants",
                    f"the robust design's plants (conditions {n} x (1 + {per}))", n * (1 + per), bounds,
                    "design.robust")
        if n * robust.check_samples > bounds.max_robust_check_plants:
            _refuse(problem.path, "max_robust_check_plants",
                    f"the robustness check's plants (conditions {n} x check_samples {robust.check_samples})",
                    n * robust.check_samples, bounds, "design.robust.check_samples")
    if getattr(design, "interpolation", None) == "altitude_mach":
        from fcs_design.design.envelope import midpoints

        conditions = [c.condition for c in problem.conditions]
        between = len(midpoints([c.altitude_m for c in conditions], [c.mach for c in conditions]))
        points = n + design.max_added_points + between
        if points > bounds.max_envelope_points:
            _refuse(problem.path, "max_envelope_points",
                    f"the envelope's points (design points {n} + max_added_points {design.max_added_points} + "
                    f"{between} midpoints)", points, bounds, "design.interpolation")
    if responses:
        samples = response_samples(problem)
        if samples > bounds.max_response_samples:
            _refuse(problem.path, "max_response_samples", "the time responses' samples", samples, bounds,
                    "conditions")


def add_options(parser):
    """The ``--max-...`` options of a command, one per bound, defaults as in :data:`DEFAULT_BOUNDS`."""
    group = parser.add_argument_group("bounds on the work (checked before any work; raise deliberately)")
    for f in fields(Bounds):
        group.add_argument(option(f.name), type=_positive_int, default=f.default, metavar="N",
                           help=f"default {f.default}")


def from_args(args):
    """The Bounds the options give."""
    return Bounds(**{f.name: getattr(args, f.name) for f in fields(Bounds)})


def _positive_int(text):
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text[:40]!r}") from None
    if not 1 <= value <= 10**12:
        raise argparse.ArgumentTypeError(f"expected 1 <= N <= 1e12, got {value}")
    return value
