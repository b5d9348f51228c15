"""Write report.html and report.pdf next to results.json, atomically."""

from __future__ import annotations

import time
from pathlib import Path

from studio.report.model import build_report
from studio.report.pool import FigurePool, all_figures
from studio.report.render import figure_placeholder, render_html, render_pdf
from studio.infra.atomic import write_atomic


def write_report(results, out: Path, formats=("html", "pdf"), workers: int | None = None, sweep=None) -> dict[str, float]:
    """Render the formats asked for into ``out``; returns the seconds each step took.

    ``results`` is a :class:`studio.results.ResultsRecord`; ``sweep`` (from :func:`studio.workflows.sweep.load_sweep`) adds the uncertainty section.

    The figures are drawn on worker processes while the PDF is laid out: ``report_pdf`` is the
    time in WeasyPrint (it includes waiting for figures not drawn yet), ``report_html`` the rest.
    """
    t0 = time.perf_counter()
    report = build_report(results, draw=False, sweep=sweep)
    problem_file = results.provenance.get("problem_file")
    figures = list(all_figures(report.sections))
    pdf_seconds = 0.0
    with FigurePool(figures, workers) as pool:
        if "pdf" in formats:
            for i, f in enumerate(figures):
                f.svg = figure_placeholder(i)
            t1 = time.perf_counter()
            pdf = render_pdf(render_html(report, problem_file), figures=pool.svg)
            pdf_seconds = time.perf_counter() - t1
            write_atomic(out / "report.pdf", pdf)
        pool.fill()
    if "html" in formats:
        write_atomic(out / "report.html", render_html(report, problem_file))
    timings = {"report_html": time.perf_counter() - t0 - pdf_seconds}
    if "pdf" in formats:
        timings["report_pdf"] = pdf_seconds
    return timings
