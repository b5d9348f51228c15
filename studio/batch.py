"""``studio batch``: many problem files solved on one Dask engine, each into its own folder.

The client reads and validates every file first (a bad file is reported at once and never
sent); each good one is solved and written by a worker (its folder swapped in whole, as by
``studio solve``). One failed problem does not stop the others. With ``--scheduler`` the
workers must see the same file system (the output folders are written where they run).
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path

from studio.errors import NumericalError, ProblemError

EXIT_OK, EXIT_NUMERICAL, EXIT_BAD_INPUT = 0, 1, 2


@dataclass(frozen=True)
class BatchOutcome:
    file: str
    code: int
    verdict: str  # "ok", "bad input", "numerical failure", "internal error"
    summary: str


def solve_file(file: str, text: str, out: str) -> BatchOutcome:
    """Solve one validated problem file into ``out`` (runs on a worker)."""
    from studio import api
    from studio.output import OutputFolder
    from studio.problem.load import parse_problem

    try:
        problem = parse_problem(text, source=file)
        folder = OutputFolder(Path(out))
        results = api.solve(problem, source=file, problem_file=text)
        formats = problem.report.formats if problem.report is not None else ["html", "pdf"]
        results.write_into(folder, formats)
        return BatchOutcome(file, EXIT_OK, "ok", f"{_headline(results.to_dict())} -> {out}")
    except ProblemError as exc:
        return BatchOutcome(file, EXIT_BAD_INPUT, "bad input", _one_line(exc))
    except NumericalError as exc:
        return BatchOutcome(file, EXIT_NUMERICAL, "numerical failure", _one_line(exc))
    except Exception as exc:  # noqa: BLE001 - one problem's failure is its own line, never the batch's
        return BatchOutcome(file, EXIT_NUMERICAL, "internal error", f"{exc.__class__.__name__}: {_one_line(exc)}")


def run_batch(files: list[Path], workers: int | None = None, scheduler: str | None = None, client=None) -> list[BatchOutcome]:
    """Every file's outcome, in the order given."""
    from studio.problem.load import read_problem_file
    from studio.uncertainty.engine import dask_client

    outcomes: dict[int, BatchOutcome] = {}
    jobs = {}
    for i, path in enumerate(files):
        try:
            problem, text = read_problem_file(path)
        except ProblemError as exc:
            outcomes[i] = BatchOutcome(str(path), EXIT_BAD_INPUT, "bad input", _one_line(exc))
            continue
        jobs[i] = (str(path), text, str((Path.cwd() / "reports" / problem.name).resolve()))
    names = [Path(j[2]).name for j in jobs.values()]
    clash = {n for n in names if names.count(n) > 1}
    for i, job in list(jobs.items()):
        if Path(job[2]).name in clash:
            outcomes[i] = BatchOutcome(job[0], EXIT_BAD_INPUT, "bad input", f"{job[0]}: name: another file of the batch writes reports/{Path(job[2]).name} too")
            del jobs[i]
    if jobs:
        context = dask_client(workers, scheduler) if client is None else contextlib.nullcontext(client)
        with context as c:
            futures = {i: c.submit(solve_file, *job, pure=False) for i, job in jobs.items()}
            for i, future in futures.items():
                try:
                    outcomes[i] = future.result()
                except Exception as exc:  # noqa: BLE001 - a lost worker, say
                    outcomes[i] = BatchOutcome(jobs[i][0], EXIT_NUMERICAL, "internal error", f"{exc.__class__.__name__}: {_one_line(exc)}")
    return [outcomes[i] for i in range(len(files))]


def _headline(results: dict) -> str:
    parts = [f"HOM order {results['hom']['order']}"]
    red = results.get("reduction")
    if red:
        parts.append(f"{red['criterion'].upper()} {red.get('hybrid', red['ga'])['error']:.6g}")
    for name, d in results.get("control", {}).get("designs", {}).items():
        hom = d["margins"].get("hom")
        if hom:
            parts.append(f"{name} {'stable' if hom['stable'] else 'UNSTABLE'} on the HOM")
    return ", ".join(parts)


def _one_line(exc) -> str:
    return " ".join(str(exc).split())[:400]

