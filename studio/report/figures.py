"""Matplotlib figures as inline SVG strings (no external references, no metadata)."""

from __future__ import annotations

import io
import re
from typing import Any

import matplotlib as mpl
import matplotlib.backends.backend_svg  # noqa: F401 - loaded before the figure workers fork, not in each
import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, NullLocator
from matplotlib.transforms import Bbox

from studio.report.svg import compact_svg

# the report's look; applied while a figure is made and saved (matplotlib's global rcParams,
# which a user's own plots read, are left alone)
STYLE: dict[Any, Any] = {
    "svg.fonttype": "none",  # real text: smaller files, searchable in the PDF
    "font.family": "DejaVu Sans",
    "font.size": 8,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "lines.linewidth": 1.2,
    "figure.dpi": 100,
    "svg.hashsalt": "studio",  # deterministic ids
    "axes.titley": 1.0,  # a fixed title position: the automatic one measures every axes' tick labels (a quarter of the time)
}

COLORS = {
    "hom": "#222222",
    "ga": "#d95f02",
    "hybrid": "#1b9e77",
    "balanced_truncation": "#7570b3",
    "paper": "#e7298a",
}
PALETTE = ["#66a61e", "#e6ab02", "#a6761d", "#1f78b4", "#b2df8a"]


def color(name: str, i: int = 0) -> str:
    return COLORS.get(name, PALETTE[i % len(PALETTE)])


class FigureSvg(str):
    """An inline SVG string that also carries the figure's curves as drawn (:func:`curves_of`)."""

    curves: list
    size: tuple  # inches


def curves_of(fig) -> list[dict]:
    """Every curve the figure draws, as data: one dict per line, scatter or bar series of each
    axes, with the axes' labels (their units in parentheses) and scales."""
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import to_hex

    def named(label, fallback):
        return label if label and not label.startswith("_") else fallback

    out = []
    for panel, ax in enumerate(fig.axes):
        x_label = ax.get_xlabel() or next(
            (a.get_xlabel() for a in ax.get_shared_x_axes().get_siblings(ax) if a.get_xlabel()), ""
        )
        box = ax.get_position()
        base = {
            "panel": panel,
            "panel_title": ax.get_title(),
            "x_label": x_label,
            "y_label": ax.get_ylabel(),
            "x_scale": ax.get_xscale(),
            "y_scale": ax.get_yscale(),
            "domain": (box.x0, box.x1, box.y0, box.y1),
            "x_range": tuple(map(float, ax.get_xlim())),
            "y_range": tuple(map(float, ax.get_ylim())),
        }
        for k, line in enumerate(ax.get_lines()):
            x = np.asarray(line.get_xdata(), float).ravel()
            y = np.asarray(line.get_ydata(), float).ravel()
            if x.size == y.size and x.size:
                style = {
                    "color": to_hex(line.get_color()),
                    "dash": line.get_linestyle(),
                    "marker": line.get_marker(),
                    "legend": not line.get_label().startswith("_"),
                }
                out.append(
                    {**base, "kind": "line", "curve": named(line.get_label(), f"line {k}"), "x": x, "y": y, **style}
                )
        for k, collection in enumerate(ax.collections):
            colour = collection.get_facecolor()
            style = {
                "color": to_hex(colour[0]) if len(colour) else "#888888",
                "dash": "-",
                "marker": "o",
                "legend": not collection.get_label().startswith("_"),
            }
            if isinstance(collection, PolyCollection):  # a filled band: its outline
                paths = collection.get_paths()
                if paths and np.asarray(paths[0].vertices).size:
                    v = np.asarray(paths[0].vertices, float)
                    out.append(
                        {
                            **base,
                            "kind": "band",
                            "curve": named(collection.get_label(), f"band {k}"),
                            "x": v[:, 0],
                            "y": v[:, 1],
                            **style,
                        }
                    )
                continue
            offsets = np.asarray(collection.get_offsets(), float)
            if offsets.ndim == 2 and offsets.shape[0] and offsets.shape[1] == 2:
                out.append(
                    {
                        **base,
                        "kind": "points",
                        "curve": named(collection.get_label(), f"points {k}"),
                        "x": offsets[:, 0],
                        "y": offsets[:, 1],
                        **style,
                    }
                )
        for k, container in enumerate(ax.containers):
            patches = [p for p in container if hasattr(p, "get_height")]
            if patches:
                out.append(
                    {
                        **base,
                        "kind": "bars",
                        "curve": named(container.get_label(), f"bars {k}"),
                        "x": np.array([p.get_x() + p.get_width() / 2 for p in patches]),
                        "y": np.array([p.get_height() for p in patches]),
                        "color": to_hex(patches[0].get_facecolor()),
                        "dash": "-",
                        "marker": "",
                        "legend": False,
                    }
                )
    return out


def to_svg(fig) -> FigureSvg:
    """The figure as an inline <svg> element, stripped of its XML prologue and metadata, with
    its curves (:func:`curves_of`) attached."""
    curves = curves_of(fig)
    for ax in fig.axes:  # minor ticks of log axes are a third of all SVG nodes
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_minor_locator(NullLocator())
            if axis.get_scale() in ("log", "symlog"):  # plain text, not mathtext: a third of the drawing time
                axis.set_major_formatter(_POWER_LABELS)
    buf = io.StringIO()
    with mpl.rc_context(STYLE):
        fig.savefig(
            buf, format="svg", metadata={"Date": None, "Creator": None}
        )  # fixed margins: bbox "tight" doubles the time
    _SPARE[fig.layout] = fig
    svg = buf.getvalue()
    svg = svg[svg.index("<svg") :]
    svg = re.sub(r"<metadata>.*?</metadata>", "", svg, flags=re.S)
    svg = re.sub(r'\s+xmlns(:xlink)?="[^"]*"', "", svg)
    svg = svg.replace("xlink:href", "href")
    out = FigureSvg(compact_svg(svg.replace("<svg", '<svg class="figure" role="img"', 1)))
    out.curves = curves
    out.size = tuple(map(float, fig.get_size_inches()))
    return out


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def power_label(value: float, _position=None) -> str:
    """A log-axis tick label: ``10⁻³`` for powers of ten (Unicode superscripts), else ``%g``.

    >>> power_label(1e-3), power_label(-100.0), power_label(0.0), power_label(2e-3)
    ('10⁻³', '−10²', '0', '0.002')
    """
    if value == 0:
        return "0"
    exponent = np.log10(abs(value))
    if abs(exponent - round(exponent)) > 1e-9:
        return f"{value:.3g}".replace("-", "−")
    return ("−" if value < 0 else "") + "10" + str(int(round(exponent))).translate(_SUPERSCRIPT)


_POWER_LABELS = FuncFormatter(power_label)


_SPARE: dict[tuple, Figure] = {}


def figure(width: float = 6.5, height: float = 2.6, ncols: int = 1, nrows: int = 1, **kw):
    """A figure of ``nrows`` x ``ncols`` axes (a 2-D array) with fixed margins in inches, so
    every figure lays out alike without a tight-layout pass.

    A figure :func:`to_svg` has saved is kept and handed out again, emptied, for the next one of
    the same layout: making the axes and their ticks is most of matplotlib's time, and the
    emptied figure draws exactly as a new one (a test compares the SVG of every report figure).
    """
    layout = (width, height, ncols, nrows, tuple(sorted(kw.items())))
    fig = _SPARE.pop(layout, None)
    if fig is not None and len(fig.axes) != nrows * ncols:  # a colorbar added an axes: not the same layout
        fig = None
    if fig is not None:
        _empty(fig)
        return fig, np.asarray(fig.axes, dtype=object).reshape(nrows, ncols)
    with mpl.rc_context(STYLE):
        fig = Figure(figsize=(width, height))
        axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    fig.subplots_adjust(
        left=0.75 / width,
        right=1 - 0.15 / width,
        bottom=0.45 / height,
        top=1 - 0.3 / height,
        wspace=0.35 if ncols > 1 else 0.2,
        hspace=(0.4 if kw.get("sharex") else 0.55) if nrows > 1 else 0.2,
    )
    fig.layout = layout  # type: ignore[attr-defined]  # studio's own tag: the layout a reused figure was made with
    return fig, axes


def _empty(fig: Figure) -> None:
    """Back to the state of a new figure of its layout: no artists, legend, titles or labels;
    linear scales, automatic limits, auto aspect, visible, the colour cycle restarted."""
    with mpl.rc_context(STYLE):
        for ax in fig.axes:
            for artist in [*ax.lines, *ax.collections, *ax.patches, *ax.texts, *ax.images, *ax.tables, *ax.artists]:
                artist.remove()
            ax.containers.clear()
            legend = ax.get_legend()
            if legend is not None:
                legend.remove()
            for loc in ("left", "center", "right"):
                ax.set_title("", loc=loc)
            for axis in (ax.xaxis, ax.yaxis):
                axis.set_label_text("")
                axis.label.set_fontsize(mpl.rcParams["axes.labelsize"])
            ax.set_xscale("linear")
            ax.set_yscale("linear")
            ax.set_aspect("auto")
            ax.set_visible(True)
            ax.set_prop_cycle(None)
            ax.dataLim.set_points(Bbox.null().get_points())
            ax.ignore_existing_data_limits = True
            ax.set_xlim(0, 1, auto=True)
            ax.set_ylim(0, 1, auto=True)


def margin_circle(ax, radius: float, style: str, label: str) -> None:
    """The circle |1 + L| = ``radius`` about the critical point -1."""
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(-1 + radius * np.cos(t), radius * np.sin(t), style, lw=0.8, label=label)


def nyquist_frame(ax) -> None:
    """The Nyquist view's frame: the critical point, a window about it, equal axes, labels."""
    ax.plot([-1], [0], "r+", ms=8)
    ax.set_xlim(-3, 1.5)
    ax.set_ylim(-2.2, 2.2)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("Re L (–)")
    ax.set_ylabel("Im L (–)")
    ax.legend(loc="lower right", fontsize=6)


def decimate(x: np.ndarray, *ys, points: int = 500):
    """At most about ``points`` samples of ``x`` and the curves ``ys`` (SVG size and PDF time),
    keeping in each run of consecutive samples its first, and the largest and smallest value of
    every curve: a resonance's peak, an overshoot, a spike of u survive, wherever they fall.

    >>> x = np.arange(1000.0); y = np.zeros(1000); y[777] = 5.0
    >>> xd, yd = decimate(x, y, points=50)
    >>> xd.size <= 50, float(yd.max()), float(xd[np.argmax(yd)])
    (True, 5.0, 777.0)
    """
    x = np.asarray(x)
    if x.size <= points:
        return (x, *ys)
    arrays = [np.asarray(y) for y in ys]
    runs = max(1, (points - 1) // (1 + 2 * len(arrays)))
    edges = np.linspace(0, x.size, runs + 1).astype(int)
    keep = [edges[:-1], [x.size - 1]]
    for y in arrays:
        finite = np.where(np.isfinite(y), y, np.nan)
        for lo, hi in zip(edges[:-1], edges[1:]):
            run = finite[lo:hi]
            if np.any(np.isfinite(run)):
                keep.append([lo + int(np.nanargmax(run)), lo + int(np.nanargmin(run))])
    idx = np.unique(np.concatenate([np.asarray(k, int) for k in keep]))
    return (x[idx], *(y[idx] for y in arrays))
