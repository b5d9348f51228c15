"""Every benchmark can still run: each name it takes from studio exists.

The benchmarks (``benchmarks/``) measure the floors and take minutes, so the suite does not run
them; a refactor that moves a function would still break them silently. This test reads every
``from studio... import ...`` in each script (at module level, inside functions, and inside the
code strings a benchmark runs in a fresh interpreter) and imports each name.
"""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import pytest

FROM_IMPORT = re.compile(r"^\s*from (studio[\w.]*) import ([\w, ]+)$", re.MULTILINE)
BENCHMARKS = sorted((Path(__file__).parents[2] / "benchmarks").glob("*.py"))


def studio_imports(source: str) -> set[tuple[str, str]]:
    """(module, name) of every ``from studio... import name`` in the source and its strings."""
    try:
        tree = ast.parse(source)
    except SyntaxError:  # a code template with format fields: its import lines are plain
        return {(m, n.strip()) for m, names in FROM_IMPORT.findall(source) for n in names.split(",") if n.strip()}
    found = {
        (node.module, alias.name)
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("studio")
        for alias in node.names
    }
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and "from studio" in node.value:
            found |= studio_imports(node.value)
    return found


def test_the_reader_finds_imports_in_functions_and_code_strings():
    source = 'def f():\n    from studio.x import a, b\nCODE = """\nfrom studio.y import c\n"""\n'
    assert studio_imports(source) == {("studio.x", "a"), ("studio.x", "b"), ("studio.y", "c")}
    template = 'CODE = """\nsys.path.insert(0, {root!r})\nfrom studio.z import d, e\n"""\n'
    assert studio_imports(template) == {("studio.z", "d"), ("studio.z", "e")}


@pytest.mark.parametrize("path", BENCHMARKS, ids=[p.stem for p in BENCHMARKS])
def test_every_studio_name_a_benchmark_uses_exists(path):
    missing = []
    for module, name in sorted(studio_imports(path.read_text())):
        if not hasattr(importlib.import_module(module), name):
            try:
                importlib.import_module(f"{module}.{name}")
            except ImportError:
                missing.append(f"{module}.{name}")
    assert not missing, f"{path.name} imports names that do not exist: {', '.join(missing)}"
