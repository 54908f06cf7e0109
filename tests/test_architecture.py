"""The shape of src/selftouch: no import circle, layers one way, small modules and functions.

Every import counts: at module level, inside functions and under ``TYPE_CHECKING`` (a lazy
import for start-up speed is fine when it goes downward). Only the standard library is used.
"""

from __future__ import annotations

import ast
import graphlib
from collections import defaultdict
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "selftouch"
MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 80

#: Bottom to top; a module may import its own layer and those below it. The first name of a
#: module inside ``selftouch`` (``selftouch.plots.figures`` -> ``plots``) names its room;
#: ``selftouch`` itself (``__init__``: the version) is at the bottom.
LAYERS: tuple[frozenset[str], ...] = tuple(
    frozenset(names.split())
    for names in (
        "selftouch validation atomic palette interface",
        "robot skin",
        "simulation",
        "gym exploration",
        "rl",
        "experiments",
        "plots",
        "viewer",
        "cli __main__",
    )
)


def _modules() -> dict[str, Path]:
    """Dotted module name -> file, for every module of the package."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(SRC).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


MODULES = _modules()
TREES = {name: ast.parse(path.read_text(encoding="utf-8")) for name, path in MODULES.items()}


def _known(name: str) -> str | None:
    """The longest module of the package that ``name`` is or lies in."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _imports(name: str) -> set[str]:
    """The package's modules that module ``name`` imports, anywhere in its code."""
    is_package = MODULES[name].name == "__init__.py"
    targets: set[str] = set()
    for node in ast.walk(TREES[name]):
        if isinstance(node, ast.Import):
            candidates = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = name.split(".") if is_package else name.split(".")[:-1]
                parts = parts[: len(parts) - (node.level - 1)]
                base = ".".join(parts + ([base] if base else []))
            candidates = [base] + [f"{base}.{alias.name}" for alias in node.names]
        else:
            continue
        for candidate in candidates:
            if candidate.split(".")[0] != "selftouch":
                continue
            target = _known(candidate)
            if target is not None and target != name:
                targets.add(target)
    return targets


# A package's __init__ importing its own submodules (re-exports) is not an edge between rooms, and
# a submodule importing its parent package is the same room.
GRAPH = {
    name: {t for t in _imports(name) if not t.startswith(name + ".") and t != "selftouch"}
    for name in MODULES
}


def _room(name: str) -> str:
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else "selftouch"


def _layer(name: str) -> int:
    room = _room(name)
    for level, rooms in enumerate(LAYERS):
        if room in rooms:
            return level
    raise AssertionError(f"{name}: room {room!r} is in no layer of tests/test_architecture.py")


def _circles(graph: dict[str, set[str]]) -> list[set[str]]:
    """The strongly connected components of more than one node (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = set()
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.add(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(component)
    return found


def _long_functions() -> dict[str, int]:
    """``module.[Class.]function`` -> its length in lines, for every function over the limit."""
    long = {}
    for name, tree in TREES.items():
        scopes: list[tuple[ast.AST, str]] = [(tree, name)]
        while scopes:
            node, prefix = scopes.pop()
            for child in ast.iter_child_nodes(node):
                if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                    qualified = f"{prefix}.{child.name}"
                    if not isinstance(child, ast.ClassDef):
                        assert child.end_lineno is not None
                        length = child.end_lineno - child.lineno + 1
                        if length > MAX_FUNCTION_LINES:
                            long[qualified] = length
                    scopes.append((child, qualified))
                else:
                    scopes.append((child, prefix))
    return long


def _long_modules() -> dict[str, int]:
    lengths = {n: len(p.read_text(encoding="utf-8").splitlines()) for n, p in MODULES.items()}
    return {n: lines for n, lines in lengths.items() if lines > MAX_MODULE_LINES}


def test_the_graph_sees_function_level_imports():
    # cli.app imports cli.execution inside functions only: the walk must find it.
    assert "selftouch.cli.execution" in GRAPH["selftouch.cli.app"]
    assert graphlib.TopologicalSorter({"a": {"b"}, "b": set()}).static_order()


def test_no_import_circle_between_modules():
    circles = _circles(GRAPH)
    assert circles == [], f"import circles: {[sorted(c) for c in circles]}"


def test_no_import_circle_between_rooms():
    rooms: dict[str, set[str]] = defaultdict(set)
    for name, targets in GRAPH.items():
        rooms[_room(name)] |= {_room(t) for t in targets if _room(t) != _room(name)}
    sorter = graphlib.TopologicalSorter(rooms)
    sorter.prepare()  # raises graphlib.CycleError naming the circle


def test_every_import_goes_down_the_layers():
    upward = sorted(
        f"{name} -> {target}"
        for name, targets in GRAPH.items()
        for target in targets
        if _layer(target) > _layer(name)
    )
    assert upward == [], "imports from a lower layer to a higher one:\n" + "\n".join(upward)


def test_no_module_over_500_lines():
    long = _long_modules()
    assert long == {}, f"modules over {MAX_MODULE_LINES} lines: {long}"


def test_no_function_over_80_lines():
    long = _long_functions()
    assert long == {}, f"functions over {MAX_FUNCTION_LINES} lines: {long}"
