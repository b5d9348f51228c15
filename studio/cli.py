"""The command line: parse, load, call the library, print. Nothing else lives here."""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
import traceback
from pathlib import Path

from studio import __version__
from studio.errors import NumericalError, ProblemError

# the stages (numpy, scipy, casadi, cvxpy, matplotlib, WeasyPrint) load when a command runs,
# so that ``studio --help`` answers at once
api = None

EXIT_OK, EXIT_NUMERICAL, EXIT_BAD_INPUT = 0, 1, 2
MAX_RESULTS_BYTES = 256 * 1024 * 1024


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``studio``; returns the exit code."""
    parser = _parser()
    args = parser.parse_args(argv)
    from rich.console import Console

    console = Console(stderr=True, highlight=False)
    _load_api()
    import numpy as np

    try:
        return args.run(args, console)
    except ProblemError as exc:
        console.print(f"[bold red]error:[/] {_escape(exc)}", soft_wrap=True)
        return EXIT_BAD_INPUT
    except (NumericalError, np.linalg.LinAlgError, FloatingPointError) as exc:
        console.print(f"[bold red]numerical failure:[/] {_escape(exc)}", soft_wrap=True)
        return EXIT_NUMERICAL
    except KeyboardInterrupt:
        console.print("[bold red]interrupted[/]")
        return 130
    except Exception as exc:  # the top-level guard: one line, never a traceback unless asked
        if args.debug:
            traceback.print_exc()
        message = " ".join(str(exc).split())[:300]
        kind = "out of memory" if isinstance(exc, MemoryError) else f"{exc.__class__.__name__}: {message}"
        console.print(f"[bold red]internal error:[/] {_escape(kind)}; rerun with --debug for the traceback", soft_wrap=True)
        return EXIT_NUMERICAL


def _load_api() -> None:
    global api
    if api is None:
        from studio import api as module

        api = module


def _escape(value) -> str:
    return str(value).replace("[", "\\[")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="studio", description="Model reduction and digital RST control studio.")
    parser.add_argument("--version", action="version", version=f"studio {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an internal error")
    commands = parser.add_subparsers(required=True, metavar="COMMAND")

    solve_cmd = commands.add_parser("solve", help="solve a problem file and write its report folder")
    solve_cmd.add_argument("file", type=Path, help="YAML problem file")
    solve_cmd.add_argument("--out", type=Path, default=None, help="output folder (default: reports/<name>/)")
    solve_cmd.set_defaults(run=_solve)

    report_cmd = commands.add_parser("report", help="re-render report.html/report.pdf from a results folder or results.json")
    report_cmd.add_argument("path", type=Path, help="folder holding results.json, or the results.json file")
    report_cmd.set_defaults(run=_report)

    check_cmd = commands.add_parser("check", help="validate a problem file without solving it")
    check_cmd.add_argument("file", type=Path, help="YAML problem file")
    check_cmd.set_defaults(run=_check)

    sweep_cmd = commands.add_parser("sweep", help="solve, then analyse every design over the problem's uncertainty (Dask)")
    sweep_cmd.add_argument("file", type=Path, help="YAML problem file with an uncertainty section")
    sweep_cmd.add_argument("--samples", type=int, default=None, help="number of samples (overrides uncertainty.samples)")
    sweep_cmd.add_argument("--out", type=Path, default=None, help="output folder (default: reports/<name>/)")
    _engine_options(sweep_cmd)
    sweep_cmd.set_defaults(run=_sweep)

    batch_cmd = commands.add_parser("batch", help="solve many problem files on one Dask engine, each into reports/<name>/")
    batch_cmd.add_argument("files", type=Path, nargs="+", help="YAML problem files")
    _engine_options(batch_cmd)
    batch_cmd.set_defaults(run=_batch)
    for sub in (solve_cmd, report_cmd, check_cmd, sweep_cmd, batch_cmd):
        sub.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS)
    return parser


def _engine_options(cmd) -> None:
    cmd.add_argument("--workers", type=_positive_int, default=None, help="worker processes of the embedded cluster (default: cores)")
    cmd.add_argument("--scheduler", default=None, metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://host:8786")


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number (got {text!r})") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1 (got {value})")
    return value


def _sweep(args, console) -> int:
    from studio.problem.load import read_problem_file
    from studio.uncertainty.campaign import run_campaign, with_samples

    problem, text = read_problem_file(args.file)
    problem = with_samples(problem, args.samples, str(args.file))
    out = args.out if args.out is not None else Path("reports") / problem.name
    formats = problem.report.formats if problem.report is not None else ["html", "pdf"]
    summary = run_campaign(
        problem, out, source=str(args.file), problem_file=text, workers=args.workers, scheduler=args.scheduler,
        formats=formats, say=lambda msg: console.print(f"  {_escape(msg)}"), bar=True,
    )
    for name, d in summary["designs"].items():
        lo, hi = d["p_stable_wilson95"]
        q = d["quantiles"]["modulus_margin"]
        dm = f"ΔM q5/q50/q95 {q['q5']:.3f}/{q['q50']:.3f}/{q['q95']:.3f}" if q["q5"] is not None else "ΔM –"
        p = f"{d['p_stable']:.4f} [{lo:.4f}, {hi:.4f}]" if d["p_stable"] is not None else "– (no sample analysed)"
        console.print(f"  {_escape(name)}: P(stable) {p}, {dm}", soft_wrap=True)
    rate = summary.get("samples_per_second")
    console.print(f"  {summary['samples']} samples, {summary['failed']} failed" + (f", {rate:.0f} samples/s" if rate else ""))
    for name in ["results.json", "sweep/samples.parquet", "sweep/sweep.json"] + [f"report.{f}" for f in formats]:
        console.print(f"[green]wrote[/] {_escape(out / name)}", soft_wrap=True)
    return EXIT_OK


def _batch(args, console) -> int:
    from studio.batch import run_batch

    outcomes = run_batch(args.files, workers=args.workers, scheduler=args.scheduler)
    worst = EXIT_OK
    for o in outcomes:
        colour = "green" if o.code == EXIT_OK else "red"
        console.print(f"[{colour}]{o.verdict}[/] {_escape(o.file)}: {_escape(o.summary)}", soft_wrap=True)
        worst = max(worst, o.code)
    return worst


def _solve(args, console) -> int:
    from studio.output import OutputFolder
    from studio.problem.load import read_problem_file

    from studio.report.renderer import ReportRenderer

    problem, text = read_problem_file(args.file)  # read once: validated here, recorded in the provenance
    out = args.out if args.out is not None else Path("reports") / problem.name
    folder = OutputFolder(out)  # checked (and staged) before the solve starts
    formats = problem.report.formats if problem.report is not None else ["html", "pdf"]
    # the report process loads the report stack on the idle core while the pipeline runs
    with ReportRenderer() if formats else contextlib.nullcontext() as renderer:
        try:
            results = api.solve(
                problem, source=str(args.file), problem_file=text, progress=lambda msg: console.print(f"  {_escape(msg)}"), ga_bar=True
            )
            results.write_into(folder, formats, on_report=lambda: console.print(f"  rendering the report ({', '.join(formats)})"),
                               renderer=renderer)
        except BaseException:
            folder.abort()
            raise
    for name in ["results.json"] + [f"report.{f}" for f in formats]:
        console.print(f"[green]wrote[/] {_escape(out / name)}", soft_wrap=True)
    return EXIT_OK


def _report(args, console) -> int:
    from studio.output import OutputFolder
    from studio.problem.load import read_text_file
    from studio.report import write_report
    from studio.results import validate_results

    path = args.path / "results.json" if args.path.is_dir() else args.path
    text = read_text_file(path, MAX_RESULTS_BYTES)
    try:
        results = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise ProblemError(f"{path}: not a readable results.json: {exc.__class__.__name__}") from None
    formats = validate_results(results, str(path))
    from studio.uncertainty.campaign import SWEEP_DIR, load_sweep

    sweep = load_sweep(path.parent)
    folder = OutputFolder(path.parent, keep=("results.json", SWEEP_DIR))
    try:  # the folder holds studio's files only (checked), so this is results.json beside its reports
        write_report(results, folder.staging, formats, sweep=sweep)
        folder.commit()
    except BaseException:
        folder.abort()
        raise
    for name in [f"report.{f}" for f in formats]:
        console.print(f"[green]wrote[/] {_escape(path.parent / name)}", soft_wrap=True)
    return EXIT_OK


def _check(args, console) -> int:
    from studio.pipeline import prepare_plant
    from studio.problem import load_problem

    problem = load_problem(args.file)
    prepare_plant(problem, source=str(args.file))
    console.print(f"[green]ok[/] {_escape(args.file)}: problem {_escape(repr(problem.name))}", soft_wrap=True)
    return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
