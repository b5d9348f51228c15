"""Drawing the report's figures on worker processes.

A worker draws a batch of figures of one kind one after another, so that each figure after the
first reuses the emptied figure of the one before (:func:`studio.report.figures.figure`: making
axes and ticks is the larger part of matplotlib's time). Batches go out largest first, so the
last to finish is a small one.
"""

from __future__ import annotations

import concurrent.futures
import gc
import hashlib
import multiprocessing
import os
import pickle
from typing import Any

import matplotlib as mpl

from studio.report import plots
from studio.report.document import Figure
from studio.report.figures import STYLE

BATCH = 8  # figures of a kind drawn by one worker in a row (the rest goes to another)
# relative drawing cost of a figure by kind (about the number of axes); unnamed kinds count 1
COST = {
    "simulation_panel": 6,
    "envelopes": 4,
    "sensitivities": 3,
    "discrete_pole_map": 2,
    "worst_poles": 2,
    "parameter_scatter": 2,
    "bode_overlay": 2,
}


def all_figures(sections):
    """Every figure of the sections, in document order."""
    for s in sections:
        yield from s.figures
        yield from all_figures(s.subsections)


def figure_key(f: Figure) -> bytes:
    """What a figure's SVG is a function of: its plot and the exact bytes of its arguments."""
    return hashlib.sha256(pickle.dumps((f.plot, f.args), protocol=5)).digest()


def draw(plot: str, args: tuple) -> str:
    """The SVG of one figure: ``plots.<plot>(*args)`` in the report's style."""
    with mpl.rc_context(STYLE):
        return getattr(plots, plot)(*args)


def _draw_batch(jobs):
    return [draw(*job) for job in jobs]


def batches(figures: list[Figure], size: int = BATCH) -> list[list[int]]:
    """The figures' indices in batches of one kind (at most ``size`` each), costliest first."""
    kinds: dict[str, list[int]] = {}
    for i, f in enumerate(figures):
        kinds.setdefault(f.plot, []).append(i)
    out = [idx[k : k + size] for idx in kinds.values() for k in range(0, len(idx), size)]
    return sorted(out, key=lambda b: -COST.get(figures[b[0]].plot, 1) * len(b))


def die_with_parent(parent: int | None = None) -> None:
    """Pool workers end with the process that started them, even on kill -9 (Linux prctl
    PR_SET_PDEATHSIG); elsewhere they end when their task queue closes. ``parent``: the pid
    that forked this process; if it died before the prctl took effect, end now."""
    try:
        import ctypes
        import signal

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if parent is not None and os.getppid() != parent:
        os._exit(0)


class FigurePool:
    """Draws figures on worker processes as soon as it is created; :meth:`completed` and
    :meth:`fill` collect them.

    ``drawn`` maps :func:`figure_key` to SVGs drawn earlier (figures of the stages that finished
    first, drawn while the later ones ran); those figures are taken from it, not drawn again.
    One process (no pool) where there is one core or few figures, and inside a daemon process
    (a Dask or multiprocessing worker), which may not start children.
    """

    def __init__(self, figures: list[Figure], workers: int | None = None, drawn: dict[bytes, str] | None = None):
        self.figures = figures
        self._ready: list[Any] = []
        self._todo: list[Any] = []
        for i, f in enumerate(figures):
            svg = drawn.get(figure_key(f)) if drawn else None
            if svg is not None:
                f.svg = svg
            (self._todo if svg is None else self._ready).append(i)
        todo = self._todo
        workers = min(os.cpu_count() or 1, 4) if workers is None else workers
        nested = multiprocessing.current_process().daemon
        self._pool = None
        if workers > 1 and len(todo) > 4 and not nested:
            context = multiprocessing.get_context("fork") if "fork" in multiprocessing.get_all_start_methods() else None
            self._pool = concurrent.futures.ProcessPoolExecutor(
                workers, mp_context=context, initializer=die_with_parent, initargs=(os.getpid(),)
            )
            sub = [figures[i] for i in todo]
            # the workers are forked at the first submit: with this process's objects frozen, their
            # garbage collections skip the inherited heap (7 % of the drawing time) and leave its pages shared
            gc.freeze()
            try:
                self._futures = [
                    ([todo[k] for k in b], self._pool.submit(_draw_batch, [(sub[k].plot, sub[k].args) for k in b]))
                    for b in batches(sub)
                ]
            finally:
                gc.unfreeze()

    def completed(self):
        """Put each figure's SVG into the model as it is drawn, yielding its index."""
        yield from self._ready
        if self._pool is None:
            for i in self._todo:
                f = self.figures[i]
                f.svg = draw(f.plot, f.args)
                yield i
            return
        indices = {future: b for b, future in self._futures}
        for future in concurrent.futures.as_completed(indices):
            for i, svg in zip(indices[future], future.result()):
                self.figures[i].svg = svg
                yield i

    def fill(self) -> None:
        """Wait for every figure and put its SVG into the model."""
        for _ in self.completed():
            pass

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
