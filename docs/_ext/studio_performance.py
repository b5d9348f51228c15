"""The performance page, built from the records ``benchmarks/`` writes (``benchmarks/results/*.json``).

Each record names the machine and the date of its run; the page shows them beside the tables,
so no figure on it is older or from another machine than it says.
"""

from __future__ import annotations

import json
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1]
RESULTS = DOCS.parent / "benchmarks" / "results"
PAGE = DOCS / "performance.md"

INTRO = """# Performance

Every table below is the output of one of the scripts in `benchmarks/`, as its last run
recorded it, with the machine and the date of that run. Run a script again
(`python benchmarks/NAME.py`) and rebuild the docs to refresh its section. Times are wall
times; studio runs BLAS on one thread unless `OPENBLAS_NUM_THREADS` says otherwise.
"""


def _machine(m: dict) -> str:
    memory = f", {m['memory_gib']} GiB" if m.get("memory_gib") else ""
    return (
        f"{m.get('processor', 'unknown processor')}, {m.get('cores')} cores{memory}, {m.get('system', '')}, "
        f"Python {m.get('python', '')}, BLAS threads: {m.get('blas_threads', 'default')}"
        + (f", load average {m['load_average']} at the start" if m.get("load_average") is not None else "")
    )


def _demoted(text: str) -> str:
    """The benchmark's Markdown with its headings two levels down, under the page's own."""
    lines = []
    for line in text.splitlines():
        lines.append("##" + line if line.startswith("#") else line)
    return "\n".join(lines)


def performance_markdown(results: Path = RESULTS) -> str:
    out = [INTRO]
    for path in sorted(results.glob("*.json")):
        record = json.loads(path.read_text())
        out += [
            f"## {record['benchmark']}",
            "",
            f"`{record['command'].strip()}`, run on {record['date']}, {record['seconds']} s in all.",
            "",
            f"Machine: {_machine(record.get('machine', {}))}.",
            "",
            "`````text" if not _is_markdown(record["output"]) else "",
            _demoted(record["output"]).rstrip(),
            "`````" if not _is_markdown(record["output"]) else "",
            "",
        ]
    if len(out) == 1:
        out.append("No benchmark has recorded a run yet.")
    return "\n".join(out) + "\n"


def _is_markdown(text: str) -> bool:
    return any(line.startswith(("|", "#")) for line in text.splitlines())


def write_page() -> None:
    text = performance_markdown()
    if not PAGE.exists() or PAGE.read_text() != text:
        PAGE.write_text(text)


def setup(app):
    app.connect("config-inited", lambda app, config: write_page())
    return {"parallel_read_safe": True}
