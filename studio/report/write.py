"""Write report.html, report.pdf and curves.parquet next to results.json, atomically."""

from __future__ import annotations

import concurrent.futures
import re
import time
from pathlib import Path

import numpy as np

from studio.infra.atomic import write_atomic, write_parquet
from studio.problem.schema import REPORT_FORMATS
from studio.report.model import build_report
from studio.report.pool import FigurePool, all_figures
from studio.results.record import report_interactive

CURVES_FILE = "curves.parquet"
_UNIT = re.compile(r"\(([^()]*)\)\s*$")
_TEXT_COLUMNS = ("figure", "panel_title", "curve", "x_label", "y_label", "x_unit", "y_unit", "x_scale", "y_scale")


def write_report(
    results,
    out: Path,
    formats=REPORT_FORMATS,
    workers: int | None = None,
    sweep=None,
    drawn: dict[bytes, str] | None = None,
) -> dict[str, float]:
    """Render the formats asked for into ``out``; returns the seconds each step took.

    ``results`` is a :class:`studio.results.ResultsRecord`; ``sweep`` (from
    :func:`studio.workflows.sweep_folder.load_sweep`) adds the uncertainty section; ``drawn``
    holds figures drawn before (:class:`studio.report.pool.FigurePool`).

    The figures are drawn on worker processes (``report_figures``); meanwhile this process
    loads the renderers and turns each finished figure into its Plotly plot. Then Typst typesets the PDF on a thread (it releases the GIL:
    ``report_pdf``) while the HTML (``report_html``, counted from the start) and the Parquet
    file are written.
    """
    t0 = time.perf_counter()
    report = build_report(results, draw=False, sweep=sweep)
    problem_file = results.provenance.get("problem_file")
    figures = list(all_figures(report.sections))
    html = "html" in formats
    interactive = html and report_interactive(results.problem)
    with FigurePool(figures, workers, drawn) as pool:
        # while the figures are drawn, this process loads the writers and plotly.js
        import pyarrow.parquet  # noqa: F401 - write_parquet's, loaded here to overlap

        from studio.report.interactive import figure_json, library
        from studio.report.render import render_html
        from studio.report.typeset import render_pdf

        if interactive:
            library()
        for i in pool.completed():
            f = figures[i]
            f.key = i
            if interactive:
                f.interactive = figure_json(f.svg.curves, f.svg.size) if getattr(f.svg, "curves", None) else ""
    t1 = time.perf_counter()
    timings = {"report_figures": t1 - t0}
    with concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="studio-typst") as typesetter:
        pdf = (
            typesetter.submit(_timed, render_pdf, report, problem_file, [f.svg for f in figures])
            if "pdf" in formats
            else None
        )
        if html:
            write_atomic(out / "report.html", render_html(report, problem_file, interactive=interactive))
            timings["report_html"] = time.perf_counter() - t0
        if formats:
            write_parquet(out / CURVES_FILE, curves_table(figures))
        if pdf is not None:
            document, timings["report_pdf"] = pdf.result()
            write_atomic(out / "report.pdf", document)
    return timings


def _timed(fn, *args):
    t = time.perf_counter()
    return fn(*args), time.perf_counter() - t


def curves_table(figures):
    """Every curve of every figure, one row per point: ``figure`` (its caption), ``figure_index``,
    ``panel``, ``panel_title``, ``curve``, ``point``, ``x``, ``y``, the axes' labels, units and
    scales."""
    import pyarrow as pa

    curves = [(i, f.caption, c) for i, f in enumerate(figures) for c in getattr(f.svg, "curves", ())]
    counts = np.array([len(c["x"]) for _, _, c in curves], dtype=np.int64)
    columns = {}
    texts = {k: [] for k in _TEXT_COLUMNS}
    for _, caption, c in curves:
        row = {"figure": caption, "x_unit": _unit(c["x_label"]), "y_unit": _unit(c["y_label"])}
        for k in _TEXT_COLUMNS:
            texts[k].append(row[k] if k in row else c[k])
    columns["figure_index"] = pa.array(np.repeat(np.array([i for i, _, _ in curves], dtype=np.int32), counts))
    columns["panel"] = pa.array(np.repeat(np.array([c["panel"] for _, _, c in curves], dtype=np.int32), counts))
    for k in _TEXT_COLUMNS:  # one string per curve, repeated per point (the same str objects)
        columns[k] = pa.array(np.repeat(np.array(texts[k], dtype=object), counts), pa.string())
    starts = np.cumsum(counts) - counts
    columns["point"] = pa.array((np.arange(counts.sum()) - np.repeat(starts, counts)).astype(np.int32))
    for k in ("x", "y"):
        parts = [np.asarray(c[k], dtype=np.float64).ravel() for _, _, c in curves]
        columns[k] = pa.array(np.concatenate(parts) if parts else np.empty(0))
    order = (
        "figure",
        "figure_index",
        "panel",
        "panel_title",
        "curve",
        "point",
        "x",
        "y",
        "x_label",
        "y_label",
        "x_unit",
        "y_unit",
        "x_scale",
        "y_scale",
    )
    return pa.table({k: columns[k] for k in order})


def _unit(label: str) -> str:
    m = _UNIT.search(label or "")
    return m.group(1) if m else ""
