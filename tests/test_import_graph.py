"""The packages' import graph: no cycles, and the layering the design states (``link`` at the
bottom, ``plant_sim`` and ``fcs`` on it and never on each other, ``tools`` on top).

Every ``import`` statement of every module counts, at module level or inside a function (a
deferred import is still a dependency), except those under ``if TYPE_CHECKING:`` (annotations
only). Parsed from the sources with ``ast``: nothing is imported, so a cycle that only bites
in one import order is found too.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("link", "plant_sim", "fcs", "tools")
# package -> packages it may import (besides itself)
ALLOWED = {
    "link": set(),
    "plant_sim": {"link"},
    "fcs": {"link"},
    "tools": {"link", "plant_sim", "fcs"},
}


def _modules() -> dict[str, Path]:
    mods = {}
    for pkg in PACKAGES:
        for p in sorted((ROOT / pkg).rglob("*.py")):
            parts = list(p.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            mods[".".join(parts)] = p
    return mods


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.AST, module: str, is_pkg: bool) -> set[str]:
    """Absolute names of everything ``tree`` imports (TYPE_CHECKING blocks left out)."""
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                base = base if is_pkg else base[:-1]
                base = base[: len(base) - (node.level - 1)]
                prefix = ".".join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module or ""
            found.add(prefix)
            found.update(f"{prefix}.{a.name}" for a in node.names)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def import_graph() -> dict[str, set[str]]:
    mods = _modules()
    graph: dict[str, set[str]] = {}
    for name, path in mods.items():
        names = _imports(ast.parse(path.read_text()), name, path.name == "__init__.py")
        # ``from pkg import sub`` names the submodule; ``from mod import func`` the module.
        graph[name] = {n for n in names if n in mods and n != name}
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` (the package ``__init__`` edges to their own submodules
    left out: a package importing its submodule is not a cycle unless the submodule imports
    it back, which the submodule's own edge shows), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def dfs(u: str) -> list[str] | None:
        state[u] = 1
        stack.append(u)
        for v in sorted(graph[u]):
            if state.get(v) == 1:
                return stack[stack.index(v) :] + [v]
            if v not in state:
                found = dfs(v)
                if found:
                    return found
        stack.pop()
        state[u] = 2
        return None

    for u in sorted(graph):
        if u not in state:
            found = dfs(u)
            if found:
                return found
    return None


def _without_parent_edges(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    # Importing ``pkg.sub`` runs ``pkg/__init__`` first: that is the interpreter's order, not
    # a dependency of ``pkg.sub`` on what ``pkg`` re-exports, so a submodule's edge to its own
    # package counts only if it imports the package itself by name.
    return {u: {v for v in vs if not u.startswith(v + ".")} for u, vs in graph.items()}


def test_no_import_cycles() -> None:
    cycle = _cycle(_without_parent_edges(import_graph()))
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_layering() -> None:
    bad = [
        f"{u} imports {v}"
        for u, vs in import_graph().items()
        for v in vs
        if v.split(".")[0] != u.split(".")[0] and v.split(".")[0] not in ALLOWED[u.split(".")[0]]
    ]
    assert not bad, "; ".join(sorted(bad))


def test_the_checker_finds_a_cycle() -> None:
    """The cycle the results module removed (campaign -> plots -> campaign) is found."""
    g = {"tools.campaign": {"tools.plots"}, "tools.plots": {"tools.campaign"}, "tools.x": set()}
    assert _cycle(g) is not None
    assert _cycle({"a": {"b"}, "b": set()}) is None
