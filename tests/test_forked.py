"""The loop checks' manoeuvres flown in a forked worker (fcs_design.forked) give the same results."""

import json
import multiprocessing
import os

import pytest

from fcs_design import forked

from solved_runs import full_c1_report

needs_fork = pytest.mark.skipif("fork" not in multiprocessing.get_all_start_methods()
                                or (multiprocessing.cpu_count() or 1) < 2, reason="no fork or one core here")


def test_below_the_threshold_the_work_is_done_here_when_asked_for():
    calls = []
    pending = forked.start({"a": lambda: calls.append("a") or 1, "b": lambda: calls.append("b") or 2},
                           forked.PARALLEL_MIN_CONDITIONS - 1)
    assert pending.pool is None and calls == []
    assert (pending.get("b"), pending.get("a")) == (2, 1)
    assert calls == ["b", "a"]
    pending.close()


@needs_fork
def test_the_worker_computes_in_order_and_a_failure_there_is_redone_here():
    parent = os.getpid()

    def only_here():
        if os.getpid() != parent:
            raise MemoryError("the worker ran out of memory")
        return "here"

    pending = forked.start({"pid": os.getpid, "only_here": only_here, "fails": lambda: 1 / 0},
                           forked.PARALLEL_MIN_CONDITIONS)
    try:
        assert pending.pool is not None
        assert pending.get("pid") != parent                 # computed by the worker
        assert pending.get("only_here") == "here"           # the worker failed: done here
        with pytest.raises(ZeroDivisionError):              # fails here too: the same error as without a worker
            pending.get("fails")
    finally:
        pending.close()


@needs_fork
def test_the_loop_checks_with_the_worker_give_the_same_record(monkeypatch):
    """seed_fighter_full at C1 (tests/solved_runs.py), its loop checks redone with the workers
    forced on: every condition's record (responses, authority, margins, pilot criteria) is the same."""
    from fcs_design.design import run
    from fcs_design.io.results import solve_record

    outcome, record, _ = full_c1_report()
    started = []
    start = forked.start

    def spy(thunks, n):
        pending = start(thunks, n)
        started.append(pending.pool is not None)
        return pending
    monkeypatch.setattr(forked, "PARALLEL_MIN_CONDITIONS", 1)
    monkeypatch.setattr(forked, "start", spy)
    again = solve_record(run._with_loop_checks(outcome, outcome.analysis.problem))
    assert started == [True, True]      # the gain-only work's worker, then the pilot paths' helper
    assert json.dumps(again["conditions"]) == json.dumps(record["conditions"])


def _checked_three_conditions():
    """seed_fighter_full's three conditions checked with C1's designed gains (no design here):
    (problem, analysis, checks, margins), what the loop criteria are graded on."""
    import fcs_design as fd
    from fcs_design.design.verify import check_design
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.qualities.margins import design_margins

    from conftest import ROOT

    outcome, _, _ = full_c1_report()
    problem = fd.load_problem(ROOT / "problems" / "seed_fighter_full.yaml")
    analysis = analyze_problem(problem)
    gains = {c.name: dict(outcome.checks[0].gains) for c in analysis.conditions}
    checks = check_design(analysis, gains, problem.flying_qualities, problem.loop)
    return problem, analysis, checks, design_margins(analysis, gains, problem.loop)


def _said(criteria):
    return repr((criteria.grades, criteria.values, criteria.failures, criteria.unverified, criteria.margins_ok,
                 criteria.criteria_ok, criteria.equivalents_fitted))


def test_the_pilot_paths_blocks_give_the_same_grades_wherever_they_are_graded(monkeypatch):
    """A block of conditions graded by the worker (claimed from the back, its grades pickled back),
    or claimed by a worker that then died (graded here after all), gives the grades of this process
    grading every block itself; the criteria keep their order in every condition's record."""
    import pickle

    from fcs_design.design import loop_criteria
    from fcs_design.design.loop_criteria import LoopGrading

    problem, analysis, checks, margins = _checked_three_conditions()
    monkeypatch.setattr(loop_criteria, "_PATH_BLOCK", 1)      # one condition a block: three blocks
    here = LoopGrading(problem, checks, analysis).grade(margins)
    assert list(here.grades) == [c.name for c in checks] and here.values

    helped = LoopGrading(problem, checks, analysis)
    assert helped.blocks.claim(front=True) == 0             # this process has the first block
    share = pickle.loads(pickle.dumps(helped.worker_share()))
    assert sorted(share) == [1, 2]                          # the worker took the rest, from the back
    helped.blocks.bounds[0] = 0                             # (the first block claimed again by grade)
    assert _said(helped.grade(margins, helped=lambda: share)) == _said(here)

    died = LoopGrading(problem, checks, analysis)
    assert died.blocks.claim(front=False) == 2              # claimed, never returned
    assert _said(died.grade(margins, helped=dict)) == _said(here)


@needs_fork
def test_the_work_started_before_the_check_serves_only_the_gains_it_was_started_on(monkeypatch):
    """The gain-only loop work a solve starts before its check (run._start_early) is closed unused
    for other gains, and for the checked gains gives the record of the loop checks done afterwards."""
    from fcs_design.design import loop_criteria, run
    from fcs_design.io.results import solve_record

    outcome, record, _ = full_c1_report()
    monkeypatch.setattr(forked, "PARALLEL_MIN_CONDITIONS", 1)
    analysis, problem = outcome.analysis, outcome.analysis.problem
    names = [c.name for c in outcome.checks]
    gains = {c.name: dict(c.gains) for c in outcome.checks}
    run._start_early(analysis, outcome.design, names, gains)
    other = {n: {k: 1.01 * v for k, v in g.items()} for n, g in gains.items()}
    assert run._taken_early(analysis, problem, other, outcome.command_gains, outcome.prefilters or None) is None
    assert "work" not in run._EARLY
    run._start_early(analysis, outcome.design, names, gains)

    def not_again(*args):
        raise AssertionError("the work started before the check is not used")
    monkeypatch.setattr(loop_criteria, "start_loop_work", not_again)
    again = solve_record(run._with_loop_checks(outcome, problem))
    assert json.dumps(again["conditions"]) == json.dumps(record["conditions"])


@needs_fork
def test_while_a_worker_works_openblas_runs_one_thread_here_and_then_as_before():
    """forked.start limits every loaded OpenBLAS to one thread in this process (and in the worker)
    while a pool is open, and the last close gives each library its thread count back."""
    import numpy  # noqa: F401 (its OpenBLAS loaded)

    libraries = forked._blas_libraries()
    if not libraries:
        pytest.skip("no OpenBLAS found in /proc/self/maps here")
    before = {path: get() for path, (get, _) in libraries.items()}

    def counts():
        return {path: forked._blas_libraries()[path][0]() for path in libraries}

    first = forked.start({"counts": counts}, forked.PARALLEL_MIN_CONDITIONS)
    second = forked.start({"pid": os.getpid}, forked.PARALLEL_MIN_CONDITIONS)
    try:
        assert first.pool is not None and second.pool is not None
        assert first.get("counts") == {path: 1 for path in libraries}      # in the worker
        assert counts() == {path: 1 for path in libraries}                 # and here
        first.close()
        assert counts() == {path: 1 for path in libraries}                 # a pool still open
    finally:
        first.close()
        second.close()
    assert counts() == before
