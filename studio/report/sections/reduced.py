"""A reduced design's part of its RST subsection: the search, the baselines, the orders tried."""

from __future__ import annotations

from studio.model.rules import meets
from studio.report.document import Figure, Section, Table, fmt

LABELS = {
    "truncation": "truncation of R', S'",
    "balanced_truncation": "balanced truncation of K' (AB09MD)",
    "weighted_balanced_truncation": "frequency-weighted BT, closed-loop weights (Enns)",
}


def reduction_part(sub: Section, d, full) -> None:
    """Text, the baselines table, the orders table and the three figures of a reduced design."""
    r = d.reduction
    keep = r.keep
    models = list(r.full_margins)
    sub.text.append(
        f"Reduced from '{r.from_design}' (degree {r.full_order}) to degree {r.order} by the GA then IPOPT on "
        f"{r.criterion.replace('_', ' ')} ({r.norm.upper()} of the difference of the closed loops' "
        f"{'Sup' if r.criterion == 'input_matching' else 'Syp'} on the {r.model.upper()}, relative to the full "
        f"loop's): {fmt(r.criterion_value, 4)}; the controller came from {r.source.replace('_', ' ')}. Keep "
        f"ΔM ≥ {fmt(keep['modulus_margin'], 4)} and Δτ ≥ {fmt(keep['delay_margin'], 4)} s on {', '.join(models)}"
        + _time_keep(keep, r.integral_gain)
        + (": met." if r.meets_keep else ": NOT MET.")
    )
    for note in r.notes:
        sub.text.append(note)
    header = ["controller", "criterion (relative)", "keep"] + [
        f"ΔM / Δτ (s) / rejection (s), {m.upper()}" for m in models
    ]
    rows, status = [], []

    def row(label, value, meets, margins):
        rows.append([label, fmt(value, 4), "met" if meets else "NOT MET"] + [_cell(margins.get(m)) for m in models])
        status.append("pass" if meets else "fail")

    row(f"full ('{r.from_design}', degree {r.full_order})", 0.0, all(_meets(m, keep) for m in r.full_margins.values()),
        r.full_margins)  # fmt: skip
    row(f"studio: GA + IPOPT (degree {r.order})", r.criterion_value, r.meets_keep, r.margins)
    for name, b in r.baselines.items():
        if b["available"]:
            row(LABELS.get(name, name), b["criterion_value"], b["meets_keep"], b["margins"])
        else:
            rows.append([LABELS.get(name, name), "–", "not available"] + ["–"] * len(models))
            status.append("fail")
    sub.tables.append(
        Table(header, rows, status, caption=f"Degree {r.order}: the reduced controller and the baselines")
    )
    orows, ostatus = [], []
    for o in r.orders:
        orows.append([o["order"], fmt(o["criterion_value"], 4), "yes" if o["hom_stable"] else "no" if o["hom_stable"]
                      is False else "–", "met" if o["meets_keep"] else "NOT MET"] + [_cell(o["margins"].get(m))
                                                                                  for m in models])  # fmt: skip
        ostatus.append("pass" if o["meets_keep"] else "fail")
    sub.tables.append(
        Table(
            ["order", "criterion", "HOM stable", "keep"]
            + [f"ΔM / Δτ (s) / rejection (s), {m.upper()}" for m in models],
            orows,
            ostatus,
            caption=(
                "Every order tried, from the full degree down; rejection: the unit output-disturbance step's "
                "settling to its final value (±2 %)"
            ),
        )  # fmt: skip
    )
    shown = [m for m in (r.model, "hom") if m in d.curves]
    loops = ({m: full.curves[m] for m in shown if m in full.curves}, {m: d.curves[m] for m in shown})
    sub.figures.append(
        Figure(
            "reduced_sensitivities",
            (*loops, keep["modulus_margin"]),
            f"The full ('{r.from_design}', dashed) and the reduced (solid) loops' |Syp| and |Sup|",
        )
    )
    sub.figures.append(
        Figure(
            "controller_orders",
            (r.orders, r.order, keep["modulus_margin"], r.criterion),
            "ΔM on each model and the criterion against the controller's order",
        )
    )
    sub.figures.append(
        Figure(
            "reduced_nyquist",
            (*loops, keep["modulus_margin"]),
            f"Nyquist curves of the full ('{r.from_design}', dashed) and the reduced (solid) loops, the ΔM circle",
        )
    )


def _meets(m: dict, keep: dict) -> bool:
    return (
        bool(m["stable"])
        and meets(m["modulus_margin"], keep["modulus_margin"])
        and meets(m["delay_margin"], keep["delay_margin"])
    )


def _time_keep(keep: dict, gain: float | None) -> str:
    """The time-domain part of ``keep``, as the text says it."""
    limits = {m: t for m, t in (keep.get("rejection_time") or {}).items() if t is not None}
    said = ""
    if limits:
        said += ", the disturbance rejection within " + ", ".join(
            f"{fmt(t, 3)} s on {m.upper()}" for m, t in limits.items()
        )
    if keep.get("integral_gain") is not None:
        said += (f", the integral gain within {keep['integral_tolerance']:.0%} of {fmt(keep['integral_gain'], 4)}"
                 f" (reduced: {fmt(gain, 4)})")  # fmt: skip
    return said


def _cell(m: dict | None) -> str:
    if m is None:
        return "–"
    if not m["stable"]:
        return "unstable"
    said = f"{fmt(m['modulus_margin'], 4)} / {fmt(m['delay_margin'], 4)}"
    if "rejection_time" in m:
        said += " / " + ("not settled" if m["rejection_time"] is None else fmt(m["rejection_time"], 3))
    return said
