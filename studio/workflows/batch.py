"""``studio batch``: many problem files solved on one Dask engine, each into its own folder.

The client reads and validates every file first (a bad file is reported at once and never
sent); each good one is solved and written by a worker (its folder swapped in whole, as by
``studio solve``). One failed problem does not stop the others. With a scheduler the workers
must see the same file system (the output folders are written where they run).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from studio.errors import ProblemError
from studio.infra.exits import EXIT_BAD_INPUT, EXIT_OK, classify
from studio.infra.messages import described, one_line
from studio.results import ResultsRecord


@dataclass(frozen=True)
class BatchOutcome:
    """One file's outcome: its exit code, verdict ("ok", "bad input", ...) and a one-line summary."""

    file: str
    code: int
    verdict: str
    summary: str


def _failed(file: str, exc: BaseException) -> BatchOutcome:
    code, verdict = classify(exc)
    return BatchOutcome(file, code, verdict, described(exc) if verdict == "internal error" else one_line(exc))


def solve_file(file: str, text: str, out: str) -> BatchOutcome:
    """Solve one validated problem file into ``out`` (runs on a worker)."""
    from studio.infra.output import OutputFolder
    from studio.problem.load import parse_problem
    from studio.workflows.solve import solve
    from studio.workflows.write import write_folder

    try:
        problem = parse_problem(text, source=file)
        folder = OutputFolder(Path(out))
        results = write_folder(solve(problem, file, problem_file=text), folder)
        return BatchOutcome(file, EXIT_OK, "ok", f"{headline(results)} -> {out}")
    except Exception as exc:  # noqa: BLE001 - one problem's failure is its own line, never the batch's
        return _failed(file, exc)


def run_batch(
    files: list[Path], workers: int | None = None, scheduler: str | None = None, client=None
) -> list[BatchOutcome]:
    """Every file's outcome, in the order given."""
    from studio.problem.load import read_problem_file
    from studio.uncertainty.engine import engine
    from studio.workflows.write import output_folder

    outcomes: dict[int, BatchOutcome] = {}
    jobs = {}
    for i, path in enumerate(files):
        try:
            problem, text = read_problem_file(path)
        except ProblemError as exc:
            outcomes[i] = BatchOutcome(str(path), EXIT_BAD_INPUT, "bad input", one_line(exc))
            continue
        jobs[i] = (str(path), text, str(output_folder(problem).resolve()))
    names = [Path(j[2]).name for j in jobs.values()]
    clash = {n for n in names if names.count(n) > 1}
    for i, job in list(jobs.items()):
        if Path(job[2]).name in clash:
            outcomes[i] = BatchOutcome(
                job[0],
                EXIT_BAD_INPUT,
                "bad input",
                f"{job[0]}: name: another file of the batch writes reports/{Path(job[2]).name} too",
            )
            del jobs[i]
    if jobs:
        with engine(workers, scheduler, client, here_for_one=False) as e:
            order = list(jobs)
            for k, outcome in e.as_completed(solve_file, [jobs[i] for i in order], retries=0, capture=True):
                # a lost worker, say, fails its own file only
                outcomes[order[k]] = _failed(jobs[order[k]][0], outcome) if isinstance(outcome, Exception) else outcome
    return [outcomes[i] for i in range(len(files))]


def headline(results: ResultsRecord) -> str:
    """HOM order, the chosen ROM's error and each design's verdict on the HOM, on one line."""
    parts = [f"HOM order {results.analysis.order}"]
    red = results.reduction
    if red is not None:
        parts.append(f"{red.criterion.upper()} {red.error:.6g}")
    for name, d in (results.control.designs if results.control is not None else {}).items():
        hom = d.margins.get("hom")
        if hom:
            parts.append(f"{name} {'stable' if hom.stable else 'UNSTABLE'} on the HOM")
    return ", ".join(parts)
