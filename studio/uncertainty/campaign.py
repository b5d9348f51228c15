"""``studio sweep``: the nominal solve, the sweep of its fixed designs, and the folder written whole.

Layout of ``reports/<name>/``: results.json and the report of the nominal problem, and
``sweep/samples.parquet`` (one row per sample) and ``sweep/sweep.json`` (the summary).
"""

from __future__ import annotations

import contextlib
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from studio.errors import ProblemError
from studio.problem.schema import Problem

SWEEP_DIR = "sweep"


@dataclass(frozen=True)
class SweepData:
    """What the report needs of a finished sweep."""

    summary: dict
    table: object  # pyarrow.Table


def with_samples(problem: Problem, samples: int | None, source: str) -> Problem:
    """The problem with ``--samples`` applied (validated like the file's own key)."""
    if problem.uncertainty is None:
        raise ProblemError(f"{source}: uncertainty: the problem has no uncertainty section to sweep")
    if samples is None:
        return problem
    if problem.uncertainty.sampling == "grid":
        raise ProblemError(f"{source}: --samples: a grid's samples are the product of its points (got {samples})")
    from studio.problem.schema import MAX_SAMPLES

    if not 1 <= samples <= MAX_SAMPLES:
        raise ProblemError(f"{source}: --samples: must be within 1 .. {MAX_SAMPLES} (got {samples})")
    return problem.model_copy(update={"uncertainty": problem.uncertainty.model_copy(update={"samples": samples})})


def controllers_of(results: dict) -> dict:
    """The fixed designs of a nominal solve, as RST controllers."""
    from studio.control.rst import RST

    out = {}
    for name, d in results["control"]["designs"].items():
        arr = {k: np.asarray(d[k], float) for k in ("R", "S", "T", "P", "Am", "Bm", "H_S", "H_R")}
        out[name] = RST(**arr, design_model=d["design_model"])
    return out


def run_campaign(
    problem: Problem,
    out: Path,
    *,
    source: str,
    problem_file: str | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    client=None,
    formats=("html", "pdf"),
    say: Callable[[str], None] = lambda _: None,
    bar: bool = False,
) -> dict:
    """Solve the nominal problem, sweep its designs over the uncertainty, write ``out`` whole.

    Returns the sweep summary (the content of sweep.json).
    """
    from studio import api
    from studio.output import OutputFolder
    from studio.pipeline import prepare_plant
    from studio.report import write_report
    from studio.results import dump_results, write_atomic
    from studio.uncertainty.analysis import build_context, loop_curves
    from studio.uncertainty.engine import dask_client, fingerprint, run_sweep
    from studio.uncertainty.parameters import parameter_space
    from studio.uncertainty.sampling import draw_samples
    from studio.uncertainty.summary import summarise

    plant, _ = prepare_plant(problem, source)  # the uncertainty block is checked against the plant here
    folder = OutputFolder(out)
    try:
        # the engine first: a scheduler that cannot be reached fails before any work, and an
        # embedded cluster starts its workers while the nominal problem is solved
        with (dask_client(workers, scheduler) if client is None else contextlib.nullcontext(client)) as c:
            results = api.solve(problem, source=source, problem_file=problem_file, progress=say, ga_bar=bar)
            data = results.to_dict()
            controllers = controllers_of(data)
            context = build_context(problem, controllers, data["control"]["targets"])
            spec = problem.uncertainty
            names, values = draw_samples(spec, parameter_space(problem))
            say(f"sweeping {values.shape[0]} samples ({spec.sampling}) of {', '.join(names)} over designs {', '.join(controllers)}")
            progress = _SweepBar(values.shape[0]) if bar else None
            t0 = time.perf_counter()
            try:
                outcome = run_sweep(context, values, spec.seed, spec.redesign, out, fingerprint(problem.model_dump_json()), c,
                                    progress.update if progress else None)
            finally:
                if progress:
                    progress.close()
            seconds = time.perf_counter() - t0
        from studio.control import polynomials as poly
        from studio.plant.discretise import zoh

        A, B = poly.plant_polynomials(zoh(plant.hom, context.sampling_time, plant.delay))
        nominal = {n: loop_curves(c, A, B, context.delay, context.sampling_time, context.frequencies) for n, c in controllers.items()}
        summary = summarise(outcome.table, names, list(controllers), outcome.envelope_min, outcome.envelope_max, context.frequencies, nominal)
        summary["sampling"] = spec.sampling
        summary["seed"] = spec.seed
        summary["redesign"] = spec.redesign
        summary["seconds"] = seconds
        summary["computed_this_run"] = outcome.computed
        summary["samples_per_second"] = outcome.computed / seconds if outcome.computed and seconds > 0 else None
        sweep_dir = folder.staging / SWEEP_DIR
        sweep_dir.mkdir()
        _write_parquet(outcome.table, sweep_dir / "samples.parquet")
        write_atomic(sweep_dir / "sweep.json", json.dumps(summary, indent=2, allow_nan=False) + "\n")
        data["provenance"]["seconds"]["sweep"] = seconds
        if formats:
            say(f"rendering the report ({', '.join(formats)})")
            data["provenance"]["seconds"].update(write_report(data, folder.staging, formats, sweep=SweepData(summary, outcome.table)))
        write_atomic(folder.staging / "results.json", dump_results(data))
        folder.commit()
    except BaseException:
        folder.abort()
        raise
    from studio.uncertainty.engine import PartsFolder

    PartsFolder.remove_for(out)
    return summary


def load_sweep(folder: Path) -> SweepData | None:
    """The sweep a results folder holds, if any (``studio report`` picks it up)."""
    path = Path(folder) / SWEEP_DIR
    if not (path / "sweep.json").is_file() or not (path / "samples.parquet").is_file():
        return None
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        summary = json.loads((path / "sweep.json").read_text(encoding="utf-8"))
        table = pq.read_table(path / "samples.parquet")
        for key in ("samples", "parameters", "designs", "envelopes", "failures", "sampling", "seed"):
            if key not in summary:
                raise ValueError(f"sweep.json has no key {key!r}")
    except (OSError, ValueError, UnicodeDecodeError, pa.ArrowException) as exc:
        raise ProblemError(f"{path}: not readable sweep results: {' '.join(str(exc).split())[:200]}") from None
    return SweepData(summary, table)


def _write_parquet(table, path: Path) -> None:
    import os

    import pyarrow.parquet as pq

    tmp = path.with_suffix(".parquet.tmp")
    pq.write_table(table, tmp)
    with open(tmp, "rb") as handle:
        os.fsync(handle.fileno())
    os.replace(tmp, path)


class _SweepBar:
    """A rich progress bar: samples done, failures, rate and ETA."""

    def __init__(self, total: int):
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        self.progress = Progress(
            TextColumn("  sweep"), BarColumn(), MofNCompleteColumn(), TextColumn("failed {task.fields[failed]}"),
            TextColumn("{task.fields[rate]}"), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
            console=Console(stderr=True), transient=True, auto_refresh=False,
        )
        self.task = self.progress.add_task("sweep", total=total, failed=0, rate="")
        self.progress.start()
        self.t0, self.first = time.perf_counter(), None

    def update(self, done: int, total: int, failed: int) -> None:
        if self.first is None:
            self.first = done  # resumed samples do not count towards the rate
        elapsed = time.perf_counter() - self.t0
        rate = f"{(done - self.first) / elapsed:.0f} samples/s" if elapsed > 0 and done > self.first else ""
        self.progress.update(self.task, completed=done, failed=failed, rate=rate, refresh=True)

    def close(self) -> None:
        self.progress.stop()
