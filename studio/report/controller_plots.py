"""The figures of a reduced controller: the full and reduced loops, and the orders tried."""

from __future__ import annotations

import numpy as np

from studio.report.figures import decimate, figure, margin_circle, nyquist_frame, to_svg

WINDOW = 4.0  # the Nyquist view keeps |1 + L| below this: near -1 is what a margin is about


def reduced_sensitivities(full: dict, reduced: dict, modulus_target: float) -> str:
    """|Syp| and |Sup| of the full and the reduced controller on each model (curves by model)."""
    fig, axes = figure(6.5, 2.6, ncols=2)
    colours = ["#1b9e77", "#222222", "#7570b3", "#d95f02"]
    for ax, (key, title) in zip(axes[0], (("syp_db", "|Syp| (dB)"), ("sup_db", "|Sup| (dB)"))):
        for i, model in enumerate(reduced):
            for curves, ls, who in ((full, "--", "full"), (reduced, "-", "reduced")):
                if model not in curves:
                    continue
                c = curves[model]
                w, values = decimate(np.asarray(c.w), np.asarray(getattr(c, key)), points=250)
                ax.semilogx(w, values, color=colours[i % 4], ls=ls, lw=1.0 if who == "reduced" else 0.8,
                            label=f"{who}, {model.upper()}")  # fmt: skip
        if key == "syp_db":
            ax.axhline(-20 * np.log10(modulus_target), color="r", ls=":", lw=0.8, label=f"ΔM = {modulus_target}")
        ax.set_title(title)
        ax.set_xlabel("ω (rad/s)")
        ax.set_ylabel(title)
        ax.set_ylim(max(ax.get_ylim()[0], -60), min(ax.get_ylim()[1], 40))
        ax.legend(loc="lower right", fontsize=5)
    return to_svg(fig)


def controller_orders(rows: list[dict], chosen: int, modulus_target: float, criterion: str) -> str:
    """ΔM on each model and the criterion against the order tried, the target and the order kept."""
    fig, axes = figure(6.5, 2.6, ncols=2)
    orders = np.array([r["order"] for r in rows], float)
    left, right = axes[0]
    models = list(rows[0]["margins"]) if rows else []
    for model in models:
        dm = [r["margins"][model]["modulus_margin"] for r in rows]
        left.plot(orders, [np.nan if v is None else v for v in dm], "o-", ms=4, label=f"ΔM, {model.upper()}")
    left.axhline(modulus_target, color="r", ls="--", lw=0.8, label=f"keep ΔM ≥ {modulus_target}")
    unstable = [r["order"] for r in rows if not all(m["stable"] for m in r["margins"].values())]
    if unstable:
        left.plot(unstable, np.zeros(len(unstable)), "x", color="#d62728", ms=7, mew=2, label="unstable loop")
    left.set_ylabel("ΔM = min |1 + L| (–)")
    right.semilogy(orders, [max(r["criterion_value"], 1e-16) for r in rows], "s-", ms=4, color="#7570b3")
    right.set_ylabel(f"{criterion.replace('_', ' ')} (relative)")
    for ax in (left, right):
        ax.axvline(chosen, color="#1b9e77", lw=0.8, alpha=0.6)
        ax.set_xticks(orders)
        ax.set_xlabel("controller order (deg R = deg S)")
    left.legend(loc="best", fontsize=6)
    return to_svg(fig)


def reduced_nyquist(full: dict, reduced: dict, modulus_target: float) -> str:
    """L(e^{jωT}) of the full (dashed) and the reduced (solid) controller on each model, the ΔM circle."""
    fig, ax = figure(4.2, 3.6)
    ax = ax[0, 0]
    colours = ["#1b9e77", "#222222", "#7570b3", "#d95f02"]
    for i, model in enumerate(reduced):
        for curves, ls, who in ((full, "--", "full"), (reduced, "-", "reduced")):
            c = curves.get(model)
            if c is None or c.loop_re is None:
                continue
            L = np.asarray(c.loop_re) + 1j * np.asarray(c.loop_im)
            shown = np.where(np.abs(1 + L) < WINDOW, L, np.nan)
            ax.plot(shown.real, shown.imag, color=colours[i % 4], ls=ls, label=f"{who}, {model.upper()}")
            ax.plot(shown.real, -shown.imag, color=colours[i % 4], ls=ls, lw=0.5, alpha=0.5)
    margin_circle(ax, modulus_target, "r:", f"|1 + L| = ΔM = {modulus_target}")
    nyquist_frame(ax)
    return to_svg(fig)
