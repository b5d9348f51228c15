"""The report stage: the results record -> a report model -> HTML and PDF from one template.

The names below load on first use: a process that only starts the report process
(:mod:`studio.report.renderer`) does not import matplotlib, Jinja2 or Typst itself.
"""

_NAMES = {
    "SECTIONS": "studio.report.model",
    "Report": "studio.report.model",
    "build_report": "studio.report.model",
    "render_html": "studio.report.render",
    "render_pdf": "studio.report.typeset",
    "write_report": "studio.report.write",
}


def __getattr__(name: str):
    if name in _NAMES:
        import importlib

        return getattr(importlib.import_module(_NAMES[name]), name)
    raise AttributeError(f"module 'studio.report' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_NAMES))


__all__ = sorted(_NAMES)
