"""Paper against studio: every printed number beside studio's."""

from __future__ import annotations

from studio.report.document import Section, Table, fmt


def paper_section(results) -> Section:
    s = Section("paper", "Paper against studio")
    rows = results.paper_comparison or ()
    if not rows:
        s.text.append("The problem file carries no printed values.")
        return s
    s.text.append(
        "Each row is a claim of the problem file (paper.claims): a printed number, where it is printed, "
        "and the results.json value it is checked against; green within the claim's tolerance, red beyond it."
    )
    body, status = [], []
    for r in rows:
        body.append(
            [
                r["quantity"],
                _shown(r["paper"]),
                _shown(r["studio"]),
                r.get("unit", ""),
                f"{100 * r['relative_difference']:+.2f}%" if r["relative_difference"] is not None else "–",
                r["finding"],
                r.get("source", ""),
            ]
        )
        finding = r["finding"] or ""
        status.append(
            "pass"
            if finding.startswith("consistent")
            else "fail"
            if finding.startswith(("differs", "not in"))
            else None
        )
    s.tables.append(Table(["quantity", "paper", "studio", "unit", "difference", "finding", "printed in"], body, status))
    return s


def _shown(value) -> str:
    if isinstance(value, list):
        return "[" + ", ".join(fmt(float(v), 5) for v in value) + "]"
    return fmt(value)
