"""The report's figures, one function each; every function returns an inline SVG string."""

from __future__ import annotations

import numpy as np

from studio.report.controller_plots import controller_orders as controller_orders
from studio.report.controller_plots import reduced_nyquist as reduced_nyquist
from studio.report.controller_plots import reduced_sensitivities as reduced_sensitivities
from studio.report.figures import PALETTE, color, decimate, figure, margin_circle, nyquist_frame, to_svg
from studio.report.order_plots import error_against_order as error_against_order  # figures are looked up here by name
from studio.report.responses import bode, impulse, step
from studio.report.worst_plots import critical_nyquist as critical_nyquist
from studio.report.worst_plots import margin_map as margin_map

LABELS = {
    "hom": "HOM",
    "ga": "GA only",
    "hybrid": "hybrid (GA + IPOPT)",
    "balanced_truncation": "balanced truncation",
}


def label(name: str, labels: dict[str, str] | None = None) -> str:
    """A model's name in legends and tables: a published model's ``label`` from the problem file,
    studio's own models' names, or the key itself."""
    return (labels or {}).get(name) or LABELS.get(name, name)


def labels_of(problem) -> dict[str, str]:
    """The labels the problem file gives its published models."""
    if problem.reduction is None:
        return {}
    return {name: m.label for name, m in problem.reduction.published.items() if m.label}


def hsv_bars(hsv: np.ndarray, order: int | None) -> str:
    fig, ax = figure(6.5, 2.2)
    ax = ax[0, 0]
    k = np.arange(1, hsv.size + 1)
    colors = ["#1b9e77" if order is None or i <= order else "#bbbbbb" for i in k]
    ax.bar(k, hsv, color=colors)
    ax.set_yscale("log")
    ax.set_xlabel("index (–)")
    ax.set_ylabel("Hankel singular value (output/input)")
    if order is not None and order < hsv.size:
        ax.axhline(hsv[order], color="#d95f02", ls="--", lw=0.8, label=f"σ{order + 1} = {hsv[order]:.4g}: lower bound")
        ax.legend(loc="upper right")
    return to_svg(fig)


def bode_overlay(models: dict, w: np.ndarray, title: str | None = None, labels: dict | None = None) -> str:
    fig, axes = figure(6.5, 3.8, nrows=2, sharex=True)
    for i, (name, tf) in enumerate(models.items()):
        wd, mag, ph = decimate(w, *bode(tf, w), points=1500)
        style = {
            "color": color(name, i),
            "ls": "-" if name in ("hom", "hybrid") else "--",
            "label": label(name, labels),
        }
        axes[0, 0].semilogx(wd, mag, **style)
        axes[1, 0].semilogx(wd, ph, **style)
    axes[0, 0].set_ylabel("magnitude (dB)")
    axes[1, 0].set_ylabel("phase (deg)")
    axes[1, 0].set_xlabel("ω (rad/s)")
    axes[0, 0].legend(loc="lower left", ncol=2)
    if title:
        axes[0, 0].set_title(title)
    return to_svg(fig)


def time_overlay(models: dict, t: np.ndarray, kind: str, height: float = 2.6, labels: dict | None = None) -> str:
    fig, ax = figure(6.5, height)
    ax = ax[0, 0]
    fn = impulse if kind == "impulse" else step
    for i, (name, tf) in enumerate(models.items()):
        ax.plot(
            t, fn(tf, t), color=color(name, i), ls="-" if name in ("hom", "hybrid") else "--", label=label(name, labels)
        )
    ax.set_xlabel("t (s)")
    ax.set_ylabel(f"{kind} response (output/input)")
    ax.legend(loc="best", ncol=2)
    return to_svg(fig)


def error_signal(hom, roms: dict, t: np.ndarray, labels: dict | None = None) -> str:
    fig, ax = figure(6.5, 2.4)
    ax = ax[0, 0]
    g = impulse(hom, t)
    for i, (name, tf) in enumerate(roms.items()):
        ax.plot(t, g - impulse(tf, t), color=color(name, i), label=f"e(t), {label(name, labels)}")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("g(t) − g_r(t) (output/input per s)")
    ax.legend(loc="best")
    return to_svg(fig)


def convergence(best: np.ndarray, mean: np.ndarray, ipopt: list[float], criterion: str) -> str:
    fig, ax = figure(6.5, 2.6)
    ax = ax[0, 0]
    g, mean_d, best_d = decimate(np.arange(best.size), mean, best)
    ax.semilogy(g, mean_d, color="#bbbbbb", label="GA mean (internal fitness)")
    ax.semilogy(g, best_d, color="#d95f02", label="GA best (internal fitness)")
    if ipopt:
        x = best.size - 1 + np.arange(len(ipopt)) * max(1, best.size // 40)
        ax.semilogy(x, ipopt, "o-", color="#1b9e77", ms=3, label="IPOPT steps (accurate)")
    finite = best_d[np.isfinite(best_d)]
    if finite.size:  # the mean of a GA population spans decades: keep the best readable
        low = min(finite.min(), min(ipopt) if ipopt else np.inf)
        ax.set_ylim(low / 1.5, finite.max() * 30)
    ax.set_xlabel("generation, then refinement step (–)")
    ax.set_ylabel(
        f"{criterion.upper()} error ({'output/input' if criterion in ('l1', 'hinf') else 'squared output/input'})"
    )
    ax.legend(loc="upper right")
    return to_svg(fig)


def pole_zero(poles: np.ndarray, zeros: np.ndarray) -> str:
    fig, ax = figure(6.5, 2.6)
    ax = ax[0, 0]
    ax.plot(poles.real, poles.imag, "x", color="#d95f02", ms=7, label="poles")
    if zeros.size:
        ax.plot(zeros.real, zeros.imag, "o", mfc="none", color="#1b9e77", ms=7, label="zeros")
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_xlabel("Re s, symlog (rad/s)")
    ax.set_ylabel("Im s, symlog (rad/s)")
    ax.legend(loc="best")
    return to_svg(fig)


def discrete_pole_map(poles_by_model: dict) -> str:
    """Each model's closed-loop poles and the unit circle, three panels a row."""
    ncols = min(3, max(1, len(poles_by_model)))
    nrows = -(-len(poles_by_model) // ncols)
    fig, axes = figure(6.5, 3.1 * nrows, ncols=ncols, nrows=nrows)
    for ax in axes.ravel()[len(poles_by_model) :]:
        ax.set_visible(False)
    theta = np.linspace(0, 2 * np.pi, 400)
    for ax, (model, poles) in zip(axes.ravel(), poles_by_model.items()):
        ax.plot(np.cos(theta), np.sin(theta), color="#888888", lw=0.8)
        outside = np.abs(poles) >= 1
        ax.plot(poles.real[~outside], poles.imag[~outside], "x", color="#1b9e77", ms=6, label="inside")
        if np.any(outside):
            ax.plot(poles.real[outside], poles.imag[outside], "x", color="#d62728", ms=8, mew=2, label="outside")
        ax.set_aspect("equal")
        lim = max(1.15, float(np.max(np.abs(poles))) * 1.1 if poles.size else 1.15)
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_title(f"closed-loop poles on the {model.upper() if model in MODEL_STYLES else model}")
        ax.set_xlabel("Re z (–)")
        ax.set_ylabel("Im z (–)")
        ax.legend(loc="lower left", fontsize=6)
    return to_svg(fig)


MODEL_STYLES = {"rom": ("#1b9e77", "-"), "hom": ("#222222", "--")}


def model_style(model: str, i: int) -> tuple[str, str]:
    """A model's colour and line style in the loop figures: the ROM and the HOM as always, the others by order."""
    return MODEL_STYLES.get(model, (PALETTE[i % len(PALETTE)], "-."))


def sensitivities(curves_by_model: dict, modulus_target: float, delay_target: float, templates=()) -> str:
    """|Syp|, |Sup|, |Typ| of every model's loop, the ΔM and Δτ templates and each band template
    (``templates``: records ``{function, max_db, from, to}``, ``to`` None: Nyquist)."""
    fig, axes = figure(6.5, 2.6, ncols=3)
    names = (("syp_db", "|Syp| (dB)", "Syp"), ("sup_db", "|Sup| (dB)", "Sup"), ("typ_db", "|Typ| (dB)", "Typ"))
    for ax, (key, title, function) in zip(axes[0], names):
        for i, (model, c) in enumerate(curves_by_model.items()):
            w, values = decimate(np.asarray(c.w), np.asarray(getattr(c, key)), points=250)
            colour, ls = model_style(model, i)
            ax.semilogx(w, values, color=colour, ls=ls, label=model.upper() if model in MODEL_STYLES else model)
        w = decimate(np.asarray(next(iter(curves_by_model.values())).w), points=250)[0]
        for t in templates:
            if t["function"] == function:
                low, high = max(t["from"], float(w[0])), t["to"] if t["to"] is not None else float(w[-1])
                ax.semilogx([low, high], [t["max_db"]] * 2, color="#d62728", ls="-.", lw=1.2,
                            label=f"{function} ≤ {t['max_db']:g} dB")  # fmt: skip
        if key == "syp_db":
            ax.semilogx(
                w, np.full(w.size, -20 * np.log10(modulus_target)), "r--", lw=0.8, label=f"ΔM = {modulus_target}"
            )
        if key == "typ_db":
            ts_w = 1 / np.maximum(np.abs(np.exp(-1j * w * delay_target) - 1), 1e-12)
            ax.semilogx(w, 20 * np.log10(ts_w), "r--", lw=0.8, label=f"Δτ = {delay_target:g} s")
        ax.set_title(title)
        ax.set_xlabel("ω (rad/s)")
        ax.set_ylabel(title)
        ax.set_ylim(max(ax.get_ylim()[0], -60), min(ax.get_ylim()[1], 40))
        ax.legend(loc="lower right", fontsize=6)
    return to_svg(fig)


def simulation_panel(runs: dict, scenario: str, physical: bool) -> str:
    """Fig. 6/7 layout: response, HOM error, ROM error, u, and (physical) roll moment and y_a."""
    panels = 6 if physical else 4
    rows = 3 if physical else 2
    fig, axes = figure(
        6.5, 4.6 if physical else 3.6, ncols=2, nrows=rows, sharex=True
    )  # t on every panel: labelled once per column
    axes = axes.ravel()
    for i, model in enumerate(sorted(runs, key=lambda m: (m != "rom", m != "hom"))):  # the ROM, the HOM, the family
        run = runs[model].get(scenario)
        if run is None:
            continue
        colour, ls = model_style(model, i)
        style = {"color": colour, "ls": ls if model != "rom" else "-"}
        s = run.signals
        t = np.asarray(s["t"])

        def shown(key, t=t, s=s):  # each signal thinned on its own, keeping its own extremes
            return decimate(t, np.asarray(s[key]), points=300)

        axes[0].plot(*shown("y"), label=model.upper() if model in MODEL_STYLES else model, **style)
        axes[1 if model == "hom" else 2].plot(*shown("error"), **style)
        axes[3].step(*shown("u"), where="post", label=model.upper(), **style)
        if physical and model == "hom" and "roll_moment" in s:
            axes[4].plot(*shown("roll_moment"), **style)
            tt, ya = shown("actuator_extension")
            axes[5].plot(tt, ya * 100, **style)
    ref = next((runs[m][scenario].signals for m in ("rom", "hom") if scenario in runs.get(m, {})), None)
    if ref is not None:
        axes[0].plot(ref["t_samples"], ref["y_star"], ":", color="#e7298a", lw=1, label="y* (reference model)")
    others = ", ".join(m.upper() if m in MODEL_STYLES else m for m in runs if m != "hom") or "ROM"
    titles = ["(a) output y", "(b) tracking error, HOM", f"(c) tracking error, {others}", "(d) control u"]
    if physical:
        titles += ["(e) roll moment (N·m), HOM", "(f) actuator extension y_a (cm), HOM"]
    units = [
        "y (output units)",
        "r − y (output units)",
        "r − y (output units)",
        "u (input units)",
        "moment (N·m)",
        "y_a (cm)",
    ]
    for k, (ax, title, unit) in enumerate(zip(axes[:panels], titles, units)):
        ax.set_title(title, fontsize=8)
        if k >= panels - 2:
            ax.set_xlabel("t (s)")
        ax.set_ylabel(unit, fontsize=7)
    axes[0].legend(loc="lower right", fontsize=6)
    for ax in axes[panels:]:
        ax.set_visible(False)
    for ax in axes[:3]:
        lo, hi = ax.get_ylim()
        if hi - lo > 50:  # a diverging loop: keep the axes readable, say so
            ax.set_ylim(-5, 5)
            ax.text(
                0.5,
                0.88,
                "diverges (clipped)",
                transform=ax.transAxes,
                ha="center",
                color="#d62728",
                bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.85, "pad": 1.5},
            )
    return to_svg(fig)


def margin_histograms(margins: dict, errors: list) -> str:
    fig, ax = figure(6.5, 2.6)
    ax = ax[0, 0]
    finite = [m[np.isfinite(m)] for m in margins.values()]
    every = np.concatenate(finite) if finite else np.empty(0)
    bins = np.linspace(every.min(), every.max(), 40) if every.size and np.ptp(every) > 0 else 20
    for i, (name, m) in enumerate(margins.items()):
        x = m[np.isfinite(m)]
        unstable = int(np.sum(~np.isfinite(m)))
        ax.hist(
            x, bins=bins, histtype="step", lw=1.2, color=color(name, i), label=f"{name} ({unstable} unstable or failed)"
        )
    ax.set_xlabel("modulus margin ΔM (–)")
    ax.set_ylabel("samples (count)")
    ax.legend(loc="best", fontsize=6)
    return to_svg(fig)


def parameter_scatter(params: dict, stable: np.ndarray, design: str) -> str:
    names = list(params)
    pairs = [(a, b) for i, a in enumerate(names) for b in names[i + 1 :]] or [(names[0], names[0])]
    pairs = pairs[:3]
    fig, axes = figure(6.5, 2.4, ncols=len(pairs))
    for ax, (a, b) in zip(axes[0], pairs):
        ax.plot(params[a][stable], params[b][stable], ".", ms=2, color="#1b9e77", label="stable")
        if np.any(~stable):
            ax.plot(params[a][~stable], params[b][~stable], "x", ms=4, color="#d62728", label="unstable")
        ax.set_xlabel(a)
        ax.set_ylabel(b)
    axes[0, 0].legend(loc="best", fontsize=6)
    axes[0, 0].set_title(design, fontsize=8)
    return to_svg(fig)


def envelopes(env: dict) -> str:
    w = np.asarray(env["frequencies"])
    shown = (
        ("plant_db", "|G| (dB), perturbed HOM"),
        ("loop_db", "|L| (dB)"),
        ("syp_db", "|Syp| (dB)"),
        ("typ_db", "|Typ| (dB)"),
    )
    fig, axes = figure(6.5, 4.4, ncols=2, nrows=2)
    for ax, (key, title) in zip(axes.ravel(), shown):
        for i, (name, curves) in enumerate(env["designs"].items()):
            c = curves[key]
            lo, hi, nom = (
                np.array([np.nan if v is None else v for v in c[k]], float) for k in ("min", "max", "nominal")
            )
            ax.fill_between(w, lo, hi, color=color(name, i), alpha=0.2, lw=0)
            ax.semilogx(w, nom, color=color(name, i), lw=0.9, label=name)
            if key == "plant_db":
                break  # the plant is the same for every design
        ax.set_title(title, fontsize=8)
        ax.set_ylabel("magnitude (dB)" if key != "loop_phase_deg" else "phase (deg)", fontsize=7)
        ax.set_xlabel("ω (rad/s)")
    axes[0, 1].legend(loc="lower left", fontsize=6)
    return to_svg(fig)


def worst_poles(worst: dict) -> str:
    fig, axes = figure(6.5, 2.8, ncols=max(1, len(worst)))
    theta = np.linspace(0, 2 * np.pi, 400)
    for ax, (name, w) in zip(axes[0], worst.items()):
        poles = np.array([complex(p[0], p[1]) for p in w["poles"]]) if w["poles"] else np.empty(0, complex)
        ax.plot(np.cos(theta), np.sin(theta), color="#888888", lw=0.8)
        outside = np.abs(poles) >= 1
        ax.plot(poles.real[~outside], poles.imag[~outside], "x", color="#1b9e77", ms=5)
        if np.any(outside):
            ax.plot(poles.real[outside], poles.imag[outside], "x", color="#d62728", ms=7, mew=2)
        lim = max(1.15, float(np.max(np.abs(poles))) * 1.1 if poles.size else 1.15)
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.set_title(f"{name}: sample {w['sample']}", fontsize=7)
        ax.set_xlabel("Re z (–)")
        ax.set_ylabel("Im z (–)")
    return to_svg(fig)


def nyquist(curves_by_model: dict, modulus_target: float) -> str:
    """L(e^{jw Ts}) for 0 < w <= Nyquist (and its mirror image), the critical point and the ΔM circle."""
    fig, ax = figure(4.2, 3.6)
    ax = ax[0, 0]
    for i, (model, c) in enumerate(curves_by_model.items()):
        if c.loop_re is None:
            continue
        L = np.asarray(c.loop_re) + 1j * np.asarray(c.loop_im)
        keep = np.abs(1 + L) < 4  # near -1 is what a margin is about; the integrator's branch runs off to infinity
        colour, ls = model_style(model, i) if not model.startswith("worst") else ("#d95f02", ":")
        shown = np.where(keep, L, np.nan)
        ax.plot(shown.real, shown.imag, color=colour, ls=ls, label=model.upper() if model in MODEL_STYLES else model)
        ax.plot(shown.real, -shown.imag, color=colour, ls=ls, lw=0.5, alpha=0.5)
    margin_circle(ax, modulus_target, "r--", f"|1 + L| = ΔM = {modulus_target}")
    nyquist_frame(ax)
    return to_svg(fig)


def trade_off(points: list[dict], chosen: dict, objective: str, unit: str) -> str:
    """The search: each feasible candidate's objective against its worst-case ΔM, the chosen one marked."""
    fig, ax = figure(6.5, 2.6)
    ax = ax[0, 0]
    feasible = [p for p in points if p["feasible"] and p["objective"] is not None]
    for j, z in enumerate(sorted({p["damping"] for p in feasible})):
        group = [p for p in feasible if p["damping"] == z]
        ax.scatter(
            [p["worst_modulus_margin"] for p in group],
            [p["objective"] for p in group],
            s=12,
            color=PALETTE[j % len(PALETTE)],
            label=f"damping {z:g}",
        )
    if chosen.get("objective") is not None:
        ax.scatter(
            [chosen["worst_modulus_margin"]],
            [chosen["objective"]],
            s=80,
            facecolors="none",
            edgecolors="r",
            label="chosen",
        )
    ax.set_xlabel("worst-case ΔM over the models and scenarios, design grid (–)")
    ax.set_ylabel(f"{objective.replace('_', ' ')} ({unit or '–'})")
    ax.legend(loc="best", fontsize=6)
    return to_svg(fig)
