"""The package's layers: physics at the bottom, then the paper's data, configs, optimisers, the runner,
the reports and studies, and the CLI on top. A module imports only from its own layer or below (at
module level or inside a function), and no two modules import each other, directly or round a circle."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "suspbench"

#: layer of each top-level module or subpackage of suspbench (the package itself: its version constants)
LAYERS = {
    "": 0,
    "errors": 0,
    "lazy": 0,
    "physics": 1,
    "paper": 2,
    "config": 3,
    "optimise": 4,
    "runner": 5,
    "report": 6,
    "study": 6,
    "frontstudy": 6,
    "plan": 6,
    "points": 6,
    "roadtest": 6,
    "measured": 6,
    "calibrate": 6,
    "bench": 6,
    "cli": 7,
}


def _name(path: Path) -> str:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_module(name: str) -> bool:
    p = SRC.parent / name.replace(".", "/")
    return p.with_suffix(".py").is_file() or (p / "__init__.py").is_file()


def import_graph() -> dict[str, set[str]]:
    """Module -> the suspbench modules it imports anywhere in its body."""
    graph: dict[str, set[str]] = {}
    for path in sorted(SRC.rglob("*.py")):
        out = graph.setdefault(_name(path), set())
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "suspbench":
                out.add(node.module)
                out.update(
                    f"{node.module}.{a.name}" for a in node.names if _is_module(f"{node.module}.{a.name}")
                )
            elif isinstance(node, ast.Import):
                out.update(a.name for a in node.names if a.name.split(".")[0] == "suspbench")
    return graph


def layer(module: str) -> int:
    parts = module.split(".")
    return LAYERS[parts[1] if len(parts) > 1 else ""]


def test_every_module_has_a_layer():
    assert all(layer(m) >= 0 for m in import_graph())


def test_no_module_imports_from_a_layer_above_it():
    up = sorted(
        f"{m} -> {t}" for m, targets in import_graph().items() for t in targets if layer(t) > layer(m)
    )
    assert up == []


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_cycle_finder_finds_a_known_circle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_circles():
    # a package importing its own submodules (``suspbench.config`` -> ``suspbench.config.schema``) is
    # not a circle between modules: leave the package nodes out
    graph = {
        m: {t for t in ts if not (SRC.parent / t.replace(".", "/") / "__init__.py").is_file()}
        for m, ts in import_graph().items()
    }
    assert cycles(graph) == []
