"""The fenced code blocks of a Markdown page, by language."""

from __future__ import annotations

import re
from pathlib import Path

FENCE = re.compile(r"^```(\w+)[^\n]*\n(.*?)^```\s*$", re.M | re.S)


def blocks(path: Path, language: str) -> list[str]:
    """The bodies of the page's blocks fenced as ``language``, in order."""
    return [body for lang, body in FENCE.findall(path.read_text()) if lang == language]
