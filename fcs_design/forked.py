"""Work handed to a forked worker while this process goes on, where it pays (issue 24).

At envelope scale the loop checks are several seconds of independent work: the full-stick
manoeuvres and the shipped manoeuvres (:mod:`fcs_design.qualities.authority`,
:func:`fcs_design.qualities.time_response.condition_responses`) do not depend on the
margins, the equivalent systems or the pilot paths graded meanwhile. From
:data:`PARALLEL_MIN_CONDITIONS` conditions, on a machine with two cores or more where
``fork`` is available, :func:`start` runs each thunk in one forked worker (in the order
given) and :meth:`Pending.get` returns its result, pickled back; else (or where the worker
fails or dies, e.g. out of memory) the thunk runs here when its result is asked for, as before.
Either way the numbers are those of the same code on the same inputs: the worker is a copy
of this process at the fork.

The report does the same with its fixed figures (:mod:`fcs_design.report.render`).
"""

from __future__ import annotations

__all__ = ["PARALLEL_MIN_CONDITIONS", "Pending", "start"]

# at 1000 full-loop conditions the worker's share is about 4 s against the 5 s this process
# does meanwhile (2 cores); below this many conditions a fork and the pickling cost more than they save
PARALLEL_MIN_CONDITIONS = 100
_TASKS = {}     # name -> thunk, handed to the worker by the fork itself (no pickling of the work)


def _run(name):
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)     # the parent alone answers Ctrl-C
    return _TASKS[name]()


class Pending:
    """Results of thunks started by :func:`start`; :meth:`get` each by name, then :meth:`close`."""

    def __init__(self, thunks, pool=None, results=None):
        self.thunks, self.pool, self.results = dict(thunks), pool, dict(results or {})

    def get(self, name):
        """The thunk's result (computed here if no worker has it, or if the worker failed or died)."""
        future = self.results.pop(name, None)
        if future is None:
            return self.thunks[name]()
        try:
            return future.result()
        except Exception:           # the worker failed or died: the same work here, with its own errors
            return self.thunks[name]()

    def close(self):
        if self.pool is not None:
            self.pool.shutdown(wait=False, cancel_futures=True)
            self.pool = None


def start(thunks, n_conditions):
    """A :class:`Pending` of ``thunks`` ({name: callable}): run in a forked worker from
    :data:`PARALLEL_MIN_CONDITIONS` conditions on two cores or more, else when asked for."""
    import multiprocessing
    import sys
    from concurrent.futures import ProcessPoolExecutor

    if (n_conditions < PARALLEL_MIN_CONDITIONS or (multiprocessing.cpu_count() or 1) < 2
            or "fork" not in multiprocessing.get_all_start_methods()):
        return Pending(thunks)
    sys.stdout.flush()          # nothing buffered here is written twice
    sys.stderr.flush()
    _TASKS.update(thunks)
    try:                        # the worker is forked at the first submit, with the thunks in _TASKS
        pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork"))
        futures = {name: pool.submit(_run, name) for name in thunks}
    except OSError:
        return Pending(thunks)
    finally:
        _TASKS.clear()
    return Pending(thunks, pool, futures)
