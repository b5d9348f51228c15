"""RST designs: the margin table design x model, then per design its polynomials, poles and templates."""

from __future__ import annotations

import numpy as np

from studio.report.document import Figure, Section, Table, fmt, poly_str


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
            rows.append([name, model.upper(), fmt(m.stable), f"{m.max_pole_modulus:.4f}", fmt(m.modulus_margin, 4),
                         fmt(m.delay_margin, 4), fmt(m.delay_margin_samples, 3), fmt(m.gain_margin, 4),
                         fmt(m.phase_margin, 4), "pass" if m.meets_targets else "fail"])
            status.append("pass" if m.meets_targets else "fail")
    s.tables.append(Table(["design", "model", "stable", "max |pole|", "ΔM", "Δτ (s)", "Δτ (samples)", "GM", "PM (deg)", "targets"],
                          rows, status, caption=f"Margins, design × model (targets ΔM ≥ {tg.modulus_margin}, Δτ ≥ {tg.delay_margin:g} s)"))
    for name, d in c.designs.items():
        s.subsections.append(_design(name, d, tg))
    return s


def _design(name: str, d, tg) -> Section:
    sub = Section(f"rst-{name}", f"Design '{name}' ({d.kind}, design model {d.design_model})")
    sub.tables.append(Table(["polynomial", "ascending powers of q⁻¹"],
                            [[k, poly_str(getattr(d, k))] for k in ("R", "S", "T", "P", "Am", "Bm", "H_S", "H_R")]))
    if d.bezout_residual is not None and np.isfinite(d.bezout_residual):
        sub.text.append(f"Bezout residual max|A S + q^-d B R − P| = {fmt(d.bezout_residual, 3)}; "
                        f"Sylvester condition number {fmt(d.sylvester_condition_number, 3)}.")
    if d.bezout_against is not None:
        sub.text.append(f"Against the P of design '{d.bezout_against.design}': residual {fmt(d.bezout_against.residual, 4)}.")
    if d.robust is not None:
        r = d.robust
        sub.text.append(f"cvxpy/{r.solver}: {r.status} in {r.seconds:.3f} s on {r.grid_points} frequencies; "
                        f"peak |Sup| {r.sup_peak_db:.2f} dB; Q = {poly_str(r.Q)}.")
    for model, m in d.margins.items():
        if m.note:
            sub.text.append(f"{model.upper()}: {m.note}.")
    poles = {m: np.asarray(v.closed_loop_poles) for m, v in d.margins.items() if m in ("rom", "hom")}
    sub.figures.append(Figure("discrete_pole_map", (poles,), "Closed-loop poles and the unit circle"))
    curves = {m: v for m, v in d.curves.items() if m in ("rom", "hom")}
    sub.figures.append(Figure("sensitivities", (curves, tg.modulus_margin, tg.delay_margin),
                              "Sensitivity functions with their templates (ΔM and Δτ)"))
    return sub
