"""The worst case of one RST loop over a plant family's box: certified bounds and critical plants.

In order: every continuous plant of the box stable (Kharitonov), the nominal loop stable (its
winding number), then branch and bound on the modulus margin (whose positive lower bound is
also the zero exclusion that makes the whole box stable) and on the peak of |Sup|; then on the
stability margin (the box scaled about its nominal point, by branch and bound on the
widest scaled box, :mod:`studio.robustness.scale`) and on the delay margin (the least PM/ω over every plant's gain
crossovers). They run as three independent tasks on the engine's workers, each one whole (the
modulus margin, then the stability margin, which starts from it; the delay margin; |Sup|),
so the answer is the same for any number of workers.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from studio.control import polynomials as poly
from studio.infra.engine import LOCAL, Engine
from studio.model.worst_case import Critical, WorstBound, WorstCase
from studio.robustness.batch import batchable
from studio.robustness.branch import LoopFamily, Minimum, minimise
from studio.robustness.delay import delay_bounds
from studio.robustness.family import ParameterBox, PlantFamily
from studio.robustness.modulus import minimise_delay, minimise_modulus
from studio.robustness.objectives import (
    DEFAULT_BUDGET,
    Budget,
    critical_at,
    crossover,
    loop_of,
    modulus_at,
    modulus_bounds,
    negative_sup_at,
    negative_sup_bounds,
    relative_gap,
    sampled_plant,
    vertices,
)
from studio.robustness.scale import stability_margin
from studio.robustness.stability import plants_stable, winding_number

__all__ = ["goal_violations", "worst_case"]

Analyse = Callable[[np.ndarray], dict]  # a plant (parameter values) -> studio's own margins on it


def worst_case(
    family: PlantFamily,
    R: np.ndarray,
    S: np.ndarray,
    delay: int,
    sampling_time: float,
    budget: Budget = DEFAULT_BUDGET,
    analyse: Analyse | None = None,
    engine: Engine = LOCAL,
) -> WorstCase:
    """Certified worst-case margins of the loop (R, S, ``delay`` samples) over ``family.box``.

    ``analyse`` (optional) gives studio's own margins of one plant (keys ``stable``,
    ``modulus_margin``, ``delay_margin``, ``delay_margin_frequency``): attained values from the
    box's vertices and the critical plants, and a check that none is below a certified bound.
    ``engine`` runs the three tasks of searches on its workers (ΔM, then the stability margin;
    Δτ; |Sup|).
    """
    t0 = time.perf_counter()
    box = family.box
    R, S = np.asarray(R, float), np.asarray(S, float)
    loop = loop_of(family, box, R, S, delay, sampling_time)
    notes: list[str] = []
    plants = plants_stable(family, box)
    winding = winding_number(loop, box.nominal, math.pi / sampling_time)
    if plants is not True and family.sampling_time is not None:
        notes.append(
            "B[0] varies over the box: the closed-loop polynomial's degree could drop, no stability is certified"
        )
    elif plants is not True:
        notes.append("the continuous plants could not be proved stable over the whole box (Kharitonov)")
    if winding != 0:
        said = (
            "could not be decided" if winding is None else f"has {-winding} closed-loop pole(s) outside the unit circle"
        )
        notes.append(f"the nominal loop {said}: no margin is certified")
        return _unstable_nominal(box, winding, budget, time.perf_counter() - t0, family.reach, notes)

    loop_args = (family, R, S, int(delay), sampling_time, budget)
    start = _least_delay(analyse, [box.nominal, *vertices(box)]) if analyse is not None else None
    chains = DISCRETE_CHAINS if family.sampling_time is not None else CHAINS
    found: dict = {}
    for part in engine.starmap(searches, [(chain, *loop_args, plants is True, start) for chain in chains]):
        found.update(part)
    modulus, (scale, scale_boxes), delay_search, sup = (
        found[k] for k in ("modulus", "stability_margin", "delay", "sup")
    )
    stable = plants is True and modulus.lower > 0
    if analyse is not None:
        notes += _cross_checks(box, analyse, modulus)
    return WorstCase(
        stability_margin=scale,
        modulus_margin=_margin_bound(box, modulus, stable),
        delay_margin=_delay_bound(box, delay_search, stable, analyse),
        sup_peak_db=_peak_bound(box, sup),
        stable_over_box=stable,
        seconds=time.perf_counter() - t0,
        boxes=modulus.boxes + sup.boxes + scale_boxes + delay_search.boxes,
        tolerance=budget.tolerance,
        reached=modulus.reached and sup.reached and delay_search.reached,
        normal_reach=family.reach,
        notes=tuple(notes),
    )


# Two chains, one per worker, balanced by measurement. With every search but |Sup|'s batched, a
# continuous family's stability margin is the longest (the certified synthesis design's: 53 s of
# 83), so it shares its worker with the shortest; a discrete family's |Sup| is (24 s of 31 on the
# identified servo's box, the stability margin under 1 s), so it follows ΔM and the stability margin.
CHAINS = (("modulus", "stability_margin"), ("delay", "sup"))
DISCRETE_CHAINS = (("modulus", "stability_margin", "sup"), ("delay",))


def searches(chain: tuple[str, ...], family: PlantFamily, R, S, delay: int, sampling_time: float, budget: Budget,
             proved: bool, start) -> dict:  # fmt: skip
    """One chain of searches on one worker, in order, by kind: the stability margin starts from the
    modulus margin (and ``proved``: the plants proved stable over the box), the delay margin from
    ``start``."""
    out: dict = {}
    for kind in chain:
        given = None
        if kind == "stability_margin":
            given = (proved and out["modulus"].lower > 0, out["modulus"])
        elif kind == "delay":
            given = start
        out[kind] = search(kind, family, R, S, delay, sampling_time, budget, given)
    return out


def search(kind: str, family: PlantFamily, R, S, delay: int, sampling_time: float, budget: Budget, given):
    """One of the worst case's searches, on any worker (the loop's balls are rebuilt there: they
    do not pickle). ``given``: the delay search's start, the stability margin's (stable, modulus)."""
    if kind == "stability_margin":
        stable, modulus = given
        return stability_margin(family, R, S, delay, sampling_time, stable, modulus, budget)
    loop = loop_of(family, family.box, R, S, delay, sampling_time)
    if kind == "delay":
        if batchable(loop):
            return minimise_delay(loop, family.box, budget.tolerance, budget.max_boxes, budget.max_seconds,
                                  (0.0, math.pi / sampling_time), given)  # fmt: skip
        return delay_search(loop, family.box, budget, given)
    bounds, objective = {"modulus": (modulus_bounds, modulus_at), "sup": (negative_sup_bounds, negative_sup_at)}[kind]
    if kind == "modulus" and batchable(loop):
        m = minimise_modulus(loop, family.box, budget.tolerance, budget.max_boxes, budget.max_seconds,
                             (0.0, math.pi / sampling_time))  # fmt: skip
        return _exactly(family, m, objective, R, S, delay, sampling_time)
    m = minimise(loop, family.box, bounds, objective, budget.tolerance, budget.max_boxes, budget.max_seconds,
                 (0.0, math.pi / sampling_time))  # fmt: skip
    return _exactly(family, m, objective, R, S, delay, sampling_time)


def _exactly(family: PlantFamily, m: Minimum, objective, R, S, delay: int, sampling_time: float) -> Minimum:
    """``m`` with its attained value recomputed at its plant and frequency from that plant's own
    ZOH (the search's point values truncate the aliasing tail: :data:`TAIL_TOLERANCE`)."""
    if not math.isfinite(m.attained):
        return m
    A, B = sampled_plant(family, m.parameters, sampling_time)
    w = np.array([m.frequency])
    value = lambda c: complex(poly.frequency_response(c, w, sampling_time)[0])  # noqa: E731
    s_value, r_value = value(S), value(R)
    n_value = s_value + value(poly.shift(B, delay)) / value(A) * r_value
    return replace(m, attained=float(objective(n_value, s_value, r_value)))


def _margin_bound(box: ParameterBox, m: Minimum, stable: bool) -> WorstBound:
    critical = critical_at(box, m.parameters, m.frequency)
    if not stable:
        note = "the box is not certified stable: no positive lower bound"
        return WorstBound(0.0, m.attained, None, critical, "lower", note)
    return WorstBound(m.lower, m.attained, relative_gap(m.lower, m.attained), critical, "lower")


def _peak_bound(box: ParameterBox, m: Minimum) -> WorstBound:
    """The peak of |Sup| in dB: the certified side is the upper bound."""
    db = lambda x: 20 * math.log10(x) if x > 0 and math.isfinite(x) else (math.inf if x > 0 else None)  # noqa: E731
    high, low = -m.lower, -m.attained
    gap = (high - low) / low if low > 0 and math.isfinite(high) else None
    return WorstBound(db(low), db(high), gap, critical_at(box, m.parameters, m.frequency), "upper")


def delay_search(loop: LoopFamily, box: ParameterBox, budget: Budget, start=None) -> Minimum:
    """The least PM/ω over every gain crossover of the box: certified below by branch and bound
    on enclosures of L (:mod:`studio.robustness.delay`); ``start``: a known (value, plant, ω)."""
    return minimise(loop, box, delay_bounds, None, budget.tolerance, budget.max_boxes, budget.max_seconds,
                    (0.0, math.pi / loop.sampled.sampling_time), attain=crossover, refine=False, start=start)  # fmt: skip


def delay_margin(loop: LoopFamily, box: ParameterBox, stable: bool, budget: Budget, analyse: Analyse | None,
                 candidates) -> tuple[WorstBound, Minimum]:  # fmt: skip
    """The worst delay margin, its search started from the least of the ``candidates`` plants'."""
    points = [np.asarray(c, float) for c in candidates] + vertices(box)
    m = delay_search(loop, box, budget, _least_delay(analyse, points) if analyse is not None else None)
    return _delay_bound(box, m, stable, analyse), m


def _delay_bound(box: ParameterBox, m: Minimum, stable: bool, analyse: Analyse | None) -> WorstBound:
    """The search's bounds, attained by the critical plant's own loop analysis where it is lower."""
    attained, where, frequency = m.attained, m.parameters, m.frequency
    if analyse is not None:
        own = _least_delay(analyse, [m.parameters])
        if own is not None and own[0] < attained:
            attained, where, frequency = own
    critical = critical_at(box, where, frequency) if math.isfinite(attained) else None
    upper = attained if math.isfinite(attained) else None
    if not stable:
        note = "the box is not certified stable: no positive lower bound"
        return WorstBound(0.0, upper, None, critical, "lower", note)
    if attained < m.lower * (1 - 1e-9):
        note = f"CHECK FAILED: an attained delay margin {attained:.6g} s is below the certified bound {m.lower:.6g} s"
        return WorstBound(m.lower, upper, None, critical, "lower", note)
    if not math.isfinite(m.lower):
        note = "no gain crossover on any plant of the box: no delay destabilises"
        return WorstBound(None, upper, None, critical, "lower", note)
    return WorstBound(m.lower, upper, relative_gap(m.lower, attained), critical, "lower", None)


def _least_delay(analyse: Analyse, points) -> tuple[float, np.ndarray, float] | None:
    """(delay margin, plant, crossover) of the least delay margin studio's own loop analysis
    finds among the plants; None if every one is infinite."""
    best: tuple[float, np.ndarray, float] | None = None
    for point in points:
        margins = analyse(point)
        value = margins.get("delay_margin") if margins.get("stable") else 0.0
        if value is not None and math.isfinite(value) and (best is None or value < best[0]):
            best = (float(value), point, float(margins.get("delay_margin_frequency") or 0.0))
    return best


def _cross_checks(box: ParameterBox, analyse: Analyse, modulus: Minimum) -> list[str]:
    """The attained modulus margin rebuilt by studio's own loop analysis of the critical plant."""
    margins = analyse(modulus.parameters)
    value = margins.get("modulus_margin")
    if value is not None and value < modulus.lower * (1 - 1e-6):
        return [f"CHECK FAILED: studio's analysis of the critical plant gives a modulus margin {value:.6g} below "
                f"the certified bound {modulus.lower:.6g}"]  # fmt: skip
    return []


def _unstable_nominal(box, winding, budget, seconds, reach, notes) -> WorstCase:
    nominal = critical_at(box, box.nominal, None)
    none = WorstBound(None, None, None, None, "none", "the nominal loop is not stable")
    scale = WorstBound(0.0, 0.0 if winding is not None else None, None, nominal, "lower")
    return WorstCase(scale, none, none, none, False, seconds, 0, budget.tolerance, False, reach, tuple(notes))


def goal_violations(
    family: PlantFamily,
    R: np.ndarray,
    S: np.ndarray,
    delay: int,
    sampling_time: float,
    goals: dict,
    budget: Budget = DEFAULT_BUDGET,
) -> list[tuple[str, float, Critical]]:
    """Plants of the box found to miss a goal, by branch and bound towards each goal as a target
    (it stops at the first plant below it): (goal, the plant's value, the plant) per goal missed.

    Empty where none was found, which proves nothing: only :func:`worst_case` certifies. Cheaper
    than it where a goal is missed, so that a certification's failing rounds stay short."""
    box = family.box
    loop = loop_of(family, box, R, S, delay, sampling_time)
    band = (0.0, math.pi / sampling_time)
    found = []
    searches: list[tuple] = [("modulus_margin", goals["modulus_margin"], modulus_bounds, modulus_at, None, 1.0)]
    if goals.get("delay_margin") is not None:
        searches.append(("delay_margin", goals["delay_margin"], delay_bounds, None, crossover, 1.0))
    if goals.get("sup_max_db") is not None:
        searches.append(("sup_max_db", -(10 ** (goals["sup_max_db"] / 20)), negative_sup_bounds, negative_sup_at,
                         None, -1.0))  # fmt: skip
    for goal, target, bounds, objective, attain, sign in searches:
        m = minimise(loop, box, bounds, objective, budget.tolerance, budget.max_boxes, budget.max_seconds, band,
                     target=target, attain=attain, refine=False)  # fmt: skip
        if m.attained < target:
            value = m.attained if sign > 0 else 20 * math.log10(-m.attained)
            found.append((goal, float(value), critical_at(box, m.parameters, m.frequency)))
    return found
