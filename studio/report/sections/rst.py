"""RST designs: the margin table design x model, then per design its polynomials, poles and templates."""

from __future__ import annotations

from typing import Any

import numpy as np

from studio.model.rules import goal_met
from studio.report.document import Figure, Math, Rich, Section, Table, fmt, poly_str
from studio.report.sections.reduced import reduction_part


def rst_section(results) -> Section:
    s = Section("rst", "RST designs")
    c = results.control
    if c is None or not c.designs:
        s.text.append("No RST designs in the problem.")
        return s
    tg = c.targets
    rows, status = [], []
    for name, d in c.designs.items():
        for model, m in d.margins.items():
            rows.append(
                [
                    name,
                    model.upper(),
                    fmt(m.stable),
                    f"{m.max_pole_modulus:.4f}",
                    fmt(m.time_constant, 3),
                    fmt(m.modulus_margin, 4),
                    fmt(m.delay_margin, 4),
                    fmt(m.delay_margin_samples, 3),
                    fmt(m.gain_margin, 4),
                    fmt(m.phase_margin, 4),
                    "pass" if m.meets_targets else "fail",
                ]
            )
            status.append("pass" if m.meets_targets else "fail")
    s.tables.append(
        Table(
            [
                "design",
                "model",
                "stable",
                "max |pole|",
                "τ_max (s)",
                "ΔM",
                "Δτ (s)",
                "Δτ (samples)",
                "GM",
                "PM (deg)",
                "targets",
            ],
            rows,
            status,
            caption=f"Margins, design × model (targets ΔM ≥ {tg.modulus_margin}, Δτ ≥ {tg.delay_margin:g} s)",
        )
    )
    for name, d in c.designs.items():
        sub = _design(name, d, tg)
        if d.reduction is not None:
            reduction_part(sub, d, c.designs[d.reduction.from_design])
        s.subsections.append(sub)
    return s


def _design(name: str, d, tg) -> Section:
    sub = Section(f"rst-{name}", f"Design '{name}' ({d.kind}, design model {d.design_model})")
    sub.tables.append(
        Table(
            ["polynomial", "ascending powers of q⁻¹"],
            [[k, poly_str(getattr(d, k))] for k in ("R", "S", "T", "P", "Am", "Bm", "H_S", "H_R")],
        )
    )
    if d.bezout_residual is not None and np.isfinite(d.bezout_residual):
        sub.text.append(
            Rich(
                (
                    "Bezout residual ",
                    Math("max|A S + q⁻ᵈ B R − P|", "max abs(A S + q^(-d) B R - P)"),
                    f" = {fmt(d.bezout_residual, 3)}; Sylvester condition number {fmt(d.sylvester_condition_number, 3)}.",
                )
            )
        )
    if d.bezout_against is not None:
        sub.text.append(
            f"Against the P of design '{d.bezout_against.design}': residual {fmt(d.bezout_against.residual, 4)}."
        )
    if d.robust is not None:
        r = d.robust
        sub.text.append(
            f"cvxpy/{r.solver}: {r.status} in {r.seconds:.3f} s on {r.grid_points} frequencies; "
            f"peak |Sup| {r.sup_peak_db:.2f} dB; Q = {poly_str(r.Q)}."
        )
    for model, m in d.margins.items():
        if m.note:
            sub.text.append(f"{model.upper()}: {m.note}.")
    disks = [
        f"{model.upper()} α = {fmt(m.disk_margin, 4)} (gain × [{fmt(m.disk_gain_margin[0], 4)}, {fmt(m.disk_gain_margin[1], 4)}], "
        f"phase ± {fmt(m.disk_phase_margin, 4)}°)"
        for model, m in d.margins.items()
        if m.disk_margin is not None
    ]
    if disks:
        sub.text.append("Disk margins (skew 0, gain and phase varied at once): " + "; ".join(disks) + ".")
    if d.synthesis is not None:
        _synthesis(sub, d.synthesis)
    poles = {m: np.asarray(v.closed_loop_poles) for m, v in d.margins.items()}
    sub.figures.append(Figure("discrete_pole_map", (poles,), "Closed-loop poles on every model and the unit circle"))
    curves = dict(d.curves)
    templates = d.synthesis.goals.get("templates") or [] if d.synthesis is not None else []
    sub.figures.append(
        Figure(
            "sensitivities",
            (curves, tg.modulus_margin, tg.delay_margin, templates),
            "Sensitivity functions on every model with their templates (ΔM, Δτ"
            + (" and the goals' bands)" if templates else ")"),
        )
    )
    loops = dict(curves)
    if d.synthesis is not None and d.synthesis.worst_scenario_curves is not None:
        loops[f"worst scenario {d.synthesis.worst_scenario['index']}"] = d.synthesis.worst_scenario_curves
    goal = d.synthesis.goals["modulus_margin"] if d.synthesis is not None else tg.modulus_margin
    sub.figures.append(Figure("nyquist", (loops, goal), "Nyquist plot of L with the ΔM circle around −1"))
    return sub


def _certificate(sub: Section, c: dict) -> None:
    """One row per round: the certified bounds over the whole box and the goals they miss (a
    screened round: the plants found below the goals, no bound certified)."""
    rows, status = [], []
    for i, r in enumerate(c["rounds"], 1):
        if r.get("screened"):
            found = "; ".join(f"{m['goal']}: a plant at {fmt(m['attained'], 4)} (goal {fmt(m['required'], 4)})"
                              for m in r["misses"])  # fmt: skip
            rows.append([i, r["critical_added"], "screened", "–", "–", "–", found])
        else:
            misses = "; ".join(f"{m['goal']} {fmt(m['certified'], 4)} against {fmt(m['required'], 4)}"
                               for m in r["misses"])  # fmt: skip
            rows.append([i, r["critical_added"], "yes" if r["stable_over_box"] else "not proved",
                         fmt(r["modulus_margin"], 4), fmt(r["delay_margin"], 4), fmt(r["sup_peak_db"], 4),
                         misses or "none"])  # fmt: skip
        status.append("fail" if r["misses"] else "pass")
    sub.tables.append(
        Table(
            [
                "round",
                "critical plants added",
                "stable over the box",
                "ΔM ≥",
                "Δτ ≥ (s)",
                "max |Sup| ≤ (dB)",
                "goals missed",
            ],  # fmt: skip
            rows,
            status,
            caption="Certificate over the whole uncertainty box (certified bounds, ball arithmetic): " + c["statement"],
        )
    )


def _synthesis(sub: Section, s) -> None:
    """The search, the scores per model and goal, the validation and the scenario bound."""
    value = f"{fmt(s.objective_value, 4)} {s.objective_unit}".strip()
    search = s.search
    sub.text.append(
        f"Synthesised from goals: objective {s.objective.replace('_', ' ')} = {value}; dominant pair natural frequency "
        f"{fmt(s.natural_frequency, 4)} rad/s, damping {fmt(s.damping, 3)}, auxiliary poles at {fmt(s.auxiliary, 3)}, "
        f"Q of FIR length {s.fir_length} (Q = {poly_str(s.Q)}). Search: {search['candidates']} candidates, "
        f"{search['feasible']} feasible, {search['seconds']:.2f} s, on {s.grid_points} frequencies; robust over "
        f"{', '.join(s.robust_over) or 'the design model only'}."
    )
    goals = [g for g in ("modulus_margin", "delay_margin", "sup_max_db") if s.goals.get(g) is not None]
    required = {
        "modulus_margin": f"ΔM ≥ {fmt(s.goals['modulus_margin'], 4)}",
        "delay_margin": f"Δτ ≥ {fmt(s.goals['delay_margin'], 4)} s",
        "sup_max_db": f"|Sup| ≤ {fmt(s.goals.get('sup_max_db'), 4)} dB",
    }
    for g, text in (("settling_time", "settling ≤ {} s"), ("overshoot", "overshoot ≤ {}"), ("rejection_time",
                    "rejection ≤ {} s")):  # fmt: skip
        if s.goals.get(g) is not None:
            goals.append(g)
            required[g] = text.format(fmt(s.goals[g], 4))
    for t in s.goals.get("templates") or []:
        goals.append(t["goal"])
        top = "Nyquist" if t["to"] is None else f"{fmt(t['to'], 4)}"
        required[t["goal"]] = f"|{t['function']}| ≤ {fmt(t['max_db'], 4)} dB on [{fmt(t['from'], 4)}, {top}] rad/s"
    rows, status = [], []
    for model, scores in s.scores.items():
        met = all(goal_met(scores.get(g, 1)) for g in goals)
        rows.append([model] + [fmt(scores.get(g), 4) for g in goals] + ["met" if met else "NOT MET"])
        status.append("pass" if met else "fail")
    sub.tables.append(
        Table(
            ["model"] + [required[g] for g in goals] + ["goals"],
            rows,
            status,
            caption="Goal scores (achieved / required; ≥ 1 met), from each loop's own poles and margins",
        )
    )
    if s.worst_scenario is not None:
        sc = s.scenarios
        params = ", ".join(f"{k} = {v:.5g}" for k, v in s.worst_scenario["parameters"].items())
        sub.text.append(
            f"Scenarios: {sc['count']} plants drawn from the uncertainty section (seed {sc['seed']}), "
            f"{sc['meeting_all_goals']} meeting every goal; the worst is scenario {s.worst_scenario['index']} ({params})."
        )
    b = s.scenario_bound
    if b.get("epsilon") is not None:
        sub.text.append(
            f"Scenario bound (Campi–Garatti): with {b['scenarios']} scenarios, {b['decision_variables']} decision "
            f"variables and β = {fmt(b['beta'], 3)} shared by {b['candidates']} candidates, a new plant violates the "
            f"design's robustness constraints with probability at most ε = {fmt(b['epsilon'], 4)}."
        )
    if s.certificate is not None:
        _certificate(sub, s.certificate)
    v = s.validation
    if v:
        lo, hi = v["p_stable_wilson95"]
        glo, ghi = v["p_all_goals_wilson95"]
        row = [
            v["analysed"],
            f"{fmt(v['p_stable'], 5)} [{fmt(lo, 5)}, {fmt(hi, 5)}]",
            f"{fmt(v['p_all_goals'], 5)} [{fmt(glo, 5)}, {fmt(ghi, 5)}]",
        ]
        w = v.get("worst_sample")
        row.append(f"sample {w['sample']}: score {fmt(w['score'], 4)}, ΔM {fmt(w['modulus_margin'], 4)}" if w else "–")
        sub.tables.append(
            Table(
                ["held-out plants", "P(stable) [95 % Wilson]", "P(all goals) [95 % Wilson]", "worst"],
                [row],
                ["pass" if v["p_all_goals"] == 1 else "fail"],
                caption=f"Validation on held-out plants (seed {v['seed']}, {v['engine']}, {v['seconds']:.1f} s)",
            )
        )
    chosen: dict[str, Any] | None = next(
        (
            p
            for p in search["trade_off"]
            if p["natural_frequency"] == s.natural_frequency
            and p["damping"] == s.damping
            and p["auxiliary"] == s.auxiliary
        ),
        {},
    )
    sub.figures.append(
        Figure(
            "trade_off",
            (search["trade_off"], chosen, s.objective, s.objective_unit),
            "The search: objective against worst-case ΔM of each feasible candidate",
        )
    )
