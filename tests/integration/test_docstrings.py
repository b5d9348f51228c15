"""Numpydoc: every parameter of every public function is documented."""

from __future__ import annotations

import inspect
import re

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
