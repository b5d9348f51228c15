"""A report process started before the solve, so the report's imports cost no wall time.

``studio solve`` spends most of its time on one core (the GA, IPOPT, the designs); the
report's stack (matplotlib, Jinja2, Typst and the fonts) takes a second to import and warm
up. :class:`ReportRenderer` forks a process at start-up that loads and warms that stack on the
idle core, then waits for the results and renders them (its own figure workers are forked from
it, with matplotlib already loaded; they never run Typst). A stage that finishes early can send
the record so far (:meth:`ReportRenderer.preview`): the process draws that record's figures
while the later stages run, and the final render takes every figure whose plot and arguments
are unchanged from those. Where ``fork`` is not available, or Typst has already run in this
process, it renders in-process (and previews nothing).
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import threading
import time
from pathlib import Path

from studio.errors import NumericalError, ProblemError
from studio.infra.messages import one_line


class ReportRenderer:
    """``render(results, out, formats)`` as :func:`studio.report.write_report`, in a process
    started when this object is made. Use as a context manager (the process always ends)."""

    def __init__(self):
        self._proc = None
        self._sending = None  # the thread sending a preview, if any
        # a fork copies no threads: a child of a process whose Typst compiler has run (its thread
        # pool) could deadlock in its own compile, so that process renders in-process instead
        typst_loaded = "typst" in sys.modules
        if (
            sys.platform.startswith("linux")
            and "fork" in multiprocessing.get_all_start_methods()
            and not multiprocessing.current_process().daemon
            and not typst_loaded
        ):
            ctx = multiprocessing.get_context("fork")
            self._conn, child = ctx.Pipe()
            self._proc = ctx.Process(
                target=_serve, args=(child, self._conn, os.getpid()), name="studio-report", daemon=False
            )
            self._proc.start()
            child.close()

    def preview(self, results) -> None:
        """Start drawing the figures of ``results``, the record of the stages finished so far;
        returns at once (a large record is sent on a thread while the process may still be
        warming up). A figure the final record draws alike is then not drawn again."""
        if self._proc is None or self._sending is not None:
            return

        def send():
            try:
                self._conn.send(("preview", results))
            except (OSError, BrokenPipeError):
                pass  # the render itself reports a dead process

        self._sending = threading.Thread(target=send, name="studio-report-preview", daemon=True)
        self._sending.start()

    def _sent(self, timeout: float | None = None) -> None:
        """Wait for a preview still being sent (one message at a time on the pipe)."""
        if self._sending is not None:
            self._sending.join(timeout)

    def render(self, results, out: Path, formats, sweep=None) -> dict[str, float]:
        if self._proc is None:
            from studio.report.write import write_report

            return write_report(results, out, formats, sweep=sweep)
        self._sent()
        try:
            self._conn.send(("render", (results, str(out), tuple(formats), sweep)))
            ok, payload = self._conn.recv()
        except (EOFError, OSError, BrokenPipeError) as exc:
            raise NumericalError(f"the report process ended unexpectedly ({exc.__class__.__name__})") from None
        finally:
            self._stop()
        if ok:
            return payload
        kind, message = payload
        if kind == "ProblemError":
            raise ProblemError(message)
        if kind == "NumericalError":
            raise NumericalError(message)
        raise RuntimeError(f"{kind}: {message}")

    def _stop(self) -> None:
        if self._proc is None:
            return
        self._sent(timeout=5)
        if self._sending is not None and self._sending.is_alive():  # a process that stopped reading
            self._proc.kill()
        try:
            self._conn.send(None)
        except (OSError, BrokenPipeError):
            pass
        self._proc.join(timeout=5)
        if self._proc.is_alive():
            self._proc.kill()
            self._proc.join()
        self._conn.close()
        self._proc = None

    def __enter__(self) -> ReportRenderer:
        return self

    def __exit__(self, *exc) -> None:
        self._stop()


def _serve(conn, parent_end, parent: int) -> None:
    from studio.report.pool import die_with_parent

    parent_end.close()  # this process's copy of the other end: recv() sees the parent's end close
    die_with_parent(parent)
    try:
        _warm_up()
    except Exception:  # noqa: BLE001 - warming is an optimisation; a real failure shows when rendering
        pass
    drawn: dict[bytes, str] = {}
    ahead = 0.0  # seconds spent drawing ahead, while the pipeline ran
    while True:
        try:
            message = conn.recv()
        except (EOFError, OSError):
            return
        if message is None:
            return
        kind, payload = message
        if kind == "preview":
            t0 = time.perf_counter()
            try:
                _draw_ahead(payload, drawn, conn)
            except Exception:  # noqa: BLE001 - drawing ahead is an optimisation: the render draws what is missing
                pass
            ahead += time.perf_counter() - t0
            continue
        results, out, formats, sweep = payload
        try:
            from studio.report.write import write_report

            timings = write_report(results, Path(out), formats, sweep=sweep, drawn=drawn)
            if drawn:
                timings["report_figures_ahead"] = ahead
            conn.send((True, timings))
        except BaseException as exc:  # noqa: BLE001 - handed back to the parent, which decides
            conn.send((False, (exc.__class__.__name__, one_line(exc))))
        finally:
            conn.close()
        return


def _draw_ahead(results, drawn: dict[bytes, str], conn) -> None:
    """Draw the figures of a partial record into ``drawn``, until the next message arrives."""
    from studio.report.model import build_report
    from studio.report.pool import all_figures, draw, figure_key

    for f in all_figures(build_report(results, draw=False).sections):
        if conn.poll():  # the final results (or the end): render now with what is drawn
            return
        key = figure_key(f)
        if key not in drawn:
            drawn[key] = draw(f.plot, f.args)


def _warm_up() -> None:
    """Import the report stack, let matplotlib load its fonts and Typst compile once."""
    import matplotlib as mpl

    from studio.report import plots, render, write  # noqa: F401
    from studio.report.document import Report, Section
    from studio.report.figures import STYLE, figure, to_svg
    from studio.report.typeset import render_pdf

    with mpl.rc_context(STYLE):
        fig, ax = figure(2.0, 1.0)
        ax[0, 0].semilogx([1.0, 10.0], [0.0, 1.0], label="x")
        ax[0, 0].legend()
    render_pdf(
        Report(name="warm", description=None, sections=[Section("summary", "Summary")], targets=[]), None, [to_svg(fig)]
    )
