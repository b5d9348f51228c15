"""Running a sweep on Dask: chunks of samples to workers, parts written as they finish, resumable.

The client (this process) draws every sample's parameters up front, ships chunks of them to
the workers (an embedded ``LocalCluster`` or a scheduler address) and writes each finished
chunk atomically as a Parquet part (with its envelope curves beside it) into a parts folder
next to the output folder. A rerun of the same problem finds the parts already there and
computes only the missing chunks; chunk boundaries depend on the number of samples only, and
each sample on its own parameters and random stream, so the final table is the same whatever
the workers, the order of completion or the interruptions.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import math
import os
import shutil
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from studio.infra.atomic import write_atomic, write_npz, write_parquet
from studio.infra.engine import LOCAL, Engine
from studio.infra.messages import described, one_line
from studio.model.codec import finite_or_none
from studio.uncertainty.analysis import CURVES, SweepContext, analyse_sample
from studio.uncertainty.sampling import sample_stream

MIN_CHUNK, MAX_CHUNK, TARGET_CHUNKS = 32, 4000, 128
CONNECT_TIMEOUT = "20s"  # to reach a --scheduler
_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "NUMBA_NUM_THREADS": "1"}


def chunk_bounds(samples: int) -> list[tuple[int, int]]:
    """[start, stop) of every chunk; a function of the number of samples only (resumable)."""
    size = min(max(math.ceil(samples / TARGET_CHUNKS), MIN_CHUNK), MAX_CHUNK)
    return [(a, min(a + size, samples)) for a in range(0, samples, size)]


@dataclass(frozen=True)
class ChunkResult:
    start: int
    rows: list[dict]
    envelope_min: np.ndarray  # (designs, curves, frequencies), NaN where no sample was analysed
    envelope_max: np.ndarray
    failures: int


Resolve = Callable  # problem -> a results record: how a redesign solves the perturbed problem


def run_chunk(
    context: SweepContext, start: int, values: np.ndarray, seed: int, resolve: Resolve | None = None
) -> ChunkResult:
    """Analyse samples start, start+1, ... (``values`` one row each); a failed sample is a row
    with its ``error`` message, never an exception. ``resolve`` (given when the sweep
    re-designs) solves each perturbed problem."""
    designs = list(context.controllers)
    shape = (len(designs), len(CURVES), context.frequencies.size)
    lo, hi = np.full(shape, np.inf), np.full(shape, -np.inf)
    rows, failures = [], 0
    for k, v in enumerate(values):
        index = start + k
        row: dict[str, Any] = {"sample": index, "error": None}
        try:
            data, curves = analyse_sample(context, v, sample_stream(seed, index) if context.noise_std > 0 else None)
            for i, name in enumerate(designs):
                rows_used = slice(None) if data[f"{name}.stable"] else slice(0, 1)  # an unstable loop: the plant only
                lo[i, rows_used] = np.fmin(lo[i, rows_used], curves[name][rows_used])
                hi[i, rows_used] = np.fmax(hi[i, rows_used], curves[name][rows_used])
            if resolve is not None:
                data.update(
                    _redesign(context, v, sample_stream(seed, index).spawn(1)[0], resolve)
                )  # independent of the noise
            row.update(data)
        except Exception as exc:  # noqa: BLE001 - recorded per sample, by design
            row["error"] = described(exc, 300)
            failures += 1
        rows.append(row)
    lo[~np.isfinite(lo)] = np.nan
    hi[~np.isfinite(hi)] = np.nan
    return ChunkResult(start, rows, lo, hi, failures)


def _redesign(context: SweepContext, values: np.ndarray, rng: np.random.Generator, resolve: Resolve) -> dict:
    """Re-reduce and re-design on the perturbed plant (GA seed from the sample's own stream)."""
    from studio.uncertainty.parameters import perturbed_problem

    problem = perturbed_problem(context.problem, dict(zip(context.names, map(float, values))))
    update: dict[str, Any] = {"uncertainty": None, "simulation": None, "paper": None, "report": None}
    if problem.reduction is not None:
        ga = problem.reduction.ga.model_copy(update={"seed": int(rng.integers(0, 2**63 - 1))})
        update["reduction"] = problem.reduction.model_copy(update={"ga": ga})
    results = resolve(problem.model_copy(update=update))
    out: dict[str, Any] = {}
    if results.reduction is not None:
        out["redesign.rom_error"] = float(results.reduction.error)
    for name, d in (results.control.designs if results.control is not None else {}).items():
        hom = d.margins.get("hom")
        out[f"redesign.{name}.stable"] = bool(hom.stable) if hom else None
        out[f"redesign.{name}.modulus_margin"] = finite_or_none(hom.modulus_margin) if hom else None
        out[f"redesign.{name}.delay_margin"] = finite_or_none(hom.delay_margin) if hom else None
    return out


# ------------------------------------------------------------------------------------ the client


class PartsFolder:
    """Finished chunks of one sweep, kept beside the output folder until the sweep is complete."""

    def __init__(self, out: Path, fingerprint: str, samples: int):
        self.path = self.location(out)
        manifest = {"fingerprint": fingerprint, "samples": samples, "chunks": len(chunk_bounds(samples))}
        existing = self.path / "manifest.json"
        try:
            same = json.loads(existing.read_text()) == manifest
        except (OSError, ValueError):
            same = False
        if not same:  # another problem, or another number of samples: start afresh
            shutil.rmtree(self.path, ignore_errors=True)
            self.path.mkdir(parents=True)
            write_atomic(existing, json.dumps(manifest))

    @staticmethod
    def location(out: Path) -> Path:
        return Path(out).parent / f".{Path(out).name[:40]}.sweep-parts"

    @classmethod
    def remove_for(cls, out: Path) -> None:
        shutil.rmtree(cls.location(out), ignore_errors=True)

    def _name(self, start: int) -> str:
        return f"part-{start:010d}"

    def done(self, start: int) -> bool:
        return (self.path / f"{self._name(start)}.parquet").exists() and (
            self.path / f"{self._name(start)}.npz"
        ).exists()

    def write(self, result: ChunkResult, table) -> None:
        base = self.path / self._name(result.start)
        write_npz(base.with_suffix(".npz"), lo=result.envelope_min, hi=result.envelope_max)
        write_parquet(base.with_suffix(".parquet"), table)  # the parquet file last: its presence means done

    def read(self, starts: list[int]):
        import pyarrow as pa
        import pyarrow.parquet as pq

        tables, lo, hi = [], None, None
        for start in starts:
            base = self.path / self._name(start)
            tables.append(pq.read_table(base.with_suffix(".parquet")))
            with np.load(base.with_suffix(".npz")) as env:
                lo = env["lo"] if lo is None else np.fmin(lo, env["lo"])
                hi = env["hi"] if hi is None else np.fmax(hi, env["hi"])
        return pa.concat_tables(tables, promote_options="permissive"), lo, hi


def rows_to_table(rows: list[dict], names: list[str], values: np.ndarray, columns: list[str]):
    """One chunk's rows as an Arrow table with a fixed column order and types."""
    import pyarrow as pa

    data = {"sample": pa.array([r["sample"] for r in rows], pa.int64())}
    for j, name in enumerate(names):
        data[name] = pa.array(values[:, j], pa.float64())
    for col in columns:
        kind = _column_type(col)
        data[col] = pa.array([r.get(col) for r in rows], kind)
    data["error"] = pa.array([r["error"] for r in rows], pa.string())
    return pa.table(data)


def _column_type(col: str):
    import pyarrow as pa

    if col.endswith(".stable"):
        return pa.bool_()
    if col.endswith(".poles"):
        return pa.list_(pa.list_(pa.float64()))
    return pa.float64()


def design_columns(designs: list[str], redesign: bool) -> list[str]:
    from studio.uncertainty.analysis import METRICS

    cols = [f"{d}.{m}" for d in designs for m in METRICS] + [f"{d}.poles" for d in designs]
    if redesign:
        cols += ["redesign.rom_error"] + [
            f"redesign.{d}.{m}" for d in designs for m in ("stable", "modulus_margin", "delay_margin")
        ]
    return cols


@contextlib.contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None):
    """A Dask client: on ``scheduler`` (an existing cluster) or on an embedded LocalCluster of
    ``workers`` single-threaded worker processes (default: one per core), closed afterwards."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            from studio.errors import ProblemError

            reason = one_line(exc, 200) or exc.__class__.__name__
            raise ProblemError(
                f"scheduler {scheduler!r}: cannot reach a Dask scheduler there: {reason}", key="scheduler"
            ) from None
        try:
            yield client
        finally:
            client.close()
        return
    for key, value in _THREAD_ENV.items():  # the worker processes inherit these: one BLAS thread each
        os.environ.setdefault(key, value)
    n = workers or os.cpu_count() or 1
    with (
        LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


@contextlib.contextmanager
def engine(
    workers: int | None = 1, scheduler: str | None = None, client=None, here_for_one: bool = True
) -> Iterator[Engine]:
    """An :class:`~studio.infra.engine.Engine`: on ``client`` (yours, neither started nor
    closed here), on the cluster at ``scheduler``, on an embedded LocalCluster of ``workers``
    processes (None: one per core), or, for one worker and no scheduler, in this process
    (unless ``here_for_one`` is false: a sweep's and a batch's work always runs in workers).

    Raises
    ------
    ProblemError
        ``workers: must be a whole number >= 1 or None`` for anything else (0, -1, "2", 1.5).
    """
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        from studio.errors import ProblemError

        raise ProblemError(f"workers: must be a whole number >= 1 or None (got {workers!r})", key="workers")
    if client is not None:
        yield Engine(client)
    elif scheduler is None and workers == 1 and here_for_one:
        yield LOCAL
    else:
        with dask_client(workers, scheduler) as c:
            yield Engine(c)


@dataclass(frozen=True)
class SweepOutcome:
    table: object  # pyarrow.Table, one row per sample, ordered by sample
    envelope_min: np.ndarray
    envelope_max: np.ndarray
    computed: int  # samples computed in this run (the rest were resumed)
    seconds: float


def run_sweep(
    context: SweepContext,
    values: np.ndarray,
    seed: int,
    redesign: bool,
    out: Path,
    fingerprint: str,
    engine: Engine,
    on_progress: Callable[[int, int, int], None] | None = None,
    resolve: Resolve | None = None,
) -> SweepOutcome:
    """Analyse every sample on the engine; ``on_progress(done, total, failures)``.

    With ``redesign``, ``resolve(problem)`` (the solve workflow) re-designs on each perturbed plant."""
    t0 = time.perf_counter()
    n = values.shape[0]
    names, designs = list(context.names), list(context.controllers)
    columns = design_columns(designs, redesign)
    parts = PartsFolder(out, fingerprint, n)
    bounds = chunk_bounds(n)
    todo = [(a, b) for a, b in bounds if not parts.done(a)]
    done = n - sum(b - a for a, b in todo)
    failures = 0
    if on_progress:
        on_progress(done, n, failures)
    if todo:
        # the context travels with each task (a few kB): scattered data would be lost with its worker
        tasks = [(context, a, values[a:b], seed, resolve if redesign else None) for a, b in todo]
        for _, result in engine.as_completed(run_chunk, tasks, retries=3):
            stop = result.start + len(result.rows)
            parts.write(result, rows_to_table(result.rows, names, values[result.start : stop], columns))
            done += len(result.rows)
            failures += result.failures
            if on_progress:
                on_progress(done, n, failures)
    table, lo, hi = parts.read([a for a, _ in bounds])
    return SweepOutcome(table, lo, hi, sum(b - a for a, b in todo), time.perf_counter() - t0)


def fingerprint(problem_json: str) -> str:
    return hashlib.sha256(problem_json.encode("utf-8")).hexdigest()
