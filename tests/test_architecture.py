"""The layout holds: no import circles, imports flow down the wings, small modules, no swallowed errors.

The graph is built from the source with ``ast`` (function-level imports included), so a circle
hidden inside a function body counts.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("robots", "controllers", "app")
#: lower rank = lower layer; a module imports only modules of its own rank or lower
RANKS = {"robots": 0, "controllers": 1, "app.errors": 2, "app.config": 3, "app.sim": 4, "app.analysis": 5,
         "app.outputs": 6, "app.dashboard": 7, "app.commands": 8, "app.cli": 9, "app": 10}
MAX_LINES = 300


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for path in (ROOT / pkg).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            out[name] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """The project modules ``name`` imports (anywhere in the file)."""
    is_pkg = path.name == "__init__.py"
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if is_pkg else name.split(".")[:-1]
                base = base[: len(base) - (node.level - 1)]
                prefix = ".".join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module or ""
            targets = [prefix] + [f"{prefix}.{a.name}" for a in node.names]
        else:
            continue
        found.update(t for t in targets if t in MODULES and t != name)
    return found


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _rank(module: str) -> int:
    best = max((k for k in RANKS if module == k or module.startswith(k + ".")), key=len)
    return RANKS[best]


def test_no_import_circles():
    """No module reaches itself through imports (package __init__ re-exports count as edges too)."""
    circles = []
    state: dict[str, int] = {}

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(GRAPH[node]):
            if nxt.startswith(node + "."):  # a package importing its own submodule is not a circle
                continue
            if state.get(nxt) == 1:
                circles.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, stack)
        stack.pop()
        state[node] = 2

    for name in sorted(GRAPH):
        if name not in state:
            visit(name, [])
    assert circles == []


def test_imports_flow_down_the_wings():
    """robots < controllers < app.errors < config < sim < analysis < outputs < dashboard < commands < cli."""
    upward = [(a, b) for a, targets in GRAPH.items() for b in targets if _rank(b) > _rank(a)]
    assert upward == []


def test_modules_are_small():
    """No module is over ~300 lines (one concept per file)."""
    long = {name: n for name, path in MODULES.items()
            if (n := len(path.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert long == {}


def test_no_swallowed_errors_or_not_built_yet_guards():
    """No ``except ImportError`` (nothing is "not built yet") and no handler whose body is only ``pass``
    for a broad exception (a failing run is reported, not dropped)."""
    bad = []
    for name, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.ExceptHandler):
                continue
            caught = ast.unparse(node.type) if node.type is not None else "BaseException"
            if "ImportError" in caught or "ModuleNotFoundError" in caught:
                bad.append((name, node.lineno, caught))
            if caught in ("Exception", "BaseException") and all(isinstance(s, ast.Pass) for s in node.body):
                bad.append((name, node.lineno, caught + ": pass"))
    assert bad == []


def test_the_graph_sees_function_level_imports():
    """The checker itself: the dashboard command imports the server only inside a function, and the graph has it."""
    assert "app.dashboard.server" in GRAPH["app.commands.dashboard"]


def test_the_cli_registers_every_command_module():
    """Every module of app/commands/ with a ``register`` is a subcommand of app.cli (and no listed one is missing)."""
    from app.cli import COMMANDS

    modules = {p.stem for p in (ROOT / "app" / "commands").glob("*.py") if "def register(" in p.read_text()}
    assert modules == set(COMMANDS)
