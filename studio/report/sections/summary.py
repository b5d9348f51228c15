"""Summary: the headline numbers, the targets (pass/fail) and the failed self-checks."""

from __future__ import annotations

import html

from studio.model.check import counts
from studio.report import plots
from studio.report.document import Figure, Rich, Section, Table, fmt, sigma


def targets(results) -> list[tuple[str, bool, str]]:
    """(target, met, detail) for the reduction and every design on the ROM and the HOM."""
    out = []
    red = results.reduction
    if red is not None and red.hybrid is not None:
        hy = red.hybrid.error
        out.append(("hybrid no worse than GA alone", hy <= red.ga.error, f"{fmt(hy)} vs {fmt(red.ga.error)}"))
        bt = red.baselines["balanced_truncation"].error
        out.append(("hybrid better than balanced truncation", hy < bt, f"{fmt(hy)} vs {fmt(bt)}"))
        for name, b in red.baselines.items():
            if name != "balanced_truncation" and b.error is not None:
                out.append(
                    (f"hybrid better than {plots.label(name, plots.labels_of(results.problem))}", hy < b.error,
                     f"{fmt(hy)} vs {fmt(b.error)}")
                )  # fmt: skip
    ctl = results.control
    if ctl is not None:
        tg = ctl.targets
        for name, d in ctl.designs.items():
            for model in ("rom", "hom"):
                m = d.margins.get(model)
                if m is None:
                    continue
                detail = (
                    f"max |pole| {m.max_pole_modulus:.4f}, ΔM {fmt(m.modulus_margin, 3)}, Δτ {fmt(m.delay_margin, 3)} s"
                )
                out.append(
                    (
                        f"{name} on the {model.upper()}: stable, ΔM ≥ {tg.modulus_margin}, Δτ ≥ {tg.delay_margin:g} s",
                        bool(m.meets_targets),
                        detail,
                    )
                )
    return out


def summary_section(results, goals) -> Section:
    hom = results.analysis
    s = Section("summary", "Summary")
    s.text.append(
        f"Plant of order {hom.order}, DC gain {fmt(hom.dc_gain)}, "
        f"{'stable' if hom.stable else 'UNSTABLE'}; {hom.minimality.verdict}"
    )
    rows: list[list] = []
    red = results.reduction
    if red is not None:
        rows.append(
            [f"{red.criterion.upper()} error, hybrid ROM (order {red.order})", fmt((red.hybrid or red.ga).error)]
        )
        rows.append(["… GA alone", fmt(red.ga.error)])
        for name, b in red.baselines.items():
            rows.append([f"… {plots.label(name, plots.labels_of(results.problem))}", fmt(b.error)])
        if red.lower_bound is not None:
            rows.append(
                [
                    Rich(("Hankel lower bound ", sigma("r+1"), " (gap of the hybrid)")),
                    f"{fmt(red.lower_bound)} ({100 * red.gap:.1f}%)",
                ]
            )
    if results.control is not None:
        for name, d in results.control.designs.items():
            hm = d.margins.get("hom")
            if hm:
                rows.append(
                    [
                        f"design '{name}' on the HOM",
                        "stable" if hm.stable else f"UNSTABLE (max |pole| {hm.max_pole_modulus:.4f})",
                    ]
                )
    s.tables.append(Table(["headline", "value"], rows, caption=f"Problem '{results.problem.name}'"))
    if red is not None:
        from studio.report.responses import tf_of
        from studio.report.sections.reduction import response_times

        rom = red.chosen
        s.figures.append(
            Figure(
                "time_overlay",
                ({"hom": tf_of(results.analysis), red.rom_name: tf_of(rom)}, response_times(results), "step", 2.0),
                "Headline: step responses of the HOM and the ROM the designs use",
            )
        )
    s.tables.append(
        Table(
            ["target", "result", "detail"],
            [[t, "pass" if ok else "fail", d] for t, ok, d in goals],
            status=["pass" if ok else "fail" for _, ok, _ in goals],
            caption="Targets",
        )
    )
    checks = results.checks
    failed = [c for c in checks if c.failed]
    rows = [[c.stage or "", c.model or "", c.name, "FAIL", c.detail] for c in failed]
    s.tables.append(
        Table(
            ["stage", "model", "check", "result", "detail"],
            rows
            or [
                [
                    "all",
                    "",
                    f"{counts(checks)['passed']} checks",
                    "pass",
                    "every number's second method or inequality holds",
                ]
            ],
            status=["fail"] * len(rows) if rows else ["pass"],
            caption=f"Self-checks: {len(failed)} failed of {len(checks)} (failed ones listed; a failed check marks a number not to trust)",
        )
    )
    return s


def summary_html(results) -> str:
    """The summary section alone as small, self-contained HTML (no figures): for notebooks."""
    s = summary_section(results, targets(results))
    esc = lambda v: html.escape(str(v), quote=True)  # noqa: E731
    colour = {"pass": "#1b7f3b", "fail": "#b00020"}
    parts = [f"<div class='studio-summary'><h3>studio: {esc(results.problem.name)}</h3>"]
    if results.problem.description:
        parts.append(f"<p><em>{esc(results.problem.description)}</em></p>")
    parts += [f"<p>{esc(t)}</p>" for t in s.text]
    for table in s.tables:
        parts.append(
            f"<table><caption>{esc(table.caption)}</caption><tr>"
            + "".join(f"<th>{esc(h)}</th>" for h in table.header)
            + "</tr>"
        )
        for i, row in enumerate(table.rows):
            status = table.status[i] if i < len(table.status) else None
            style = f" style='color:{colour[status]}'" if status in colour else ""
            parts.append(f"<tr{style}>" + "".join(f"<td>{esc(c)}</td>" for c in row) + "</tr>")
        parts.append("</table>")
    parts.append("</div>")
    return "".join(parts)
