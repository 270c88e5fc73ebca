"""The package's shape: modules that depend one way, and commands only in ``uavform.cli``
(docs/architecture.md)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PKG = REPO / "python" / "uavform"


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _module_level_imports(path: Path, modules: set[str]) -> set[str]:
    """uavform modules imported when ``path`` is imported (not inside functions, not under
    ``if TYPE_CHECKING``); ``from . import x`` counts as importing ``x`` when x is a module."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()

    def visit(body: list[ast.stmt]) -> None:
        for node in body:
            if isinstance(node, ast.If):
                if not _is_type_checking(node.test):
                    visit(node.body)
                visit(node.orelse)
            elif isinstance(node, ast.Try):
                visit(node.body)
                for h in node.handlers:
                    visit(h.body)
            elif isinstance(node, ast.Import):
                found.update(a.name for a in node.names if a.name in modules)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[: len(base) - (node.level - 1)]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                if target in modules:
                    found.add(target)
                for a in node.names:
                    if f"{target}.{a.name}" in modules:
                        found.add(f"{target}.{a.name}")

    visit(ast.parse(path.read_text()).body)
    found.discard(name)
    return found


def _graph() -> dict[str, set[str]]:
    files = sorted(PKG.rglob("*.py"))
    modules = {_module_name(p) for p in files}
    return {_module_name(p): _module_level_imports(p, modules) for p in files}


def test_graph_is_read() -> None:
    g = _graph()
    # A module the package certainly imports at module level, as a check of the reader.
    assert "uavform.simulation" in g["uavform"]
    assert "uavform.spec" in g["uavform.simulation"]


def test_no_two_modules_import_each_other() -> None:
    """No import cycle among the package's modules, counting module-level imports (a
    package imports its submodules; a parent package importing a child is not a cycle with
    the child's relative imports of siblings)."""
    g = _graph()
    cycles = []
    state: dict[str, int] = {}

    def dfs(u: str, stack: list[str]) -> None:
        state[u] = 1
        stack.append(u)
        for v in sorted(g.get(u, ())):
            # A submodule that imports its own package's __init__ re-enters a package being
            # initialised; that is the parent/child relation, not a cycle between siblings.
            if u.startswith(v + "."):
                continue
            if state.get(v) == 1:
                cycles.append(stack[stack.index(v) :] + [v])
            elif v not in state:
                dfs(v, stack)
        stack.pop()
        state[u] = 2

    for m in sorted(g):
        if m not in state:
            dfs(m, [])
    assert not cycles, f"import cycles: {cycles}"


@pytest.mark.parametrize(
    "path", [p for p in sorted(PKG.rglob("*.py")) if "cli" not in p.relative_to(PKG).parts]
)
def test_library_modules_have_no_command_line_code(path: Path) -> None:
    tree = ast.parse(path.read_text())
    names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert "argparse" not in names, f"{path.name} imports argparse: commands go to uavform.cli"
    defs = [n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)]
    assert not [d for d in defs if d.startswith("cmd_")], f"{path.name} defines cmd_* functions"
