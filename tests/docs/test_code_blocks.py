"""The README's and the tutorials' code runs: problem files validate, commands parse, Python executes.

A YAML block that is a problem file (it has a ``name``) is validated and checked against its
plant as ``studio check`` does; a shell line calling ``studio`` is parsed by the CLI's own parser
and the files it names exist; each page's Python blocks run in order in one namespace, from the
repository's root, as a reader would paste them.
"""

from __future__ import annotations

import contextlib
import io
import os
import shlex
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from code_blocks import blocks  # noqa: E402

PAGES = [ROOT / "README.md", ROOT / "docs" / "getting-started.md", *sorted((ROOT / "docs" / "tutorials").glob("*.md"))]
IDS = [str(p.relative_to(ROOT)) for p in PAGES]


@pytest.mark.parametrize("page", PAGES, ids=IDS)
def test_problem_files_on_the_page_are_valid(page):
    import studio

    for text in blocks(page, "yaml"):
        data = yaml.safe_load(text)
        if isinstance(data, dict) and "name" in data:
            studio.check(studio.parse_problem(text, name=f"{page.name} ({data['name']})"))


@pytest.mark.parametrize("page", PAGES, ids=IDS)
def test_commands_on_the_page_parse(page):
    from studio.cli import _parser

    parser = _parser()
    for text in blocks(page, "bash"):
        for line in text.splitlines():
            for command in line.split("&&"):
                words = shlex.split(command.strip())
                if words[:1] != ["studio"]:
                    continue
                args = parser.parse_args(words[1:])
                for name in ("file", "files", "path"):
                    for f in _as_list(getattr(args, name, None) or []):
                        assert (ROOT / f).exists(), f"{page.name}: {command.strip()!r} names a missing {f}"


def _as_list(value):
    return value if isinstance(value, list) else [value]


@pytest.mark.parametrize("page", PAGES[1:], ids=IDS[1:])  # the README's: tests/integration/test_readme.py
def test_python_on_the_page_runs(page, monkeypatch):
    code = blocks(page, "python")
    if not code:
        pytest.skip(f"{page.name} has no Python block")
    monkeypatch.chdir(ROOT)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {"__name__": "__page__"}
    with contextlib.redirect_stdout(io.StringIO()):
        for i, text in enumerate(code):
            exec(compile(text, f"{page.name}, Python block {i + 1}", "exec"), namespace)  # noqa: S102


def test_pages_are_found():
    assert len(PAGES) >= 8 and all(p.exists() for p in PAGES), [str(p) for p in PAGES if not p.exists()]
    assert os.path.isdir(ROOT / "problems")
