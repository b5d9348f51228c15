"""No words for insiders in what a user reads: README, docs, examples, docstrings, messages, report text.

An issue number, a numbered stop or round of work, or a date means nothing to a user; what
changed goes to the changelog as what changed for a user, and measured figures come from the
benchmarks' own records (whose page names the machine and the date).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
INSIDER = re.compile(
    r"\bissues? #?\d+|\bstop \d+|\b(?:work|review) rounds?\b|\bround \d+ of (?:the )?work|\b20\d\d-\d\d-\d\d\b",
    re.I,
)
GENERATED = {"performance.md"}  # built from the benchmark records: their dates are the point


def _pages() -> list[Path]:
    docs = [
        p
        for p in (ROOT / "docs").rglob("*.md")
        if "_build" not in p.parts and "auto_examples" not in p.parts and p.name not in GENERATED
    ]
    return [ROOT / "README.md", ROOT / "CHANGELOG.md", *docs, *(ROOT / "studio" / "report" / "templates").glob("*")]


def _user_strings(path: Path) -> list[tuple[int, str]]:
    """Docstrings and string literals of a module: messages, report text, CLI help."""
    tree = ast.parse(path.read_text())
    return [(n.lineno, n.value) for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)]


def test_the_pattern_finds_what_it_should():
    for text in ("as of issue 17", "(issues 25, 26)", "stop 38 measured", "on 2026-12-21", "the review round"):
        assert INSIDER.search(text), text
    for text in ("certify_rounds: 3", "the round-off error", "issue a warning", "stop the search"):
        assert not INSIDER.search(text), text


@pytest.mark.parametrize("page", _pages(), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_insider_words_on_a_page(page):
    found = [(i + 1, line) for i, line in enumerate(page.read_text().splitlines()) if INSIDER.search(line)]
    assert not found, f"{page.relative_to(ROOT)}: {found[:5]}"


@pytest.mark.parametrize("folder", ["studio", "examples"], ids=lambda f: f"{f}/ docstrings, messages and report text")
def test_no_insider_words_in_the_code_a_user_reads(folder):
    found = [
        f"{path.relative_to(ROOT)}:{line}: {INSIDER.search(text).group(0)!r}"
        for path in sorted((ROOT / folder).rglob("*.py"))
        for line, text in _user_strings(path)
        if INSIDER.search(text)
    ]
    assert not found, found[:10]


def test_no_insider_words_in_the_benchmarks_printed_tables():
    """The benchmarks' output is rendered on the performance page: their tables must read for users."""
    import json

    found = []
    for record in sorted((ROOT / "benchmarks" / "results").glob("*.json")):
        output = json.loads(record.read_text())["output"]
        found += [f"{record.name}: {line}" for line in output.splitlines() if INSIDER.search(line)]
    assert not found, found[:10]
