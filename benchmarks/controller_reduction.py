"""Controller order reduction benchmark (issue 26) on ``problems/antiroll_bar.yaml``.

    python benchmarks/controller_reduction.py [--criteria output_matching input_matching]

Floors (2 cores): the robust design (degree 8) reduced to degree 3 with ΔM >= 0.5 and
Δτ >= 0.1 s on the ROM and the HOM, the HOM's disturbance rejection time (to the true steady
state, ±2 % of the disturbance) within 10 % of the full controller's, in <= 5 s; ``order: auto`` over orders 1-7 in <= 20 s. The seconds are the
reduction's own (``reduction.seconds``: the descent, its baselines and exact checks); the solve
around it (plant reduction, robust design, simulations) is printed apart.

Beside them, each baseline at degree 3 (truncation, balanced truncation, weighted balanced
truncation): its criterion and whether it keeps the margins on both models.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from studio.api.problems import load_problem, parse_problem  # noqa: E402
from studio.api.solving import solve  # noqa: E402

KEEP = {"modulus_margin": 0.5, "delay_margin": 0.1}


def problem_with_reductions(criterion: str):
    data = load_problem(ROOT / "problems" / "antiroll_bar.yaml").model_dump(exclude_none=True, by_alias=True)
    designs = data["control"]["designs"]
    for name, order in (("reduced_3", 3), ("reduced_auto", "auto")):
        designs[name] = {"type": "reduced", "from": "robust", "order": order, "criterion": criterion, "keep": KEEP,
                         "robust_over": ["rom", "hom"]}  # fmt: skip
    data["report"] = {"formats": []}
    return parse_problem(data)


def rejection_time(design) -> float | None:
    return design.simulation["hom"]["disturbed"].metrics.disturbance_rejection_time


def main(argv=None) -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--criteria", nargs="+", default=["output_matching", "input_matching"])
    args = parser.parse_args(argv)
    print("| criterion | design | order | criterion value | ΔM ROM / HOM | Δτ ROM / HOM (s) | HOM rejection time (s) "
          "| vs full | reduction (s) | floor |")  # fmt: skip
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for criterion in args.criteria:
        t0 = time.perf_counter()
        res = solve(problem_with_reductions(criterion))
        total = time.perf_counter() - t0
        full = res.designs["robust"]
        t_full = rejection_time(full)
        print(f"| {criterion} | robust (full) | {max(full.R.size, full.S.size) - 1} | 0 | "
              f"{full.margins['rom'].modulus_margin:.4f} / {full.margins['hom'].modulus_margin:.4f} | "
              f"{full.margins['rom'].delay_margin:.4f} / {full.margins['hom'].delay_margin:.4f} | {t_full:.2f} | | | |")  # fmt: skip
        for name, floor in (("reduced_3", 5.0), ("reduced_auto", 20.0)):
            d = res.designs[name]
            r = d.reduction
            m = r.margins
            t = rejection_time(d)
            ok = r.meets_keep and r.seconds <= floor and t is not None and t <= 1.1 * t_full
            print(f"| {criterion} | {name} | {r.order} | {r.criterion_value:.4g} | "
                  f"{m['rom']['modulus_margin']:.4f} / {m['hom']['modulus_margin']:.4f} | "
                  f"{m['rom']['delay_margin']:.4f} / {m['hom']['delay_margin']:.4f} | {_s(t)} | "
                  f"{_vs(t, t_full)} | {r.seconds:.2f} | ≤ {floor:g} s {'✓' if ok else '✗'} |")  # fmt: skip
        print(f"\n{criterion}: whole solve {total:.1f} s; baselines at degree 3:")
        for label, b in res.designs["reduced_3"].reduction.baselines.items():
            text = (f"criterion {b['criterion_value']:.4g}, keeps the margins: {b['meets_keep']}" if b["available"]
                    else f"not available ({b['note']})")  # fmt: skip
            print(f"  {label}: {text}")
        auto = res.designs["reduced_auto"].reduction
        print(f"  each order's disturbance rejection (s, to the true steady state), full design ROM {_s(auto.full_margins['rom']['rejection_time'])} / HOM {_s(auto.full_margins['hom']['rejection_time'])}, bound {auto.keep['rejection_time']}:")  # fmt: skip
        for o in auto.orders:
            times = " / ".join(_s(o["margins"][k]["rejection_time"]) for k in ("rom", "hom"))
            print(f"    order {o['order']}: criterion {o['criterion_value']:.4g}, rejection ROM / HOM {times}, meets keep {o['meets_keep']}")  # fmt: skip
        print()


def _s(t) -> str:
    return "not settled" if t is None else f"{t:.2f}"


def _vs(t, full) -> str:
    return "" if t is None or not full else f"{100 * (t / full - 1):+.1f} %"


if __name__ == "__main__":
    from record import run_recorded

    run_recorded(main, __file__)
