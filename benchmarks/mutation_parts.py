"""The mutation run in parts: each part's modules and tests, in its own folder.

``pyproject.toml`` holds ``[tool.mutmut]`` (the settings every part shares; its own
``only_mutate`` and test selection are the ``core`` part) and
``[tool.fcs_design.mutation.PART]`` (each other part's ``modules`` and ``tests``). A part
runs in ``mutation-runs/PART/``: a copy of the package, tests, problems and data with a
pyproject whose ``[tool.mutmut]`` names that part's modules and tests (the fast ones,
``-m "not slow"``, for every part but core), so that each part
keeps its own mutmut cache (``mutants/``) and the parts can run one at a time, resumed.

    python benchmarks/mutation_parts.py list          # the parts and their modules
    python benchmarks/mutation_parts.py setup PART    # (re)create mutation-runs/PART; prints it
    python benchmarks/mutation_parts.py missing       # modules of design/ qualities/ laws/ plant/
                                                      # sim/ io/export.py io/schedule.py in no part
"""

from __future__ import annotations

import shutil
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RUNS = ROOT / "mutation-runs"
COPIED = ("fcs_design", "tests", "problems", "data")
COVERED = ("fcs_design/design", "fcs_design/qualities", "fcs_design/laws", "fcs_design/plant", "fcs_design/sim")
COVERED_FILES = ("fcs_design/io/export.py", "fcs_design/design/schedule.py")


def _pyproject():
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def parts():
    """part -> (modules, tests, slow tests too); ``core`` is [tool.mutmut]'s own."""
    data = _pyproject()["tool"]
    base = data["mutmut"]
    out = {"core": (list(base["only_mutate"]), list(base["pytest_add_cli_args_test_selection"]), True)}
    for name, part in data["fcs_design"]["mutation"].items():
        out[name] = (list(part["modules"]), list(part["tests"]), bool(part.get("slow_tests", False)))
    return out


def _toml_list(values):
    return "[" + ", ".join(f'"{v}"' for v in values) + "]"


def setup(name):
    modules, tests, slow = parts()[name]
    base = _pyproject()["tool"]["mutmut"]
    folder = RUNS / name
    folder.mkdir(parents=True, exist_ok=True)
    for item in COPIED:
        # replaced as a whole (mutmut's cache in mutants/ stays and re-checks what changed)
        if (folder / item).exists():
            shutil.rmtree(folder / item)
        shutil.copytree(ROOT / item, folder / item, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "README.md", folder / "README.md")
    lines = ["[tool.mutmut]"]
    for key, value in base.items():
        if key == "only_mutate":
            value = modules
        elif key == "pytest_add_cli_args_test_selection":
            value = tests
        elif key == "pytest_add_cli_args" and not slow:
            # a part runs the fast tests of its files (tests/conftest.py's slow marker): a
            # mutant of a function every solve calls would otherwise wait for whole solves
            # (slow_tests = true where the slow ones are the only ones, e.g. the flights)
            value = list(value) + ["-m", "not slow"]
        lines.append(f"{key} = {_toml_list(value)}")
    lines += ["", "[tool.pytest.ini_options]", 'testpaths = ["tests"]', 'markers = ["slow: left out of a part"]', ""]
    (folder / "pyproject.toml").write_text("\n".join(lines))
    return folder


def missing():
    import fnmatch

    patterns = [m for modules, _, _ in parts().values() for m in modules]
    wanted = sorted(str(p.relative_to(ROOT)) for d in COVERED for p in (ROOT / d).rglob("*.py")
                    if p.name != "__init__.py") + list(COVERED_FILES)
    return [m for m in wanted if not any(fnmatch.fnmatch(m, p) for p in patterns)]


def main(argv):
    if argv[:1] == ["list"]:
        for name, (modules, tests, _) in parts().items():
            print(f"{name}: {' '.join(m.removeprefix('fcs_design/') for m in modules)}  ({len(tests)} test files)")
    elif argv[:1] == ["setup"] and len(argv) == 2:
        if argv[1] not in parts():
            print(f"unknown part {argv[1]!r}; parts: {', '.join(parts())}", file=sys.stderr)
            return 2
        print(setup(argv[1]))
    elif argv[:1] == ["missing"]:
        for m in missing():
            print(m)
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
