"""The stability margin: the largest scale of the box about its nominal point with every plant
of the scaled box stable in the loop (robstab's margin), certified by zero exclusion."""

from __future__ import annotations

import math

import numpy as np

from studio.control import polynomials as poly
from studio.model.worst_case import Critical, WorstBound
from studio.robustness.branch import Minimum, minimise
from studio.robustness.family import PlantFamily
from studio.robustness.objectives import (
    critical_at,
    loop_of,
    modulus_at,
    modulus_bounds,
    relative_gap,
    sampled_plant,
    vertices,
)
from studio.robustness.stability import plants_stable, winding_number

SCALE_LIMIT = 8.0  # the stability margin is searched up to this scale of the box
SCALE_STEPS = 5  # bisection steps on the scale
SCALE_BOXES = 16  # each step's share of the budget: 1/16 of max_boxes (and of max_seconds)
CROSSING = 1e-6  # a scaled box is proved stable once min |N|/|S| is certainly above this


def stability_margin(family, R, S, delay, sampling_time, stable, modulus, budget) -> tuple[WorstBound, int]:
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
    return WorstBound(lo, upper, relative_gap(lo, upper), critical, "lower"), boxes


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


def _certify_scale(family, box, R, S, delay, sampling_time, budget) -> tuple[bool, Minimum]:
    """Whether every plant of ``box`` is certainly stable in the loop (zero exclusion), and the search."""
    shifted = PlantFamily(box, family.constants, family.factors, family.delay, family.reach)
    loop = loop_of(shifted, box, R, S, delay, sampling_time)
    m = minimise(loop, box, modulus_bounds, modulus_at, budget.tolerance, budget.max_boxes // SCALE_BOXES,
                 budget.max_seconds / SCALE_BOXES, (0.0, math.pi / sampling_time), target=CROSSING)  # fmt: skip
    return bool(m.reached and plants_stable(shifted, box) is True), m
