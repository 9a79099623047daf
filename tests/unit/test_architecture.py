"""The package's layout, read from its source with ast (nothing is imported): no import circle
between sphflume's modules, no module over 600 lines, and no import between sphflume modules
inside a function except in the CLI, whose subcommands start their heavy imports lazily."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "sphflume"
MAX_LINES = 600
LAZY_IMPORTS_ALLOWED = ("sphflume.cli",)  # the CLI's lazy start-up (`sphflume --help` at once)


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {module_name(path): path for path in sorted(PACKAGE.rglob("*.py"))}


def _imported(node: ast.Import | ast.ImportFrom, module: str, is_package: bool) -> set[str]:
    """The sphflume modules an import statement names: for ``from P import x`` the module P.x
    where x is one, else P (x is defined in P); for ``import P.Q`` the module P.Q."""
    if isinstance(node, ast.Import):
        names = [alias.name for alias in node.names]
    else:
        base = node.module or ""
        if node.level:
            parts = module.split(".") if is_package else module.split(".")[:-1]
            parts = parts[: len(parts) - node.level + 1]
            base = ".".join(parts + ([node.module] if node.module else []))
        names = [
            f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base
            for alias in node.names
        ]
    found = set()
    for name in names:
        while name and name not in MODULES:
            name = name.rpartition(".")[0]
        if name.startswith("sphflume") and name != module:
            found.add(name)
    return found


def imports(module: str) -> tuple[set[str], set[str]]:
    """(modules imported at module level, modules imported inside functions) by ``module``."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    in_functions = {
        id(inner)
        for node in ast.walk(tree)
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
        for inner in ast.walk(node)
        if isinstance(inner, (ast.Import, ast.ImportFrom))
    }
    top, lazy = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            found = _imported(node, module, path.name == "__init__.py")
            (lazy if id(node) in in_functions else top).update(found)
    return top, lazy


def graph() -> dict[str, set[str]]:
    """Every module's imports, at module level or in functions. (Loading a submodule also runs
    its package's ``__init__``; that is Python's order of loading, not a dependency, and is
    left out: a package that gathers its modules' API, as ``sphflume.batch`` does, would
    otherwise be a circle with each of them.)"""
    return {module: set.union(*imports(module)) for module in MODULES}


def circles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for other in sorted(edges[node]):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in on_stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                on_stack.discard(top)
                component.append(top)
                if top == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(edges):
        if node not in index:
            visit(node)
    return found


def test_the_package_has_no_import_circle() -> None:
    assert circles(graph()) == []


def test_the_circle_finder_finds_a_circle() -> None:
    edges = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert circles(edges) == [["a", "b", "c"]]


def test_no_module_is_over_600_lines() -> None:
    lengths = {
        module: len(path.read_text(encoding="utf-8").splitlines())
        for module, path in MODULES.items()
    }
    assert {module: n for module, n in lengths.items() if n > MAX_LINES} == {}


def test_sphflume_modules_are_imported_at_module_level_outside_the_cli() -> None:
    lazy = {
        module: sorted(imports(module)[1])
        for module in MODULES
        if not module.startswith(LAZY_IMPORTS_ALLOWED)
    }
    assert {module: found for module, found in lazy.items() if found} == {}


def test_the_reader_sees_imports_of_every_kind() -> None:
    top, lazy = imports("sphflume.cli.run")
    assert "sphflume.cli.common" in top
    assert "sphflume.simulation.loop" in lazy  # a lazy import in a subcommand
    top, _ = imports("sphflume.batch")
    assert {"sphflume.batch.planning", "sphflume.batch.runner", "sphflume.batch.table"} <= top
