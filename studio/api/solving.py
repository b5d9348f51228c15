"""Solving a problem, writing its folder and re-rendering a saved one."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

from studio.api.problems import as_problem
from studio.errors import ProblemError
from studio.infra.engine import LOCAL
from studio.infra.events import Events
from studio.model.check import counts
from studio.model.codec import CONTEXT
from studio.problem.schema import REPORT_FORMATS, Problem
from studio.results import ResultsRecord


@dataclass(frozen=True)
class Results(ResultsRecord):
    """Everything a solve computed. ``to_dict()`` is exactly results.json.

    Attributes
    ----------
    problem : Problem
    hom : control.TransferFunction
        The continuous high-order model (``analysis`` holds its poles, modes, HSV, ...).
    reduction : Reduction or None
    designs : mapping of name to Design
    folder : Path or None
        Where the results were written, if they were.

    Examples
    --------
    >>> import studio
    >>> res = studio.solve(studio.parse_problem({"name": "r", "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}}}))
    >>> res.hom.dt, res.reduction is None, res.to_dict()["hom"]["order"]
    (0, True, 1)
    """

    folder: Path | None = field(default=None, metadata=CONTEXT)

    @classmethod
    def of(cls, record: ResultsRecord, folder: Path | None = None) -> Results:
        """The API's view of a results record (the same fields, no copy)."""
        values = {f.name: getattr(record, f.name) for f in fields(ResultsRecord)}
        return cls(**values, folder=folder)

    def write(self, out_dir: str | Path | None = None, formats=None) -> Path:
        """Write results.json and the report into ``out_dir`` as one atomic swap, as the CLI does.

        Parameters
        ----------
        out_dir : str or Path, optional
            Default ``reports/<name>``.
        formats : sequence of {'html', 'pdf'}, optional
            Default: the problem's ``report.formats`` (html and pdf unless it says otherwise).

        Returns
        -------
        Path
            The folder written.

        Raises
        ------
        ProblemError
            If ``out_dir`` is a file, lies under one, cannot be created, or holds files studio
            did not write, or a format is unknown.
        """
        from studio.infra.output import OutputFolder
        from studio.workflows.write import output_folder as default_folder
        from studio.workflows.write import write_folder

        formats = self.formats if formats is None else tuple(formats)
        bad = [f for f in formats if f not in REPORT_FORMATS]
        if bad:
            raise ProblemError(f"report.formats: must be 'html' or 'pdf' (got {bad[0]!r})", key="report.formats")
        out = default_folder(self.problem, out_dir)
        write_folder(self, OutputFolder(out), formats)
        return out

    def _repr_html_(self) -> str:
        """The report's summary: headline numbers, targets and failed checks (no figures)."""
        from studio.report.summary import summary_html

        return summary_html(self)

    def __repr__(self) -> str:
        red = self.reduction
        tail = f", {red.criterion} error {red.error:.6g}" if red is not None and red.error is not None else ""
        designs = list(self.control.designs) if self.control is not None else []
        passed, failed, _ = counts(self.checks).values()
        return (
            f"<studio.Results {self.problem.name!r}: HOM order {self.analysis.order}{tail}, designs {designs}, "
            f"checks {passed} passed, {failed} failed>"
        )


def output_folder(problem: Problem, out: str | Path | None = None) -> Path:
    """The folder a solve of ``problem`` writes: ``out``, or ``reports/<name>`` by default.

    Parameters
    ----------
    problem : Problem
    out : str or Path, optional
        An explicit folder.

    Returns
    -------
    Path

    Examples
    --------
    >>> import studio
    >>> str(studio.output_folder(studio.load_problem("problems/antiroll_bar.yaml")))
    'reports/antiroll_bar'
    """
    from studio.workflows.write import output_folder as folder

    return folder(problem, out)


def printer(progress) -> Callable[[str], None] | None:
    """The ``progress`` argument of the API as a line callback: True prints to stderr."""
    if progress is True:
        return lambda line: print(f"  {line}", file=sys.stderr, flush=True)
    return progress if callable(progress) else None


def events_of(progress=False, on_generation=None, on_report=None, on_samples=None) -> Events:
    """The API's keyword callbacks as the one :class:`~studio.infra.events.Events` the layers take."""
    return Events(progress=printer(progress), generation=on_generation, report=on_report, samples=on_samples)


def solve(
    problem: Problem | str | Path,
    *,
    write: bool = False,
    out: str | Path | None = None,
    progress: bool | Callable[[str], None] = False,
    on_generation: Callable[[int, int, float], None] | None = None,
    on_report: Callable[[tuple[str, ...]], None] | None = None,
    workers: int | None = 1,
    scheduler: str | None = None,
) -> Results:
    """Run every stage a problem asks for, and write its folder if asked.

    Parameters
    ----------
    problem : Problem, str or Path
        A validated problem, or the path of a problem file (its text goes into the provenance).
    write : bool
        Write results.json and the report formats the problem asks for, as ``studio solve``
        does, into ``out`` (default ``reports/<name>``). The folder is checked before any work
        and changes as a whole.
    out : str or Path, optional
        The output folder; giving it implies ``write``.
    progress : bool or callable
        ``True``: a line per stage on stderr; a callable receives each stage's line.
    on_generation : callable, optional
        ``on_generation(generation, generations, best)`` once per GA generation.
    on_report : callable, optional
        ``on_report(formats)`` when the report starts rendering.
    workers : int or None
        Where a ``synthesis`` design runs its candidates and its held-out validation: 1 (the
        default) in this process; more, or None (one per core), on an embedded Dask
        ``LocalCluster`` of that many worker processes. Problems without a synthesis ignore it.
    scheduler : str, optional
        The address of a running Dask scheduler to use instead of an embedded cluster.

    Returns
    -------
    Results

    Raises
    ------
    ProblemError
        Bad input (the same one-line message as the CLI).
    NumericalError
        A computation that could not be carried out soundly.

    Examples
    --------
    >>> import studio
    >>> p = studio.parse_problem({"name": "tiny", "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 3.0, 2.0]}}})
    >>> round(studio.solve(p).to_dict()["hom"]["dc_gain"], 12)
    0.5
    """
    from studio.workflows.solve import solve as run

    problem, source, text = as_problem(problem, "solve")
    events = events_of(progress, on_generation, on_report)
    if not (write or out is not None):
        with _engine(problem, workers, scheduler) as engine:
            return Results.of(run(problem, source, events, text, engine))
    from studio.infra.output import OutputFolder
    from studio.results.record import report_formats
    from studio.workflows.write import output_folder as default_folder
    from studio.workflows.write import write_folder

    folder_path = default_folder(problem, out)
    folder = OutputFolder(folder_path)  # checked (and staged) before the solve starts
    formats = report_formats(problem)
    try:
        # the report process loads the report stack on the idle core while the pipeline runs
        with _renderer(formats) as renderer, _engine(problem, workers, scheduler) as engine:
            if renderer is not None:
                events = replace(events, partial=renderer.preview)
            record = run(problem, source, events, text, engine)
            record = write_folder(record, folder, formats, renderer=renderer, events=events)
    except BaseException:
        folder.abort()
        raise
    return Results.of(record, folder_path)


def _engine(problem: Problem, workers: int | None, scheduler: str | None):
    """The engine a solve runs on: a Dask cluster only for a synthesis or worst cases to spread
    (and more than one worker asked), else this process."""
    from studio.problem.schema import SynthesisDesign

    designs = problem.control.designs.values() if problem.control is not None else ()
    worst_cases = problem.uncertainty is not None and problem.uncertainty.worst_case is not None
    if not worst_cases and not any(isinstance(d, SynthesisDesign) for d in designs):
        return contextlib.nullcontext(LOCAL)
    from studio.uncertainty.engine import engine

    return engine(workers, scheduler)


def _renderer(formats):
    if not formats:
        return contextlib.nullcontext()
    from studio.report.renderer import ReportRenderer

    return ReportRenderer()


def render_report(path: str | Path) -> Path:
    """Re-render report.html / report.pdf from a saved results folder (or its results.json).

    The results are read and validated first; a sweep saved beside them is kept and its
    section rendered again. The folder changes as a whole.

    Parameters
    ----------
    path : str or Path
        A folder holding results.json, or the results.json file.

    Returns
    -------
    Path
        The folder re-rendered.

    Raises
    ------
    ProblemError
        An unreadable or invalid results.json (naming the first bad key).

    Examples
    --------
    >>> import studio  # doctest: +SKIP
    >>> studio.render_report("reports/antiroll_bar")  # doctest: +SKIP
    PosixPath('reports/antiroll_bar')
    """
    from studio.workflows.render import render_folder

    return render_folder(Path(path))
