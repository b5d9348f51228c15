"""Write docs/api.md from the public API's docstrings: ``python docs/make_api.py``.

tests/test_api.py checks that the committed file is what this script writes.
"""

from __future__ import annotations

import dataclasses
import inspect
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def public_fields(cls) -> list:
    """The fields a user passes or reads: neither private nor filled in by the record's owner."""
    return [f for f in dataclasses.fields(cls) if not f.name.startswith("_") and not f.metadata.get("context")]


def public_members(cls) -> list[tuple[str, str]]:
    """Public properties and methods defined by the class or its studio bases, with their summary line."""
    out = []
    for name, value in inspect.getmembers(cls):
        if name.startswith("_") or not (
            isinstance(inspect.getattr_static(cls, name), property) or inspect.isfunction(value)
        ):
            continue
        owner = next((k for k in cls.__mro__ if name in vars(k)), None)
        if owner is None or not owner.__module__.startswith("studio"):
            continue
        doc = inspect.getdoc(value) or ""
        out.append((name, doc.splitlines()[0] if doc else ""))
    return out


def render() -> str:
    import studio

    out = [
        "# The Python API",
        "",
        "Generated from the docstrings by `python docs/make_api.py`. Every name below is in",
        "`studio.__all__`; names are a public contract (extended, never renamed). Arguments not",
        "shown follow the problem-file keys and defaults of [problem-file.md](problem-file.md).",
        "",
    ]
    for name in studio.__all__:
        if name == "__version__":
            continue
        obj = getattr(studio, name)
        kind = "class" if inspect.isclass(obj) else "function"
        try:
            sig = str(inspect.signature(obj))
        except (TypeError, ValueError):
            sig = ""
        if kind == "class" and dataclasses.is_dataclass(obj):
            sig = "(" + ", ".join(f.name for f in public_fields(obj)) + ")"
        out += [f"## `studio.{name}`", "", f"```python\n{kind} {name}{sig}\n```", ""]
        doc = inspect.getdoc(obj) or ""
        out += [doc, ""]
        if kind == "class":
            members = public_members(obj)
            if members:
                out += ["Members:", ""] + [f"- `{m}`: {summary}" for m, summary in members] + [""]
    return "\n".join(out).rstrip() + "\n"


if __name__ == "__main__":
    (ROOT / "docs" / "api.md").write_text(render(), encoding="utf-8")
