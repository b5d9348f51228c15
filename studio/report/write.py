"""Write report.html and report.pdf next to results.json, atomically."""

from __future__ import annotations

import re
import time
from pathlib import Path

from studio.report.model import build_report
from studio.report.pool import FigurePool, all_figures
from studio.report.render import render_html
from studio.report.typeset import render_pdf
from studio.infra.atomic import write_atomic, write_parquet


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
        from studio.report.interactive import figure_json

        for i, f in enumerate(figures):
            f.key = i
            f.interactive = figure_json(f.svg.curves, f.svg.size) if getattr(f.svg, "curves", None) else ""
        write_atomic(out / "report.html", render_html(report, problem_file, interactive=True))
    timings = {"report_html": time.perf_counter() - t0}
    if "pdf" in formats:
        t2 = time.perf_counter()
        write_atomic(out / "report.pdf", render_pdf(report, problem_file, [f.svg for f in figures]))
        timings["report_pdf"] = time.perf_counter() - t2
    if formats:
        write_parquet(out / CURVES_FILE, curves_table(figures))
    timings["report_figures"] = t1 - t0
    return timings


CURVES_FILE = "curves.parquet"
_UNIT = re.compile(r"\(([^()]*)\)\s*$")


def curves_table(figures):
    """Every curve of every figure, one row per point: ``figure`` (its caption), ``figure_index``,
    ``panel``, ``panel_title``, ``curve``, ``x``, ``y``, the axes' labels, units and scales."""
    import pyarrow as pa

    columns = {k: [] for k in ("figure", "figure_index", "panel", "panel_title", "curve", "point", "x", "y",
                               "x_label", "y_label", "x_unit", "y_unit", "x_scale", "y_scale")}
    for i, f in enumerate(figures):
        for c in getattr(f.svg, "curves", ()):
            n = len(c["x"])
            fixed = {"figure": f.caption, "figure_index": i, "panel": c["panel"], "panel_title": c["panel_title"],
                     "curve": c["curve"], "x_label": c["x_label"], "y_label": c["y_label"],
                     "x_unit": _unit(c["x_label"]), "y_unit": _unit(c["y_label"]), "x_scale": c["x_scale"], "y_scale": c["y_scale"]}
            for k, v in fixed.items():
                columns[k].extend([v] * n)
            columns["point"].extend(range(n))
            columns["x"].extend(map(float, c["x"]))
            columns["y"].extend(map(float, c["y"]))
    types = {"figure_index": pa.int32(), "panel": pa.int32(), "point": pa.int32(), "x": pa.float64(), "y": pa.float64()}
    return pa.table({k: pa.array(v, types.get(k, pa.string())) for k, v in columns.items()})


def _unit(label: str) -> str:
    m = _UNIT.search(label or "")
    return m.group(1) if m else ""
