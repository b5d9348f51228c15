"""Discrete-time reduction benchmark (issue 27).

    python benchmarks/discrete.py [--runs 5] [--quick]

Floors (2 cores, in process; the first call, which imports numba and loads its cached kernel
(0.8 s once per process) and builds CasADi's NLP, beside the median of the next runs; the hybrid's
floor is judged on the median, as the continuous hybrid's is in benchmarks/performance.py, the
others on the first call):
* the antiroll HOM discretised at 0.1 s given as ``plant.discrete`` (problems/antiroll_bar_discrete.yaml):
  the order-2 l1 hybrid (GA 150 x 60, then IPOPT) in <= 1 s;
* ``order: auto`` over orders 1-6 (a budget no order meets, so every order is reduced) in <= 5 s;
* a 200-state discrete model's HSV (with the second method's check) and balanced truncation in <= 2 s.
The H2 and H-infinity hybrids at order 2 are timed beside them (no floor).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from studio.api.problems import load_problem  # noqa: E402
from studio.plant.build import build_discrete_plant  # noqa: E402
from studio.plant.discrete import discrete_from_state_space  # noqa: E402
from studio.plant.discrete_analysis import analyse_discrete  # noqa: E402
from studio.problem.schema import ReductionSpec  # noqa: E402
from studio.reduction.discrete_stage import (  # noqa: E402
    balanced_truncation_discrete,
    discrete_absolute_tolerance,
    discrete_target,
    reduce_discrete,
)
from studio.reduction.orders import reduce_at_orders  # noqa: E402

GA = {"population": 150, "generations": 60, "elite": 10, "seed": 1}


def timed(fn, runs: int) -> tuple[float, float, object]:
    """(the first call's seconds: numba's cache, CasADi's plugin and NLP built; the median of the
    next ``runs``; the result)."""
    t0 = time.perf_counter()
    out = fn()
    first = time.perf_counter() - t0
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return first, statistics.median(times), out


def large_model(n: int, seed: int = 0):
    """A stable n-state discrete model: random poles in the disk, a random orthogonal basis."""
    rng = np.random.default_rng(seed)
    blocks = []
    for _ in range(n // 2):
        r, phi = rng.uniform(0.3, 0.995), rng.uniform(0.01, np.pi - 0.01)
        blocks.append(r * np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]]))
    A = np.zeros((n, n))
    for i, b in enumerate(blocks):
        A[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = b
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return discrete_from_state_space(Q @ A @ Q.T, rng.normal(size=(n, 1)), rng.normal(size=(1, n)), 0.0, 0.1)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="one run of each, small GA (the suite's smoke test)")
    args = parser.parse_args(argv)
    runs = 1 if args.quick else args.runs
    ga = {**GA, "population": 20, "generations": 5} if args.quick else GA
    problem = load_problem(ROOT / "problems" / "antiroll_bar_discrete.yaml")
    plant = build_discrete_plant(problem.plant)
    analysis = analyse_discrete(plant)
    hsv = analysis.hankel_singular_values
    print("| figure | first call (s) | median after (s) | result | floor |")
    print("| --- | --- | --- | --- | --- |")
    for criterion, floor in (("l1", 1.0), ("h2", None), ("hinf", None)):
        spec = ReductionSpec(order=2, criterion=criterion, ga=ga)
        first, seconds, run = timed(lambda spec=spec: reduce_discrete(plant, hsv, spec), runs)
        bt = run.baselines["balanced_truncation"].error
        said = f"hybrid {run.hybrid.error:.6g} (BT {bt:.6g}, σ3 {hsv[2]:.6g})"
        verdict = "–" if floor is None else (f"≤ {floor} s {'✓' if seconds <= floor else '✗'}")
        name = f"order-2 {criterion} hybrid, GA {ga['population']} x {ga['generations']} + IPOPT"
        print(f"| {name} | {first:.3f} | {seconds:.3f} | {said} | {verdict} |")
    auto = ReductionSpec(order="auto", tolerance={"relative": 1e-12}, orders=[1, 2, 3, 4, 5, 6], ga=ga)
    budget = discrete_absolute_tolerance(auto, plant)
    first, seconds, ordered = timed(
        lambda: reduce_at_orders(plant, hsv, auto, analysis.unstable_order, None, reduce_discrete, budget), runs
    )
    errors = ", ".join(f"{t.order}: {t.hybrid:.3g}" for t in ordered.trials)
    verdict = f"≤ 5 s {'✓' if first <= 5 else '✗'}"
    print(f"| order: auto over orders 1-6 (every order reduced) | {first:.3f} | {seconds:.3f} | {errors} | {verdict} |")
    big = large_model(200)

    def hsv_and_bt():
        a = analyse_discrete(big)
        target = discrete_target(big)
        return a, balanced_truncation_discrete(target.stable, 10)

    first, seconds, (a, _) = timed(hsv_and_bt, runs)
    check = a.checks[0]
    print(f"| 200-state HSV (two methods) and BT to 10 | {first:.3f} | {seconds:.3f} | σ1 {a.hankel_singular_values[0]:.6g}, "
          f"check {'passed' if check.passed else 'FAILED'} ({check.value:.2g}) | ≤ 2 s {'✓' if first <= 2 else '✗'} |")  # fmt: skip


if __name__ == "__main__":
    from record import run_recorded

    run_recorded(main, __file__)
