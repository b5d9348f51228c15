"""Sweep benchmark (issue 11): fixed-design analysis rate on antiroll_bar_uncertain with 1 and 2
workers, the speed-up, peak memory per worker, and the redesign cost per sample.

    python benchmarks/sweep.py [--samples 2000] [--redesign-samples 4]

The rate is that of the sweep itself (chunks shipped, analysed, written as Parquet parts,
collected), after the embedded LocalCluster has started and its workers have imported studio;
the start-up is printed beside it.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

PROBLEM = ROOT / "problems" / "antiroll_bar_uncertain.yaml"


def _peak_rss_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _warm(ctx, values, seed):
    from studio.uncertainty.engine import run_chunk

    return run_chunk(ctx, 0, values[:2], seed, None).failures


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--samples", type=int, default=2000)
    parser.add_argument("--redesign-samples", type=int, default=4)
    args = parser.parse_args(argv)

    import studio
    from studio.results import read_results
    from studio.uncertainty.analysis import build_context
    from studio.uncertainty.engine import dask_client, fingerprint, run_sweep
    from studio.uncertainty.parameters import parameter_space
    from studio.uncertainty.sampling import draw_samples
    from studio.workflows.sweep import controllers_of

    problem = studio.load_problem(PROBLEM)
    problem = problem.model_copy(
        update={"uncertainty": problem.uncertainty.model_copy(update={"samples": args.samples})}
    )
    data = studio.solve(problem).to_dict()
    ctx = build_context(problem, controllers_of(read_results(data)), data["control"]["targets"])
    names, values = draw_samples(problem.uncertainty, parameter_space(problem))
    print(
        f"machine: {os.cpu_count()} cores; {args.samples} samples of {', '.join(names)}; designs {', '.join(ctx.controllers)}"
    )

    rows, rates, tables = [], {}, {}
    for workers in (1, 2):
        t0 = time.perf_counter()
        with dask_client(workers) as client:
            client.gather(
                client.map(_warm, [ctx] * workers, [values] * workers, [problem.uncertainty.seed] * workers, pure=False)
            )
            startup = time.perf_counter() - t0
            with tempfile.TemporaryDirectory() as tmp:
                outcome = run_sweep(
                    ctx,
                    values,
                    problem.uncertainty.seed,
                    False,
                    Path(tmp) / "out",
                    fingerprint(problem.model_dump_json()),
                    client,
                )
            peak = client.run(_peak_rss_mb)
        rate = args.samples / outcome.seconds
        rates[workers], tables[workers] = rate, outcome.table
        rows.append(
            [
                workers,
                f"{startup:.1f}",
                f"{outcome.seconds:.2f}",
                f"{rate:.0f}",
                f"{1e3 / rate * workers:.1f}",
                f"{max(peak.values()):.0f}",
            ]
        )
    print(
        "\n| workers | cluster start-up (s) | sweep (s) | samples/s | ms per sample per worker | peak RSS per worker (MB) |"
    )
    print("|---|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(map(str, r)) + " |")
    print(
        f"\nspeed-up 1 -> 2 workers: {rates[2] / rates[1]:.2f}x (floor 1.6x); 2-worker rate {rates[2]:.0f} samples/s (floor 100)"
    )
    print(f"same table with 1 and 2 workers: {tables[1].equals(tables[2])}")

    if args.redesign_samples:
        red = problem.model_copy(
            update={
                "uncertainty": problem.uncertainty.model_copy(
                    update={"samples": args.redesign_samples, "redesign": True}
                )
            }
        )
        ctx_r = build_context(red, controllers_of(read_results(data)), data["control"]["targets"])
        _, vr = draw_samples(red.uncertainty, parameter_space(red))
        with dask_client(1) as client:
            client.gather(client.map(_warm, [ctx], [values], [0], pure=False))
            with tempfile.TemporaryDirectory() as tmp:
                outcome = run_sweep(
                    ctx_r, vr, red.uncertainty.seed, True, Path(tmp) / "out", fingerprint(red.model_dump_json()), client
                )
        per = outcome.seconds / args.redesign_samples
        errors = outcome.table.column("redesign.rom_error").to_pylist()
        print(
            f"\nredesign: true, 1 worker: {per:.2f} s per sample (floor 2 s) over {args.redesign_samples} samples "
            f"(the first pays the worker's casadi/cvxpy imports); ROM L1 errors {', '.join(f'{e:.4g}' for e in errors if e is not None)}"
        )


if __name__ == "__main__":
    from record import run_recorded

    run_recorded(main, __file__)
