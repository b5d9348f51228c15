"""Model reduction: every model under every norm, the bound, IPOPT, convergence and figs. 2-4."""

from __future__ import annotations

import dataclasses

import numpy as np

from studio.report import plots
from studio.report.document import Figure, Math, Rich, Section, Table, fmt, poly_s, poly_str, sigma
from studio.report.responses import tf_of
from studio.report.sections.hom import bode_grid


def _coefficients(m) -> list:
    """A model's numerator and denominator: in s, or in q⁻¹ for a discrete model."""
    if m.sampling_time is not None:
        return [poly_str(m.num), poly_str(m.den)]
    return [poly_s(m.num), poly_s(m.den)]


def reduction_section(results) -> Section:
    s = Section("reduction", "Model reduction")
    red = results.reduction
    if red is None:
        s.text.append("No reduction section in the problem.")
        return s
    models = {"ga": red.ga, **({"hybrid": red.hybrid} if red.hybrid is not None else {}), **red.baselines}
    labels = plots.labels_of(results.problem)
    rows = []
    for name, m in models.items():
        n = red.norms[name]
        evals = red.ga.evaluations if name in ("ga", "hybrid") else None
        rows.append(
            [
                plots.label(name, labels),
                fmt(n.l1),
                fmt(n.ise),
                fmt(n.h2),
                fmt(n.hinf),
                fmt(n.steady_state_error, 4),
                fmt(m.seconds, 3),
                fmt(evals),
                fmt(getattr(m, "published_error", None)),
            ]
        )
    s.tables.append(
        Table(
            ["model", "L1", "ISE", "H2", "H∞", "G(0) − Gr(0)", "time (s)", "GA evaluations", "published"],
            rows,
            caption=f"Every norm of every model (criterion {red.criterion.upper()}, accurate evaluator)",
        )
    )
    s.tables.append(
        Table(
            ["model", "numerator", "denominator"],
            [[plots.label(k, labels), *_coefficients(m)] for k, m in models.items()],
            caption="Reduced models"
            + (
                f" (discrete at Ts = {red.ga.sampling_time:g} s, ascending powers of q⁻¹)"
                if red.ga.sampling_time is not None
                else ""
            ),
        )
    )
    if red.lower_bound is not None:
        s.text.append(
            Rich(
                (
                    "Lower bound: ",
                    sigma(red.order + 1),
                    f" = {fmt(red.lower_bound)} ",
                    Math("≤ ‖G − Gᵣ‖∞ ≤ ‖g − gᵣ‖₁", "<= norm(G - G_r)_oo <= norm(g - g_r)_1"),
                    f" for every order-{red.order} model; the hybrid is {100 * red.gap:.1f}% above it.",
                )
            )
        )
    if red.orders is not None:
        _orders(s, red)
    if red.hybrid is not None:
        hy, ip = red.hybrid, red.hybrid.ipopt
        s.text.append(
            f"IPOPT: {ip.status}, {ip.iterations} iterations in {ip.rounds} rounds, {ip.seconds:.3f} s; "
            f"started from {hy.start}; accurate-gradient norm at the optimum {fmt(hy.gradient_norm, 3)}; "
            f"improvement over the GA {100 * hy.improvement_over_ga:.3f}%."
        )
    for note in red.notes:
        s.text.append(f"Note: {note}")
    history = red.ga.history
    ipopt_steps = list(red.hybrid.ipopt.history) if red.hybrid is not None else []
    s.figures.append(
        Figure(
            "convergence",
            (np.asarray(history.best), np.asarray(history.mean), ipopt_steps, red.criterion),
            "GA convergence, then the IPOPT refinement steps (accurate criterion)",
        )
    )
    hom = tf_of(results.analysis)
    tfs = {"hom": hom, **{k: tf_of(m) for k, m in models.items()}}
    t = response_times(results)
    s.figures.append(Figure("time_overlay", (tfs, t, "impulse", 2.6, labels), "Impulse responses (paper fig. 2)"))
    s.figures.append(Figure("time_overlay", (tfs, t, "step", 2.6, labels), "Step responses (paper fig. 3)"))
    s.figures.append(
        Figure("bode_overlay", (tfs, bode_grid(list(tfs.values())), None, labels), "Bode plots (paper fig. 4)")
    )
    roms = {k: tfs[k] for k in ("hybrid", "paper") if k in tfs} or {"ga": tfs["ga"]}
    s.figures.append(Figure("error_signal", (hom, roms, t, labels), "Impulse-response error e(t)"))
    return s


def _orders(s: Section, red) -> None:
    """The error-against-order table and figure (``order: auto`` or ``orders``)."""
    rows = [
        [t.order, fmt(t.hybrid), fmt(t.ga), fmt(t.balanced_truncation), fmt(t.lower_bound), fmt(t.upper_bound),
         fmt(t.seconds, 3)]
        for t in red.orders
    ]  # fmt: skip
    budget = f"; the budget {fmt(red.tolerance)}" if red.tolerance is not None else ""
    s.tables.append(
        Table(
            ["order", "hybrid", "GA", "balanced truncation", "σ_{r+1}", "2 Σ σ_{k>r}", "seconds"],
            rows,
            caption=f"{red.criterion.upper()} error at every order tried (order {red.order} kept{budget})",
        )
    )
    data = [dataclasses.asdict(t) for t in red.orders]
    s.figures.append(
        Figure(
            "error_against_order",
            (data, red.order, red.tolerance, red.criterion),
            "Error against order: every model, the Hankel bounds, the budget and the order kept",
        )  # fmt: skip
    )


def response_times(results) -> np.ndarray:
    """The time grid of the reduction's response figures: the norms' horizon, or ten slowest time constants."""
    red = results.reduction
    horizon = red.norms.get("hybrid", red.norms["ga"]).horizon or 30.0
    decays = np.abs(np.real(np.asarray(results.analysis.poles)))
    decays = decays[decays > 0]
    return np.linspace(0, min(horizon, 10 / max(float(decays.min()) if decays.size else 1.0, 1e-3)), 600)
