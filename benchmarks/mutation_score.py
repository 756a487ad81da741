"""Mutation score per module from mutmut 3's verdicts (mutants/**/*.py.meta).

Run after ``mutmut run`` (benchmarks/mutation.sh does both); ``--folder F`` reads F/mutants
(a part's folder, mutation-runs/PART) instead of the repository's own mutants/. A mutant with no test
that reaches it ("no tests") counts as not killed; timeouts and segfaults count as
killed (the mutant broke the code badly enough to hang or crash the tests).

    python benchmarks/mutation_score.py            # table
    python benchmarks/mutation_score.py --survivors  # one surviving mutant name a line
    python benchmarks/mutation_score.py --folder mutation-runs/margins
"""

from __future__ import annotations

import json
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
KILLED = {1, 3, 36, 24, -24, 152, 255, -11, -9, 37}


def verdicts(folder=ROOT):
    for meta in sorted((folder / "mutants").rglob("*.py.meta")):
        module = str(meta.relative_to(folder / "mutants"))[: -len(".meta")]
        for name, code in json.loads(meta.read_text())["exit_code_by_key"].items():
            yield module, name, code


def main(argv):
    folder = ROOT
    if "--folder" in argv:
        folder = Path(argv[argv.index("--folder") + 1]).resolve()
    if "--survivors" in argv:
        for module, name, code in verdicts(folder):
            if code not in KILLED and code is not None:
                print(name)
        return
    by_module = {}
    for module, _, code in verdicts(folder):
        by_module.setdefault(module, Counter())[
            "killed" if code in KILLED else "not checked" if code is None
            else "survived" if code == 0 else "no tests" if code in (5, 33) else f"exit {code}"] += 1
    total = Counter()
    print(f"{'module':45s} {'mutants':>8s} {'killed':>7s} {'survived':>9s} {'no tests':>9s} {'score':>7s}")
    for module, c in by_module.items():
        n = sum(c.values()) - c["not checked"]
        total.update(c)
        print(f"{module:45s} {n:8d} {c['killed']:7d} {c['survived']:9d} {c['no tests']:9d} "
              f"{100.0 * c['killed'] / max(n, 1):6.1f}%")
    n = sum(total.values()) - total["not checked"]
    print(f"{'all':45s} {n:8d} {total['killed']:7d} {total['survived']:9d} {total['no tests']:9d} "
          f"{100.0 * total['killed'] / max(n, 1):6.1f}%")
    if total["not checked"]:
        print(f"({total['not checked']} mutants not checked yet)")


if __name__ == "__main__":
    main(sys.argv[1:])
