"""The report's "Worst case over the uncertainty box" section (``uncertainty.worst_case``)."""

from __future__ import annotations

from studio.report.document import Figure, Section, Table, fmt


def worst_case_section(results) -> Section | None:
    """A table per bound kind, one row per design; None where no design has a worst case."""
    designs = {n: d.worst_case for n, d in (results.control.designs.items() if results.control else ())}
    designs = {n: w for n, w in designs.items() if w is not None}
    if not designs:
        return None
    s = Section("worst_case", "Worst case over the uncertainty box")
    s.text.append(
        "Over every plant of the set (not sampled): the certified side of each bound comes from enclosures of the "
        "sampled loop's frequency response (a discrete plant's own) in ball arithmetic (a margin's lower bound, a peak's upper bound); the other "
        "side is attained by the critical plant, whose parameters rebuild it. The delay margin's lower bound is the least "
        "PM/ω over every gain crossover of the box, enclosed the same way."
    )
    covers = next((w.covers for w in designs.values() if w.covers), None)
    if covers:
        s.text.append(f"The set: {covers}.")
    rows, status = [], []
    for name, w in designs.items():
        m, k, sup, tau = w.modulus_margin, w.stability_margin, w.sup_peak_db, w.delay_margin
        critical = m.critical or k.critical
        where = ", ".join(f"{p} = {v:.5g}" for p, v in critical.parameters.items()) if critical else ""
        if critical is not None and critical.frequency is not None:
            where += f" at {critical.frequency:.4g} rad/s"
        rows.append(
            [
                name,
                "yes" if w.stable_over_box else "not proved",
                f"[{fmt(k.lower, 4)}, {fmt(k.upper, 4) if k.upper is not None else '—'}]",
                f"[{fmt(m.lower, 4)}, {fmt(m.upper, 4)}]"
                + (f" ({fmt(100 * m.gap, 2)} %)" if m.gap is not None else ""),
                f"[{fmt(sup.lower, 4)}, {fmt(sup.upper, 4)}]",
                _delay_cell(tau),
                where,
                f"{w.boxes} in {w.seconds:.1f} s" + ("" if w.reached else " (tolerance not reached)"),
            ]
        )
        status.append("pass" if w.stable_over_box else "fail")
    s.tables.append(
        Table(
            [
                "design",
                "stable over the box",
                "stability margin [certified, unstable at]",
                "ΔM [certified, attained] (gap)",
                "max |Sup| dB [attained, certified]",
                "Δτ (s) [certified, attained] (gap)",
                "critical plant (ΔM)",
                "boxes",
            ],
            rows,
            status,
            caption="Per design: bounds over the whole box",
        )
    )
    for name, w in designs.items():
        for note in w.notes:
            s.text.append(f"{name}: {note}")
    for name, w in designs.items():
        s.figures += _figures(name, w)
    return s


def _figures(name: str, w) -> list[Figure]:
    """The critical plant's Nyquist curve beside the nominal's, and the ΔM map."""
    out = []
    m = w.modulus_margin
    if w.nyquist is not None:
        n = w.nyquist
        out.append(
            Figure(
                "critical_nyquist",
                (n.frequency, n.nominal, n.critical, m.lower, m.upper),
                f"{name}: the loop on the nominal and on the critical plant (ΔM's); no plant of the box enters the "
                "certified circle about −1",
            )
        )
    if w.margin_map is not None:
        g = w.margin_map
        others = ", ".join(f"{p} = {v:.5g}" for p, v in g.fixed.items())
        influence = ", ".join(f"{p} {v:.3g}" for p, v in sorted(g.influence.items(), key=lambda kv: -kv[1]))
        out.append(
            Figure(
                "margin_map",
                (g.parameters, g.x, g.y, g.modulus_margin, g.critical, g.nominal, m.lower),
                f"{name}: ΔM sampled over {' and '.join(g.parameters)}"
                + (f" ({others}, the critical plant's)" if others else "")
                + f"; spread of ΔM along each parameter: {influence}"
                + ("; white: within 5 % of the certified bound" if len(g.parameters) == 2 else ""),
            )
        )
    return out


def _delay_cell(tau) -> str:
    if tau.lower is None and tau.upper is None:
        return "∞ (no gain crossover)"
    cell = f"[{fmt(tau.lower, 4) if tau.lower is not None else '—'}, {fmt(tau.upper, 4) if tau.upper is not None else '—'}]"
    return cell + (f" ({fmt(100 * tau.gap, 2)} %)" if tau.gap is not None else "")
