"""The report as a data model, built from the results record one section module at a time.

The template only lays this out; every number comes from the record (re-rendering a saved
results.json gives the same report).
"""

from __future__ import annotations

from studio.report.document import Report
from studio.report.pool import draw_figures
from studio.report.sections.discrete import discrete_section
from studio.report.sections.hom import hom_section
from studio.report.sections.paper import paper_section
from studio.report.sections.provenance import provenance_section
from studio.report.sections.reduction import reduction_section
from studio.report.sections.rst import rst_section
from studio.report.sections.simulations import simulations_section
from studio.report.sections.summary import summary_section, targets
from studio.report.sections.uncertainty import uncertainty_section
from studio.report.sections.worst_case import worst_case_section

SECTIONS = ("summary", "hom", "reduction", "discrete", "rst", "simulations", "paper", "provenance")


def build_report(results, workers: int | None = None, draw: bool = True, sweep=None) -> Report:
    """Build the report model from a results record, drawing its figures on ``workers``
    processes (default: one per core, at most 4); ``draw=False`` leaves them to the caller
    (:class:`studio.report.pool.FigurePool`). ``sweep`` (a :class:`studio.workflows.sweep_folder.SweepData`,
    duck-typed: ``summary`` and ``table``) adds the "Robustness over uncertainty" section."""
    goals = targets(results)
    sections = [
        summary_section(results, goals),
        hom_section(results),
        reduction_section(results),
        discrete_section(results),
        rst_section(results),
        simulations_section(results),
        paper_section(results),
        provenance_section(results),
    ]
    worst = worst_case_section(results)
    if worst is not None:
        sections.insert(-2, worst)
    if sweep is not None:
        designs = results.control.designs if results.control is not None else {}
        cases = {n: d.worst_case for n, d in designs.items() if d.worst_case is not None}
        sections.insert(-1, uncertainty_section(sweep, cases))
    if draw:
        draw_figures(sections, workers)
    return Report(name=results.problem.name, description=results.problem.description, sections=sections, targets=goals)
