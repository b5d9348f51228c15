"""The command line: parse, load, call the public API, print. Nothing else lives here.

It imports nothing of studio but the public namespace (``import studio``); library messages
name problem keys and API arguments, and this module names its own flags instead.
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import time
import traceback
from pathlib import Path
from typing import Any

import studio

# the stages (numpy, scipy, casadi, cvxpy, matplotlib, Typst) load when a command runs,
# so that ``studio --help`` answers at once
FLAGS = {"uncertainty.samples": "--samples", "out": "--out", "scheduler": "--scheduler"}


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``studio``; returns the exit code."""
    parser = _parser()
    args = parser.parse_args(argv)
    from rich.console import Console

    console = Console(stderr=True, highlight=False)
    try:
        return args.run(args, console)
    except BaseException as exc:  # the top-level guard: one line, never a traceback unless asked
        if isinstance(exc, SystemExit):
            raise
        code, verdict = studio.exit_status(exc)
        if verdict == "interrupted":
            console.print("[bold red]interrupted[/]")
        elif verdict in ("bad input", "numerical failure"):
            label = "error" if verdict == "bad input" else "numerical failure"
            console.print(f"[bold red]{label}:[/] {_escape(_flagged(exc))}", soft_wrap=True)
        else:
            if args.debug:
                traceback.print_exc()
            message = " ".join(str(exc).split())[:300]
            kind = "out of memory" if isinstance(exc, MemoryError) else f"{exc.__class__.__name__}: {message}"
            console.print(
                f"[bold red]internal error:[/] {_escape(kind)}; rerun with --debug for the traceback", soft_wrap=True
            )
        return code


def run() -> int:
    """The ``studio`` executable (and ``python -m studio``): :func:`main`, then no garbage
    collection while the interpreter shuts down: every output is written and closed by then, and
    collecting the objects of numpy, scipy and matplotlib only to exit is a noticeable wait.

    BLAS runs on one thread unless ``OPENBLAS_NUM_THREADS`` says otherwise (set before numpy
    loads): studio's matrices are small (a Schur form of order 1000 takes the same time on one
    thread as on two), and OpenBLAS's idle threads spin on the cores that the report process,
    the figure workers and the Dask workers need."""
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    code = main()
    gc.freeze()
    return code


def _flagged(exc: BaseException) -> str:
    """The message, with the key of a value that came from a flag named as that flag."""
    text = str(exc)
    key = getattr(exc, "key", None)
    if key in FLAGS:
        text = text.replace(f"{key}:", f"{FLAGS[key]}:", 1).replace(f"{key} ", f"{FLAGS[key]} ", 1)
    return text


def _escape(value) -> str:
    return str(value).replace("[", "\\[")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="studio", description="Model reduction and digital RST control studio.")
    parser.add_argument("--version", action="version", version=f"studio {studio.__version__}")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an internal error")
    commands = parser.add_subparsers(required=True, metavar="COMMAND")

    solve_cmd = commands.add_parser("solve", help="solve a problem file and write its report folder")
    solve_cmd.add_argument("file", type=Path, help="YAML problem file")
    solve_cmd.add_argument("--out", type=Path, default=None, help="output folder (default: reports/<name>/)")
    _engine_options(solve_cmd, "(a synthesis's search and validation) ")
    solve_cmd.set_defaults(run=_solve)

    report_cmd = commands.add_parser(
        "report", help="re-render report.html/report.pdf from a results folder or results.json"
    )
    report_cmd.add_argument("path", type=Path, help="folder holding results.json, or the results.json file")
    report_cmd.set_defaults(run=_report)

    check_cmd = commands.add_parser("check", help="validate a problem file without solving it")
    check_cmd.add_argument("file", type=Path, help="YAML problem file")
    check_cmd.set_defaults(run=_check)

    sweep_cmd = commands.add_parser(
        "sweep", help="solve, then analyse every design over the problem's uncertainty (Dask)"
    )
    sweep_cmd.add_argument("file", type=Path, help="YAML problem file with an uncertainty section")
    sweep_cmd.add_argument(
        "--samples", type=int, default=None, help="number of samples (overrides uncertainty.samples)"
    )
    sweep_cmd.add_argument("--out", type=Path, default=None, help="output folder (default: reports/<name>/)")
    _engine_options(sweep_cmd)
    sweep_cmd.set_defaults(run=_sweep)

    batch_cmd = commands.add_parser(
        "batch", help="solve many problem files on one Dask engine, each into reports/<name>/"
    )
    batch_cmd.add_argument("files", type=Path, nargs="+", help="YAML problem files")
    _engine_options(batch_cmd)
    batch_cmd.set_defaults(run=_batch)
    for sub in (solve_cmd, report_cmd, check_cmd, sweep_cmd, batch_cmd):
        sub.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS)
    return parser


def _engine_options(cmd, what: str = "") -> None:
    cmd.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        help=f"worker processes of the embedded cluster {what}(default: cores)",
    )
    cmd.add_argument(
        "--scheduler", default=None, metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://host:8786"
    )


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number (got {text!r})") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1 (got {value})")
    return value


def _solve(args, console) -> int:
    say = _say(console)
    with _Bar("GA", "best {task.fields[best]}", best="-") as bar:
        results = studio.solve(
            args.file,
            out=args.out if args.out is not None else None,
            write=True,
            progress=say,
            on_generation=bar.generation,
            on_report=lambda formats: say(f"rendering the report ({', '.join(formats)})"),
            workers=args.workers,
            scheduler=args.scheduler,
        )
    for name, d in (results.designs or {}).items():
        if d.synthesis is not None:
            console.print(f"  {_escape(name)}: {_synthesis_line(d.synthesis)}", soft_wrap=True)
    for name in (
        ["results.json"] + [f"report.{f}" for f in results.formats] + (["curves.parquet"] if results.formats else [])
    ):
        console.print(f"[green]wrote[/] {_escape(results.folder / name)}", soft_wrap=True)
    return 0


def _synthesis_line(s) -> str:
    value = f"{s.objective_value:.4g} {s.objective_unit}".strip() if s.objective_value is not None else "–"
    worst = min((v for sc in s.scores.values() for v in sc.values()), default=None)
    line = (
        f"synthesised: natural frequency {s.natural_frequency:.4g} rad/s, damping {s.damping:g}, FIR {s.fir_length}; "
        f"{s.objective.replace('_', ' ')} {value}; lowest goal score {worst:.3f}"
        if worst is not None
        else ""
    )
    v = s.validation
    if v and v.get("p_all_goals") is not None:
        lo, hi = v["p_all_goals_wilson95"]
        line += f"; P(all goals) {v['p_all_goals']:.4f} [{lo:.4f}, {hi:.4f}] on {v['analysed']} held-out plants"
    return line


def _sweep(args, console) -> int:
    say = _say(console)
    problem = studio.load_problem(args.file)
    out = studio.output_folder(problem, args.out)
    with (
        _Bar("GA", "best {task.fields[best]}", best="-") as ga,
        _Bar("sweep", "failed {task.fields[failed]}", failed=0) as bar,
    ):
        summary = studio.sweep(
            args.file,
            out,
            samples=args.samples,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=say,
            on_generation=ga.generation,
            on_samples=bar.samples,
        )
    for name, d in summary["designs"].items():
        lo, hi = d["p_stable_wilson95"]
        q = d["quantiles"]["modulus_margin"]
        dm = f"ΔM q5/q50/q95 {q['q5']:.3f}/{q['q50']:.3f}/{q['q95']:.3f}" if q["q5"] is not None else "ΔM –"
        p = f"{d['p_stable']:.4f} [{lo:.4f}, {hi:.4f}]" if d["p_stable"] is not None else "– (no sample analysed)"
        console.print(f"  {_escape(name)}: P(stable) {p}, {dm}", soft_wrap=True)
    rate = summary.get("samples_per_second")
    console.print(
        f"  {summary['samples']} samples, {summary['failed']} failed" + (f", {rate:.0f} samples/s" if rate else "")
    )
    formats = problem.report_formats
    for name in (
        ["results.json", "sweep/samples.parquet", "sweep/sweep.json"]
        + [f"report.{f}" for f in formats]
        + (["curves.parquet"] if formats else [])
    ):
        console.print(f"[green]wrote[/] {_escape(out / name)}", soft_wrap=True)
    return 0


def _batch(args, console) -> int:
    worst = 0
    for o in studio.batch(args.files, workers=args.workers, scheduler=args.scheduler):
        colour = "green" if o.code == 0 else "red"
        console.print(f"[{colour}]{o.verdict}[/] {_escape(o.file)}: {_escape(o.summary)}", soft_wrap=True)
        worst = max(worst, o.code)
    return worst


def _report(args, console) -> int:
    folder = studio.render_report(args.path)
    problem_formats = [p.name for p in sorted(folder.glob("report.*"))]
    for name in problem_formats:
        console.print(f"[green]wrote[/] {_escape(folder / name)}", soft_wrap=True)
    return 0


def _check(args, console) -> int:
    problem = studio.check(args.file)
    console.print(f"[green]ok[/] {_escape(args.file)}: problem {_escape(repr(problem.name))}", soft_wrap=True)
    return 0


def _say(console):
    return lambda msg: console.print(f"  {_escape(msg)}")


class _Bar:
    """A rich progress bar fed by the API's callbacks (GA generations or sweep samples); started
    on the first call, gone when the block ends."""

    def __init__(self, label: str, field: str, **fields):
        self.label, self.field, self.fields = label, field, fields
        self.progress: Any = None  # rich.progress.Progress once started
        self.last = 0.0
        self.t0, self.first = time.perf_counter(), 0

    def _start(self, total: int) -> None:
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        self.progress = Progress(
            TextColumn(f"  {self.label}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn(self.field),
            TextColumn("{task.fields[rate]}"),
            TimeElapsedColumn(),
            console=Console(stderr=True),
            transient=True,
            auto_refresh=False,
        )  # a refresh thread would contend for the GIL
        self.task = self.progress.add_task(self.label, total=total, rate="", **self.fields)
        self.progress.start()

    def generation(self, generation: int, generations: int, best: float) -> None:
        if self.progress is None:
            self._start(generations)
        now = time.perf_counter()
        if now - self.last > 0.05 or generation + 1 == generations:
            self.progress.update(self.task, completed=generation + 1, best=f"{best:.6g}", refresh=True)
            self.last = now

    def samples(self, done: int, total: int, failed: int) -> None:
        if self.progress is None:
            self._start(total)
        if self.first is None:
            self.first = done  # resumed samples do not count towards the rate
        elapsed = time.perf_counter() - self.t0
        rate = f"{(done - self.first) / elapsed:.0f} samples/s" if elapsed > 0 and done > self.first else ""
        self.progress.update(self.task, completed=done, failed=failed, rate=rate, refresh=True)

    def __enter__(self) -> _Bar:
        return self

    def __exit__(self, *exc) -> None:
        if self.progress is not None:
            self.progress.stop()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
