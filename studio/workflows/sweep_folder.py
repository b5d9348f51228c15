"""A sweep's files in a results folder (``sweep/samples.parquet``, ``sweep/sweep.json``), read
without the solve stack: ``studio report`` re-renders a swept folder from these."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from studio.errors import ProblemError
from studio.infra.messages import one_line

SWEEP_DIR = "sweep"


@dataclass(frozen=True)
class SweepData:
    """What the report needs of a finished sweep."""

    summary: dict
    table: object  # pyarrow.Table


def load_sweep(folder: Path) -> SweepData | None:
    """The sweep a results folder holds, if any (``studio report`` picks it up)."""
    path = Path(folder) / SWEEP_DIR
    if not (path / "sweep.json").is_file() or not (path / "samples.parquet").is_file():
        return None
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        summary = json.loads((path / "sweep.json").read_text(encoding="utf-8"))
        table = pq.read_table(path / "samples.parquet")
        for key in ("samples", "parameters", "designs", "envelopes", "failures", "sampling", "seed"):
            if key not in summary:
                raise ValueError(f"sweep.json has no key {key!r}")
    except (OSError, ValueError, UnicodeDecodeError, pa.ArrowException) as exc:
        raise ProblemError(f"{path}: not readable sweep results: {one_line(exc, 200)}") from None
    return SweepData(summary, table)
