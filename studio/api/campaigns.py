"""Uncertainty sweeps and batches, on an embedded Dask cluster or an existing one."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from studio.api.problems import as_problem
from studio.problem.schema import Problem


def sweep(
    problem: Problem | str | Path,
    out: str | Path | None = None,
    *,
    samples: int | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    client=None,
    formats=None,
    progress: bool | Callable[[str], None] = False,
    on_generation: Callable[[int, int, float], None] | None = None,
    on_samples: Callable[[int, int, int], None] | None = None,
) -> dict:
    """Solve the nominal problem, then check its fixed designs on every perturbed plant.

    The same engine as ``studio sweep``: an embedded Dask ``LocalCluster`` of ``workers``
    single-threaded processes (default: one per core), or the cluster at ``scheduler``
    (``"tcp://host:8786"``), or a ``distributed.Client`` you pass. A script that starts the
    embedded cluster must guard its entry point (``if __name__ == "__main__":``), as any
    multiprocessing program: the workers import the main module.

    Parameters
    ----------
    problem : Problem, str or Path
        A problem with an ``uncertainty`` section, or its file.
    out : str or Path, optional
        The output folder (default ``reports/<name>``): results.json, the reports and
        ``sweep/``; written whole.
    samples : int, optional
        Overrides ``uncertainty.samples``.
    workers : int, optional
        Worker processes of the embedded cluster (default: one per core).
    scheduler : str, optional
        Address of an existing Dask scheduler; no embedded cluster is started.
    client : distributed.Client, optional
        A client of your own (neither started nor closed here).
    formats : sequence of {'html', 'pdf'}, optional
        Report formats (default: the problem's ``report.formats``).
    progress : bool or callable
        ``True``: a line per stage on stderr; a callable receives each line.
    on_generation : callable, optional
        ``on_generation(generation, generations, best)`` per GA generation of the nominal solve.
    on_samples : callable, optional
        ``on_samples(done, total, failed)`` as chunks of samples finish.

    Returns
    -------
    dict
        The content of ``sweep/sweep.json``; the table is ``sweep/samples.parquet``.

    Raises
    ------
    ProblemError
        No uncertainty section, a bad ``samples``, an unreachable scheduler, a bad folder.

    Examples
    --------
    >>> import studio  # doctest: +SKIP
    >>> summary = studio.sweep("problems/antiroll_bar_uncertain.yaml", "reports/u", samples=200)  # doctest: +SKIP
    >>> summary["designs"]["robust"]["p_stable"]  # doctest: +SKIP
    1.0
    """
    from studio.api.solving import events_of
    from studio.workflows.sweep import run_campaign, with_samples
    from studio.workflows.write import output_folder

    problem, source, text = as_problem(problem, "sweep")
    problem = with_samples(problem, samples, source)
    _, summary = run_campaign(
        problem,
        output_folder(problem, out),
        source=source,
        problem_file=text,
        workers=workers,
        scheduler=scheduler,
        client=client,
        formats=formats,
        events=events_of(progress, on_generation, on_samples=on_samples),
    )
    return summary


def batch(files, *, workers: int | None = None, scheduler: str | None = None, client=None) -> list:
    """Solve many problem files on one Dask engine, each into ``reports/<name>``, as ``studio batch`` does.

    Parameters
    ----------
    files : sequence of str or Path
        Problem files; each is validated first, and a bad one is reported, never sent.
    workers, scheduler, client
        The engine, as for :func:`sweep`.

    Returns
    -------
    list of BatchOutcome
        Per file, in order: ``file``, ``code`` (the exit code), ``verdict`` and ``summary``.

    Examples
    --------
    >>> import studio  # doctest: +SKIP
    >>> [o.verdict for o in studio.batch(["problems/shamash8.yaml", "problems/routh_ks3.yaml"])]  # doctest: +SKIP
    ['ok', 'ok']
    """
    from studio.workflows.batch import run_batch

    return run_batch([Path(f) for f in files], workers=workers, scheduler=scheduler, client=client)
