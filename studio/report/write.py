"""Write report.html and report.pdf next to results.json, atomically."""

from __future__ import annotations

import time
from pathlib import Path

from studio.report.model import build_report
from studio.report.pool import FigurePool, all_figures
from studio.report.render import render_html
from studio.report.typeset import render_pdf
from studio.infra.atomic import write_atomic


def write_report(results, out: Path, formats=("html", "pdf"), workers: int | None = None, sweep=None) -> dict[str, float]:
    """Render the formats asked for into ``out``; returns the seconds each step took.

    ``results`` is a :class:`studio.results.ResultsRecord`; ``sweep`` (from :func:`studio.workflows.sweep.load_sweep`) adds the uncertainty section.

    The figures are drawn on worker processes first (``report_figures``, included in
    ``report_html``), then the HTML is rendered and the PDF typeset by Typst (``report_pdf``).
    """
    t0 = time.perf_counter()
    report = build_report(results, draw=False, sweep=sweep)
    problem_file = results.provenance.get("problem_file")
    figures = list(all_figures(report.sections))
    with FigurePool(figures, workers) as pool:
        pool.fill()
    t1 = time.perf_counter()
    if "html" in formats:
        write_atomic(out / "report.html", render_html(report, problem_file))
    timings = {"report_html": time.perf_counter() - t0}
    if "pdf" in formats:
        t2 = time.perf_counter()
        write_atomic(out / "report.pdf", render_pdf(report, problem_file, [f.svg for f in figures]))
        timings["report_pdf"] = time.perf_counter() - t2
    timings["report_figures"] = t1 - t0
    return timings
