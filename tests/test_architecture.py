"""The package's import graph has no circles (issue #12).

The graph is built from the source with ``ast``, not by importing: every ``import`` and
``from ... import`` of a ``fuzzydsl`` module anywhere in a file counts, including those inside
functions (a deferred import still ties the two modules together; it only hides the circle until
the function runs) and those guarded by ``try``. Only imports under ``if TYPE_CHECKING:`` are left
out: they never run, so they cannot make an import fail or a module half-initialised, and they
are how a module names another's type for the type checker without depending on it. (They
are still collected, as ``type_only`` below, and printed when a circle is found.)

``from . import x`` and ``from .pkg import name`` count as an edge to the submodule when ``x``
(``pkg.name``) is one, else to the package's ``__init__``; a module's implicit import of its own
parent packages is not an edge (every module would then depend on ``fuzzydsl/__init__``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "fuzzydsl"

#: Import edges (importer, imported) of circles that are known and being broken elsewhere: empty
#: since #12 landed. An edge may be listed only while a branch breaks it, with the reason; the
#: guard tests below fail once it no longer exists or no longer closes a circle.
OWNED_ELSEWHERE: frozenset[tuple[str, str]] = frozenset({
})


def _modules(package: Path) -> dict[str, tuple[Path, bool]]:
    """Dotted name -> (file, is a package ``__init__``) of every module of the package."""
    out: dict[str, tuple[Path, bool]] = {}
    for f in sorted(package.rglob("*.py")):
        parts = list(f.relative_to(package.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        if is_package:
            parts.pop()
        out[".".join(parts)] = (f, is_package)
    return out


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imports(tree: ast.AST) -> list[tuple[ast.Import | ast.ImportFrom, bool]]:
    """Every import statement with whether it sits under ``if TYPE_CHECKING:`` (its body only;
    an ``else:`` branch runs)."""
    found: list[tuple[ast.Import | ast.ImportFrom, bool]] = []

    def walk(node: ast.AST, type_only: bool) -> None:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            found.append((node, type_only))
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.body:
                walk(child, True)
            for child in node.orelse:
                walk(child, type_only)
            return
        for child in ast.iter_child_nodes(node):
            walk(child, type_only)

    walk(tree, False)
    return found


def import_graph(package: Path = PACKAGE) -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(edges that run, edges under TYPE_CHECKING) between the package's modules."""
    modules = _modules(package)
    top = package.name

    def owner(name: str) -> str | None:
        """The module ``name`` is, or the innermost package holding it."""
        while name and name not in modules:
            name = name.rpartition(".")[0]
        return name or None

    runs: dict[str, set[str]] = {m: set() for m in modules}
    type_only: dict[str, set[str]] = {m: set() for m in modules}
    for name, (path, is_package) in modules.items():
        here = name.split(".") if is_package else name.split(".")[:-1]
        for node, only_types in _imports(ast.parse(path.read_text(encoding="utf-8"))):
            targets: list[str | None] = []
            if isinstance(node, ast.Import):
                targets = [owner(a.name) for a in node.names if a.name.split(".")[0] == top]
            else:
                if node.level:
                    base = here[:len(here) - node.level + 1]
                    source = ".".join(base + ([node.module] if node.module else []))
                else:
                    source = node.module or ""
                if source.split(".")[0] != top:
                    continue
                for alias in node.names:
                    sub = f"{source}.{alias.name}"
                    targets.append(sub if sub in modules else owner(source))
            for target in targets:
                if target is not None and target != name:
                    (type_only if only_types else runs)[name].add(target)
    return runs, type_only


def find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """One circle of ``edges`` as [a, b, ..., a], or None (a depth-first search, iterative)."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    for start in sorted(edges):
        if state.get(start):
            continue
        path = [start]
        stack = [iter(sorted(edges[start]))]
        state[start] = 1
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                stack.pop()
            elif state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            elif not state.get(nxt):
                state[nxt] = 1
                path.append(nxt)
                stack.append(iter(sorted(edges.get(nxt, ()))))
    return None


def test_the_import_graph_has_no_circles() -> None:
    runs, type_only = import_graph()
    edges = {m: {t for t in targets if (m, t) not in OWNED_ELSEWHERE} for m, targets in runs.items()}
    cycle = find_cycle(edges)
    if cycle is not None:
        pairs = list(zip(cycle, cycle[1:]))
        hidden = [f"{a} -> {b} (TYPE_CHECKING)" for a, b in pairs if b in type_only[a]]
        pytest.fail("import circle: " + " -> ".join(cycle) + ("; " + ", ".join(hidden)
                                                              if hidden else ""))


def test_owned_elsewhere_lists_only_edges_that_exist() -> None:
    """An edge broken since (by its owner's merge) must leave the set, so it cannot hide a new
    circle through the same two modules."""
    runs, _ = import_graph()
    stale = sorted(e for e in OWNED_ELSEWHERE if e[1] not in runs.get(e[0], set()))
    assert not stale, f"OWNED_ELSEWHERE edges no longer in the graph, remove them: {stale}"


def test_each_owned_elsewhere_edge_closes_a_circle() -> None:
    """Each listed edge is there because it closes a circle; with it the graph has one."""
    runs, _ = import_graph()
    for edge in sorted(OWNED_ELSEWHERE):
        edges = {m: {t for t in ts if (m, t) not in OWNED_ELSEWHERE or (m, t) == edge}
                 for m, ts in runs.items()}
        assert find_cycle(edges) is not None, f"{edge} closes no circle: remove it from the set"


# --- the graph builder itself, on graphs whose answer is known ------------------------------


def test_find_cycle_finds_a_planted_circle_and_no_false_one() -> None:
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None
    assert find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None  # a diamond is fine
    cycle = find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}})
    assert cycle is not None and cycle[0] == cycle[-1] and set(cycle) == {"a", "b", "c"}


def test_the_builder_on_a_planted_package(tmp_path: Path) -> None:
    """Each kind of import on a small package whose graph is known."""
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    files = {
        "__init__.py": "from .a import f\n",
        "a.py": "import os\nfrom . import b\ndef f():\n    from .sub.c import g\n",
        "b.py": ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .a import f\n"
                 "else:\n    from . import d\n"),
        "d.py": "try:\n    import pkg.sub\nexcept ImportError:\n    pass\n",
        "sub/__init__.py": "",
        "sub/c.py": "from ..b import name_in_b\nfrom .. import a\n",
    }
    for name, text in files.items():
        (pkg / name).write_text(text, encoding="utf-8")
    runs, type_only = import_graph(pkg)
    assert runs == {"pkg": {"pkg.a"}, "pkg.a": {"pkg.b", "pkg.sub.c"}, "pkg.b": {"pkg.d"},
                    "pkg.d": {"pkg.sub"}, "pkg.sub": set(), "pkg.sub.c": {"pkg.b", "pkg.a"}}
    assert type_only["pkg.b"] == {"pkg.a"}
    cycle = find_cycle(runs)  # a -> sub.c -> a, through the deferred import
    assert cycle is not None and set(cycle) == {"pkg.a", "pkg.sub.c"}
