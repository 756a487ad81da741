"""Rules the suite keeps about itself."""

from pathlib import Path

TESTS = Path(__file__).resolve().parent


def test_no_declared_dependency_is_skipped_when_absent():
    """jsbsim, hypothesis and the rest are declared in pyproject's extras: a missing one
    must fail the suite, never quietly skip its tests."""
    offenders = [p.name for p in TESTS.glob("*.py")
                 if p.name != Path(__file__).name and "importorskip(" in p.read_text()]
    assert offenders == []
