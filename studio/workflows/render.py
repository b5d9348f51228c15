"""``studio report``: re-render the report of a saved results folder."""

from __future__ import annotations

import json
from pathlib import Path

from studio.errors import ProblemError
from studio.infra.output import staged_output
from studio.problem.load import read_text_file
from studio.results import read_results
from studio.workflows.sweep_folder import SWEEP_DIR, load_sweep

MAX_RESULTS_BYTES = 256 * 1024 * 1024


def read_results_file(path: Path):
    """The validated record of a results.json file (or of the one in a folder)."""
    path = path / "results.json" if path.is_dir() else path
    text = read_text_file(path, MAX_RESULTS_BYTES)
    try:
        data = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise ProblemError(f"{path}: not a readable results.json: {exc.__class__.__name__}") from None
    return read_results(data, str(path)), path


def render_folder(path: Path) -> Path:
    """Render the formats the saved problem asks for beside its results.json; returns the folder."""
    from studio.report import write_report

    record, file = read_results_file(path)
    sweep = load_sweep(file.parent)
    # the folder holds studio's files only (checked), so this is results.json beside its reports
    with staged_output(file.parent, keep=("results.json", SWEEP_DIR)) as folder:
        write_report(record, folder.staging, record.formats, sweep=sweep)
    return file.parent
