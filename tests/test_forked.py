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
    """seed_fighter_full at C1 (tests/solved_runs.py), its loop checks redone with the worker
    forced on: every condition's record (responses, authority, pilot criteria) is the same."""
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
    assert started == [True]
    assert json.dumps(again["conditions"]) == json.dumps(record["conditions"])
