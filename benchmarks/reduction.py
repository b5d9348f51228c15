"""Reduction benchmark: one run, a table per section. Full budgets; not part of the test suite.

    python benchmarks/reduction.py            # everything (about two minutes on 2 cores)
    python benchmarks/reduction.py --quick    # skip the per-individual libraries

Floors (issue 3): GA at the Table 1 budget <= 5 s; hybrid to the best L1 within 1e-6 in <= 2 s,
strictly better than the paper's ROM and balanced truncation; peak memory <= 500 MB; ours at
least 10x faster than scipy differential_evolution and a per-individual GA library (pygad)
for the same accuracy.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import scipy.optimize

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from studio.plant import TransferFunction, analyse_hom  # noqa: E402
from studio.problem import load_problem  # noqa: E402
from studio.problem.schema import ReductionSpec  # noqa: E402
from studio.reduction import reduce_model  # noqa: E402
from studio.reduction.fitness import BatchFitness  # noqa: E402
from studio.reduction.ga import run_ga  # noqa: E402
from studio.reduction.rom import RomParametrisation  # noqa: E402
from studio.reduction.stage import initial_range  # noqa: E402
from studio.reduction.target import (  # noqa: E402
    build_target,
    error_norms,  # noqa: E402
    rescale_tf,
)
from studio.workflows.check import prepare_plant  # noqa: E402


def table(title, header, rows):
    print(f"\n## {title}\n")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for row in rows:
        print("| " + " | ".join(str(c) for c in row) + " |")


def timed(fn, *args, **kwargs):
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="skip differential_evolution and pygad")
    args = parser.parse_args(argv)

    problem = load_problem(ROOT / "problems" / "antiroll_bar.yaml")
    plant, hom = prepare_plant(problem)
    g = plant.hom
    spec = problem.reduction
    param = RomParametrisation(2)
    target = build_target(g)  # the stage's own normalised stable part: genes live in its units
    fitness = BatchFitness.build(target.stable, param, "l1")
    accurate = lambda genes: error_norms(g, target.to_user(param.transfer_function(genes)), only="l1").l1  # noqa: E731
    lo, hi = initial_range(target.stable, param)

    # --- GA at the full Table 1 budget -------------------------------------------------
    tracemalloc.start()
    ga, ga_s = timed(run_ga, fitness, (lo, hi), spec.ga, np.random.default_rng(spec.ga.seed))
    _, ga_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    ga_l1 = accurate(ga.best)

    # --- hybrid: a short GA, then IPOPT (through the public stage) -----------------------
    short = ReductionSpec.model_validate({**spec.model_dump(), "ga": {**spec.ga.model_dump(), "generations": 60}})
    hybrid, hybrid_s = timed(reduce_model, g, hom.hankel_singular_values, short)
    full, full_s = timed(reduce_model, g, hom.hankel_singular_values, spec)
    # the best L1 we know: an independent Nelder-Mead polish of both hybrids
    starts = [
        param.from_transfer_function(rescale_tf(r.hybrid.tf, 1 / target.time_scale, 1 / target.gain_scale))
        for r in (hybrid, full)
    ]
    polished = [
        scipy.optimize.minimize(
            accurate, x, method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-13, "maxfev": 3000}
        )
        for x in starts
    ]
    best = min([p.fun for p in polished] + [hybrid.hybrid.error, full.hybrid.error])
    paper_l1 = hybrid.baselines["paper"].error
    bt_l1 = hybrid.baselines["balanced_truncation"].error

    rows = [
        [
            "GA, Table 1 budget (150 x 1500)",
            f"{ga_s:.2f}",
            ga.evaluations,
            f"{ga_l1:.10f}",
            f"{(ga_l1 - best) / best:.2e}",
        ],
        [
            "hybrid: GA 150 x 60 + IPOPT",
            f"{hybrid_s:.2f}",
            hybrid.ga_run.evaluations,
            f"{hybrid.hybrid.error:.10f}",
            f"{(hybrid.hybrid.error - best) / best:.2e}",
        ],
        [
            "hybrid: GA 150 x 1500 + IPOPT",
            f"{full_s:.2f}",
            full.ga_run.evaluations,
            f"{full.hybrid.error:.10f}",
            f"{(full.hybrid.error - best) / best:.2e}",
        ],
        ["balanced truncation", "-", "-", f"{bt_l1:.10f}", f"{(bt_l1 - best) / best:.2e}"],
        ["paper eq. (9) (printed L1 4.7147225)", "-", "-", f"{paper_l1:.10f}", f"{(paper_l1 - best) / best:.2e}"],
    ]
    table("antiroll_bar, L1, order 2", ["method", "wall s", "evaluations", "accurate L1", "rel. above best"], rows)
    print(f"\nbest L1 known: {best:.12f} (Nelder-Mead polish of the hybrids)")
    print(
        f"IPOPT (short hybrid): {hybrid.refinement.status}, {hybrid.refinement.iterations} iterations, "
        f"{hybrid.refinement.rounds} trust-region rounds, {hybrid.refinement.seconds:.3f} s"
    )
    print(f"GA peak traced memory: {ga_peak / 2**20:.1f} MB")

    # --- the same fitness, the same budget, per-individual optimisers -------------------
    if not args.quick:
        budget = spec.ga.population * (spec.ga.generations + 1)
        one = lambda x: float(fitness(np.asarray(x)[None, :])[0])  # noqa: E731
        de_pop = 15
        de_iters = budget // (de_pop * lo.size) - 1
        de, de_s = timed(
            scipy.optimize.differential_evolution,
            one,
            list(zip(lo, hi)),
            popsize=de_pop,
            maxiter=de_iters,
            polish=True,
            seed=1,
            tol=0,
            atol=0,
        )
        de_l1 = accurate(de.x)
        rows = [
            [
                "studio hybrid (GA 150 x 60 + IPOPT)",
                f"{hybrid_s:.2f}",
                hybrid.ga_run.evaluations,
                f"{hybrid.hybrid.error:.10f}",
                "1.0",
            ]
        ]
        rows.append(
            ["scipy differential_evolution + polish", f"{de_s:.2f}", de.nfev, f"{de_l1:.10f}", f"{de_s / hybrid_s:.1f}"]
        )
        try:
            import pygad

            sol_gens = spec.ga.generations
            ga_instance = pygad.GA(
                num_generations=sol_gens,
                num_parents_mating=40,
                sol_per_pop=spec.ga.population,
                num_genes=lo.size,
                fitness_func=lambda inst, x, i: -one(x),
                init_range_low=lo,
                init_range_high=hi,
                keep_elitism=spec.ga.elite,
                crossover_type="scattered",
                mutation_type="random",
                mutation_percent_genes=50,
                random_seed=1,
                suppress_warnings=True,
            )
            _, pg_s = timed(ga_instance.run)
            x, _, _ = ga_instance.best_solution()
            pg_l1 = accurate(x)
            rows.append(
                [
                    f"pygad {pygad.__version__} (same budget)",
                    f"{pg_s:.2f}",
                    budget,
                    f"{pg_l1:.10f}",
                    f"{pg_s / hybrid_s:.1f}",
                ]
            )
        except ImportError:
            rows.append(["pygad", "not installed (pip install '.[benchmark]')", "-", "-", "-"])
        table("same fitness, same budget", ["optimiser", "wall s", "evaluations", "accurate L1", "time / hybrid"], rows)

    # --- scaling ------------------------------------------------------------------------
    rng = np.random.default_rng(2026)
    rows = []
    for n in (8, 20, 50):
        hom_tf = random_stable(n, rng)
        hsv = analyse_hom(hom_tf).hankel_singular_values
        for r in (2, 3, 4):
            s = ReductionSpec(order=r, ga={"population": 150, "generations": 150, "elite": 10, "seed": 1})
            res, secs = timed(reduce_model, hom_tf, hsv, s)
            bt = res.baselines["balanced_truncation"].error
            rows.append(
                [
                    n,
                    r,
                    f"{secs:.2f}",
                    f"{res.ga.error:.5g}",
                    f"{res.hybrid.error:.5g}",
                    f"{bt:.5g}",
                    f"{hsv[r]:.4g}",
                    res.refinement.status,
                ]
            )
    table(
        "scaling: random stable HOMs (seed 2026), L1, GA 150 x 150 + IPOPT",
        ["HOM order", "ROM order", "wall s", "GA L1", "hybrid L1", "BT L1", "sigma_r+1", "IPOPT"],
        rows,
    )
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\nprocess peak RSS: {peak:.0f} MB (includes every library the studio imports)")


def random_stable(n: int, rng: np.random.Generator) -> TransferFunction:
    """A random stable, strictly proper SISO plant with n poles in 0.2..20 rad/s."""
    poles = []
    while len(poles) < n:
        w = 10 ** rng.uniform(np.log10(0.2), np.log10(20))
        if n - len(poles) >= 2 and rng.random() < 0.6:
            z = rng.uniform(0.05, 0.9)
            p = -z * w + 1j * w * np.sqrt(1 - z * z)
            poles += [p, np.conj(p)]
        else:
            poles.append(-w + 0j)
    poles = np.array(poles)
    residues = rng.normal(size=n) * np.abs(poles)
    residues = residues.astype(complex)
    for i, p in enumerate(poles):  # conjugate poles get conjugate residues
        if p.imag > 0:
            residues[i + 1] = np.conj(residues[i] + 1j * rng.normal() * abs(p))
            residues[i] = np.conj(residues[i + 1])
    num = np.zeros(n, dtype=complex)
    for i in range(n):
        num = np.polyadd(num, residues[i] * np.poly(np.delete(poles, i)))
    return TransferFunction.from_coefficients(np.real(num), np.real(np.poly(poles)))


if __name__ == "__main__":
    from record import run_recorded

    run_recorded(main, __file__)
