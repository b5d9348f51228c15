"""The HTML report's figures as interactive Plotly plots (zoom, pan, hover with values, legend toggles).

Each figure is drawn once by matplotlib (the PDF's vector figure); the curves it draws, with its
axes' positions, scales, ranges and labels (:func:`studio.report.figures.curves_of`), become a
Plotly figure of the same layout, so the two formats show the same data. Plotly's JavaScript is
inlined once (no network request: the page opens offline); each figure's data is a JSON script.
"""

from __future__ import annotations

import base64
import functools
import json
import math
from typing import Any

import numpy as np

DASH = {
    "-": "solid",
    "--": "dash",
    ":": "dot",
    "-.": "dashdot",
    "solid": "solid",
    "dashed": "dash",
    "dotted": "dot",
    "dashdot": "dashdot",
}
PIXELS_PER_INCH = 110


def plotly_figure(curves: list[dict], size: tuple[float, float]) -> dict:
    """``{data, layout}`` for ``Plotly.newPlot`` from a matplotlib figure's curves."""
    panels: dict[int, dict] = {}
    data = []
    for c in curves:
        n = c["panel"] + 1
        panels.setdefault(n, c)
        axis = "" if n == 1 else str(n)
        trace = {
            "x": _plain(c["x"]),
            "y": _plain(c["y"]),
            "name": c["curve"],
            "xaxis": f"x{axis}",
            "yaxis": f"y{axis}",
            "showlegend": bool(c.get("legend")) and _first_of(curves, c),
            "legendgroup": c["curve"],
            "hovertemplate": f"{c['x_label'] or 'x'} %{{x:.6g}}<br>"
            f"{c['y_label'] or 'y'} %{{y:.6g}}<extra>{c['curve']}</extra>",
        }
        kind = c.get("kind", "line")
        if kind == "bars":
            trace.update(type="bar", marker={"color": c.get("color", "#1b9e77")})
        elif kind == "band":
            trace.update(
                type="scatter",
                mode="lines",
                fill="toself",
                line={"width": 0, "color": c.get("color")},
                opacity=0.25,
                hoverinfo="skip",
            )
            trace.pop("hovertemplate")
        else:
            marker = c.get("marker") or "None"
            lines = c.get("dash") not in ("None", "none", " ", "")
            mode = "lines" if lines and marker in ("None", "none", "") else "markers" if not lines else "lines+markers"
            trace.update(
                type="scatter",
                mode=mode,
                line={"color": c.get("color"), "dash": DASH.get(c.get("dash") or "", "solid"), "width": 1.4},
                marker={"color": c.get("color"), "size": 6, "symbol": "x" if marker == "x" else "circle"},
            )
        data.append(trace)
    layout: dict[str, Any] = {
        "height": int(size[1] * PIXELS_PER_INCH),
        "margin": {"l": 60, "r": 20, "t": 30, "b": 45},
        "legend": {"font": {"size": 10}},
        "hovermode": "closest",
        "annotations": [],
        "font": {"family": "DejaVu Sans, Helvetica, Arial, sans-serif", "size": 11},
        "template": None,
    }
    for n, c in panels.items():
        axis = "" if n == 1 else str(n)
        x0, x1, y0, y1 = c["domain"]
        layout[f"xaxis{axis}"] = {
            "domain": [x0, x1],
            "anchor": f"y{axis}",
            "type": _scale(c["x_scale"]),
            "title": {"text": c["x_label"], "font": {"size": 10}},
            "range": _range(c["x_range"], c["x_scale"]),
            "showgrid": True,
            "zeroline": False,
            "exponentformat": "power",
        }
        layout[f"yaxis{axis}"] = {
            "domain": [y0, y1],
            "anchor": f"x{axis}",
            "type": _scale(c["y_scale"]),
            "title": {"text": c["y_label"], "font": {"size": 10}},
            "range": _range(c["y_range"], c["y_scale"]),
            "showgrid": True,
            "zeroline": False,
            "exponentformat": "power",
        }
        if c["panel_title"]:
            layout["annotations"].append(
                {
                    "text": c["panel_title"],
                    "xref": "paper",
                    "yref": "paper",
                    "x": (x0 + x1) / 2,
                    "y": y1,
                    "yanchor": "bottom",
                    "showarrow": False,
                    "font": {"size": 11},
                }
            )
    return {"data": data, "layout": layout}


def figure_json(curves: list[dict], size) -> str:
    """The figure as JSON safe inside a <script> element."""
    text = json.dumps(plotly_figure(curves, size), allow_nan=False, separators=(",", ":"))
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


@functools.lru_cache(maxsize=1)
def library() -> str:
    """Plotly's JavaScript, inlined once per page (read once per process)."""
    import plotly.offline

    return plotly.offline.get_plotlyjs()


def _first_of(curves, c) -> bool:
    """A legend entry once per label (the first panel that draws it)."""
    for other in curves:
        if other["curve"] == c["curve"] and other.get("legend"):
            return other is c
    return False


def _plain(values) -> dict:
    """An array as Plotly's typed-array form (little-endian float64, base64): compact, and
    exact to the last bit (NaN, a gap in a line, included)."""
    array = np.ascontiguousarray(np.asarray(values, "<f8").ravel())
    array = np.where(np.isfinite(array), array, np.nan)
    return {"dtype": "f8", "bdata": base64.b64encode(array.tobytes()).decode("ascii")}


def _scale(scale: str) -> str:
    return "log" if scale == "log" else "linear"


def _range(limits, scale: str):
    lo, hi = limits
    if scale == "log":
        if lo <= 0 or hi <= 0:
            return None
        return [math.log10(lo), math.log10(hi)]
    return [lo, hi] if math.isfinite(lo) and math.isfinite(hi) else None
