"""One controller for a family of models: time and worst margins, and what the envelope costs.

    python benchmarks/families.py [--workers 2]

1. problems/resonance_family.yaml (three identified 4th-order models, the first resonance at
   12, 9 and 6 rad/s) with its default search, on an embedded Dask cluster: the synthesis time
   (floor <= 30 s on a 2-core machine), the outcome, and the worst modulus and delay margins
   over the three models; then the same search with ``search.conditions: envelope``.
2. The same family's design reduced (``type: reduced``, ``order: auto``, ``robust_over: all``,
   keep ΔM >= 0.45 and Δτ >= 0.035 s): the orders, the time and the worst margins per model.
3. problems/antiroll_bar_synthesis.yaml (200 scenario plants): the synthesis time with the named
   models on their own loops and the scenarios on the envelope (as shipped) against every model
   on the envelope (floor: no slower); and one inner cone program of one candidate with the 200
   scenarios in the envelope against each scenario on its own loop (why scenarios keep the
   envelope).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from unittest import mock

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _with_conditions(problem, conditions: str):
    designs = {
        k: d.model_copy(update={"search": d.search.model_copy(update={"conditions": conditions})})
        if getattr(d, "type", "") == "synthesis"
        else d
        for k, d in problem.control.designs.items()
    }
    control = problem.control.model_copy(update={"designs": designs})
    return problem.model_copy(update={"control": control, "report": {"formats": []}})


def family(workers: int) -> None:
    import studio
    from studio.errors import ProblemError

    problem = studio.load_problem(ROOT / "problems" / "resonance_family.yaml")
    print("## A family of three identified models (problems/resonance_family.yaml)\n")
    print("| conditions | outcome | synthesis (s) | candidates | worst ΔM | worst Δτ (s) | chosen |")
    print("|---|---|---:|---:|---:|---:|---|")
    for conditions in ("exact", "envelope"):
        t0 = time.perf_counter()
        try:
            res = studio.solve(_with_conditions(problem, conditions), workers=workers)
        except ProblemError as exc:
            wall = time.perf_counter() - t0
            print(
                f"| {conditions} | not found | {wall:.1f} (whole solve) | | | | {str(exc).split(': ', 2)[-1][:90]}… |"
            )
            continue
        d = res.designs["tuned"]
        s = d.synthesis
        dm = min(m.modulus_margin for m in d.margins.values())
        tau = min(m.delay_margin for m in d.margins.values())
        print(
            f"| {conditions} | {s.outcome} | {s.seconds:.1f} | {s.search['candidates']} | {dm:.4f} | {tau:.4f} | "
            f"{s.natural_frequency:.3g} rad/s, damping {s.damping:g}, FIR {s.fir_length} |"
        )
    print("\nfloor: the exact synthesis <= 30 s; goals ΔM >= 0.5 and Δτ >= 0.04 s on every model\n")


def reduced(workers: int) -> None:
    import yaml

    import studio

    data = yaml.safe_load((ROOT / "problems" / "resonance_family.yaml").read_text())
    keep = {"modulus_margin": 0.45, "delay_margin": 0.035}
    data["control"]["designs"]["small"] = {"type": "reduced", "from": "tuned", "robust_over": "all", "keep": keep}
    data["report"] = {"formats": []}
    res = studio.solve(studio.parse_problem(data), workers=workers)
    r = res.designs["small"].reduction
    print("## The family's design reduced (keep ΔM >= 0.45, Δτ >= 0.035 s on every model)\n")
    print(f"degree {r.full_order} -> {r.order} (meets keep: {r.meets_keep}) in {r.seconds:.1f} s; orders searched: "
          f"{len(r.orders)}\n")  # fmt: skip
    print("| model | ΔM full | ΔM reduced | Δτ full (s) | Δτ reduced (s) |")
    print("|---|---:|---:|---:|---:|")
    for model, m in res.designs["small"].margins.items():
        f = res.designs["tuned"].margins[model]
        print(
            f"| {model} | {f.modulus_margin:.4f} | {m.modulus_margin:.4f} | {f.delay_margin:.4f} | {m.delay_margin:.4f} |"
        )
    print()


class _Captured(Exception):
    pass


def _search_data(problem):
    """The synthesis's inner-problem data as the search builds it (the search itself not run)."""
    import studio
    import studio.control.synthesis.search as search

    captured = {}

    def capture(spec, data, frequencies, engine, where):
        captured["data"], captured["frequencies"] = data, frequencies
        raise _Captured

    with mock.patch.object(search, "_searched", capture):
        try:
            studio.solve(problem)
        except _Captured:
            pass
    return captured["data"], captured["frequencies"]


def scenarios(workers: int) -> None:
    import dataclasses

    import numpy as np

    import studio
    from studio.control.synthesis.inner import Candidate, InnerProblem, closed_loop_for

    problem = studio.load_problem(ROOT / "problems" / "antiroll_bar_synthesis.yaml")
    print("## 200 scenario plants (problems/antiroll_bar_synthesis.yaml)\n")
    print("| named models | scenarios | synthesis (s) | search (s) | worst ΔM on the HOM |")
    print("|---|---|---:|---:|---:|")
    for conditions, scenario in (("exact", "envelope"), ("envelope", "envelope")):
        res = studio.solve(_with_conditions(problem, conditions), workers=workers)
        d = res.designs["tuned"]
        s = d.synthesis
        print(
            f"| {conditions} | {scenario} | {s.seconds:.1f} | {s.search['seconds']:.1f} | "
            f"{d.margins['hom'].modulus_margin:.4f} |"
        )
    data, frequencies = _search_data(_with_conditions(problem, "exact"))
    candidate = Candidate(float(frequencies[len(frequencies) // 2]), 1.0, 0.2)
    P = closed_loop_for(data, candidate)
    n = data.fir_lengths[-1]
    print(f"\none inner cone program (FIR {n}, {data.w.size} frequencies, {len(data.labels)} models):\n")
    print("| scenarios enter by | build + solve (s) | status |")
    print("|---|---:|---|")
    every = dataclasses.replace(data, scenario_rows=tuple(False for _ in data.labels))
    for label, d in (("the envelope", data), ("each scenario's own loop", every)):
        t0 = time.perf_counter()
        inner = InnerProblem(d, n, P, elastic=True, around=np.zeros(n))
        status = inner.solve()
        print(f"| {label} | {time.perf_counter() - t0:.2f} | {status} |")
    print("\nfloor: the shipped synthesis no slower than with every model on the envelope")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    family(args.workers)
    reduced(args.workers)
    scenarios(args.workers)


if __name__ == "__main__":
    from record import run_recorded

    run_recorded(main, __file__)
