"""The package's layers: no import from a lower layer to a higher one, and no cycle between packages.

Every ``import`` in every module counts, at module level or inside a function (a lazy
import is still a dependency). The layers, bottom first: what everything may read
(errors, the canonical states, the input fields), the plant, the control laws, the
handling qualities, the design, input/output, their presentation and simulation, and
the commands and the public API on top. The top layer is the application: its units (the
package's ``__init__`` re-exporting the API, the commands, the ``-m`` shims) may use each
other freely, so the cycle check takes it as one unit.
"""

import ast
import functools
import itertools
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "fcs_design"

LAYERS = (
    ("errors", "states", "lru", "fields", "forked"),
    ("plant",),
    ("laws",),
    ("qualities",),
    ("design",),
    ("sources",),
    ("io",),
    ("report", "plotting", "sim"),
    ("commands", "api", "analyze", "solve", "check", "fly", "compare", "import_jsbsim", "__main__", "__init__"),
)
RANK = {name: rank for rank, names in enumerate(LAYERS) for name in names}


def _unit(module):
    """The layer unit of a dotted module name: its subpackage (or top-level module) under fcs_design."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


@functools.lru_cache(maxsize=None)
def _imports():
    """(importing module, imported module, line) of every fcs_design import in the package,
    parsed once for the tests below (the package's ~27 000 lines: about half a second each time)."""
    return tuple(_parsed_imports())


def _parsed_imports():
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        module = ".".join(rel.parts)
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("fcs_design"):
                targets = [node.module]
                if node.module == "fcs_design":        # from fcs_design import plant, __version__, ...
                    targets = [f"fcs_design.{a.name}" if (PACKAGE / a.name).is_dir()
                               or (PACKAGE / f"{a.name}.py").is_file() else "fcs_design" for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names if a.name.startswith("fcs_design")]
            else:
                continue
            for target in targets:
                yield module, target, node.lineno


def test_every_unit_has_a_layer():
    units = {_unit(m) for m, _, _ in _imports()} | {_unit(t) for _, t, _ in _imports()}
    assert units <= set(RANK), f"units without a layer: {sorted(units - set(RANK))}"


def test_no_import_goes_up_a_layer():
    upward = [f"{m}:{line} imports {t}" for m, t, line in _imports()
              if RANK.get(_unit(t), -1) > RANK.get(_unit(m), -1)]
    assert not upward, "upward imports:\n" + "\n".join(sorted(upward))


def _package(module):
    unit = _unit(module)
    return "application" if RANK.get(unit) == len(LAYERS) - 1 else unit


def test_no_cycle_between_packages():
    edges = {(_package(m), _package(t)) for m, t, _ in _imports() if _package(m) != _package(t)}
    units = {u for e in edges for u in e}
    reach = {u: {b for a, b in edges if a == u} for u in units}
    for _ in units:                                   # transitive closure
        for u in units:
            reach[u] |= set(itertools.chain.from_iterable(reach[v] for v in reach[u]))
    cycles = sorted(u for u in units if u in reach[u])
    assert not cycles, f"packages on an import cycle: {cycles}"
