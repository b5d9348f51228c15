"""Writing a solve's folder: results.json and the report, staged and swapped in as a whole."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from studio.infra.atomic import write_atomic
from studio.infra.events import SILENT, Events
from studio.infra.output import OutputFolder, staged_output
from studio.results import ResultsRecord, dump_results

REPORTS = Path("reports")


def output_folder(problem, out: str | Path | None = None) -> Path:
    """``out``, or ``reports/<problem name>`` (the one place the default folder is written)."""
    return Path(out) if out is not None else REPORTS / problem.name


def with_timings(record: ResultsRecord, seconds: dict) -> ResultsRecord:
    """The record with more wall times in its provenance."""
    provenance = {**record.provenance, "seconds": {**record.provenance.get("seconds", {}), **seconds}}
    return replace(record, provenance=provenance)


def write_folder(
    record: ResultsRecord,
    folder: OutputFolder,
    formats=None,
    *,
    renderer=None,
    sweep=None,
    extra: Callable[[Path], None] | None = None,
    events: Events = SILENT,
) -> ResultsRecord:
    """Render the report and write results.json into ``folder``, then swap it in (or discard it on error).

    ``formats`` defaults to the problem's; ``renderer`` is a started
    :class:`studio.report.renderer.ReportRenderer`; ``extra(staging)`` writes further files
    (a sweep's). Returns the record with the report's wall times.
    """
    formats = tuple(record.formats if formats is None else formats)
    with staged_output(folder):
        if extra is not None:
            extra(folder.staging)
        if formats:
            if events.report is not None:
                events.report(formats)
            if renderer is not None:
                timings = renderer.render(record, folder.staging, formats, sweep=sweep)
            else:
                from studio.report import write_report

                timings = write_report(record, folder.staging, formats, sweep=sweep)
            record = with_timings(record, timings)
        write_atomic(folder.staging / "results.json", dump_results(record))
    return record
