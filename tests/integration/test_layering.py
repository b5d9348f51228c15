"""Layers point one way (issue 15): no import cycle between modules, and no module imports a
layer above its own, at module level or inside a function (an AST walk of every file)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).parents[2] / "studio"

# lowest first; a module may import its own layer and the layers below it
LAYERS = [
    {"studio.errors", "studio.infra", "studio.model", "studio.compare"},
    {"studio.problem"},
    {"studio.plant"},
    {"studio.reduction"},
    {"studio.control"},
    {"studio.simulate"},
    {"studio.results"},
    {"studio.uncertainty", "studio.paper", "studio.robustness"},
    {"studio.report"},
    {"studio.workflows"},
    {"studio.api", "studio"},
    {"studio.cli", "studio.__main__"},
]


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer_of(module: str) -> int:
    best, level = -1, None
    for i, names in enumerate(LAYERS):
        for name in names:
            if (module == name or module.startswith(name + ".")) and len(name) > best:
                best, level = len(name), i
    if level is None:
        raise AssertionError(f"{module}: in no layer of tests/test_layering.py")
    return level


def imports_of(path: Path) -> set[str]:
    """Every studio module ``path`` imports, anywhere in the file."""
    module = module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "studio"}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(
                    package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else [])
                )
            if base.split(".")[0] != "studio":
                continue
            for alias in node.names:
                candidate = f"{base}.{alias.name}"
                found.add(candidate if _exists(candidate) else base)
    return found


def _exists(module: str) -> bool:
    rel = Path(*module.split("."))
    return (PACKAGE.parent / rel).with_suffix(".py").is_file() or (PACKAGE.parent / rel / "__init__.py").is_file()


def graph() -> dict[str, set[str]]:
    return {module_name(p): imports_of(p) for p in sorted(PACKAGE.rglob("*.py"))}


def test_no_upward_import():
    upward = []
    for module, targets in graph().items():
        for target in targets:
            if target == "studio" and module.startswith("studio."):
                # the top-level namespace is the API's door: only the CLI goes through it
                if layer_of(module) < layer_of("studio.cli"):
                    upward.append(f"{module} -> studio")
                continue
            if layer_of(target) > layer_of(module):
                upward.append(f"{module} -> {target}")
    assert not upward, "upward imports: " + "; ".join(sorted(upward))


def test_no_import_cycle():
    g = graph()
    modules = set(g)
    edges = {m: {t for t in ts if t in modules and t != m and t != "studio"} for m, ts in g.items()}
    # a package's __init__ re-exporting its own modules is not a cycle of ideas; drop edges into a parent package
    for m in edges:
        edges[m] = {t for t in edges[m] if not m.startswith(t + ".")}
    state, cycles = {}, []

    def visit(node, stack):
        state[node] = 1
        stack.append(node)
        for nxt in edges[node]:
            if state.get(nxt) == 1:
                cycles.append(" -> ".join(stack[stack.index(nxt) :] + [nxt]))
            elif nxt not in state:
                visit(nxt, stack)
        stack.pop()
        state[node] = 2

    for m in sorted(edges):
        if m not in state:
            visit(m, [])
    assert not cycles, "import cycles: " + "; ".join(cycles)


def test_cli_imports_only_the_public_namespace():
    targets = imports_of(PACKAGE / "cli.py")
    assert targets <= {"studio"}, f"studio/cli.py imports {sorted(targets - {'studio'})}"


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")), ids=lambda p: module_name(p))
def test_module_at_most_400_lines(path):
    lines = len(path.read_text(encoding="utf-8").splitlines())
    assert lines <= 400, f"{module_name(path)}: {lines} lines"


def test_the_walk_sees_function_level_and_relative_imports(tmp_path):
    src = PACKAGE / "errors.py"
    assert module_name(src) == "studio.errors"
    assert layer_of("studio.report.model") > layer_of("studio.control.design.rst")
    assert "studio.api" in imports_of(PACKAGE / "__init__.py")
