"""Plants drawn from the uncertainty section for a synthesis: its scenarios and its held-out validation.

Both are drawn with the section's sampling and distributions, from seeds derived from its
``seed`` (one for the scenarios, another for the validation: the held-out plants are
independent of the ones the design saw). A grid section is drawn by Latin hypercube here: a
scenario program needs independent draws.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from studio.control.synthesis.search import ScenarioPlant
from studio.control.synthesis.synthesis_scores import goal_scores
from studio.errors import ProblemError
from studio.infra.engine import LOCAL, Engine
from studio.model.rules import goal_met
from studio.problem.schema import Problem
from studio.uncertainty.coefficients import coefficient_set
from studio.uncertainty.parameters import parameter_space, sampled_polynomials
from studio.uncertainty.sampling import draw_samples

SCENARIOS, VALIDATION = 1, 2


def derived_seed(seed: int, purpose: int) -> int:
    """A seed for one purpose, independent of the section's own stream and of the other purpose's."""
    return int(np.random.SeedSequence([int(seed), 17, purpose]).generate_state(1, np.uint64)[0] >> np.uint64(1))


def draw(problem: Problem, count: int, purpose: int) -> tuple[int, list[str], np.ndarray]:
    """(seed, parameter names, values one row per plant) of ``count`` plants for ``purpose``."""
    spec = problem.uncertainty
    assert spec is not None  # scenarios are drawn only for a problem with uncertainty
    seed = derived_seed(spec.seed, purpose)
    sampling = "latin_hypercube" if spec.sampling == "grid" else spec.sampling
    own = spec.model_copy(update={"samples": int(count), "seed": seed, "sampling": sampling, "points": None})
    names, values = draw_samples(own, parameter_space(problem), coefficient_set(problem))
    return seed, names, values


def scenario_plants(problem: Problem, count: int) -> tuple[int, tuple[ScenarioPlant, ...]]:
    """``count`` perturbed plants, ZOH-sampled at the control sampling time (a non-physical draw is skipped)."""
    seed, names, values = draw(problem, count, SCENARIOS)
    out = []
    for i, row in enumerate(values):
        try:
            out.append(scenario_plant(problem, i, dict(zip(names, map(float, row)))))
        except ProblemError:
            continue
    return seed, tuple(out)


def scenario_plant(problem: Problem, index: int, parameters: dict, frequency: float | None = None) -> ScenarioPlant:
    """The plant at ``parameters`` (name -> value), ZOH-sampled at the control sampling time;
    ProblemError where those values are not physical."""
    A, B = sampled_polynomials(problem, parameters)
    return ScenarioPlant(index=index, parameters=dict(parameters), A=A, B=B, frequency=frequency)


def validate(
    problem: Problem, name: str, controller, goals: dict, samples: int, targets: dict, engine: Engine = LOCAL
) -> dict:
    """The design checked on ``samples`` held-out plants on the sweep engine (:func:`run_chunk`).

    Returns P(stable) and P(all goals) with 95 % Wilson intervals and the worst sample."""
    from studio.uncertainty.analysis import build_context
    from studio.uncertainty.engine import chunk_bounds, run_chunk
    from studio.uncertainty.summary import wilson_interval

    t0 = time.perf_counter()
    seed, names, values = draw(problem, samples, VALIDATION)
    context = build_context(problem, {name: controller}, targets)
    bounds = chunk_bounds(values.shape[0])
    chunks = engine.starmap(run_chunk, [(context, a, values[a:b], seed) for a, b in bounds], retries=3)
    rows = [r for c in chunks for r in c.rows]
    analysed = [r for r in rows if r["error"] is None]
    stable = [r for r in analysed if r[f"{name}.stable"]]
    met, worst, worst_score = 0, None, np.inf
    for r in analysed:
        scores = goal_scores(_Row(r, name), goals)
        lowest = min(scores.values()) if scores else 1.0
        met += goal_met(lowest)
        if lowest < worst_score:
            worst_score, worst = lowest, r
    n = len(analysed)
    out: dict[str, Any] = {
        "samples": samples,
        "analysed": n,
        "failed": len(rows) - n,
        "seed": seed,
        "stable": len(stable),
        "p_stable": len(stable) / n if n else None,
        "p_stable_wilson95": list(wilson_interval(len(stable), n)),
        "all_goals": int(met),
        "p_all_goals": met / n if n else None,
        "p_all_goals_wilson95": list(wilson_interval(int(met), n)),
        "seconds": time.perf_counter() - t0,
        "engine": engine.kind,
    }
    if worst is not None:
        out["worst_sample"] = {
            "sample": int(worst["sample"]),
            "parameters": {k: float(values[worst["sample"], j]) for j, k in enumerate(names)},
            "score": float(worst_score),
            "stable": bool(worst[f"{name}.stable"]),
            **{
                k: worst.get(f"{name}.{k}")
                for k in ("modulus_margin", "delay_margin", "sup_max_db", "disturbance_rejection_time")
            },
        }
    return out


class _Row:
    """A sweep row seen as a loop analysis (for :func:`goal_scores`)."""

    def __init__(self, row: dict, name: str):
        self.stable = bool(row[f"{name}.stable"])
        self.modulus_margin = row.get(f"{name}.modulus_margin")
        self.delay_margin = row.get(f"{name}.delay_margin")
        self.sup_max_db = row.get(f"{name}.sup_max_db")
