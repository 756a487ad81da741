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
of this process at the fork. The loop checks use two (:func:`fcs_design.design.loop_criteria.start_loop_work`):
one started before the independent check with the work that reads only the gains (the
manoeuvres, the margins), one forked once the manoeuvres are in hand to grade the pilot
paths' blocks from the back while this process grades them from the front. While a worker
works, every process here runs OpenBLAS on one thread (the processes are the parallelism).

The report does the same with its fixed figures (:mod:`fcs_design.report.render`).
"""

from __future__ import annotations

__all__ = ["PARALLEL_MIN_CONDITIONS", "Pending", "start"]

# at 1000 full-loop conditions the workers' share of the check and the loop checks is about as large
# as what this process does meanwhile (2 cores); below this many conditions a fork and the pickling
# cost more than they save
PARALLEL_MIN_CONDITIONS = 100
_TASKS = {}     # name -> thunk, handed to the worker by the fork itself (no pickling of the work)


_BLAS = {"open": 0, "before": {}}     # pools open here, and this process's OpenBLAS thread counts before them


def _blas_libraries():
    """{path: (get, set)} of the OpenBLAS thread-count functions of the OpenBLAS libraries loaded in
    this process (numpy's and scipy's wheels each bring one), found through /proc/self/maps; {} where
    there is no such file or library (then nothing is changed)."""
    import ctypes

    try:
        with open("/proc/self/maps") as maps:
            paths = {line.split(maxsplit=5)[-1].strip() for line in maps
                     if "openblas" in line.lower() and len(line.split(maxsplit=5)) == 6}
    except OSError:
        return {}
    found = {}
    for path in sorted(paths):
        try:
            lib = ctypes.CDLL(path)         # already loaded: the same library, not a second copy
        except OSError:
            continue
        for name in ("scipy_openblas_{}_num_threads64_", "scipy_openblas_{}_num_threads", "openblas_{}_num_threads64_",
                     "openblas_{}_num_threads"):
            get, put = getattr(lib, name.format("get"), None), getattr(lib, name.format("set"), None)
            if get is not None and put is not None:
                get.restype, put.argtypes = ctypes.c_int, [ctypes.c_int]
                found[path] = (get, put)
                break
    return found


def _one_blas_thread():
    """Each process one OpenBLAS thread while the workers work: on two cores the processes are the
    parallelism, and a library's own threads only wait for one another (issue 24: at 1000 conditions,
    with OpenBLAS's default threads, 10 % more CPU than with one). Returns the previous counts.
    The products here are small (a few states): results.json at 1000 conditions is the same byte
    for byte with one thread as with the default (benchmarks/README.md)."""
    before = {}
    for path, (get, put) in _blas_libraries().items():
        before[path] = get()
        put(1)
    return before


def _run(name):
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)     # the parent alone answers Ctrl-C
    _one_blas_thread()
    return _TASKS[name]()


def _opened():
    for path, n in _one_blas_thread().items():       # a library loaded since the first pool: limited too
        _BLAS["before"].setdefault(path, n)
    _BLAS["open"] += 1


def _closed():
    _BLAS["open"] -= 1
    if _BLAS["open"] == 0:
        libraries = _blas_libraries()
        for path, n in _BLAS["before"].items():
            if path in libraries:
                libraries[path][1](n)
        _BLAS["before"] = {}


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
            _closed()


def start(thunks, n_conditions):
    """A :class:`Pending` of ``thunks`` ({name: callable}): run in a forked worker from
    :data:`PARALLEL_MIN_CONDITIONS` conditions on two cores or more, else when asked for."""
    if n_conditions < PARALLEL_MIN_CONDITIONS:     # before the imports: ~7 ms of a small problem's start
        return Pending(thunks)
    import multiprocessing
    import sys
    from concurrent.futures import ProcessPoolExecutor

    if (multiprocessing.cpu_count() or 1) < 2 or "fork" not in multiprocessing.get_all_start_methods():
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
    _opened()
    return Pending(thunks, pool, futures)
