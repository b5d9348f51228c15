"""A genetic algorithm with MATLAB ``ga`` semantics, evaluated a whole population at a time.

One generation, as MATLAB's ``gaoptimset`` documents it:

1. rank scaling: the individual of rank k gets 1/sqrt(k), rescaled so the expectations add up
   to the number of parents needed;
2. the ``elite`` best pass unchanged;
3. of the other ``population - elite`` children, ``round(crossover_fraction * (population - elite))``
   come from crossover and the rest from mutation;
4. parents are drawn by selection on the expectations (roulette: independent spins;
   stochastic uniform: one spin of equally spaced pointers; tournament: best of k), then
   shuffled;
5. scattered crossover: a random binary mask picks each gene from one of two parents;
6. Gaussian mutation: parent + N(0, sigma_g^2) per gene, sigma_g = scale * (1 - shrink * g/G)
   times the width of the initial range of that gene.

Ranking: scores are ranked to :data:`RANK_DIGITS` significant bits (about nine decimal
digits), ties by position. A score is accurate to rounding only, and rounding differs between
BLAS kernels: two near-equal children ranked by their last bits would send the search down a
different path on another machine.

Stopping: ``generations`` reached, or the best fitness improved on average by at most
``function_tolerance`` (relative, per generation) over the last ``stall_generations``.
Table 1's "mutation fraction" has no meaning for MATLAB's Gaussian mutation (it mutates
every gene); it is recorded but not used.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from studio.problem.schema import GASettings

BatchFitness = Callable[[np.ndarray], np.ndarray]
RANK_DIGITS = 30  # binary digits of a score that decide its rank (2^-30 ~ 9e-10 relative)


@dataclass(frozen=True)
class GAResult:
    best: np.ndarray
    best_fitness: float
    history_best: np.ndarray
    history_mean: np.ndarray
    generations: int
    evaluations: int
    stop_reason: str
    population: np.ndarray | None = None  # the last generation, best first
    scores: np.ndarray | None = None


def run_ga(
    fitness: BatchFitness,
    initial_range: tuple[np.ndarray, np.ndarray],
    settings: GASettings,
    rng: np.random.Generator,
    initial_population: np.ndarray | None = None,
    on_generation: Callable[[int, int, float], None] | None = None,
) -> GAResult:
    """Minimise ``fitness`` (population (N, n) -> scores (N,)) over real genes.

    Examples
    --------
    >>> import numpy as np
    >>> from studio.problem.schema import GASettings
    >>> sphere = lambda x: np.sum(x**2, axis=1)
    >>> res = run_ga(sphere, (-np.ones(2), np.ones(2)), GASettings(population=30, generations=60, elite=2),
    ...              np.random.default_rng(0))
    >>> bool(res.best_fitness < 1e-3)
    True
    """
    lower, upper = (np.asarray(b, dtype=float) for b in initial_range)
    width = upper - lower
    n_pop, n_genes = settings.population, lower.size
    n_elite = settings.elite
    n_xover = int(round(settings.crossover_fraction * (n_pop - n_elite)))
    n_mut = n_pop - n_elite - n_xover
    n_parents = 2 * n_xover + n_mut

    pop = lower + width * rng.random((n_pop, n_genes))
    if initial_population is not None:
        seeds = np.atleast_2d(initial_population)[:n_pop]
        pop[: seeds.shape[0]] = seeds
    scores = _safe(fitness(pop))
    evaluations = n_pop
    best_hist, mean_hist = [], []
    raw = 1.0 / np.sqrt(np.arange(1, n_pop + 1))
    expectation = raw * n_parents / raw.sum()
    reason = "maximum generations"

    for gen in range(settings.generations):
        order = rank_order(scores)
        pop, scores = pop[order], scores[order]
        best_hist.append(scores[0])
        finite = scores[np.isfinite(scores)]
        mean_hist.append(finite.mean() if finite.size else np.inf)
        if on_generation is not None:
            on_generation(gen, settings.generations, float(scores[0]))
        if _stalled(best_hist, settings):
            reason = "stall generations"
            break

        parents = _select(expectation, n_parents, settings, rng)
        parents = parents[rng.permutation(n_parents)]
        p1, p2 = parents[:n_xover], parents[n_xover : 2 * n_xover]
        mask = rng.random((n_xover, n_genes)) < 0.5
        xover_kids = np.where(mask, pop[p1], pop[p2])
        sigma = settings.mutation_scale * (1 - settings.mutation_shrink * gen / settings.generations)
        mut_kids = pop[parents[2 * n_xover :]] + sigma * width * rng.standard_normal((n_mut, n_genes))

        kids = np.vstack([xover_kids, mut_kids])
        kid_scores = _safe(fitness(kids))
        evaluations += kids.shape[0]
        pop = np.vstack([pop[:n_elite], kids])
        scores = np.concatenate([scores[:n_elite], kid_scores])
    else:
        order = rank_order(scores)
        pop, scores = pop[order], scores[order]
        best_hist.append(scores[0])
        finite = scores[np.isfinite(scores)]
        mean_hist.append(finite.mean() if finite.size else np.inf)

    return GAResult(
        best=pop[0].copy(),
        best_fitness=float(scores[0]),
        history_best=np.array(best_hist),
        history_mean=np.array(mean_hist),
        generations=len(best_hist) - 1,
        evaluations=evaluations,
        stop_reason=reason,
        population=pop,
        scores=scores,
    )


def rank_order(scores: np.ndarray) -> np.ndarray:
    """Indices that sort ``scores`` by their first :data:`RANK_DIGITS` bits, ties by position.

    Examples
    --------
    >>> rank_order(np.array([2.0, 1.0 + 1e-12, 1.0, np.inf])).tolist()
    [1, 2, 0, 3]
    """
    mantissa, exponent = np.frexp(np.asarray(scores, dtype=float))
    finite = np.isfinite(scores)
    coarse = np.where(finite, np.ldexp(np.round(np.ldexp(mantissa, RANK_DIGITS)), exponent - RANK_DIGITS), scores)
    return np.argsort(coarse, kind="stable")


def _safe(scores: np.ndarray) -> np.ndarray:
    scores = np.asarray(scores, dtype=float)
    return np.where(np.isnan(scores), np.inf, scores)


def _stalled(best: list[float], settings: GASettings) -> bool:
    window = settings.stall_generations
    if len(best) <= window:
        return False
    old, new = best[-1 - window], best[-1]
    if not np.isfinite(old):
        return False
    return (old - new) / (window * max(abs(new), 1.0)) <= settings.function_tolerance


def _select(expectation: np.ndarray, n: int, settings: GASettings, rng: np.random.Generator) -> np.ndarray:
    """Indices (into the rank-sorted population) of ``n`` parents."""
    if settings.selection == "tournament":
        entrants = rng.integers(0, expectation.size, size=(n, settings.tournament_size))
        return entrants.min(axis=1)  # a lower index is a better rank
    wheel = np.cumsum(expectation)
    total = wheel[-1]
    if settings.selection == "roulette":
        spins = rng.random(n) * total
    else:  # stochastic uniform
        step = total / n
        spins = rng.random() * step + step * np.arange(n)
    return np.minimum(np.searchsorted(wheel, spins, side="right"), expectation.size - 1)
