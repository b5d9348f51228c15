"""Provenance: versions, seeds, solver statuses, wall times and the problem file."""

from __future__ import annotations

from studio.model.check import counts
from studio.report.document import Section, Table, fmt

PROBLEM_FILE = "__problem_file__"  # where the template puts the problem file's text


def provenance_section(results) -> Section:
    s = Section("provenance", "Provenance")
    p = results.provenance
    rows = [["studio", p["studio_version"]], ["python", p["python"]]] + [
        [k, v or "–"] for k, v in p["dependencies"].items()
    ]
    s.tables.append(Table(["package", "version"], rows, caption="Versions"))
    red = results.reduction
    srows = []
    if red is not None:
        srows.append(["GA seed", results.problem.reduction.ga.seed])
        srows.append(["GA stop", red.ga.stop_reason])
        if red.hybrid is not None:
            srows.append(["IPOPT status", red.hybrid.ipopt.status])
    for name, d in (results.control.designs if results.control is not None else {}).items():
        if d.robust is not None:
            srows.append([f"cvxpy ({name})", f"{d.robust.solver}: {d.robust.status}"])
    srows += [[f"wall time: {k}", f"{v:.3f} s"] for k, v in p["seconds"].items()]
    s.tables.append(Table(["item", "value"], srows, caption="Seeds, solver statuses, wall times"))
    s.tables.append(checks_by_stage(results.checks))
    s.text.append(PROBLEM_FILE)
    return s


STAGES = ("plant", "reduction", "discretise", "control")


def checks_by_stage(checks) -> Table:
    """Every self-check, grouped by stage in pipeline order (the stage named on its group's first row)."""
    order = {stage: i for i, stage in enumerate(STAGES)}
    ranked = sorted(checks, key=lambda c: (order.get(c.stage, len(STAGES)), c.stage or ""))
    rows, status, last = [], [], None
    verdict = {True: "pass", False: "fail", None: "–"}
    for c in ranked:
        rows.append(
            [
                c.stage if c.stage != last else "",
                c.model or "",
                c.name,
                verdict[c.passed],
                fmt(c.value, 4) if isinstance(c.value, float) else fmt(c.value),
                c.detail,
            ]
        )
        status.append(verdict[c.passed] if c.passed is not None else None)
        last = c.stage
    n = counts(checks)
    caption = f"Every self-check, by stage: {n['passed']} passed, {n['failed']} failed, {n['skipped']} not applicable"
    return Table(["stage", "model", "check", "result", "value", "detail"], rows, status, caption=caption)
