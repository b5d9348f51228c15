"""Drawing the report's figures on worker processes (in document order, as soon as asked)."""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os

from studio.report import plots
from studio.report.document import Figure


def all_figures(sections):
    """Every figure of the sections, in document order."""
    for s in sections:
        yield from s.figures
        yield from all_figures(s.subsections)


def _draw(job):
    plot, args = job
    return getattr(plots, plot)(*args)


def die_with_parent() -> None:
    """Pool workers end with the process that started them, even on kill -9 (Linux prctl
    PR_SET_PDEATHSIG); elsewhere they end when their task queue closes."""
    try:
        import ctypes
        import signal

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


class FigurePool:
    """Draws figures on worker processes, in document order, as soon as it is created, so the
    caller can lay out the PDF while they are drawn (``svg(i)`` waits for figure ``i``).

    One process (no pool) where there is one core or few figures, and inside a daemon process
    (a Dask or multiprocessing worker), which may not start children.
    """

    def __init__(self, figures: list[Figure], workers: int | None = None):
        self.figures = figures
        jobs = [(f.plot, f.args) for f in figures]
        workers = min(os.cpu_count() or 1, 4) if workers is None else workers
        nested = multiprocessing.current_process().daemon
        self._pool = None
        if workers > 1 and len(jobs) > 4 and not nested:
            context = multiprocessing.get_context("fork") if "fork" in multiprocessing.get_all_start_methods() else None
            self._pool = concurrent.futures.ProcessPoolExecutor(workers, mp_context=context, initializer=die_with_parent)
            self._futures = [self._pool.submit(_draw, job) for job in jobs]
        else:
            self._jobs = jobs
            self._done: dict[int, str] = {}

    def svg(self, i: int) -> str:
        if self._pool is not None:
            return self._futures[i].result()
        if i not in self._done:
            self._done[i] = _draw(self._jobs[i])
        return self._done[i]

    def fill(self) -> None:
        """Wait for every figure and put its SVG into the model."""
        for i, f in enumerate(self.figures):
            f.svg = self.svg(i)

    def __enter__(self) -> FigurePool:
        return self

    def __exit__(self, *exc) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)


def draw_figures(sections, workers: int | None = None) -> None:
    """Fill in every figure's SVG; figures are independent, so they are drawn in parallel."""
    figures = list(all_figures(sections))
    with FigurePool(figures, workers) as pool:
        pool.fill()
