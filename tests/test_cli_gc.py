"""The command's process collects cyclic garbage less often (issue 24); a caller's process is left alone."""

import gc

import pytest

from fcs_design.commands import cli


@pytest.fixture
def threshold():
    saved = gc.get_threshold()
    yield saved
    gc.set_threshold(*saved)


def test_the_command_raises_the_young_threshold_only(threshold):
    gc.set_threshold(700, 10, 10)
    cli._fewer_collections()
    assert gc.get_threshold() == (cli.YOUNG_COLLECTION_ALLOCATIONS, 10, 10)
    assert gc.isenabled()


def test_a_higher_or_disabled_threshold_is_kept(threshold):
    gc.set_threshold(10**6, 5, 5)
    cli._fewer_collections()
    assert gc.get_threshold() == (10**6, 5, 5)
    gc.set_threshold(0, 10, 10)
    cli._fewer_collections()
    assert gc.get_threshold() == (0, 10, 10)


def test_an_in_process_run_leaves_the_callers_collector_alone(threshold):
    gc.set_threshold(700, 10, 10)
    with pytest.raises(SystemExit) as exit_:
        cli.run(lambda argv: 0, [])
    assert exit_.value.code == 0
    assert gc.get_threshold() == (700, 10, 10)
