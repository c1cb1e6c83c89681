"""The package's structure: no import cycle, layers that import only downward, no private
name used across modules, lazy top-level imports, and modules and functions of a size a
reader can hold (``docs/architecture.md`` describes the layers checked here)."""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
PKG = SRC / "geodesia"

# Units of the package, bottom up. A module may import its own unit (the cycle test orders
# the modules inside it) and units of a lower rank only; the top-level package, the public
# facade, may import everything.
RANKS = {
    "_core": 0, "_lazy": 0, "_validate": 0, "_result": 0, "_synthetic": 0,
    "_solve": 1,
    "grid": 2, "mesh": 2,
    "eikonal": 3, "metrics": 3,
    "sampling": 4, "io": 4, "data": 4, "viz": 4,
    "meshing": 5, "embedding": 5,
    "surface": 6, "shapes": 6,  # surface's flattening and canonical forms embed by embedding/
    "cli": 7,
}  # fmt: skip
# io reads and writes the domains' data only: it must load no solver.
IO_MAY_IMPORT = {"geodesia._lazy", "geodesia._validate", "geodesia._result", "geodesia.grid.domain", "geodesia.grid.path",
                 "geodesia.mesh.trimesh"}  # fmt: skip
MAX_LINES = 500
MAX_FUNCTION_LINES = 80
MAX_COMPLEXITY = 25


def _modules() -> dict[str, Path]:
    out = {}
    for path in PKG.rglob("*.py"):
        name = ".".join(path.relative_to(SRC).with_suffix("").parts)
        out[name.removesuffix(".__init__")] = path
    return out


MODULES = _modules()


def _is_package(name: str) -> bool:
    return MODULES[name].name == "__init__.py"


def _targets(module: str, node: ast.Import | ast.ImportFrom) -> set[str]:
    """The package's modules (and ``geodesia._core``) that an import statement names.

    ``from x import name`` names ``x.name`` when that is a module, else ``x``. Importing a
    module runs its ancestors' ``__init__`` first, whoever imports it: edges to one's own
    ancestors are implicit and left out.
    """
    if isinstance(node, ast.Import):
        names = {a.name for a in node.names}
    else:
        stem = _stem(module, node)
        names = {f"{stem}.{a.name}" if f"{stem}.{a.name}" in MODULES or f"{stem}.{a.name}" == "geodesia._core" else stem
                 for a in node.names}  # fmt: skip
    ancestors = {".".join(module.split(".")[:k]) for k in range(1, module.count(".") + 1)}
    return {n for n in names if n.startswith("geodesia") and (n in MODULES or n == "geodesia._core")} - ancestors - {module}


def _graph() -> dict[str, set[str]]:
    """Every import edge between the package's modules: top level, deferred, TYPE_CHECKING.

    ``from .x import name`` is an edge to ``x`` (and to ``x.name`` when that is a module);
    an import of a package runs its ``__init__``, so it is an edge to the package.
    """
    edges: dict[str, set[str]] = {m: set() for m in MODULES}
    for m, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import | ast.ImportFrom):
                edges[m] |= _targets(m, node)
    return edges


def _unit(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def test_no_import_cycles():
    edges = _graph()
    state: dict[str, int] = {}
    cycles = []

    def visit(m: str, stack: list[str]) -> None:
        state[m] = 1
        stack.append(m)
        for t in sorted(edges.get(m, ())):
            if state.get(t) == 1:
                cycles.append(" -> ".join(stack[stack.index(t) :] + [t]))
            elif t not in state:
                visit(t, stack)
        stack.pop()
        state[m] = 2

    for m in sorted(edges):
        if m not in state:
            visit(m, [])
    assert not cycles, "import cycles:\n" + "\n".join(cycles)


def test_layers_import_only_downward():
    bad = []
    for m, targets in _graph().items():
        if m == "geodesia":
            continue
        unit = _unit(m)
        assert unit in RANKS, f"{m}: unit {unit!r} has no place in RANKS (tests/layout/test_layers.py, docs/architecture.md)"
        for t in targets:
            tu = _unit(t)
            if tu != unit and RANKS[tu] >= RANKS[unit]:
                bad.append(f"{m} imports {t} ({unit} is layer {RANKS[unit]}, {tu or 'geodesia'} is not below it)")
            if unit == "io" and tu != "io" and t not in IO_MAY_IMPORT:
                bad.append(f"{m} imports {t}: io reads and writes data and loads no solver")
    assert not bad, "\n".join(sorted(bad))


def test_children_do_not_import_their_package():
    """A module never takes names from its own subpackage's ``__init__`` (which imports
    the module back, for type checkers): it imports the sibling module that defines them."""
    bad = []
    for m, path in MODULES.items():
        ancestors = {".".join(m.split(".")[:k]) for k in range(2, m.count(".") + 1)}
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                for a in node.names:
                    if a.name in ("_core",):
                        continue
                    stem = _targets(m, ast.ImportFrom(module=node.module, names=[a], level=node.level))
                    raw = _stem(m, node)
                    if raw in ancestors and not stem:
                        bad.append(f"{m}:{node.lineno} imports {a.name} from its package {raw}")
    assert not bad, "\n".join(bad)


def _stem(module: str, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".")
    base = base if _is_package(module) else base[:-1]
    base = base[: len(base) - node.level + 1]
    return ".".join(base + ([node.module] if node.module else []))


def test_no_private_name_crosses_a_module():
    """``from x import _name`` of a function or class, and ``obj._attr`` on anything but
    ``self``/``cls`` (or a copy of ``self`` in its own class), are private uses."""
    bad = []
    for m, path in MODULES.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                for a in node.names:
                    is_module = any(t.endswith("." + a.name) for t in _targets(m, node))
                    if a.name.startswith("_") and not a.name.startswith("__") and not is_module:
                        bad.append(f"{m}:{node.lineno} imports the private name {a.name}")
            elif isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
                owner = node.value.id if isinstance(node.value, ast.Name) else None
                if owner not in ("self", "cls", "out") and not (owner or "").startswith("_"):
                    bad.append(f"{m}:{node.lineno} uses {ast.unparse(node)}")
    assert not bad, "\n".join(bad)


def test_no_deferred_imports_inside_the_package():
    """Imports of geodesia's own modules sit at the top of a module: an import inside a
    function hides a dependency (or a cycle). Optional third-party imports may be deferred."""
    bad = []
    for m, path in MODULES.items():
        for func in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(func, ast.FunctionDef | ast.AsyncFunctionDef):
                for node in ast.walk(func):
                    if isinstance(node, ast.Import | ast.ImportFrom) and _targets(m, node):
                        bad.append(f"{m}:{node.lineno} imports {sorted(_targets(m, node))} inside {func.name}()")
    assert not bad, "\n".join(bad)


def test_no_writes_into_other_objects_dicts():
    bad = [f"{m}: {line.strip()}" for m, p in MODULES.items() for line in p.read_text(encoding="utf-8").splitlines() if ".__dict__[" in line]
    assert not bad, "caches belong to their owners (functools.cached_property):\n" + "\n".join(bad)


def test_modules_and_functions_stay_small():
    lizard = pytest.importorskip("lizard")
    bad = []
    for m, path in MODULES.items():
        n = len(path.read_text(encoding="utf-8").splitlines())
        if n > MAX_LINES:
            bad.append(f"{m}: {n} lines (at most {MAX_LINES})")
        for f in lizard.analyze_file(str(path)).function_list:
            if f.nloc > MAX_FUNCTION_LINES or f.cyclomatic_complexity > MAX_COMPLEXITY:  # nloc: code, not docstrings
                bad.append(f"{m}.{f.name}: {f.nloc} lines of code, complexity {f.cyclomatic_complexity}")
    assert not bad, "\n".join(bad)


def _lazy_packages() -> list[str]:
    return sorted(m for m in MODULES if _is_package(m) and "attach(" in MODULES[m].read_text(encoding="utf-8"))


@pytest.mark.parametrize("package", _lazy_packages())
def test_lazy_names_resolve_and_match_the_type_checking_imports(package):
    """Every lazy name loads the object it names (not a submodule of the same name), and
    the ``TYPE_CHECKING`` block imports the same names, so readers and type checkers see
    what users get."""
    mod = importlib.import_module(package)
    tree = ast.parse(MODULES[package].read_text(encoding="utf-8"))
    checked = {
        a.asname or a.name
        for node in ast.walk(tree)
        if isinstance(node, ast.If) and ast.unparse(node.test) == "TYPE_CHECKING"
        for stmt in node.body
        if isinstance(stmt, ast.ImportFrom)
        for a in stmt.names
    }
    names = set(mod.__dir__())
    assert checked == names
    for name in names:
        value = getattr(mod, name)
        submodule = getattr(value, "__name__", None) == f"{package}.{name}"
        assert not (type(value).__name__ == "module" and not submodule), f"{package}.{name} is a module"


def _loaded_after(code: str) -> set[str]:
    out = subprocess.run(
        [sys.executable, "-c", f"import sys\n{code}\nprint('\\n'.join(sorted(sys.modules)))"],
        capture_output=True, text=True, timeout=120, check=True,
    )  # fmt: skip
    return set(out.stdout.split())


def test_import_geodesia_loads_no_subpackage_nor_scipy():
    loaded = _loaded_after("import geodesia")
    ours = {m for m in loaded if m.startswith("geodesia")}
    assert ours == {"geodesia", "geodesia._lazy"}
    assert not any(m.split(".")[0] == "scipy" for m in loaded)


def test_io_loads_no_solver_and_no_scipy_ndimage():
    loaded = _loaded_after("import geodesia.io\nfrom geodesia.io import read_swc, write_swc, read_image, Image")
    assert "geodesia._core" not in loaded
    assert not any(m.startswith(("scipy.ndimage", "geodesia.grid.march", "geodesia.eikonal")) for m in loaded)
