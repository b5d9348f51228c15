"""Render the report model: one Jinja2 template (autoescape on) for the HTML and, through
WeasyPrint, for the PDF."""

from __future__ import annotations

import base64
import logging
import re
from collections.abc import Callable
from pathlib import Path

import jinja2

from studio.report.document import Report

TEMPLATES = Path(__file__).parent / "templates"
FIGURE_SCHEME = "studio-figure:"


def render_html(report: Report, problem_file: str | None) -> str:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES),
        autoescape=jinja2.select_autoescape(default=True, default_for_string=True),
        undefined=jinja2.StrictUndefined,
    )
    return env.get_template("report.html.j2").render(report=report, problem_file=problem_file or "(not recorded)")


def figure_placeholder(i: int) -> str:
    """What stands for figure ``i`` in the HTML handed to :func:`render_pdf` with a ``figures`` source."""
    return f'<img class="figure" alt="figure" src="{FIGURE_SCHEME}{i}">'


def render_pdf(html: str, figures: Callable[[int], str] | None = None) -> bytes:
    """The PDF of the same HTML.

    Each figure reaches WeasyPrint as an SVG image, not inline: the same drawing, without a CSS
    cascade over every path element. Inline ``<svg>`` elements are turned into data-URI images;
    placeholders (:func:`figure_placeholder`) are fetched from ``figures(i)`` when the layout
    reaches them, so the layout of the pages before a figure overlaps its drawing.
    """
    import weasyprint
    from weasyprint.urls import URLFetcher, URLFetcherResponse

    class _Fetcher(URLFetcher):
        def fetch(self, url, headers=None):
            if figures is not None and url.startswith(FIGURE_SCHEME):
                svg = _standalone(figures(int(url[len(FIGURE_SCHEME) :])))
                return URLFetcherResponse(url, svg.encode("utf-8"), {"Content-Type": "image/svg+xml"})
            return super().fetch(url, headers)

    logging.getLogger("weasyprint").setLevel(logging.ERROR)
    logging.getLogger("fontTools").setLevel(logging.ERROR)
    fetcher = _Fetcher(fail_on_errors=True)  # a figure that failed to draw fails the PDF, never a blank space
    return weasyprint.HTML(string=_svg_as_images(html), base_url=None, url_fetcher=fetcher).write_pdf()


def _standalone(svg: str) -> str:
    return svg.replace("<svg", f'<svg xmlns="{_SVG_NS}"', 1)


def _svg_as_images(html: str) -> str:
    def image(match: re.Match) -> str:
        data = base64.b64encode(_standalone(match.group(0)).encode("utf-8")).decode("ascii")
        return f'<img class="figure" alt="figure" src="data:image/svg+xml;base64,{data}">'

    return re.sub(r"<svg\b.*?</svg>", image, html, flags=re.S)


_SVG_NS = "http://www.w3.org/2000/svg"
