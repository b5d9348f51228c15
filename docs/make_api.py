"""Write docs/api.md from the public API's docstrings: ``python docs/make_api.py``.

tests/test_api.py checks that the committed file is what this script writes.
"""

from __future__ import annotations

import inspect
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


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
        if kind == "class" and "dataclass" in repr(getattr(obj, "__dataclass_params__", "")):
            sig = ""
        out += [f"## `studio.{name}`", "", f"```python\n{kind} {name}{sig}\n```", ""]
        doc = inspect.getdoc(obj) or ""
        out += [doc, ""]
    return "\n".join(out).rstrip() + "\n"


if __name__ == "__main__":
    (ROOT / "docs" / "api.md").write_text(render(), encoding="utf-8")
