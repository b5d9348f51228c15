"""Provenance: versions, seeds, solver statuses, wall times and the problem file."""

from __future__ import annotations

from studio.report.document import Section, Table

PROBLEM_FILE = "__problem_file__"  # where the template puts the problem file's text


def provenance_section(results) -> Section:
    s = Section("provenance", "Provenance")
    p = results.provenance
    rows = [["studio", p["studio_version"]], ["python", p["python"]]] + [[k, v or "–"] for k, v in p["dependencies"].items()]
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
    s.text.append(PROBLEM_FILE)
    return s
