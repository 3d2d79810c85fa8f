"""The import graph of python/offroad: no cycles, and heavy imports in their corners.

Every module is parsed with `ast` (nothing is imported to build the graph). An edge
A → B means A imports the offroad module B when A itself is imported: module-level
`import` / `from … import` statements, including `from offroad import x` of a
submodule x; imports under `if TYPE_CHECKING:` are for the type checker only and
do not count. Function-local imports are allowed only for rasterio and matplotlib,
the two heavy dependencies, and fiona and shapely (the optional `vector` extra), so
that `import offroad` stays light.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "python" / "offroad"
#: The only packages a function may import lazily (fiona and shapely: the `vector` extra).
LAZY_OK = frozenset({"rasterio", "matplotlib", "fiona", "shapely"})
#: offroad modules of an optional extra that a command imports lazily (`offroad layers
#: --tiled` imports offroad.tiled, which needs the `dask` extra).
LAZY_MODULES = frozenset({"offroad.tiled"})
#: Which offroad modules may import each heavy package (lazily, inside functions).
HEAVY_HOMES = {
    "rasterio": frozenset(
        {
            "offroad.io",
            "offroad.geo",
            "offroad.vector_io",
            "offroad.tiled.source",
            "offroad.tiled.writer",
            "offroad.tiled.layerfile",
            "offroad.tiled.build",
        }
    ),
    "fiona": frozenset({"offroad.vector_io"}),
    "shapely": frozenset({"offroad.vector_io"}),
    "matplotlib": frozenset(
        {"offroad._figure", "offroad.plot", "offroad.plot_layers", "offroad.paper.figures"}
    ),
}


def module_sources(root: Path = PACKAGE) -> dict[str, str]:
    """``{dotted module name: source}`` of every .py file under the package `root`;
    a native module (a ``.pyi`` stub without a ``.py``, e.g. ``offroad._core``) is a
    node with no source: it imports no offroad module."""
    out = {}
    for path in sorted([*root.rglob("*.py"), *root.rglob("*.pyi")]):
        if path.suffix == ".pyi" and path.with_suffix(".py").exists():
            continue
        parts = path.relative_to(root.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = "" if path.suffix == ".pyi" else path.read_text(encoding="utf-8")
    return out


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(
    body: Sequence[ast.AST], in_function: bool = False
) -> Iterator[tuple[ast.Import | ast.ImportFrom, bool]]:
    """Every import statement in `body` and whether it runs inside a function;
    `if TYPE_CHECKING:` blocks are skipped (their `else` branch is kept)."""
    for node in body:
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node, in_function
        elif isinstance(node, ast.If) and _is_type_checking(node.test):
            yield from _imports(node.orelse, in_function)
        elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            yield from _imports(node.body, True)
        else:  # class bodies, if/try/with/for blocks, except handlers
            for field in ("body", "orelse", "finalbody", "handlers"):
                inner = getattr(node, field, None)
                if isinstance(inner, list):
                    yield from _imports(inner, in_function)


def _targets(
    node: ast.Import | ast.ImportFrom, module: str, is_package: bool, modules: Mapping[str, str]
) -> list[str]:
    """The dotted names `node` imports (offroad or not), submodules resolved."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    base = node.module or ""
    if node.level:
        package = module if is_package else module.rpartition(".")[0]
        for _ in range(node.level - 1):
            package = package.rpartition(".")[0]
        base = f"{package}.{base}" if base else package
    out = []
    for a in node.names:
        sub = f"{base}.{a.name}"
        out.append(sub if sub in modules else base)
    return out


def _owner(name: str, modules: Mapping[str, str]) -> str | None:
    """The offroad module that `name` (a dotted import target) is, or lies in."""
    while name:
        if name in modules:
            return name
        name = name.rpartition(".")[0]
    return None


def import_graph(modules: Mapping[str, str]) -> tuple[dict[str, set[str]], list[str]]:
    """The module-level import graph of `modules` (``{name: source}``) and the list of
    function-local imports of anything but rasterio or matplotlib, as
    ``"module:line imports target"`` lines."""
    graph: dict[str, set[str]] = {m: set() for m in modules}
    lazy_bad = []
    for module, source in modules.items():
        tree = ast.parse(source)
        is_package = f"{module}.__init__" not in modules and any(
            other.startswith(f"{module}.") for other in modules
        )
        for node, in_function in _imports(tree.body):
            for target in _targets(node, module, is_package, modules):
                if in_function:
                    lazy_ok = target.split(".")[0] in LAZY_OK or any(
                        target == m or target.startswith(m + ".") for m in LAZY_MODULES
                    )
                    if not lazy_ok:
                        lazy_bad.append(f"{module}:{node.lineno} imports {target}")
                    continue
                owner = _owner(target, modules)
                if owner is not None and owner != module:
                    graph[module].add(owner)
    return graph, lazy_bad


def find_cycle(graph: Mapping[str, set[str]]) -> list[str] | None:
    """One cycle of `graph` as ``[a, b, …, a]``, or None when it has none."""
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return [*stack[stack.index(nxt) :], nxt]
            if nxt not in state and (found := visit(nxt)) is not None:
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)) is not None:
            return found
    return None


def heavy_imports(modules: Mapping[str, str]) -> dict[str, set[tuple[str, bool]]]:
    """``{heavy package: {(module, at module level?)}}`` for rasterio and matplotlib,
    `if TYPE_CHECKING:` imports excluded."""
    out: dict[str, set[tuple[str, bool]]] = {pkg: set() for pkg in HEAVY_HOMES}
    for module, source in modules.items():
        for node, in_function in _imports(ast.parse(source).body):
            for target in _targets(node, module, False, modules):
                top = target.split(".")[0]
                if top in out:
                    out[top].add((module, not in_function))
    return out


# --- the checker itself, on tiny made-up packages -------------------------------------


def test_the_checker_finds_a_cycle_through_from_package_import() -> None:
    fake = {
        "pkg": "",
        "pkg.a": "from pkg import b\n",
        "pkg.b": "import os\nfrom pkg.c import thing\n",
        "pkg.c": "from . import a\n",
    }
    graph, lazy = import_graph(fake)
    assert graph == {"pkg": set(), "pkg.a": {"pkg.b"}, "pkg.b": {"pkg.c"}, "pkg.c": {"pkg.a"}}
    assert lazy == []
    assert find_cycle(graph) == ["pkg.a", "pkg.b", "pkg.c", "pkg.a"]


def test_the_checker_skips_type_checking_and_flags_lazy_imports() -> None:
    fake = {
        "pkg": "",
        "pkg.a": (
            "from typing import TYPE_CHECKING\n"
            "if TYPE_CHECKING:\n    from pkg.b import B\n"
            "def f():\n    import matplotlib.pyplot\n    from pkg import b\n"
        ),
        "pkg.b": "from pkg.a import f\n",
    }
    graph, lazy = import_graph(fake)
    assert graph["pkg.a"] == set() and graph["pkg.b"] == {"pkg.a"}
    assert find_cycle(graph) is None
    assert lazy == ["pkg.a:6 imports pkg.b"]
    assert heavy_imports(fake)["matplotlib"] == {("pkg.a", False)}


# --- python/offroad -------------------------------------------------------------------


@pytest.fixture(scope="module")
def offroad_modules() -> dict[str, str]:
    modules = module_sources()
    assert {"offroad", "offroad._core", "offroad.cli", "offroad.paper.measure"} <= set(modules)
    return modules


def test_offroad_import_graph_has_no_cycle(offroad_modules: dict[str, str]) -> None:
    graph, _ = import_graph(offroad_modules)
    assert graph["offroad.cli"] >= {"offroad.cli.plan", "offroad.cli._common"}
    assert find_cycle(graph) is None, " → ".join(find_cycle(graph) or [])


def test_function_local_imports_are_only_rasterio_and_matplotlib(
    offroad_modules: dict[str, str],
) -> None:
    _, lazy_bad = import_graph(offroad_modules)
    assert lazy_bad == [], "move these imports to module level:\n" + "\n".join(lazy_bad)


def test_heavy_imports_stay_in_their_corners(offroad_modules: dict[str, str]) -> None:
    for package, users in heavy_imports(offroad_modules).items():
        assert {m for m, _ in users} <= HEAVY_HOMES[package], package
        assert not [m for m, module_level in users if module_level], package


def test_importing_the_package_loads_no_heavy_dependency() -> None:
    code = (
        "import sys, offroad, offroad.cli, offroad.paper, offroad.plot, offroad.io\n"
        "heavy = {'matplotlib', 'rasterio', 'fiona', 'shapely'}\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & heavy))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    assert out.stdout.strip() == "[]"
