"""Rules the suite keeps about itself."""

from pathlib import Path

TESTS = Path(__file__).resolve().parent


def test_no_declared_dependency_is_skipped_when_absent():
    """jsbsim, hypothesis and the rest are declared in pyproject's extras: a missing one
    must fail the suite, never quietly skip its tests."""
    offenders = [p.name for p in TESTS.glob("*.py")
                 if p.name != Path(__file__).name and "importorskip(" in p.read_text()]
    assert offenders == []


def test_every_test_listed_slow_still_exists():
    """conftest's slow lists name files and test functions: a rename must not quietly
    move a slow test into the fast subset."""
    import re

    from conftest import ROOT, SLOW_MODULES, SLOW_TESTS

    for module in SLOW_MODULES:
        assert (ROOT / module).is_file(), module
    for test in SLOW_TESTS:
        path, _, name = test.partition("::")
        name = name.split("[", 1)[0]                           # a parametrised case: its function
        assert (ROOT / path).is_file(), test
        if path.startswith("tests/"):
            assert re.search(rf"^def {re.escape(name)}\(", (ROOT / path).read_text(), re.M), test
        elif path.startswith("fcs_design/"):                  # a doctest: module.function
            assert f"def {name.rsplit('.', 1)[-1]}(" in (ROOT / path).read_text() or name.count(".") == 1, test


def test_every_file_named_for_the_xdist_workers_still_exists():
    """conftest's SHARED_GROUPS and LONGEST_FIRST name files: a rename must not quietly split a
    shared result across the two workers or hand a long file out last."""
    from conftest import LONGEST_FIRST, ROOT, SHARED_GROUPS

    for path in SHARED_GROUPS:
        assert (ROOT / path).is_file(), path
    for group in LONGEST_FIRST:
        assert group in SHARED_GROUPS.values() or (ROOT / group).is_file(), group


def test_every_file_reading_a_shared_result_is_in_its_group():
    """A file importing a result of tests/solved_runs.py runs on the worker that made it
    (conftest's SHARED_GROUPS), or that worker's result is made a second time on the other."""
    import re

    from conftest import ROOT, SHARED_GROUPS, SHARED_RESULTS

    for path in sorted(TESTS.glob("test_*.py")):
        text = path.read_text()
        names = set()
        for imported in re.findall(r"^\s*from solved_runs import (.+)$", text, re.M):
            names |= {n.strip().split(" as ")[0] for n in imported.split(",")}
        groups = {SHARED_RESULTS[n] for n in names if n in SHARED_RESULTS}
        assert len(groups) <= 1, (path.name, groups)
        if groups:
            assert SHARED_GROUPS.get(path.relative_to(ROOT).as_posix()) in groups, path.name
