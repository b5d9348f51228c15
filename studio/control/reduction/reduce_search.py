"""One order of a controller reduction: the GA, IPOPT, and the exact choice among them and the starts."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from studio.control.reduction.reduce_baselines import baselines, free_part
from studio.control.reduction.reduce_ipopt import refine_controller
from studio.control.reduction.reduce_rst import PENALTY, Fitness, Structure, Task, Verdict, equation_error_start, verify
from studio.reduction.ga import run_ga

RUNNERS_UP = 8  # the GA's best individuals (feasible on the grid) checked exactly where those before them miss keep


@dataclass(frozen=True)
class Search:
    """The reduced controller of one order, and how it was found."""

    order: int
    R: np.ndarray
    S: np.ndarray
    criterion_value: float
    verdict: Verdict
    source: str  # ga, ipopt, or the baseline it fell back to
    generations: int
    evaluations: int
    ipopt_iterations: int
    ipopt_status: str | None
    seconds: float


def search_order(task: Task, structure: Structure, starts: dict[str, np.ndarray], rng: np.random.Generator) -> Search:
    """The GA from ``starts`` (name -> free coefficients, e.g. the baselines), then IPOPT; the best
    controller that meets ``keep`` exactly among the GA's, IPOPT's and the starts (the least
    criterion where none does)."""
    t0 = time.perf_counter()
    scale = _scale(starts, structure.size)
    fitness = Fitness(task, structure, scale)
    seeds = np.array([c / scale for c in starts.values()])
    centre = seeds[0]
    half = 1.5 * np.maximum(np.ptp(seeds, axis=0), 1.0)
    ga = run_ga(fitness, (centre - half, centre + half), task.ga, rng, initial_population=seeds)
    candidates = {"ga": ga.best * scale, **starts}
    assert ga.population is not None and ga.scores is not None
    runners_up = ga.population[1:RUNNERS_UP][ga.scores[1:RUNNERS_UP] < PENALTY]  # feasible on the grid
    candidates.update({f"ga {i + 2}": g * scale for i, g in enumerate(runners_up)})
    iterations, status = 0, None
    if task.refine:
        refined, iterations, status = refine_controller(task, structure, ga.best, scale)
        candidates = {"ipopt": refined, **candidates}
    R, S, source, verdict = _best(task, structure, candidates, ga.best * scale)
    return Search(
        order=structure.order,
        R=R,
        S=S,
        criterion_value=task.criterion_value(R, S),
        verdict=verdict,
        source=source,
        generations=ga.generations,
        evaluations=ga.evaluations,
        ipopt_iterations=iterations,
        ipopt_status=status,
        seconds=time.perf_counter() - t0,
    )


def _scale(starts: dict[str, np.ndarray], size: int) -> np.ndarray:
    """Per coefficient, the largest magnitude among the starts (at least a tenth of their mean)."""
    C = np.abs(np.array(list(starts.values()))).reshape(-1, size)
    big = C.max(axis=0)
    return np.maximum(big, 0.1 * max(float(big.mean()), 1e-300))


def _best(task: Task, structure: Structure, candidates: dict, ga_point: np.ndarray):
    """The candidate of least criterion that meets ``keep`` (checked exactly, in the order of the
    criterion, so that only the winner and those before it are analysed); a refined point that
    misses ``keep`` is pulled back towards the GA's by halving. None meets it: the least criterion."""
    ranked = sorted(
        ((task.criterion_value(*structure.controller(c)), name, c) for name, c in candidates.items()),
        key=lambda item: (not np.isfinite(item[0]), item[0]),
    )
    first = None
    for _, name, c in ranked:
        R, S = structure.controller(c)
        verdict = verify(task, R, S)
        if not verdict.meets and name == "ipopt":
            for t in (0.5, 0.25, 0.125, 0.0625):
                R, S = structure.controller(ga_point + t * (c - ga_point))
                verdict = verify(task, R, S)
                if verdict.meets:
                    break
        if verdict.meets:
            return R, S, name, verdict
        first = first or (R, S, name, verdict)
    assert first is not None
    return first


@dataclass(frozen=True)
class ReductionOutcome:
    """The chosen reduced controller, every order tried, and the baselines at the chosen order."""

    chosen: Search
    orders: tuple[Search, ...]
    baselines: dict  # name -> {"criterion_value", "meets_keep", "margins"} or {"note"}
    full_degree: int
    full_margins: dict  # the full controller's own margins (Verdict.entry) on the keep models
    notes: tuple[str, ...]
    seconds: float


def reduce_rst(task: Task, order: int | str, rng: np.random.Generator) -> ReductionOutcome:
    """The reduced controller of ``order``, or for ``"auto"`` the least order that meets ``keep``
    (and the criterion budget).

    The search descends one degree at a time from the full controller (:func:`_descend`); for
    ``auto`` down to max(1, deg H_R, deg H_S), then each order above the least acceptable one that
    missed is searched again from that controller, padded (:func:`_repaired`): the same loop, so
    it meets ``keep``, and every order above the one kept is shown meeting it. A fixed order is
    reached whatever the orders above it met, and a miss of ``keep`` said.
    """
    t0 = time.perf_counter()
    full_degree = max(task.R.size, task.S.size) - 1
    lowest = max(1, task.H_R.size - 1, task.H_S.size - 1)
    if isinstance(order, int) and order < lowest:
        raise ValueError(f"order {order} is below the fixed parts' degree {lowest} (H_R, H_S are kept exactly)")
    notes: list[str] = []
    full = verify(task, task.R, task.S)
    searches = _descend(task, order if isinstance(order, int) else lowest, rng)
    if order == "auto":
        met = [s for s in searches if _acceptable(task, s)]
        if met:
            chosen = met[-1]
            searches = _repaired(task, searches, chosen, rng, notes)
            below = [s for s in searches if s.order < chosen.order]
            if below:
                notes.append(
                    f"order {below[0].order} {_missed(task, below[0])}: {chosen.order} is the least order kept"
                )
        else:
            chosen = Search(full_degree, task.R, task.S, 0.0, full, "full", 0, 0, 0, None, 0.0)
            notes.append(f"no order below {full_degree} meets keep (and the budget): the full controller is kept")
    else:
        chosen = searches[-1]
        if not chosen.verdict.meets:
            notes.append(f"the controller of order {order} does not meet keep on every model")
    table = _baseline_table(task, Structure(chosen.order, task.H_R, task.H_S)) if chosen.source != "full" else {}
    return ReductionOutcome(
        chosen=chosen,
        orders=tuple(searches),
        baselines=table,
        full_degree=full_degree,
        full_margins=full.entry(),
        notes=tuple(notes),
        seconds=time.perf_counter() - t0,
    )


def _descend(task: Task, bottom: int, rng: np.random.Generator) -> list[Search]:
    """Every order from the full degree - 1 down to ``bottom``, each started from the equation-error
    fit, the full controller's baselines (so that none of them, where it meets ``keep``, is closer
    than the result) and the baselines of the last controller that met ``keep``."""
    full_degree = max(task.R.size, task.S.size) - 1
    searches: list[Search] = []
    R, S, source = task.R, task.S, full_degree
    for k in range(full_degree - 1, bottom - 1, -1):
        structure = Structure(k, task.H_R, task.H_S)
        starts = {"equation_error": equation_error_start(task, structure)}
        if task.criterion == "input_matching":  # the output's fit keeps the loop closer to stable
            starts["equation_error of Syp"] = equation_error_start(
                replace(task, criterion="output_matching"), structure
            )
        starts.update(_available(baselines(task, structure)))
        if source != full_degree:
            above = _available(baselines(task, structure, R, S))
            starts.update({f"{name} of order {source}": c for name, c in above.items()})
        found = search_order(task, structure, starts, rng)
        searches.append(found)
        if found.verdict.meets:
            R, S, source = found.R, found.S, k
    return searches


def _repaired(task: Task, searches: list[Search], kept: Search, rng, notes: list[str]) -> list[Search]:
    """The orders above ``kept`` that missed ``keep``, searched again from ``kept`` padded."""
    out = []
    for found in searches:
        if found.order > kept.order and not found.verdict.meets:
            structure = Structure(found.order, task.H_R, task.H_S)
            start = structure.coefficients(free_part(kept.R, task.H_R), free_part(kept.S, task.H_S))
            again = search_order(task, structure, {f"order {kept.order}": start}, rng)
            notes.append(
                f"order {found.order} missed keep in the descent; searched again from order {kept.order}'s controller"
            )
            found = again
        out.append(found)
    return out


def _available(found: dict) -> dict:
    return {name: c for name, c in found.items() if not isinstance(c, str)}


def _acceptable(task: Task, found: Search) -> bool:
    """Whether an order meets ``keep`` (and is within the criterion budget, if any)."""
    return found.verdict.meets and (task.budget is None or found.criterion_value <= task.budget)


def _missed(task: Task, found: Search) -> str:
    if not found.verdict.meets:
        return f"misses keep ({_why(task, found.verdict)})"
    return f"is outside the criterion budget ({found.criterion_value:.4g} > {task.budget:.4g})"


def _why(task: Task, verdict) -> str:
    """What of ``keep`` a verdict misses: stability, a margin, the rejection time, the integral gain."""
    unstable = [name for name, a in verdict.analyses.items() if not a.stable]
    if unstable:
        return "unstable on " + ", ".join(unstable)
    slow = [
        f"rejection {'not settled' if verdict.rejection_times.get(m.name) is None else f'{verdict.rejection_times[m.name]:.4g} s'}"
        f" > {limit:.4g} s on {m.name}"
        for m, limit in zip(task.models, task.rejection_limits)
        if limit is not None
        and (verdict.rejection_times.get(m.name) is None or verdict.rejection_times[m.name] > limit * (1 + 1e-9))
    ]
    slow += [
        f"tracking {'not settled' if verdict.tracking_times.get(m.name) is None else f'{verdict.tracking_times[m.name]:.4g} s'}"
        f" > {limit:.4g} s on {m.name}"
        for m, limit in zip(task.models, task.tracking_limits)
        if limit is not None
        and (verdict.tracking_times.get(m.name) is None or verdict.tracking_times[m.name] > limit * (1 + 1e-9))
    ]
    gain, full = verdict.integral_gain, task.integral_gain
    if gain is not None and full is not None and not abs(gain / full - 1) <= task.integral_tolerance:
        slow.append(f"integral gain {gain:.4g}, not within {task.integral_tolerance:.0%} of {full:.4g}")
    return "; ".join(slow) if slow else "a margin"


def _baseline_table(task: Task, structure: Structure) -> dict:
    """Each baseline of the full controller at this order: its criterion and exact margins on
    every model (or why it is not available)."""
    table = {}
    for name, c in baselines(task, structure).items():
        if isinstance(c, str):
            table[name] = {"available": False, "note": c}
            continue
        R, S = structure.controller(c)
        verdict = verify(task, R, S)
        table[name] = {
            "available": True,
            "R": R,
            "S": S,
            "criterion_value": task.criterion_value(R, S),
            "meets_keep": verdict.meets,
            "margins": verdict.entry(),
        }
    return table
