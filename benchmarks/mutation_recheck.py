"""Re-check a part's surviving mutants against test files written since its run, without a new run.

mutmut 3 resets every verdict of a part when its test selection changes, and every verdict
of the functions an edited test file covers, so a part re-run after tests were added to a
file it already ran takes as long as the first run. This re-checks only the survivors of
the last run (exit code 0 in ``mutation-runs/PART/mutants``), each with mutmut's own
mutated code (its trampolines select the mutant named by ``MUTANT_UNDER_TEST``), against
the given test files as they are now: a copy of the part's ``mutants/`` with the
repository's current ``tests/`` in ``/tmp``, one pytest session per mutant in one process
(niced by the caller). mutmut's cache is not touched.

    nice -n 15 python benchmarks/mutation_recheck.py PART tests/test_mutants_X.py [...]
    nice -n 15 python benchmarks/mutation_recheck.py PART --only NAME,NAME tests/...   # given mutants

Prints one line per survivor (``killed`` or ``survived``) and the totals; the survivors
still surviving are what ``benchmarks/results/mutation_survivors.md`` lists.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))


def survivors(part):
    from mutation_score import verdicts

    return [name for _, name, code in verdicts(ROOT / "mutation-runs" / part) if code == 0]


def main(argv):
    only = None
    if "--only" in argv:                       # these mutants instead of the survivors (a check of the check)
        i = argv.index("--only")
        only, argv = argv[i + 1].split(","), argv[:i] + argv[i + 2:]
    part, tests = argv[0], argv[1:]
    names = only or survivors(part)
    work = Path(tempfile.mkdtemp(prefix=f"recheck_{part}_"))
    copy = work / "mutants"
    shutil.copytree(ROOT / "mutation-runs" / part / "mutants", copy,
                    ignore=shutil.ignore_patterns("__pycache__", "tests"))
    shutil.copytree(ROOT / "tests", copy / "tests", ignore=shutil.ignore_patterns("__pycache__"))
    os.chdir(copy)
    sys.path.insert(0, str(copy))
    os.environ.setdefault("MPLBACKEND", "Agg")
    import pytest
    from mutmut.mutation.trampoline import set_mutant_under_test

    args = ["-x", "-q", "-p", "no:cacheprovider", "-o", "addopts=", "-W", "ignore", *tests]
    set_mutant_under_test("")
    with contextlib.redirect_stdout(io.StringIO()):
        clean = pytest.main(args)
    if clean != 0:
        print(f"the tests fail without a mutant (exit {clean}): nothing re-checked")
        return 1
    killed = 0
    for name in names:
        set_mutant_under_test(name)
        with contextlib.redirect_stdout(io.StringIO()):
            code = pytest.main(args)
        killed += code != 0
        print(f"{'killed' if code != 0 else 'survived'} {name}", flush=True)
    set_mutant_under_test("")
    print(f"{part}: {len(names)} survivors re-checked with {' '.join(tests)}: {killed} killed, "
          f"{len(names) - killed} still surviving")
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
