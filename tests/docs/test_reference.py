"""The generated reference pages are complete: every key of the code is on its page, described.

The pages are rendered from the code when the docs are built; these tests render them again
and compare each with its source of truth: the problem schema's fields (each must carry a
description), the result records' stored keys, the CLI parser's commands and options, and
``studio.__all__``.
"""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys
import typing
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))
import studio_reference as ref  # noqa: E402


def _sections(markdown: str) -> dict[str, str]:
    parts = re.split(r"^## (.+)$", markdown, flags=re.M)
    return {parts[i].strip(): parts[i + 1] for i in range(1, len(parts), 2)}


def _rows(section: str) -> dict[str, str]:
    """key -> the row's last cell, for each table row of a section."""
    out = {}
    for line in section.splitlines():
        m = re.match(r"^\| `([^`]+)` \|(.*)\|\s*$", line)
        if m:
            out[m.group(1)] = re.split(r"(?<!\\)\|", m.group(2))[-1].strip()
    return out


def _schema_models():
    from pydantic import BaseModel

    from studio.problem.schema import Problem

    seen, queue = [], [Problem]
    while queue:
        cls = queue.pop()
        if cls in seen:
            continue
        seen.append(cls)
        for f in cls.model_fields.values():
            stack = [f.annotation]
            while stack:
                t = stack.pop()
                if isinstance(t, type) and issubclass(t, BaseModel):
                    queue.append(t)
                stack.extend(typing.get_args(t))
    return seen


def test_every_problem_field_has_a_description():
    missing = [
        f"{cls.__name__}.{name}"
        for cls in _schema_models()
        for name, f in cls.model_fields.items()
        if not (f.description or "").strip()
    ]
    assert not missing, f"fields without a docstring (their description in the reference): {missing}"


def test_the_problem_file_reference_lists_every_field_with_its_description():
    page = _sections(ref.problem_file_markdown())
    models = _schema_models()
    assert len(models) >= 30
    for cls in models:
        rows = _rows(page[cls.__name__])
        for name, f in cls.model_fields.items():
            key = f.alias or name
            assert key in rows, f"{cls.__name__}.{key} is not on the problem-file page"
            assert " ".join(f.description.split())[:40].replace("|", "\\|") in rows[key], (cls.__name__, key)


def test_the_problem_file_reference_follows_a_change_of_the_schema(monkeypatch):
    """A field added to the schema appears on the page at the next build (the page cannot drift)."""
    schema = ref.problem_schema()
    schema["$defs"]["ControlSpec"]["properties"]["new_key"] = {"type": "integer", "description": "A new key."}
    monkeypatch.setattr(ref, "problem_schema", lambda: schema)
    assert "| `new_key` | int |" in _sections(ref.problem_file_markdown())["ControlSpec"]


def test_the_results_reference_lists_every_stored_key():
    page = _sections(ref.results_markdown())
    records = ref.result_records()
    assert len(records) >= 30
    for cls in records:
        rows = _rows(page[cls.__name__])
        stored = [ref.stored_key(f) for f in dataclasses.fields(cls) if not f.metadata.get("context")]
        stored = [k for k in stored if not k.startswith("_")]
        assert set(stored) <= set(rows), (cls.__name__, set(stored) - set(rows))


def test_the_results_reference_describes_the_margins_of_a_loop():

    rows = _rows(_sections(ref.results_markdown())["Margins"])
    assert "Delta M" in rows["modulus_margin"] and rows["stable"]


def test_the_cli_reference_lists_every_command_and_option():
    from studio.cli import _parser

    page = ref.cli_markdown()
    parser = _parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices
    assert {"solve", "report", "check", "sweep", "batch"} <= set(commands)
    sections = _sections(page)
    for name, sub in commands.items():
        section = sections[f"studio {name}"]
        for action in sub._actions:
            if action.help == argparse.SUPPRESS:
                continue
            for option in action.option_strings or [action.dest]:
                assert f"`{option}`" in section, (name, option)


def test_the_api_reference_lists_every_public_name():
    import studio

    page = ref.api_markdown()
    listed = set(re.findall(r"^   (\w+)$", page, flags=re.M))
    assert listed == set(studio.__all__) - {"__version__"}


@pytest.mark.parametrize("page", ["problem-file.md", "results.md", "cli.md", "api.md", "problem-file.schema.json"])
def test_write_all_writes_each_page(tmp_path, page):
    written = {p.name for p in ref.write_all(tmp_path)}
    assert page in written and (tmp_path / page).stat().st_size > 200
