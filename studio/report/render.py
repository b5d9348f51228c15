"""Render the report model as HTML: one Jinja2 template, autoescape on (the PDF is
:mod:`studio.report.typeset`'s)."""

from __future__ import annotations

from pathlib import Path

import jinja2

from studio.report.document import Report

TEMPLATES = Path(__file__).parent / "templates"


def render_html(report: Report, problem_file: str | None, interactive: bool = False) -> str:
    """The HTML page; with ``interactive``, figures that carry Plotly JSON are drawn by Plotly
    (its library inlined once), the others by their SVG."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES),
        autoescape=jinja2.select_autoescape(default=True, default_for_string=True),
        undefined=jinja2.StrictUndefined,
    )
    from studio.report.interactive import PIXELS_PER_INCH
    from studio.report.interactive import library as plotly_library

    library = plotly_library() if interactive else ""
    return env.get_template("report.html.j2").render(
        report=report,
        problem_file=problem_file or "(not recorded)",
        interactive=interactive,
        plotly_js=library,
        pixels_per_inch=PIXELS_PER_INCH,
    )
