"""The stability margin: the largest scale of the box about its nominal point with every plant
of the scaled box stable in the loop (robstab's margin), certified by zero exclusion."""

from __future__ import annotations

import heapq
import math
import time

import numpy as np

from studio.control import polynomials as poly
from studio.model.worst_case import Critical, WorstBound
from studio.robustness.branch import FREQUENCY_CELLS, PROBE_EVERY, Cell, LoopFamily, spread
from studio.robustness.family import ParameterBox, PlantFamily
from studio.robustness.objectives import (
    critical_at,
    loop_of,
    modulus_bounds,
    relative_gap,
    sampled_plant,
    vertices,
)
from studio.robustness.stability import plants_stable, winding_number

SCALE_LIMIT = 8.0  # the stability margin is searched up to this scale of the box
SCALE_SHARE = 4  # the certified scale's share of the budget: 1/4 of max_boxes (and of max_seconds)
HURWITZ_TRIES = 8
LADDER = 0.85  # the boxes whose aliasing tails the cells use: ceiling·0.85^j, j <= RUNGS
RUNGS = 24
FIRST_SHELL = 2.0  # the first shell's scale; each next one twice the last
CROSSING = 1e-6  # a cell is free of closed-loop poles on the circle once min |N|/|S| is certainly above this


def stability_margin(family, R, S, delay, sampling_time, stable, modulus, budget) -> tuple[WorstBound, int]:
    """The largest scale k of the box about its nominal point with every plant stable.

    ``upper``: the least k at which a plant of k·box is found unstable, searching along the rays
    from the nominal point to the box's vertices and to the modulus margin's critical plant (the
    loop's closed-loop poles in floating point, the plant found then proved unstable by its
    winding number); null if none was found up to the physical limits (or :data:`SCALE_LIMIT`).
    ``lower``: certified by zero exclusion, :func:`certified_scale`.
    """
    box = family.box
    limit = min(SCALE_LIMIT, box.largest_physical_scale() * (1 - 1e-9))
    upper, critical = _destabilising_scale(family, R, S, delay, sampling_time, modulus.parameters, limit)
    if not stable:  # the nominal plant is in every scaled box
        return WorstBound(0.0, upper, relative_gap(0.0, upper) if upper else None, critical, "lower"), 0
    lower, boxes = certified_scale(family, R, S, delay, sampling_time, upper or limit, budget, known=1.0)
    if upper is None:
        note = f"no unstable plant found up to {limit:.4g} times the box"
        return WorstBound(lower, None, None, None, "lower", note), boxes
    return WorstBound(lower, upper, relative_gap(lower, upper), critical, "lower"), boxes


def certified_scale(
    family, R, S, delay, sampling_time, ceiling: float, budget, known: float = 0.0
) -> tuple[float, int]:
    """A scale k <= ``ceiling`` with every plant of k·box certainly stable in the loop (the nominal
    loop being stable), and the cells examined.

    Shell by shell (up to 2·box, then each twice the last, up to the ceiling), a branch and bound
    over the shell's box × [0, π/T] takes first the cell of least scale (the least k for which
    k·box meets it); a cell inside the scale already proved, or on which N = S + q^-d G_d R is
    enclosed away from 0, is dropped; any other is split. Every point of scale below the least
    scale of the cells left lies in a dropped cell, so no closed-loop pole crosses the circle
    there (zero exclusion): that least scale is certified, once the continuous plants of its box
    are proved stable (else the first scale so proved, halving its excess over ``known`` at most
    :data:`HURWITZ_TRIES` times). ``known``: a scale already certified (1 for a box proved
    stable), where the search starts. The search stops at ``budget.tolerance`` of the ceiling, or after
    1/:data:`SCALE_SHARE` of the budget.
    """
    deadline = time.perf_counter() + budget.max_seconds / SCALE_SHARE
    ladder = _TailLadder(family, R, S, delay, sampling_time, ceiling)
    proved, target, boxes = known, min(ceiling, FIRST_SHELL), 0
    while True:
        k, used = _prove_shell(ladder, proved, target, budget.tolerance, budget.max_boxes // SCALE_SHARE - boxes,
                               deadline)  # fmt: skip
        boxes += used
        if k < target * (1 - budget.tolerance) or target >= ceiling:
            break
        proved, target = k, min(ceiling, 2 * target)
    k = max(k, proved)
    for _ in range(HURWITZ_TRIES):
        if k <= known or plants_stable(family, family.box.scaled(k)) is True:
            return k, boxes
        k = known + (k - known) / 2
    return known, boxes


class _TailLadder:
    """Loops over the boxes ceiling·:data:`LADDER`^j (built when first asked for): a cell is
    enclosed with the aliasing tail of the smallest one holding it, far tighter than the
    ceiling box's."""

    def __init__(
        self, family: PlantFamily, R: np.ndarray, S: np.ndarray, delay: int, sampling_time: float, ceiling: float
    ) -> None:
        self.family, self.R, self.S, self.delay, self.sampling_time = family, R, S, delay, sampling_time
        self.ceiling = ceiling
        self.loops: dict[int, LoopFamily] = {}

    def holding(self, cell: Cell) -> LoopFamily:
        reach = _scales_of(self.family.box, cell)[1]
        rung = int(math.floor(math.log(self.ceiling / reach, 1 / LADDER))) if 0 < reach < self.ceiling else 0
        rung = min(rung, RUNGS)
        if rung not in self.loops:
            family = self.family
            scaled = family.box.scaled(self.ceiling * LADDER**rung)
            shifted = PlantFamily(scaled, family.constants, family.factors, family.delay, family.reach)
            self.loops[rung] = loop_of(shifted, scaled, self.R, self.S, self.delay, self.sampling_time)
        return self.loops[rung]


def _prove_shell(ladder: _TailLadder, proved: float, target: float, tolerance: float, max_boxes: int, deadline):
    """The least scale of the cells of target·box left unproved (``target`` if none), and the cells examined."""
    box = ladder.family.box
    outer = box.scaled(target)
    edges = np.linspace(0.0, math.pi / ladder.sampling_time, FREQUENCY_CELLS + 1)
    sizes = np.append(outer.upper - outer.lower, edges[1])
    sizes = np.where(sizes > 0, sizes, 1.0)
    heap: list[tuple[float, int, Cell, np.ndarray | None, int]] = [
        (0.0, i, Cell(outer.lower.copy(), outer.upper.copy(), float(a), float(b)), None, 0)
        for i, (a, b) in enumerate(zip(edges[:-1], edges[1:]))
    ]
    boxes, count = 0, len(heap)
    while heap and heap[0][0] < target * (1 - tolerance) and boxes < max_boxes and time.perf_counter() < deadline:
        _, _, cell, widening, age = heapq.heappop(heap)
        if _scales_of(box, cell)[1] < proved:
            continue  # inside the scale already proved
        boxes += 1
        loop = ladder.holding(cell)
        if loop.enclose(cell).modulus_margin()[0] > CROSSING:
            continue  # N excluded from 0 on the whole cell
        if widening is None or age >= PROBE_EVERY:  # which interval widens the enclosure most
            widening, age = spread(loop, cell, modulus_bounds), 0
            if not np.all(np.isfinite(widening)):  # no guide: the widest interval, relative to the box's
                widening = np.append(cell.upper - cell.lower, cell.w_upper - cell.w_lower) / sizes
        dim = int(np.argmax(widening))
        inherited = widening.copy()
        inherited[dim] /= 2
        for child in cell.split(dim):
            count += 1
            heapq.heappush(heap, (_scales_of(box, child)[0], count, child, inherited, age + 1))
    return (min(heap[0][0], target) if heap else target), boxes


def _scales_of(box: ParameterBox, cell: Cell) -> tuple[float, float]:
    """The least k for which k·box meets the cell's parameters (0 if the cell holds the nominal),
    and the least k for which k·box holds them."""
    up = np.maximum(box.upper - box.nominal, 1e-300)
    down = np.maximum(box.nominal - box.lower, 1e-300)
    meets = np.maximum((cell.lower - box.nominal) / up, (box.nominal - cell.upper) / down)
    holds = np.maximum((cell.upper - box.nominal) / up, (box.nominal - cell.lower) / down)
    flat = (box.upper <= box.nominal) & (box.nominal <= box.lower)  # a range of one value
    return float(max(0.0, np.max(np.where(flat, 0, meets)))), float(max(0.0, np.max(np.where(flat, 0, holds))))


def _destabilising_scale(family, R, S, delay, sampling_time, towards, limit) -> tuple[float | None, Critical | None]:
    """The least scale along the rays at which the loop is unstable, and that plant (proved)."""
    box = family.box
    half = np.where(towards >= box.nominal, box.upper - box.nominal, box.nominal - box.lower)
    ray = (towards - box.nominal) / np.maximum(np.max(np.abs(towards - box.nominal) / np.maximum(half, 1e-300)), 1e-300)
    rays = [v - box.nominal for v in vertices(box)] + ([ray] if np.any(ray) else [])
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
        loop = loop_of(family, box.scaled(scale), R, S, delay, sampling_time)
        if winding_number(loop, point, math.pi / sampling_time) not in (0, None):
            return scale, critical_at(box, point, w)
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
