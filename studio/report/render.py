"""Render the report model as HTML: one Jinja2 template, autoescape on (the PDF is
:mod:`studio.report.typeset`'s)."""

from __future__ import annotations

from pathlib import Path

import jinja2

from studio.report.document import Report

TEMPLATES = Path(__file__).parent / "templates"


def render_html(report: Report, problem_file: str | None) -> str:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES),
        autoescape=jinja2.select_autoescape(default=True, default_for_string=True),
        undefined=jinja2.StrictUndefined,
    )
    return env.get_template("report.html.j2").render(report=report, problem_file=problem_file or "(not recorded)")
