"""The report's "Robustness over uncertainty" section, from sweep/sweep.json and samples.parquet."""

from __future__ import annotations

import numpy as np

from studio.report.document import Figure, Section, Table, fmt

MAX_SCATTER = 5000  # points per scatter figure: a deterministic thinning beyond (every k-th sample)


def certified_rows(summary: dict, worst_cases: dict) -> tuple[list[list], list[str]]:
    """Per design with a worst case: the sweep's least ΔM beside the certified bound over the box,
    "fail" where a sample went below it (it may never: the bound holds for every plant)."""
    rows, status = [], []
    for d, e in summary["designs"].items():
        w = worst_cases.get(d)
        if w is None or w.modulus_margin.lower is None:
            continue
        worst = e.get("worst") or {}
        sampled = worst.get("modulus_margin") if worst.get("stable") else None
        below = sampled is not None and sampled < w.modulus_margin.lower
        rows.append([d, fmt(sampled, 4), fmt(w.modulus_margin.lower, 4), fmt(w.modulus_margin.upper, 4),
                     "CHECK FAILED: a sample below the certified bound" if below else "samples at or above it"])  # fmt: skip
        status.append("fail" if below else "pass")
    return rows, status


def uncertainty_section(sweep, worst_cases: dict | None = None) -> Section:
    """``worst_cases`` (design -> WorstCase, from the nominal solve) adds the certified bounds
    beside the sampled minimum."""
    summary, table = sweep.summary, sweep.table
    s = Section("uncertainty", "Robustness over uncertainty")
    names = summary["parameters"]
    s.text.append(
        f"{summary['samples']} samples ({summary['sampling']}, seed {summary['seed']}) of {', '.join(names)}; "
        f"{summary['failed']} failed. Every design is the nominal one, fixed, analysed on each perturbed HOM: closed-loop "
        "poles, margins on the sampled loop, and the step and disturbance metrics at the sampling instants."
        + (" Each sample was also re-reduced and re-designed." if summary.get("redesign") else "")
    )
    rows = []
    for d, e in summary["designs"].items():
        lo, hi = e["p_stable_wilson95"]
        q = e["quantiles"]
        cell = lambda m, q=q: "/".join(fmt(q[m][k], 3) for k in ("q5", "q50", "q95"))  # noqa: E731
        rows.append(
            [
                d,
                f"{fmt(e['p_stable'], 4)} [{fmt(lo, 4)}, {fmt(hi, 4)}]",
                cell("modulus_margin"),
                cell("delay_margin"),
                cell("gain_margin"),
                cell("phase_margin"),
                cell("overshoot"),
                cell("settling_time"),
            ]
        )
    s.tables.append(
        Table(
            [
                "design",
                "P(stable) [95 % Wilson]",
                "ΔM q5/q50/q95",
                "Δτ (s)",
                "gain margin",
                "phase margin (°)",
                "overshoot %",
                "settling (s)",
            ],
            rows,
            caption="Per design, over the samples (quantiles over the stable ones)",
        )
    )
    worst_rows, corr_rows = [], []
    for d, e in summary["designs"].items():
        w = e["worst"]
        if w:
            params = ", ".join(f"{k} = {v:.5g}" for k, v in w["parameters"].items())
            worst_rows.append(
                [
                    d,
                    w["sample"],
                    "stable" if w["stable"] else "UNSTABLE",
                    fmt(w["max_pole_modulus"], 4),
                    fmt(w["modulus_margin"], 3),
                    params,
                ]
            )
        corr_rows.append([d] + [fmt(e["spearman_modulus_margin"][n], 3) for n in names])
    s.tables.append(
        Table(
            ["design", "sample", "loop", "max |pole|", "ΔM", "parameters"],
            worst_rows,
            caption="Worst sample per design (unstable first, else the lowest modulus margin)",
        )
    )
    s.tables.append(
        Table(
            ["design"] + names, corr_rows, caption="Spearman rank correlation of each parameter with ΔM (unstable = 0)"
        )
    )
    rows, status = certified_rows(summary, worst_cases or {})
    if rows:
        s.tables.append(
            Table(
                ["design", "least ΔM sampled", "ΔM certified over the box", "ΔM attained", "check"],
                rows,
                status,
                caption="The samples against the worst case over the whole box (uncertainty.worst_case)",
            )
        )
    if summary["failures"]:
        s.tables.append(
            Table(
                ["sample", "error"],
                [[f["sample"], f["error"]] for f in summary["failures"]],
                caption="Failed samples (the first five)",
            )
        )
    never = [d for d, e in summary["designs"].items() if e["analysed"] and e["stable"] == 0]
    for d in never:
        e = summary["designs"][d]
        s.text.append(
            f"'{d}' is unstable on every one of the {e['analysed']} samples: no margin, scatter or envelope "
            "to show (its worst sample is in the table above)."
        )
    designs = [d for d in summary["designs"] if d not in never]
    if not designs:
        return s
    margins = {d: _column(table, f"{d}.modulus_margin") for d in designs}
    s.figures.append(
        Figure(
            "margin_histograms",
            (margins, _column(table, "error", float_=False)),
            "Modulus margin per design over the samples",
        )
    )
    step = max(1, table.num_rows // MAX_SCATTER)
    columns = {n: _column(table, n)[::step] for n in names}
    for d in designs:
        stable = np.array([bool(x) for x in _column(table, f"{d}.stable", float_=False)])[::step]
        s.figures.append(Figure("parameter_scatter", (columns, stable, d), f"'{d}': the samples coloured by stability"))
    env = summary["envelopes"]
    env = {**env, "designs": {d: v for d, v in env["designs"].items() if d in designs}}
    s.figures.append(
        Figure(
            "envelopes", (env,), "Bode and sensitivity envelopes of the perturbed loops (min-max band, nominal line)"
        )
    )
    worst = {d: e["worst"] for d, e in summary["designs"].items() if e["worst"] and d in designs}
    s.figures.append(Figure("worst_poles", (worst,), "Closed-loop poles of each design's worst sample"))
    return s


def _column(table, name, float_=True):
    values = table.column(name).to_pylist()
    if not float_:
        return values
    return np.array([np.nan if v is None else float(v) for v in values], dtype=float)
