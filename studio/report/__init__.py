"""The report stage: the results record -> a report model -> HTML and PDF from one template."""

from studio.report.model import SECTIONS, Report, build_report
from studio.report.render import render_html
from studio.report.typeset import render_pdf
from studio.report.write import write_report

__all__ = ["SECTIONS", "Report", "build_report", "render_html", "render_pdf", "write_report"]
