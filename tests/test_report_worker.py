"""The report's condition-independent figures drawn in a forked worker give the same files."""

import multiprocessing
import os

import pytest

from fcs_design.report import render

from solved_runs import full_c1_report

pytestmark = pytest.mark.skipif("fork" not in multiprocessing.get_all_start_methods(), reason="no fork here")


def _few_fixed_figures(patch):
    """The worker's figures cut to one static derivative and one manoeuvre's response (the
    same code draws the others; about 1 s of CPU each): the worker shows with two figures
    what it does with twenty."""
    from fcs_design.plotting import responses, static

    figures = responses.response_figures
    patch.setattr(static, "STATIC_DERIVATIVES", static.STATIC_DERIVATIVES[:1])
    patch.setattr(responses, "response_figures", lambda flown: figures(dict(list(flown.items())[:1])))


@pytest.fixture(scope="module")
def solved():
    """seed_fighter_full at C1 alone (the worker is forced on below its threshold, so one
    condition shows it as well as a thousand; tests/solved_runs.py: tests/test_robust_design.py
    reads the same report), and the figures the worker would draw rendered here, once (the
    others are the shared report's, made but not rasterised)."""
    from conftest import _unrendered_png

    outcome, record, _ = full_c1_report()
    with pytest.MonkeyPatch.context() as patch:
        _few_fixed_figures(patch)
        fixed = render._fixed_figures(outcome)
        patch.setattr(render, "png", _unrendered_png)
        files = render.solve_files(outcome, record, with_report=True)
    assert [name[:9] for name, _, _ in fixed] == ["static_Cm", "response_"]
    assert all(f"figures/{name}" in files for name, _, _ in fixed)
    files.update({f"figures/{name}": data for name, _, data in fixed})
    return outcome, record, _figures_and_text(files)


@pytest.fixture(autouse=True)
def few_fixed_figures(monkeypatch):
    _few_fixed_figures(monkeypatch)


def _figures_and_text(files):
    return {name: data for name, data in files.items() if name.endswith(".png") or name.endswith(".md")}


def _files(outcome, record):
    return _figures_and_text(render.solve_files(outcome, record, with_report=True))


def test_the_forked_worker_draws_the_same_figures_as_this_process(solved, monkeypatch):
    """The whole report again with the worker forced on. This process's own figures (the
    design and pilot figures, drawn here with or without the worker) are made but taken from
    the serial report rather than rendered a second time; the worker's are rendered there,
    and none of them here (a fallback to this process would show in ``here``)."""
    outcome, record, serial = solved
    assert render._start_fixed(outcome) is None            # 1 condition: below the threshold
    monkeypatch.setattr(render, "PARALLEL_MIN_CONDITIONS", 1)
    pending = render._start_fixed(outcome)
    assert pending is not None
    pending[0].terminate()
    parent, rendered, here = os.getpid(), render._rendered, []

    def rendered_in_the_worker_only(figures):
        if os.getpid() != parent:                          # the forked worker: rendered for real
            return rendered(figures)
        here.extend(name for name, _, _ in figures)
        return [(name, caption, serial[f"figures/{name}"]) for name, caption, _ in figures]
    monkeypatch.setattr(render, "_rendered", rendered_in_the_worker_only)
    parallel = _files(outcome, record)
    assert here and not any("response_" in n or "static_" in n for n in here)
    assert any("response_" in n for n in parallel) and any("static_" in n for n in parallel)
    assert parallel.keys() == serial.keys()
    for name in serial:
        assert parallel[name] == serial[name], name


def test_a_failing_worker_leaves_the_figures_to_this_process(solved, monkeypatch):
    """The worker's figures (the static derivatives and the responses) drawn here when it
    fails: the report's own files. Taken from the pending worker itself (render._start_fixed,
    render._finish_fixed: what _solve_report calls, the test above drawing the whole report
    through them), so that only the figures the worker owed are drawn again here."""
    outcome, record, serial = solved
    monkeypatch.setattr(render, "PARALLEL_MIN_CONDITIONS", 1)

    def broken():
        raise MemoryError("the worker ran out of memory")
    monkeypatch.setattr(render, "_fixed_in_worker", broken)
    pending = render._start_fixed(outcome)
    assert pending is not None                 # a worker started, and failed
    drawn = render._finish_fixed(pending, outcome)
    names = [name for name, _, _ in drawn]
    assert any("response_" in n for n in names) and any("static_" in n for n in names)
    for name, _, data in drawn:
        assert serial[f"figures/{name}"] == data, name
