"""Numpydoc: every parameter of every public function is documented, and docs/api.md holds no private member."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import pytest

import studio

PUBLIC = [
    n
    for n in studio.__all__
    if n != "__version__" and callable(getattr(studio, n)) and not inspect.isclass(getattr(studio, n))
]


def documented_parameters(doc: str) -> set[str]:
    """Names in the numpydoc Parameters section (``a, b : type`` lines)."""
    match = re.search(r"Parameters\n-+\n(.*?)(\n\S[^\n]*\n-+\n|\Z)", doc, re.S)
    if not match:
        return set()
    names = set()
    for line in match.group(1).splitlines():
        if line and not line.startswith(" "):
            names |= {n.strip() for n in line.split(":")[0].split(",")}
    return names


def test_the_parser_reads_grouped_names():
    doc = "Summary.\n\nParameters\n----------\na, b : int\n    Text.\nc\n    More.\n\nReturns\n-------\nint\n"
    assert documented_parameters(doc) == {"a", "b", "c"}


@pytest.mark.parametrize("name", PUBLIC)
def test_every_parameter_is_documented(name):
    obj = getattr(studio, name)
    params = [p for p in inspect.signature(obj).parameters.values() if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    missing = {p.name for p in params} - documented_parameters(inspect.getdoc(obj) or "")
    assert not missing, f"studio.{name}: undocumented parameter(s) {sorted(missing)}"


def test_api_md_lists_no_private_member():
    text = (Path(__file__).parents[2] / "docs" / "api.md").read_text(encoding="utf-8")
    signatures = re.findall(r"```python\n(?:class|function) \w+(\(.*?\))?\n```", text)
    private = [s for s in signatures if re.search(r"[(,]\s*_\w", s)]
    members = re.findall(r"^- `(\w+)`", text, re.M)
    assert not private and not [m for m in members if m.startswith("_")], private
