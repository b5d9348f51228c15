"""The summary as small HTML for notebooks (``Results._repr_html_``)."""

from studio.report.sections.summary import summary_html

__all__ = ["summary_html"]
