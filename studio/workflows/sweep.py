"""``studio sweep``: the nominal solve, the sweep of its fixed designs, and the folder written whole.

Layout of ``reports/<name>/``: results.json and the report of the nominal problem, and
``sweep/samples.parquet`` (one row per sample) and ``sweep/sweep.json`` (the summary).
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict
from pathlib import Path

from studio.control.design.rst import RST
from studio.errors import ProblemError
from studio.infra.atomic import write_atomic, write_parquet
from studio.infra.events import SILENT, Events
from studio.infra.output import OutputFolder
from studio.problem.schema import MAX_SAMPLES, Problem
from studio.results import ResultsRecord
from studio.workflows.check import prepare_discrete_plant, prepare_plant, with_absolute_model_file
from studio.workflows.solve import solve
from studio.workflows.sweep_folder import SWEEP_DIR, SweepData
from studio.workflows.write import with_timings, write_folder


def with_samples(problem: Problem, samples: int | None, source: str) -> Problem:
    """The problem with its ``uncertainty.samples`` overridden (validated like the file's own key)."""
    if problem.uncertainty is None:
        raise ProblemError(f"{source}: uncertainty: the problem has no uncertainty section to sweep")
    if samples is None:
        return problem
    if problem.uncertainty.sampling == "grid":
        raise ProblemError(
            f"{source}: uncertainty.samples: a grid's samples are the product of its points (got {samples})",
            key="uncertainty.samples",
        )
    if not 1 <= samples <= MAX_SAMPLES:
        raise ProblemError(
            f"{source}: uncertainty.samples: must be within 1 .. {MAX_SAMPLES} (got {samples})",
            key="uncertainty.samples",
        )
    return problem.model_copy(update={"uncertainty": problem.uncertainty.model_copy(update={"samples": samples})})


def controllers_of(results: ResultsRecord) -> dict[str, RST]:
    """The fixed designs of a nominal solve, as RST controllers."""
    if results.control is None:
        return {}
    return {
        name: RST(R=d.R, S=d.S, T=d.T, P=d.P, Am=d.Am, Bm=d.Bm, H_S=d.H_S, H_R=d.H_R, design_model=d.design_model)
        for name, d in results.control.designs.items()
    }


def run_campaign(
    problem: Problem,
    out: Path,
    *,
    source: str,
    problem_file: str | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    client=None,
    formats=None,
    events: Events = SILENT,
) -> tuple[ResultsRecord, dict]:
    """Solve the nominal problem, sweep its designs over the uncertainty, write ``out`` whole.

    Returns the nominal results and the sweep summary (the content of sweep.json);
    ``events.samples(done, total, failed)`` reports the sweep's progress. The sweep runs on an
    embedded cluster of ``workers`` (None: one per core), the one at ``scheduler``, or ``client``.
    """
    from studio.uncertainty.analysis import build_context, loop_curves
    from studio.uncertainty.coefficients import coefficient_set
    from studio.uncertainty.engine import PartsFolder, engine, fingerprint, run_sweep
    from studio.uncertainty.parameters import parameter_space, sampled_polynomials
    from studio.uncertainty.sampling import draw_samples
    from studio.uncertainty.summary import summarise

    say = events.say
    problem = with_absolute_model_file(problem, source)
    if problem.plant.sampling_time is not None:  # the uncertainty block is checked against the plant here
        prepare_discrete_plant(problem, source)
    else:
        prepare_plant(problem, source)
    folder = OutputFolder(out)
    try:
        # the engine first: a scheduler that cannot be reached fails before any work, and an
        # embedded cluster starts its workers while the nominal problem is solved
        with engine(workers, scheduler, client, here_for_one=False) as e:
            results = solve(
                problem, source, Events(progress=events.progress, generation=events.generation), problem_file
            )
            controllers = controllers_of(results)
            assert (
                results.control is not None and problem.uncertainty is not None
            )  # checked by with_samples, prepare_plant
            context = build_context(problem, controllers, asdict(results.control.targets))
            spec = problem.uncertainty
            names, values = draw_samples(spec, parameter_space(problem), coefficient_set(problem, source))
            say(
                f"sweeping {values.shape[0]} samples ({spec.sampling}) of {', '.join(names)} over designs {', '.join(controllers)}"
            )
            t0 = time.perf_counter()
            outcome = run_sweep(
                context,
                values,
                spec.seed,
                spec.redesign,
                out,
                fingerprint(problem.model_dump_json()),
                e,
                events.samples,
                resolve=solve,
            )
            seconds = time.perf_counter() - t0
        A, B = sampled_polynomials(problem, {})
        nominal = {
            n: loop_curves(k, A, B, context.delay, context.sampling_time, context.frequencies)
            for n, k in controllers.items()
        }
        summary = summarise(
            outcome.table,
            names,
            list(controllers),
            outcome.envelope_min,
            outcome.envelope_max,
            context.frequencies,
            nominal,
        )
        summary.update(
            sampling=spec.sampling,
            seed=spec.seed,
            redesign=spec.redesign,
            seconds=seconds,
            computed_this_run=outcome.computed,
            samples_per_second=outcome.computed / seconds if outcome.computed and seconds > 0 else None,
        )

        def write_sweep(staging: Path) -> None:
            (staging / SWEEP_DIR).mkdir()
            write_parquet(staging / SWEEP_DIR / "samples.parquet", outcome.table)
            write_atomic(staging / SWEEP_DIR / "sweep.json", json.dumps(summary, indent=2, allow_nan=False) + "\n")

        results = with_timings(results, {"sweep": seconds})
        formats = results.formats if formats is None else tuple(formats)
        if formats:
            say(f"rendering the report ({', '.join(formats)})")
        results = write_folder(results, folder, formats, sweep=SweepData(summary, outcome.table), extra=write_sweep)
    except BaseException:
        folder.abort()
        raise
    PartsFolder.remove_for(out)
    return results, summary
