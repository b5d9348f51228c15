"""Paper against studio: every printed number beside studio's."""

from __future__ import annotations

from studio.report.document import Section, Table, fmt


def paper_section(results) -> Section:
    s = Section("paper", "Paper against studio")
    rows = results.paper_comparison or ()
    if not rows:
        s.text.append("The problem file carries no printed values.")
        return s
    body, status = [], []
    for r in rows:
        body.append([r["quantity"], fmt(r["paper"]), fmt(r["studio"]), r["unit"],
                     f"{100 * r['relative_difference']:+.2f}%" if r["relative_difference"] is not None else "–", r["finding"]])
        status.append("pass" if r["finding"] in ("consistent", "solved to rounding", "stable") else None)
    s.tables.append(Table(["quantity", "paper", "studio", "unit", "difference", "finding"], body, status))
    return s
