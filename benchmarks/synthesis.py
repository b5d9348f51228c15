"""Issue 17's floors on problems/antiroll_bar_synthesis.yaml (2-core machine).

    python benchmarks/synthesis.py [--validation 10000] [--workers 2]

Solves the problem with its 200 scenarios and ``--validation`` held-out plants on an embedded
Dask cluster of ``--workers`` processes (and once in-process, for the search time alone), and
prints: the synthesis time (drawing the scenarios, the search, the exact scores), floor
<= 20 s; the held-out validation (P(stable), P(all goals), 95 % Wilson lower bound on
P(all goals), floor >= 0.999); and the 2 % settling time of a unit output-disturbance step on
the HOM for the synthesised and the hand-tuned robust design, measured here by the same
filter (floor: the tuned design no slower than the robust one, and within 1.5 s).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def settling(d, hom) -> float:
    """2 % settling of y + d after a unit output-disturbance step, on the sampled HOM (A, B)."""
    import numpy as np
    import scipy.signal

    A, B = hom
    AS = np.convolve(A, d.S)
    BR = np.convolve(B, d.R)
    n = max(AS.size, BR.size)
    P = np.pad(AS, (0, n - AS.size)) + np.pad(BR, (0, n - BR.size))
    y = scipy.signal.lfilter(AS, P, np.ones(2000))
    outside = np.nonzero(np.abs(y) > 0.02)[0]
    return float((outside[-1] + 1) * d.sampling_time) if outside.size else 0.0


def run(validation: int, workers: int) -> dict:
    import studio

    problem = studio.load_problem(ROOT / "problems" / "antiroll_bar_synthesis.yaml")
    designs = dict(problem.control.designs)
    designs["tuned"] = designs["tuned"].model_copy(update={"validation_samples": validation})
    problem = problem.model_copy(
        update={"control": problem.control.model_copy(update={"designs": designs}), "report": {"formats": []}}
    )
    out = {}
    for label, w in (("in-process", 1), (f"{workers} Dask workers", workers)):
        t0 = time.perf_counter()
        res = studio.solve(problem, workers=w)
        wall = time.perf_counter() - t0
        s = res.designs["tuned"].synthesis
        out[label] = {
            "wall": wall,
            "synthesis": s.scenarios["seconds"] + s.seconds,
            "search": s.search["seconds"],
            "validation": s.validation,
            "result": res,
            "synthesis_record": s,
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--validation", type=int, default=10_000)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    runs = run(args.validation, args.workers)
    for label, r in runs.items():
        s, v = r["synthesis_record"], r["validation"]
        lo = v["p_all_goals_wilson95"][0]
        print(
            f"{label}: synthesis {r['synthesis']:.2f} s (floor <= 20; scenarios {s.scenarios['seconds']:.2f} s, "
            f"search {r['search']:.2f} s over {s.search['candidates']} candidates), validation {v['seconds']:.1f} s, "
            f"whole solve {r['wall']:.1f} s"
        )
        print(
            f"  validation on {v['analysed']} held-out plants: P(stable) {v['p_stable']:.5f}, P(all goals) "
            f"{v['p_all_goals']:.5f}, Wilson 95 % lower bound {lo:.5f} (floor >= 0.999) "
            f"{'ok' if lo >= 0.999 else 'BELOW THE FLOOR'}"
        )
        w = v["worst_sample"]
        print(
            f"  worst held-out sample {w['sample']}: score {w['score']:.4f}, ΔM {w['modulus_margin']:.4f}, "
            f"Δτ {w['delay_margin']:.4f} s, |Sup| {w['sup_max_db']:.2f} dB, parameters "
            + ", ".join(f"{k} = {x:.5g}" for k, x in w["parameters"].items())
        )
    res = runs[next(iter(runs))]["result"]
    s = res.designs["tuned"].synthesis
    hom = res.designs["tuned"].plants["hom"]
    tuned, robust = settling(res.designs["tuned"], hom), settling(res.designs["robust"], hom)
    print(
        f"chosen: natural frequency {s.natural_frequency:.4g} rad/s, damping {s.damping:g}, auxiliary {s.auxiliary:g}, "
        f"FIR {s.fir_length}; scores {s.scores}"
    )
    print(
        f"disturbance settling on the HOM (2 %, unit output step): tuned {tuned:.2f} s, robust {robust:.2f} s "
        f"(floor: tuned <= robust and <= 1.5 s) {'ok' if tuned <= robust and tuned <= 1.5 else 'NOT MET'}"
    )
    b = s.scenario_bound
    print(
        f"scenario bound: N = {b['scenarios']}, d = {b['decision_variables']}, K = {b['candidates']}, "
        f"beta = {b['beta']:g}: epsilon = {b['epsilon']:.4f}"
    )


if __name__ == "__main__":
    from record import run_recorded

    run_recorded(main, __file__)
