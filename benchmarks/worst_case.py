"""Worst-case benchmark: certified bounds over the uncertainty set, per design.

    python benchmarks/worst_case.py [--tolerance 0.01] [--samples 10000] [--problems antiroll_bar_uncertain ...]
                                    [--designs tuned ...] [--workers 2]

For each shipped uncertain problem (the identified servo's: a ±2σ box of an identified 4th-order
discrete model's coefficients): one solve (no report), then every design's worst case over
the box (modulus margin, |Sup| peak, stability margin, delay margin) with its time and gap, and beside it the
least modulus and delay margins of a Latin-hypercube sample of the same box (studio's own loop analysis of
each plant): no sample may go below a certified bound, and the attained bound is at or below the
samples' minimum wherever the tolerance was reached.

With ``--certify``, each problem is solved again with ``uncertainty.worst_case`` on: every
synthesis over the uncertainty is certified over the box (``certify_rounds``), and its rounds
(certified bounds, goals missed, critical plants added, seconds) are printed.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import studio
from studio.control.analysis.margins import analyse_loop
from studio.model.rules import delay_target
from studio.robustness.objectives import Budget
from studio.uncertainty.coefficients import coefficient_set
from studio.uncertainty.engine import engine
from studio.uncertainty.parameters import parameter_space
from studio.uncertainty.sampling import draw_samples
from studio.uncertainty.scenarios import scenario_plant
from studio.workflows.robustness import design_worst_cases

ROOT = Path(__file__).resolve().parents[1]


def sampled_minimum(problem, R, S, samples: int) -> tuple[float | None, float | None, int]:
    """The least modulus and delay margins over ``samples`` LHS plants of the set (a box, an
    ellipsoid, each delay), and how many were unstable."""
    spec = problem.uncertainty.model_copy(update={"samples": samples, "sampling": "latin_hypercube"})
    names, values = draw_samples(spec, parameter_space(problem), coefficient_set(problem))
    ts, d = problem.control.sampling_time, problem.control.delay

    def analyse(row) -> dict:
        plant = scenario_plant(problem, 0, dict(zip(names, map(float, row))))
        a = analyse_loop(R, S, plant.A, plant.B, d, ts, 0.5, delay_target(ts, None), 600, second_methods=False)
        return {"stable": bool(a.stable), "modulus_margin": a.modulus_margin, "delay_margin": a.delay_margin}

    margins = [analyse(v) for v in values]
    stable = [m["modulus_margin"] for m in margins if m["stable"] and m["modulus_margin"] is not None]
    delays = [m["delay_margin"] for m in margins if m["stable"] and m["delay_margin"] is not None]
    return (min(stable) if stable else None), (min(delays) if delays else None), len(margins) - len(stable)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tolerance", type=float, default=0.01)
    parser.add_argument("--max-boxes", type=int, default=40_000)
    parser.add_argument("--max-seconds", type=float, default=600.0)
    parser.add_argument("--samples", type=int, default=10_000)
    parser.add_argument("--problems", nargs="*",
                        default=["antiroll_bar_uncertain", "antiroll_bar_synthesis", "identified_servo"])  # fmt: skip
    parser.add_argument("--designs", nargs="*", default=None, help="only these designs (default: all)")
    parser.add_argument("--workers", type=int, default=2, help="Dask workers for the searches (1: in this process)")
    parser.add_argument("--certify", action="store_true", help="only the syntheses' certification rounds")
    args = parser.parse_args()
    if args.certify:
        for name in args.problems:
            certification(name, Budget(args.tolerance, args.max_boxes, args.max_seconds), args.workers)
        return
    with engine(args.workers, None) as e:
        table(args, e)


def table(args, e) -> None:
    """One row per design of each problem: its worst case on the engine ``e``, and the samples."""
    print("| problem | design | stable over box | ΔM certified | ΔM attained | gap | stability margin | "
          "max \\|Sup\\| dB certified | Δτ certified | Δτ attained | Δτ gap | seconds | min ΔM of samples (unstable) | "
          "min Δτ of samples |")  # fmt: skip
    print("| --- " * 14 + "|")
    for name in args.problems:
        problem = studio.load_problem(ROOT / "problems" / f"{name}.yaml")
        results = studio.solve(problem.model_copy(update={"uncertainty": problem.uncertainty.model_copy(
            update={"worst_case": None})}))  # fmt: skip
        for design, record in results.control.designs.items():
            if args.designs and design not in args.designs:
                continue
            R, S = np.asarray(record.R), np.asarray(record.S)
            t0 = time.perf_counter()
            budget = Budget(args.tolerance, args.max_boxes, args.max_seconds)
            w = design_worst_cases(problem, {design: (R, S)}, budget, engine=e)[design]
            seconds = time.perf_counter() - t0
            low, least_delay, unstable = sampled_minimum(problem, R, S, args.samples)
            m, k, sup, tau = w.modulus_margin, w.stability_margin, w.sup_peak_db, w.delay_margin
            fmt = lambda x: "–" if x is None else f"{x:.4g}"  # noqa: E731
            print(f"| {name} | {design} | {w.stable_over_box} | {fmt(m.lower)} | {fmt(m.upper)} | "
                  f"{fmt(None if m.gap is None else 100 * m.gap)} % | [{fmt(k.lower)}, {fmt(k.upper)}] | {fmt(sup.upper)} | "
                  f"{fmt(tau.lower)} | {fmt(tau.upper)} | {fmt(None if tau.gap is None else 100 * tau.gap)} % | "
                  f"{seconds:.1f} | {fmt(low)} ({unstable}) | {fmt(least_delay)} |")  # fmt: skip
            if low is not None and m.lower is not None and w.stable_over_box:
                assert low >= m.lower, f"{name}.{design}: a sample below the certified bound"
            if least_delay is not None and tau.lower is not None and w.stable_over_box:
                assert least_delay >= tau.lower, f"{name}.{design}: a sample below the certified delay margin"


def certification(name: str, budget: Budget, workers: int) -> None:
    """The solve of ``name`` with worst cases on, its syntheses' certificates round by round."""
    problem = studio.load_problem(ROOT / "problems" / f"{name}.yaml")
    spec = {"tolerance": budget.tolerance, "max_boxes": budget.max_boxes, "max_seconds": budget.max_seconds}
    mapping = problem.model_dump(exclude_none=True)
    mapping["uncertainty"].setdefault("worst_case", spec)
    problem = studio.parse_problem(mapping)
    t0 = time.perf_counter()
    results = studio.solve(problem, workers=workers)
    print(f"\n{name}: solve with certification {time.perf_counter() - t0:.1f} s")
    print("| design | search | critical plants added | stable over box | ΔM ≥ | Δτ ≥ (s) | max \\|Sup\\| ≤ (dB) | "
          "goals missed | seconds |")  # fmt: skip
    print("| --- " * 9 + "|")
    for design, record in results.control.designs.items():
        c = record.synthesis.certificate if record.synthesis is not None else None
        for i, r in enumerate(c["rounds"] if c else [], 1):
            missed = ", ".join(m["goal"] for m in r["misses"]) or "none"
            if r.get("screened"):
                print(f"| {design} | {i} | {r['critical_added']} | screened | – | – | – | {missed} | – |")
                continue
            print(f"| {design} | {i} | {r['critical_added']} | {r['stable_over_box']} | {r['modulus_margin']:.4g} | "
                  f"{r['delay_margin']:.4g} | {r['sup_peak_db']:.4g} | {missed} | {r['seconds']:.1f} |")  # fmt: skip
        if c:
            print(f"\n{design}: {c['statement']}")
        w = record.worst_case
        if w is not None and w.stable_over_box:
            bounds = ", ".join(
                f"{key} [{b.lower:.4g}, {b.upper:.4g}] (gap {100 * b.gap:.3g} %)"
                for key, b in (
                    ("ΔM", w.modulus_margin),
                    ("stability margin", w.stability_margin),
                    ("Δτ", w.delay_margin),
                )
                if b.upper is not None and b.gap is not None
            )
            print(f"{design}: final worst case {bounds}; {w.seconds:.1f} s, {w.boxes} boxes")


if __name__ == "__main__":
    from record import run_recorded

    run_recorded(main, __file__)
