"""Discrete models: the ZOH coefficients, and the paper's section 4.1 beside them."""

from __future__ import annotations

from studio.report.document import Section, Table, fmt


def discrete_section(results) -> Section:
    s = Section("discrete", "Discrete models")
    d = results.discrete
    if d is None:
        s.text.append("No control section: no discretisation.")
        return s
    how = (
        f"The plant was given in discrete time at Ts = {d.sampling_time:g} s: used as it is (no ZOH)"
        if d.given
        else f"ZOH at Ts = {d.sampling_time:g} s"
    )
    s.text.append(f"{how}; coefficients in descending powers of z (= ascending powers of q⁻¹).")
    for key, label in (("hom", "HOM"), ("rom", "ROM")):
        m = getattr(d, key)
        if m is None:
            continue
        caption = ("" if d.given else "ZOH ") + label + (f" ({m.model})" if m.model is not None else "")
        if m.num is None:
            s.text.append(
                f"{caption}: {len(m.poles)} poles, {len(m.zeros) if m.zeros is not None else 0} zeros, gain "
                f"{fmt(m.gain, 6)}; no coefficient list (it would be off by "
                + (f"{m.coefficient_error:.2g}" if m.coefficient_error is not None else "more than it holds")
                + " of the peak on the unit circle): margins and closed loops come from the sampled state space."
            )
            continue
        rows = [[i, fmt(n, 6), fmt(dd, 6)] for i, (n, dd) in enumerate(zip(m.num, m.den))]
        s.tables.append(Table(["power of q⁻¹", "numerator", "denominator"], rows, caption=caption))
        if m.paper:
            for part in ("num", "den"):
                c = m.paper[part]
                rows = [
                    [fmt(p, 5), fmt(v, 6), f"{100 * r:+.2f}%" if r is not None else "–"]
                    for p, v, r in zip(c["printed"], c["studio"], c["relative_difference"])
                ]
                s.tables.append(
                    Table(
                        ["printed", "studio", "difference"],
                        rows,
                        caption=f"{label} {part}: paper section 4.1 against studio",
                    )
                )
    return s
