"""The error-against-order figure of a reduction at several orders (``reduction.orders``)."""

from __future__ import annotations

import numpy as np

from studio.report.figures import color, figure, to_svg


def error_against_order(rows: list[dict], chosen: int, tolerance: float | None, criterion: str) -> str:
    """Each model's error and the HSV bounds against the order, the budget and the order kept."""
    fig, ax = figure(6.5, 2.8)
    ax = ax[0, 0]
    orders = np.array([r["order"] for r in rows], float)

    def series(key):
        return np.array([np.nan if r[key] is None or r[key] <= 0 else r[key] for r in rows], float)

    for key, label, style in (
        ("hybrid", "hybrid (GA + IPOPT)", "o-"),
        ("ga", "GA only", "s--"),
        ("balanced_truncation", "balanced truncation", "^:"),
    ):
        values = series(key)
        if np.any(np.isfinite(values)):
            ax.plot(orders, values, style, color=color(key), ms=4, label=label)
    for key, label, style in (("lower_bound", "σᵣ₊₁ (lower bound)", "v"), ("upper_bound", "2 Σ σₖ, k > r (BT)", "^")):
        values = series(key)
        if np.any(np.isfinite(values)):
            ax.plot(orders, values, style, color="#888888", ms=5, ls="none", label=label)
    if tolerance is not None:
        ax.axhline(tolerance, color="r", ls="--", lw=0.8, label=f"budget {tolerance:.3g}")
    ax.axvline(chosen, color="#1b9e77", lw=0.8, alpha=0.6, label=f"order kept: {chosen}")
    ax.set_yscale("log")
    ax.set_xticks(orders)
    ax.set_xlabel("order (–)")
    ax.set_ylabel(f"{criterion.upper()} error (plant units)")
    ax.legend(loc="best", fontsize=6, framealpha=0.7)
    return to_svg(fig)
