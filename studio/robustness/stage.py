"""The worst case of one RST loop over a plant family's box: certified bounds and critical plants.

In order: every continuous plant of the box stable (Kharitonov), the nominal loop stable (its
winding number), then branch and bound on the modulus margin (whose positive lower bound is
also the zero exclusion that makes the whole box stable), on the peak of |Sup|, and on the
stability margin (the box scaled about its nominal point, by bisection on the scale), and on
the delay margin (the least PM/ω over every plant's gain crossovers).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from flint import arb

from studio.control import polynomials as poly
from studio.model.worst_case import Critical, WorstBound, WorstCase
from studio.plant.discretise import zoh
from studio.plant.transfer import TransferFunction
from studio.robustness.branch import Cell, LoopFamily, Minimum, minimise
from studio.robustness.delay import crossover_delay, delay_bounds
from studio.robustness.enclosure import ball, sampled_family
from studio.robustness.family import ParameterBox, PlantFamily
from studio.robustness.stability import plants_stable, winding_number

TAIL_TOLERANCE = 1e-5  # the aliasing tail's bound, relative to the plant's peak: far below the gaps asked for
SCALE_LIMIT = 8.0  # the stability margin is searched up to this scale of the box
SCALE_STEPS = 5  # bisection steps on the scale
SCALE_BOXES = 16  # each step's share of the budget: 1/16 of max_boxes (and of max_seconds)
CROSSING = 1e-6  # a scaled box is proved stable once min |N|/|S| is certainly above this


@dataclass(frozen=True)
class Budget:
    """Tolerance on the relative gap, and limits per objective."""

    tolerance: float = 0.01
    max_boxes: int = 40_000
    max_seconds: float = 600.0  # a safety net: a run stopped by it depends on the machine's speed


DEFAULT_BUDGET = Budget()
Analyse = Callable[[np.ndarray], dict]  # a plant (parameter values) -> studio's own margins on it


def worst_case(
    family: PlantFamily,
    R: np.ndarray,
    S: np.ndarray,
    delay: int,
    sampling_time: float,
    budget: Budget = DEFAULT_BUDGET,
    analyse: Analyse | None = None,
) -> WorstCase:
    """Certified worst-case margins of the loop (R, S, ``delay`` samples) over ``family.box``.

    ``analyse`` (optional) gives studio's own margins of one plant (keys ``stable``,
    ``modulus_margin``, ``delay_margin``, ``delay_margin_frequency``): attained values from the
    box's vertices and the critical plants, and a check that none is below a certified bound.
    """
    t0 = time.perf_counter()
    box = family.box
    loop = _loop(family, box, R, S, delay, sampling_time)
    nyquist = math.pi / sampling_time
    notes: list[str] = []
    plants = plants_stable(family, box)
    winding = winding_number(loop, box.nominal, nyquist)
    if plants is not True:
        notes.append("the continuous plants could not be proved stable over the whole box (Kharitonov)")
    if winding != 0:
        said = (
            "could not be decided" if winding is None else f"has {-winding} closed-loop pole(s) outside the unit circle"
        )
        notes.append(f"the nominal loop {said}: no margin is certified")
        return _unstable_nominal(box, winding, budget, time.perf_counter() - t0, family.reach, notes)

    modulus = minimise(loop, box, _modulus_bounds, _modulus, budget.tolerance, budget.max_boxes,
                       budget.max_seconds, (0.0, nyquist))  # fmt: skip
    modulus = _exactly(family, modulus, _modulus, R, S, delay, sampling_time)
    stable = plants is True and modulus.lower > 0
    sup = minimise(loop, box, _negative_sup_bounds, _negative_sup, budget.tolerance, budget.max_boxes,
                   budget.max_seconds, (0.0, nyquist))  # fmt: skip
    sup = _exactly(family, sup, _negative_sup, R, S, delay, sampling_time)
    scale, scale_boxes = _stability_margin(family, R, S, delay, sampling_time, stable, modulus, budget)
    delay_bound, delay_search = _delay_margin(
        loop, box, stable, budget, analyse, [box.nominal, modulus.parameters, sup.parameters]
    )
    if analyse is not None:
        notes += _cross_checks(box, analyse, modulus)
    return WorstCase(
        stability_margin=scale,
        modulus_margin=_margin_bound(box, modulus, stable),
        delay_margin=delay_bound,
        sup_peak_db=_peak_bound(box, sup),
        stable_over_box=stable,
        seconds=time.perf_counter() - t0,
        boxes=modulus.boxes + sup.boxes + scale_boxes + delay_search.boxes,
        tolerance=budget.tolerance,
        reached=modulus.reached and sup.reached and delay_search.reached,
        normal_reach=family.reach,
        notes=tuple(notes),
    )


def _loop(family: PlantFamily, box: ParameterBox, R, S, delay: int, sampling_time: float) -> LoopFamily:
    balls = {n: ball(float(lo), float(hi)) for n, lo, hi in zip(box.names, box.lower, box.upper)}
    box_factors = family.factors(family.values(balls, arb))
    nominal = family.plant_factors(box.nominal)
    scale = _plant_scale(nominal)
    sampled = sampled_family(box_factors, sampling_time, family.delay, TAIL_TOLERANCE * scale)
    return LoopFamily(family, sampled, np.asarray(R, float), np.asarray(S, float), int(delay))


def _plant_scale(factors) -> float:
    """|G| at its DC or, for a plant with a zero or pole at s = 0, its peak on a coarse grid."""
    w = np.logspace(-3, 3, 61)
    g = np.ones(w.size, complex)
    for num, den in factors:
        g *= np.polyval(np.asarray(num, float), 1j * w) / np.polyval(np.asarray(den, float), 1j * w)
    return float(np.max(np.abs(g[np.isfinite(g)]))) if np.any(np.isfinite(g)) else 1.0


def _exactly(family: PlantFamily, m: Minimum, objective, R, S, delay: int, sampling_time: float) -> Minimum:
    """``m`` with its attained value recomputed at its plant and frequency from that plant's own
    ZOH (the search's point values truncate the aliasing tail: :data:`TAIL_TOLERANCE`)."""
    if not math.isfinite(m.attained):
        return m
    A, B = sampled_plant(family, m.parameters, sampling_time)
    q = np.exp(-1j * m.frequency * sampling_time)
    value = lambda c: complex(np.polyval(np.asarray(c, float)[::-1], q))  # noqa: E731 - ascending powers of q^-1
    s_value, r_value = value(S), value(R)
    n_value = s_value + q**delay * value(B) / value(A) * r_value
    return replace(m, attained=float(objective(n_value, s_value, r_value)))


def _modulus_bounds(enclosure) -> tuple[float, float]:
    return enclosure.modulus_margin()


def _modulus(N: complex, S: complex, R: complex) -> float:
    return abs(N) / abs(S) if S else math.inf


def _negative_sup_bounds(enclosure) -> tuple[float, float]:
    low, high = enclosure.sup()
    return -high, -low


def _negative_sup(N: complex, S: complex, R: complex) -> float:
    return -abs(R) / abs(N) if N else -math.inf


def _critical(box: ParameterBox, parameters: np.ndarray, frequency: float | None) -> Critical:
    return Critical({n: float(v) for n, v in zip(box.names, parameters)}, frequency)


def _gap(lower: float, upper: float) -> float | None:
    return (upper - lower) / abs(upper) if upper and math.isfinite(upper) and math.isfinite(lower) else None


def _margin_bound(box: ParameterBox, m: Minimum, stable: bool) -> WorstBound:
    critical = _critical(box, m.parameters, m.frequency)
    if not stable:
        note = "the box is not certified stable: no positive lower bound"
        return WorstBound(0.0, m.attained, None, critical, "lower", note)
    return WorstBound(m.lower, m.attained, _gap(m.lower, m.attained), critical, "lower")


def _peak_bound(box: ParameterBox, m: Minimum) -> WorstBound:
    """The peak of |Sup| in dB: the certified side is the upper bound."""
    db = lambda x: 20 * math.log10(x) if x > 0 and math.isfinite(x) else (math.inf if x > 0 else None)  # noqa: E731
    high, low = -m.lower, -m.attained
    gap = (high - low) / low if low > 0 and math.isfinite(high) else None
    return WorstBound(db(low), db(high), gap, _critical(box, m.parameters, m.frequency), "upper")


def _stability_margin(family, R, S, delay, sampling_time, stable, modulus, budget) -> tuple[WorstBound, int]:
    """The largest scale k of the box about its nominal point with every plant stable.

    ``upper``: the least k at which a plant of k·box is found unstable, searching along the rays
    from the nominal point to the box's vertices and to the modulus margin's critical plant (the
    loop's closed-loop poles in floating point, the plant found then proved unstable by its
    winding number); null if none was found up to the physical limits (or :data:`SCALE_LIMIT`).
    ``lower``: certified, by bisection on k between 1 (or 0) and that, each k proved by zero
    exclusion over k·box.
    """
    box = family.box
    limit = min(SCALE_LIMIT, box.largest_physical_scale() * (1 - 1e-9))
    upper, critical = _destabilising_scale(family, R, S, delay, sampling_time, modulus.parameters, limit)
    lo, hi = (1.0, upper if upper is not None else limit) if stable else (0.0, 1.0)
    boxes = 0
    for _ in range(SCALE_STEPS):
        if hi - lo <= budget.tolerance * hi:
            break
        k = (lo + hi) / 2
        certified, m = _certify_scale(family, box.scaled(k), R, S, delay, sampling_time, budget)
        boxes += m.boxes
        lo, hi = (k, hi) if certified else (lo, k)
    if upper is None:
        note = f"no unstable plant found up to {limit:.4g} times the box"
        return WorstBound(lo, None, None, None, "lower", note), boxes
    return WorstBound(lo, upper, _gap(lo, upper), critical, "lower"), boxes


def _destabilising_scale(family, R, S, delay, sampling_time, towards, limit) -> tuple[float | None, Critical | None]:
    """The least scale along the rays at which the loop is unstable, and that plant (proved)."""
    box = family.box
    half = np.where(towards >= box.nominal, box.upper - box.nominal, box.nominal - box.lower)
    ray = (towards - box.nominal) / np.maximum(np.max(np.abs(towards - box.nominal) / np.maximum(half, 1e-300)), 1e-300)
    rays = [v - box.nominal for v in _vertices(box)] + ([ray] if np.any(ray) else [])
    best: tuple[float, np.ndarray, float, np.ndarray] | None = None
    for direction in rays:
        found = _first_unstable(family, R, S, delay, sampling_time, direction, limit if best is None else best[0])
        if found is not None and (best is None or found[0] < best[0]):
            best = (*found, direction)
    if best is None:
        return None, None
    k, _, w, direction = best
    # at the crossing itself N touches 0 and its winding is undecidable: prove a plant just beyond
    for step in (1e-6, 1e-4, 1e-2):
        scale = min(k * (1 + step), limit)
        point = box.nominal + scale * direction
        loop = _loop(family, box.scaled(scale), R, S, delay, sampling_time)
        if winding_number(loop, point, math.pi / sampling_time) not in (0, None):
            return scale, _critical(box, point, w)
    return None, None  # not proved: say nothing


def _first_unstable(family, R, S, delay, sampling_time, direction, limit):
    """(k, plant, crossing frequency) of the first unstable loop along nominal + k·direction, k <= limit."""
    nominal = family.box.nominal
    previous = 0.0
    for k in (1.0, 1.25, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0):
        k = min(k, limit)
        if closed_loop_radius(family, nominal + k * direction, R, S, delay, sampling_time)[0] > 1:
            lo, hi = previous, k
            for _ in range(40):
                mid = (lo + hi) / 2
                if closed_loop_radius(family, nominal + mid * direction, R, S, delay, sampling_time)[0] > 1:
                    hi = mid
                else:
                    lo = mid
                if hi - lo <= 1e-9 * hi:
                    break
            point = nominal + hi * direction
            return hi, point, closed_loop_radius(family, point, R, S, delay, sampling_time)[1]
        previous = k
        if k >= limit:
            return None
    return None


def closed_loop_radius(family, point, R, S, delay, sampling_time) -> tuple[float, float | None]:
    """The largest closed-loop pole modulus of the loop on the plant at ``point`` (floating point)
    and that pole's frequency (rad/s), from the ZOH model q^-d B/A."""
    A, B = sampled_plant(family, point, sampling_time)
    roots = poly.roots_z(poly.add(poly.mul(A, S), poly.shift(poly.mul(B, R), delay)))
    if not roots.size:
        return 0.0, None
    k = int(np.argmax(np.abs(roots)))
    return float(np.abs(roots[k])), abs(float(np.angle(roots[k]))) / sampling_time


def sampled_plant(family: PlantFamily, point: np.ndarray, sampling_time: float) -> tuple[np.ndarray, np.ndarray]:
    """A and B (ascending q^-1, the plant's own delay in B) of the ZOH of the plant at ``point``."""
    num, den = np.ones(1), np.ones(1)
    for n, d in family.plant_factors(point):
        num, den = np.polymul(num, np.asarray(n, float)), np.polymul(den, np.asarray(d, float))
    gd = zoh(TransferFunction.from_coefficients(num, den), sampling_time, family.delay, keep_coefficients=True,
             measure=False)  # fmt: skip
    return poly.plant_polynomials(gd)


def _certify_scale(family, box, R, S, delay, sampling_time, budget) -> tuple[bool, Minimum]:
    """Whether every plant of ``box`` is certainly stable in the loop (zero exclusion), and the search."""
    shifted = PlantFamily(box, family.constants, family.factors, family.delay, family.reach)
    loop = _loop(shifted, box, R, S, delay, sampling_time)
    m = minimise(loop, box, _modulus_bounds, _modulus, budget.tolerance, budget.max_boxes // SCALE_BOXES,
                 budget.max_seconds / SCALE_BOXES, (0.0, math.pi / sampling_time), target=CROSSING)  # fmt: skip
    return bool(m.reached and plants_stable(shifted, box) is True), m


def _delay_margin(loop: LoopFamily, box: ParameterBox, stable: bool, budget: Budget, analyse: Analyse | None,
                  candidates) -> tuple[WorstBound, Minimum]:  # fmt: skip
    """The worst delay margin: certified below by branch and bound on the crossovers' PM/ω
    (:mod:`studio.robustness.delay`), attained by the critical plants' own loop analysis."""
    points = [np.asarray(c, float) for c in candidates] + _vertices(box)
    start = _least_delay(analyse, points) if analyse is not None else None
    m = minimise(loop, box, delay_bounds, None, budget.tolerance, budget.max_boxes, budget.max_seconds,
                 (0.0, math.pi / loop.sampled.sampling_time), attain=_crossover, refine=False, start=start)  # fmt: skip
    attained, where, frequency = m.attained, m.parameters, m.frequency
    if analyse is not None:
        own = _least_delay(analyse, [m.parameters])
        if own is not None and own[0] < attained:
            attained, where, frequency = own
    critical = _critical(box, where, frequency) if math.isfinite(attained) else None
    upper = attained if math.isfinite(attained) else None
    if not stable:
        note = "the box is not certified stable: no positive lower bound"
        return WorstBound(0.0, upper, None, critical, "lower", note), m
    if attained < m.lower * (1 - 1e-9):
        note = f"CHECK FAILED: an attained delay margin {attained:.6g} s is below the certified bound {m.lower:.6g} s"
        return WorstBound(m.lower, upper, None, critical, "lower", note), m
    if not math.isfinite(m.lower):
        note = "no gain crossover on any plant of the box: no delay destabilises"
        return WorstBound(None, upper, None, critical, "lower", note), m
    return WorstBound(m.lower, upper, _gap(m.lower, attained), critical, "lower", None), m


def _crossover(loop: LoopFamily, cell: Cell) -> tuple[float, float]:
    theta = cell.centre[0]
    return crossover_delay(lambda w: loop.at(theta, w), cell.w_lower, cell.w_upper)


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


def _vertices(box: ParameterBox) -> list[np.ndarray]:
    if box.lower.size > 6:
        return []
    grids = np.meshgrid(*[[lo, hi] for lo, hi in zip(box.lower, box.upper)], indexing="ij")
    return [np.array(v) for v in zip(*(g.ravel() for g in grids))]


def _cross_checks(box: ParameterBox, analyse: Analyse, modulus: Minimum) -> list[str]:
    """The attained modulus margin rebuilt by studio's own loop analysis of the critical plant."""
    margins = analyse(modulus.parameters)
    value = margins.get("modulus_margin")
    if value is not None and value < modulus.lower * (1 - 1e-6):
        return [f"CHECK FAILED: studio's analysis of the critical plant gives a modulus margin {value:.6g} below "
                f"the certified bound {modulus.lower:.6g}"]  # fmt: skip
    return []


def _unstable_nominal(box, winding, budget, seconds, reach, notes) -> WorstCase:
    nominal = _critical(box, box.nominal, None)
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
    loop = _loop(family, box, R, S, delay, sampling_time)
    band = (0.0, math.pi / sampling_time)
    found = []
    searches: list[tuple] = [("modulus_margin", goals["modulus_margin"], _modulus_bounds, _modulus, None, 1.0)]
    if goals.get("delay_margin") is not None:
        searches.append(("delay_margin", goals["delay_margin"], delay_bounds, None, _crossover, 1.0))
    if goals.get("sup_max_db") is not None:
        searches.append(("sup_max_db", -(10 ** (goals["sup_max_db"] / 20)), _negative_sup_bounds, _negative_sup,
                         None, -1.0))  # fmt: skip
    for goal, target, bounds, objective, attain, sign in searches:
        m = minimise(loop, box, bounds, objective, budget.tolerance, budget.max_boxes, budget.max_seconds, band,
                     target=target, attain=attain, refine=False)  # fmt: skip
        if m.attained < target:
            value = m.attained if sign > 0 else 20 * math.log10(-m.attained)
            found.append((goal, float(value), _critical(box, m.parameters, m.frequency)))
    return found
