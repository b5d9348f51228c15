"""Performance benchmark (issue 10): the table of floors, measured in one run on this machine.

    python benchmarks/performance.py            # everything (about eight minutes on 2 cores)
    python benchmarks/performance.py --quick    # skip the optimiser comparison

Every timing of a "new process" starts a fresh Python interpreter (imports and any JIT
compilation or cache loading included). The baseline column re-runs the previous
implementation where it can still run (the numpy GA fitness is kept below for that purpose);
elsewhere it quotes the figure measured before this issue's changes.

The comparison with scipy differential_evolution, pygad, DEAP and pymoo (``pip install
'.[benchmark]'``) measures the time to reach an accurate L1 within 1e-3 of the best known
value: (A) each library minimising the accurate L1 itself, per individual (the internal GA
fitness's own minimiser is 0.05 above the best, so no optimiser of that fitness alone can get
there); (B) each library on studio's internal GA fitness (vectorised where the library allows),
time to bring that fitness within 1e-3 (relative) of its own best known value.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy.optimize

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
from reduction import table  # noqa: E402 - the reduction benchmark's markdown table printer

PROBLEM = ROOT / "problems" / "antiroll_bar.yaml"
CAP = 60.0  # s per library and table in the comparison


def new_process(code: str, env: dict | None = None) -> dict:
    """Run ``code`` in a fresh interpreter; it prints one JSON line."""
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
        env={**os.environ, **(env or {})},
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


GA_CODE = """
import json, sys, time
import numpy as np
sys.path.insert(0, {root!r})
from studio.problem import load_problem
from studio.workflows.check import prepare_plant
from studio.reduction.fitness import BatchFitness
from studio.reduction.ga import run_ga
from studio.reduction.rom import RomParametrisation
from studio.reduction.stage import initial_range
from studio.reduction.target import build_target
baseline = {baseline!r}
if baseline:
    sys.path.insert(0, {bench!r})
    from performance import numpy_l1
    BatchFitness._l1 = numpy_l1
problem = load_problem({problem!r})
plant, _ = prepare_plant(problem)
stable = build_target(plant.hom).stable
param = RomParametrisation(2)
t0 = time.perf_counter()
fitness = BatchFitness.build(stable, param, "l1")
res = run_ga(fitness, initial_range(stable, param), problem.reduction.ga, np.random.default_rng(problem.reduction.ga.seed))
print(json.dumps({{"seconds": time.perf_counter() - t0, "best": res.best_fitness, "evaluations": res.evaluations}}))
"""


def numpy_l1(self, poles, residues):
    """The GA's L1 fitness before issue 10: a complex running product over (N, modes, samples)."""
    terms = np.empty(poles.shape + self.t.shape, dtype=complex)
    terms[:, :, 0] = residues
    terms[:, :, 1:] = np.exp(poles * (self.t[1] - self.t[0]))[:, :, None]
    np.cumprod(terms, axis=2, out=terms)
    g_rom = terms.real.sum(axis=1)
    body = np.abs(self.g_hom[None, :] - g_rom) @ self.weights
    decay = -poles.real
    return body + np.sum(np.abs(residues) * np.exp(-decay * self.t[-1]) / decay, axis=1)


def ga_rows(repeat: int):
    def run(baseline=False, env=None):
        code = GA_CODE.format(root=str(ROOT), bench=str(ROOT / "benchmarks"), problem=str(PROBLEM), baseline=baseline)
        return new_process(code, env)

    run()  # make sure the kernel cache exists (a first run after installation compiles it)
    warm = [run() for _ in range(repeat)]
    with tempfile.TemporaryDirectory() as cache:
        cold = run(env={"NUMBA_CACHE_DIR": cache})  # an empty cache: the kernel is compiled in this process
    base = [run(baseline=True) for _ in range(max(1, repeat // 2))]
    same = all(w["best"] == warm[0]["best"] for w in warm)
    return warm, cold, base, same


def hybrid_rows(repeat: int):
    from studio.plant import TransferFunction
    from studio.problem import load_problem
    from studio.problem.schema import ReductionSpec
    from studio.reduction import reduce_model
    from studio.workflows.check import prepare_plant

    problem = load_problem(PROBLEM)
    plant, hom = prepare_plant(problem)
    spec = problem.reduction
    short = ReductionSpec.model_validate({**spec.model_dump(), "ga": {**spec.ga.model_dump(), "generations": 60}})
    times, errors = [], []
    for _ in range(repeat + 1):
        g = TransferFunction.from_coefficients(plant.hom.num, plant.hom.den)  # fresh: no cached realisation
        t0 = time.perf_counter()
        r = reduce_model(g, hom.hankel_singular_values, short)
        times.append(time.perf_counter() - t0)
        errors.append(r.hybrid.error)
    return times[1:], errors[-1], r


def best_known_l1(reduction) -> tuple[float, object]:
    """The best accurate L1 we know: an independent Nelder-Mead polish of the hybrid."""
    from studio.plant import TransferFunction  # noqa: F401
    from studio.problem import load_problem
    from studio.reduction.rom import RomParametrisation
    from studio.reduction.target import build_target, error_norms, rescale_tf
    from studio.workflows.check import prepare_plant

    plant, _ = prepare_plant(load_problem(PROBLEM))
    g = plant.hom
    target = build_target(g)
    param = RomParametrisation(2)

    def accurate(genes):
        try:
            value = error_norms(g, target.to_user(param.transfer_function(genes)), only="l1").l1
        except Exception:  # noqa: BLE001 - a failed evaluation is a bad point for the optimisers
            return np.inf
        return float(value) if value is not None and np.isfinite(value) else np.inf

    x0 = param.from_transfer_function(rescale_tf(reduction.hybrid.tf, 1 / target.time_scale, 1 / target.gain_scale))
    polished = scipy.optimize.minimize(
        accurate, x0, method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-13, "maxfev": 3000}
    )
    return min(polished.fun, reduction.hybrid.error), accurate


def median(xs):
    return statistics.median(xs)


def cli_time(args: list[str], repeat: int, out: Path | None = None) -> list[float]:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "studio", *args], check=True, capture_output=True, cwd=ROOT)
        times.append(time.perf_counter() - t0)
    return times


REPORT_CODE = """
import json, sys, time
from pathlib import Path
sys.path.insert(0, {root!r})
t0 = time.perf_counter()
from studio.report import write_report
from studio.results import read_results
results = read_results(json.loads(Path({results!r}).read_text()))
t1 = time.perf_counter()
split = write_report(results, Path({out!r}))
print(json.dumps({{"seconds": time.perf_counter() - t1, "import": t1 - t0, **split}}))
"""


# ----------------------------------------------------------------------------------- comparison


class Trace:
    """Best-so-far (time, genes, value) of one optimiser run, from its own callbacks."""

    def __init__(self):
        self.t0 = time.perf_counter()
        self.points = []
        self.best = np.inf

    def offer(self, genes, value):
        if value < self.best:
            self.best = float(value)
            self.points.append((time.perf_counter() - self.t0, np.array(genes, dtype=float), float(value)))

    def elapsed(self):
        return time.perf_counter() - self.t0

    def time_to(self, target) -> float | None:
        return next((t for t, _, v in self.points if v <= target), None)


def run_de(f_batch, lo, hi, trace, seed=1):
    def cb(intermediate_result):  # scipy passes the OptimizeResult to a parameter of this name
        trace.offer(intermediate_result.x, intermediate_result.fun)
        return trace.elapsed() > CAP or trace.best <= trace.stop_at

    res = scipy.optimize.differential_evolution(
        lambda X: f_batch(np.atleast_2d(X.T)),
        list(zip(lo, hi)),
        vectorized=True,
        updating="deferred",
        popsize=15,
        strategy="best1bin",
        mutation=(0.5, 1.0),
        recombination=0.9,
        maxiter=100000,
        tol=0,
        atol=0,
        polish=True,
        seed=seed,
        callback=cb,
    )
    trace.offer(res.x, res.fun)


def run_pygad(f_batch, lo, hi, trace, seed=1):
    import pygad

    def fitness(inst, X, idx):
        return list(-f_batch(np.atleast_2d(X)))

    def on_generation(inst):
        x, fit, _ = inst.best_solution(inst.last_generation_fitness)
        trace.offer(x, -fit)
        return "stop" if trace.elapsed() > CAP or trace.best <= trace.stop_at else None

    ga = pygad.GA(
        num_generations=100000,
        num_parents_mating=60,
        sol_per_pop=150,
        num_genes=lo.size,
        fitness_func=fitness,
        fitness_batch_size=150,
        init_range_low=lo,
        init_range_high=hi,
        keep_elitism=10,
        parent_selection_type="tournament",
        K_tournament=3,
        crossover_type="scattered",
        mutation_type="random",
        mutation_percent_genes=50,
        random_mutation_min_val=-0.1 * (hi - lo).max(),
        random_mutation_max_val=0.1 * (hi - lo).max(),
        random_seed=seed,
        on_generation=on_generation,
        suppress_warnings=True,
    )
    ga.run()


def run_deap(f_batch, lo, hi, trace, seed=1):
    import random

    from deap import base, creator, tools

    random.seed(seed)
    if not hasattr(creator, "FitnessMin"):
        creator.create("FitnessMin", base.Fitness, weights=(-1.0,))
        creator.create("Individual", list, fitness=creator.FitnessMin)
    tb = base.Toolbox()
    rng = np.random.default_rng(seed)
    pop = [creator.Individual(lo + (hi - lo) * rng.random(lo.size)) for _ in range(150)]
    sigma = list(0.1 * (hi - lo))

    def evaluate(inds):
        values = f_batch(np.array(inds, dtype=float))
        for ind, v in zip(inds, values):
            ind.fitness.values = (float(v) if np.isfinite(v) else 1e300,)

    tb.register("mate", tools.cxBlend, alpha=0.5)
    tb.register("mutate", tools.mutGaussian, mu=0.0, sigma=sigma, indpb=0.5)
    tb.register("select", tools.selTournament, tournsize=3)
    evaluate(pop)
    while trace.elapsed() <= CAP:
        elite = tools.selBest(pop, 10)
        kids = [tb.clone(k) for k in tb.select(pop, len(pop) - 10)]
        for a, b in zip(kids[::2], kids[1::2]):
            if random.random() < 0.8:
                tb.mate(a, b)
                del a.fitness.values, b.fitness.values
        for k in kids:
            if random.random() < 0.2:
                tb.mutate(k)
                del k.fitness.values
        invalid = [k for k in kids if not k.fitness.valid]
        if invalid:
            evaluate(invalid)
        pop = elite + kids
        best = tools.selBest(pop, 1)[0]
        trace.offer(best, best.fitness.values[0])
        if trace.best <= trace.stop_at:
            break


def run_pymoo(f_batch, lo, hi, trace, seed=1):
    from pymoo.algorithms.soo.nonconvex.ga import GA
    from pymoo.core.callback import Callback
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    class L1(Problem):
        def __init__(self):
            super().__init__(n_var=lo.size, n_obj=1, xl=lo - 2 * (hi - lo), xu=hi + 2 * (hi - lo))

        def _evaluate(self, X, out, *args, **kwargs):
            v = f_batch(np.atleast_2d(X))
            out["F"] = np.where(np.isfinite(v), v, 1e300)

    class Record(Callback):
        def notify(self, algorithm):
            opt = algorithm.opt[0]
            trace.offer(opt.X, opt.F[0])
            if trace.elapsed() > CAP or trace.best <= trace.stop_at:
                algorithm.termination.force_termination = True

    minimize(
        L1(), GA(pop_size=150, eliminate_duplicates=True), ("time", CAP), seed=seed, callback=Record(), verbose=False
    )


LIBRARIES = {
    "scipy differential_evolution (vectorised, polish)": run_de,
    "pygad (batch fitness)": run_pygad,
    "DEAP (batch evaluation)": run_deap,
    "pymoo GA (vectorised problem)": run_pymoo,
}


def compare(f_batch, lo, hi, target, ours_seconds, label):
    rows = []
    for name, runner in LIBRARIES.items():
        trace = Trace()
        trace.stop_at = target
        try:
            runner(f_batch, lo, hi, trace)
        except ImportError:
            rows.append([name, "not installed (pip install '.[benchmark]')", "-", "-"])
            continue
        reached = trace.time_to(target)
        if reached is None:
            rows.append(
                [
                    name,
                    f"not reached in {trace.elapsed():.1f} s",
                    f"{trace.best:.10g}",
                    f"> {trace.elapsed() / ours_seconds:.0f}x",
                ]
            )
        else:
            rows.append([name, f"{reached:.2f}", f"{trace.best:.10g}", f"{reached / ours_seconds:.0f}x"])
        print(f"  {' | '.join(str(c) for c in rows[-1])}", flush=True)
    table(label, ["optimiser", "time to target (s)", "best value reached", "vs studio"], rows)
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="skip the optimiser comparison")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--compare-only", action="store_true", help="only the optimiser comparison")
    args = parser.parse_args(argv)
    n = args.repeat
    print(f"machine: {os.cpu_count()} cores; python {sys.version.split()[0]}; medians of {n} unless said")

    hybrid_times, hybrid_error, reduction = hybrid_rows(n + 2)
    best, accurate = best_known_l1(reduction)
    if args.compare_only:
        return comparison(hybrid_times, reduction, best, accurate, None)
    warm, cold, base, same = ga_rows(n)

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "antiroll_bar"
        solve = []
        for _ in range(n):
            t0 = time.perf_counter()
            subprocess.run(
                [sys.executable, "-m", "studio", "solve", str(PROBLEM), "--out", str(out)],
                check=True,
                capture_output=True,
                cwd=ROOT,
            )
            solve.append(time.perf_counter() - t0)
        stages = json.loads((out / "results.json").read_text())["provenance"]["seconds"]
        reports = [
            new_process(REPORT_CODE.format(root=str(ROOT), results=str(out / "results.json"), out=str(out)))
            for _ in range(n)
        ]
    helps = cli_time(["--help"], n + 2)
    checks = cli_time(["check", str(PROBLEM)], n + 2)

    ga_s = median([w["seconds"] for w in warm])
    rep = sorted(reports, key=lambda r: r["seconds"])[len(reports) // 2]
    rows = [
        [
            "GA, Table 1 budget (150 x 1500), new process, kernel cache present",
            f"{median([b['seconds'] for b in base]):.2f} (numpy fitness)",
            f"{ga_s:.2f}",
            "<= 1.5",
            "yes" if ga_s <= 1.5 else "NO",
        ],
        [
            "... same, empty kernel cache (compiled in the process)",
            "-",
            f"{cold['seconds']:.2f}",
            "<= 1.5",
            "yes" if cold["seconds"] <= 1.5 else "NO",
        ],
        [
            "hybrid (GA 150 x 60 + IPOPT), to within 1e-6 of the best L1",
            f"{median(hybrid_times):.2f} ({(hybrid_error - best) / best:.1e} above)",
            "<= 0.4",
            "yes" if median(hybrid_times) <= 0.4 and hybrid_error - best <= 1e-6 else "NO",
        ],
        [
            "report rendering (HTML + PDF), new process, imports excluded",
            f"{rep['seconds']:.2f} (of which Typst {rep.get('report_pdf', 0):.2f})",
            "<= 2.5",
            "yes" if rep["seconds"] <= 2.5 else "NO",
        ],
        [
            "whole `studio solve problems/antiroll_bar.yaml`, new process",
            f"{median(solve):.2f}",
            "<= 6",
            "yes" if median(solve) <= 6 else "NO",
        ],
        ["`studio --help`", f"{median(helps):.2f}", "<= 0.5", "yes" if median(helps) <= 0.5 else "NO"],
        [
            "`studio check problems/antiroll_bar.yaml`",
            f"{median(checks):.2f}",
            "<= 0.8",
            "yes" if median(checks) <= 0.8 else "NO",
        ],
    ]
    table("floors (antiroll_bar)", ["figure", "measured", "floor", "met"], rows)
    print(
        f"\nGA best internal fitness identical across runs: {same}; internal best {warm[0]['best']:.12g} "
        f"(numpy baseline {base[0]['best']:.12g}); hybrid L1 {hybrid_error:.12f}; best known {best:.12f}"
    )
    print("stages of the last solve (s): " + ", ".join(f"{k} {v:.2f}" for k, v in stages.items()))

    if not args.quick:
        comparison(hybrid_times, reduction, best, accurate, warm[0]["best"])


def comparison(hybrid_times, reduction, best, accurate, ga_best):
    if True:
        from studio.problem import load_problem
        from studio.reduction.fitness import BatchFitness
        from studio.reduction.rom import RomParametrisation
        from studio.reduction.stage import initial_range
        from studio.reduction.target import build_target
        from studio.workflows.check import prepare_plant

        plant, _ = prepare_plant(load_problem(PROBLEM))
        stable = build_target(plant.hom).stable
        param = RomParametrisation(2)
        lo, hi = initial_range(stable, param)
        ours = median(hybrid_times)
        compare(
            lambda X: np.array([accurate(x) for x in X]),
            lo,
            hi,
            best + 1e-3,
            ours,
            f"(A) time to an accurate L1 within 1e-3 of {best:.6f}; studio's hybrid: {ours:.2f} s",
        )
        fitness = BatchFitness.build(stable, param, "l1")
        internal_best = min(
            ga_best if ga_best is not None else np.inf,
            scipy.optimize.minimize(
                lambda x: fitness(x[None])[0],
                param.from_transfer_function(
                    __import__("studio.reduction.target", fromlist=["rescale_tf"]).rescale_tf(
                        reduction.hybrid.tf,
                        1 / build_target(plant.hom).time_scale,
                        1 / build_target(plant.hom).gain_scale,
                    )
                ),
                method="Nelder-Mead",
                options={"xatol": 1e-12, "fatol": 1e-15, "maxfev": 20000},
            ).fun,
        )
        target = internal_best * (1 + 1e-3)
        from studio.reduction.ga import run_ga

        problem = load_problem(PROBLEM)
        stamps = []
        t0 = time.perf_counter()
        run_ga(
            fitness,
            (lo, hi),
            problem.reduction.ga,
            np.random.default_rng(problem.reduction.ga.seed),
            on_generation=lambda g, G, b: stamps.append((time.perf_counter() - t0, b)),
        )
        ours_internal = next((t for t, b in stamps if b <= target), None)
        if ours_internal is None:
            print(f"\nstudio's GA did not bring the internal fitness within 1e-3 of {internal_best:.8g}")
        else:
            compare(
                fitness,
                lo,
                hi,
                target,
                ours_internal,
                f"(B) time to the internal GA fitness within 1e-3 (relative) of {internal_best:.8g}; studio's GA: {ours_internal:.3f} s",
            )


if __name__ == "__main__":
    from record import run_recorded

    run_recorded(main, __file__)
