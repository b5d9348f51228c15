"""The worst-case section's figures: the critical plant's Nyquist curve and the ΔM map."""

from __future__ import annotations

import numpy as np

from studio.report.figures import figure, margin_circle, nyquist_frame, to_svg

WINDOW = 4.0  # the Nyquist view keeps |1 + L| below this: near -1 is what a margin is about


def critical_nyquist(frequency, nominal, critical, certified: float | None, attained: float | None) -> str:
    """L(e^{jωT}) on the nominal and the critical plant, and the circles about -1 of the
    certified and the attained ΔM (no plant of the box enters the certified one)."""
    fig, ax = figure(4.2, 3.6)
    ax = ax[0, 0]
    for L, colour, ls, name in (
        (nominal, "#222222", "--", "nominal plant"),
        (critical, "#d62728", "-", "critical plant"),
    ):
        L = np.asarray(L, complex)
        shown = np.where(np.abs(1 + L) < WINDOW, L, np.nan)
        ax.plot(shown.real, shown.imag, color=colour, ls=ls, label=name)
        ax.plot(shown.real, -shown.imag, color=colour, ls=ls, lw=0.5, alpha=0.5)
    for radius, style, text in ((certified, "b:", "certified"), (attained, "r--", "attained")):
        if radius is not None and radius > 0:
            margin_circle(ax, radius, style, f"ΔM {text} = {radius:.4g}")
    nyquist_frame(ax)
    return to_svg(fig)


def margin_map(parameters, x, y, values, critical: dict, nominal: dict, certified: float | None) -> str:
    """ΔM over the two most influential parameters (a curve for one), the critical and the
    nominal plant marked, the certified bound as a contour (or a line)."""
    fig, ax = figure(4.6, 3.4)
    ax = ax[0, 0]
    values = np.asarray(values, float)
    if len(parameters) == 1:
        name = parameters[0]
        ax.plot(x, values, color="#1b9e77", label="ΔM (sampled)")
        ax.plot([critical[name]], [np.min(values)], "x", color="#d62728", ms=7, mew=2, label="critical plant")
        if certified is not None:
            ax.axhline(certified, color="b", ls=":", lw=0.8, label=f"certified ≥ {certified:.4g}")
        ax.set_xlabel(name)
        ax.set_ylabel("ΔM = min |1 + L| (–)")
        ax.legend(loc="best", fontsize=6)
        return to_svg(fig)
    a, b = parameters
    mesh = ax.pcolormesh(x, y, values, shading="gouraud", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="ΔM = min |1 + L| (–)")
    if certified is not None and values.min() < certified * 1.05 < values.max():
        ax.contour(x, y, values, levels=[certified * 1.05], colors="w", linewidths=0.6)
    ax.plot([critical[a]], [critical[b]], "x", color="#d62728", ms=8, mew=2, label="critical plant", clip_on=False)
    ax.plot([nominal[a]], [nominal[b]], "o", color="w", mec="k", ms=5, label="nominal plant", clip_on=False)
    ax.grid(False)
    ax.set_xlabel(a)  # a parameter in the problem file's own units
    ax.set_ylabel(b)
    ax.legend(loc="best", fontsize=6, framealpha=0.6)
    return to_svg(fig)
