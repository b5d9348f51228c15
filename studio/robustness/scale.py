"""The stability margin: the largest scale of the box about its nominal point with every plant
of the scaled box stable in the loop (robstab's margin), certified by zero exclusion."""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import replace

import numpy as np

from studio.control import polynomials as poly
from studio.model.worst_case import Critical, WorstBound
from studio.robustness import batch
from studio.robustness.branch import FREQUENCY_CELLS, Cell
from studio.robustness.family import ParameterBox
from studio.robustness.objectives import (
    Budget,
    critical_at,
    loop_of,
    modulus_bounds,
    relative_gap,
    sampled_plant,
    vertices,
)
from studio.robustness.stability import plants_stable, winding_number

SCALE_LIMIT = 8.0  # the stability margin is searched up to this scale of the box
SCALE_SHARE = 5 / 16  # the stability margin's share of max_boxes (and of max_seconds)
BATCHED_SHARE = 8.0  # its share of max_boxes where its cells are batched (each about 1/8 of a ball cell's cost)
CROSSING = 1e-6  # a cell is proved free of closed-loop poles on the circle once min |N|/|S| is certainly above this
POINT_TAIL = 1e-11  # the aliasing tail at a destabilising plant: N is near 0 on the circle just past the crossing
BATCH = 1024  # cells split together, their children enclosed in one array pass (studio.robustness.batch)
RADIAL = 1.6  # a cell reaching beyond this times its own scale is first cut there (radial_split)
KHARITONOV_STEPS = 40  # bisection steps on the scale where the open-loop plants' stability binds


def stability_margin(family, R, S, delay, sampling_time, stable, modulus, budget) -> tuple[WorstBound, int]:
    """The largest scale k of the box about its nominal point with every plant stable.

    ``upper``: the least k at which a plant of k·box is found unstable, searching along the rays
    from the nominal point to the box's vertices and to the modulus margin's critical plant (the
    loop's closed-loop poles in floating point, the plant found then proved unstable by its
    winding number); null if none was found up to the physical limits (or :data:`SCALE_LIMIT`).
    ``lower``: certified, by branch and bound on that scaled box (:func:`certified_scale`), with
    every continuous plant of the certified box proved stable (Kharitonov, in balls).
    """
    box = family.box
    limit = min(SCALE_LIMIT, box.largest_physical_scale() * (1 - 1e-9))
    upper, critical = _destabilising_scale(family, R, S, delay, sampling_time, modulus.parameters, limit)
    if not stable:  # the box itself is not proved stable: no scale of it is
        lo, boxes = 0.0, 0
    else:
        reach = upper if upper is not None else limit
        boxes_share = BATCHED_SHARE if batch.batchable_family(family) else SCALE_SHARE
        share = Budget(budget.tolerance, int(budget.max_boxes * boxes_share), budget.max_seconds * SCALE_SHARE)
        lo, boxes = certified_scale(family, R, S, delay, sampling_time, reach, share)
        lo = max(1.0, _open_loop_stable_scale(family, lo))  # the box itself is proved (the modulus search)
    if upper is None:
        note = f"no unstable plant found up to {limit:.4g} times the box"
        return WorstBound(lo, None, None, None, "lower", note), boxes
    return WorstBound(lo, upper, relative_gap(lo, upper), critical, "lower"), boxes


def certified_scale(family, R, S, delay, sampling_time, reach: float, budget) -> tuple[float, int]:
    """The largest k <= ``reach`` for which no plant of k·box has a closed-loop pole on the unit
    circle (zero exclusion of N = S + q^-d G R), and the cells examined.

    One branch and bound over (reach·box × frequency): a cell whose enclosure keeps |N|/|S|
    above :data:`CROSSING` is proved and dropped; the cell left whose parameters come nearest
    the nominal point (the least k for which k·box meets it, :func:`scale_reached`) is split
    next: cut at :data:`RADIAL` times that scale if it reaches beyond (:func:`radial_split`), else
    halved across the dimension that widens N's mean-value form most. Every cell of k·box is
    proved for any k below the least such scale left, so that scale is the certified one; proved
    cells are never examined again. It stops once that scale is within ``budget.tolerance`` of
    ``reach``, or the budget ends.
    """
    t0 = time.perf_counter()
    box = family.box
    wide = box.scaled(reach)
    loop = loop_of(replace(family, box=wide), wide, R, S, delay, sampling_time)
    heap: list[tuple[float, int, Cell, int]] = []
    boxes = 0

    def examine(cells: list[Cell]) -> None:
        nonlocal boxes
        for cell, proved, shares in exclusions(loop, cells):
            boxes += 1
            if not proved:
                heapq.heappush(heap, (scale_reached(cell, box), boxes, cell, batch.split_dimension(loop, cell, shares)))

    edges = np.linspace(0.0, math.pi / sampling_time, FREQUENCY_CELLS + 1)
    examine([Cell(wide.lower.copy(), wide.upper.copy(), float(a), float(b)) for a, b in zip(edges[:-1], edges[1:])])
    target = reach * (1 - 0.999999 * budget.tolerance)  # a hair inside: the closure below keeps the gap within
    while heap and heap[0][0] < target:
        if boxes >= budget.max_boxes or time.perf_counter() - t0 > budget.max_seconds:
            break
        popped: list[tuple[float, int, Cell, int]] = []
        while heap and heap[0][0] < target and len(popped) < min(BATCH, max(1, (budget.max_boxes - boxes) // 2)):
            popped.append(heapq.heappop(heap))
        # the part beyond RADIAL times a cell's scale waits its turn
        examine([child for reached, _, cell, dim in popped for child in radial_split(cell, box, reached, reach, target) or cell.split(dim)])  # fmt: skip
    least = min(heap[0][0], reach) if heap else reach
    return least * (1 - 1e-9), boxes  # below the scale at which a cell left is met: k·box is closed


def exclusions(loop, cells: list[Cell]):
    """(cell, proved, shares) for each cell: whether |N|/|S| is certainly above :data:`CROSSING`
    on it, and |∂N|·r per dimension; in one array pass where :func:`batch.batchable`, else by
    python-flint cell by cell."""
    if batch.batchable(loop) and cells:
        e = batch.exclude_cells(loop, cells, CROSSING)
        yield from zip(cells, e.proved.tolist(), e.shares)
        return
    for cell in cells:
        enclosure = loop.enclose(cell)
        yield cell, modulus_bounds(enclosure)[0] > CROSSING, np.asarray(enclosure.shares)


def radial_split(
    cell: Cell, box, reached: float, reach: float = math.inf, stop: float = math.inf
) -> tuple[Cell, Cell] | None:
    """The cell cut across the parameter that reaches farthest from the nominal point, at
    :data:`RADIAL` times the cell's own scale (at least the box's), if it reaches beyond that:
    the inner part is proved before the outer one is looked at, so that a cell never has to
    be proved far beyond the scale the search has reached. Where that edge lies at or beyond
    ``stop`` (the scale at which the search ends) or ``reach`` (the searched box's scale, where a
    destabilising plant may sit on the cell's outer face), the cut is at ``stop`` if it lies
    inside ``reach``, else halfway to ``reach``: a cell holding that plant can never be proved,
    and its inner part can."""
    edge = RADIAL * max(reached, 1.0)
    if edge >= min(stop, reach):
        edge = stop if stop < reach else (reached + reach) / 2
    up, down = box.upper - box.nominal, box.nominal - box.lower
    with np.errstate(divide="ignore", invalid="ignore"):
        outer = np.maximum(
            np.where(up > 0, (cell.upper - box.nominal) / up, 0.0),
            np.where(down > 0, (box.nominal - cell.lower) / down, 0.0),
        )
    dim = int(np.argmax(outer))
    if outer[dim] <= edge * (1 + 1e-9):
        return None
    above_side = (cell.upper[dim] - box.nominal[dim]) * down[dim] >= (box.nominal[dim] - cell.lower[dim]) * up[dim]
    cut = box.nominal[dim] + edge * up[dim] if above_side else box.nominal[dim] - edge * down[dim]
    outward = math.inf if above_side else -math.inf
    # rounding may put the outer part's scale an ulp below the edge, and the search (which ends
    # once every cell left is at ``stop``) on a face it can never prove
    for _ in range(8):
        reached_at = (cut - box.nominal[dim]) / up[dim] if above_side else (box.nominal[dim] - cut) / down[dim]
        if reached_at >= edge:
            break
        cut = float(np.nextafter(cut, outward))
    return cell.cut(dim, cut)


def scale_reached(cell: Cell, box) -> float:
    """The least k for which k·box (about its nominal point; an ellipsoid's k·ball) meets the cell's parameters."""
    return box.reached(cell.lower, cell.upper)


def _open_loop_stable_scale(family, k: float) -> float:
    """``k``, or the largest scale below it (bisection) at which every continuous plant of the
    scaled box is proved stable: zero exclusion on the circle proves the loop stable only where
    the open-loop plants' unstable poles stay the nominal's (none)."""
    if plants_stable(family, family.box.scaled(k)) is True:
        return k
    lo, hi = 0.0, k
    for _ in range(KHARITONOV_STEPS):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if plants_stable(family, family.box.scaled(mid)) is True else (lo, mid)
    return lo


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
    for step in (1e-6, 1e-5, 1e-4, 1e-3, 1e-2):
        scale = min(k * (1 + step), limit)
        point = box.nominal + scale * direction
        at_point = ParameterBox(box.names, point, point, point, box.limits)  # its aliasing tail bounded there alone
        loop = loop_of(family, at_point, R, S, delay, sampling_time, POINT_TAIL)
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
