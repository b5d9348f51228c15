"""The loop of a family over a box, the objectives its worst case searches, and their pieces.

Shared by :mod:`studio.robustness.stage` (the worst case), :mod:`studio.robustness.scale` (the
stability margin) and :mod:`studio.robustness.views`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from flint import arb

from studio.control import polynomials as poly
from studio.model.worst_case import Critical
from studio.plant.discretise import zoh
from studio.plant.transfer import TransferFunction
from studio.robustness.branch import Cell, LoopFamily
from studio.robustness.delay import crossover_delay
from studio.robustness.discrete import DiscreteSampling, discrete_polynomials
from studio.robustness.enclosure import ball, sampled_family, tail_is_bounded
from studio.robustness.family import ParameterBox, PlantFamily

TAIL_TOLERANCE = 1e-5  # the aliasing tail's bound, relative to the plant's peak: far below the gaps asked for
TAIL_SPLITS = 6  # halvings of a box whose enclosure leaves the tail unbounded (a large scaled box)


@dataclass(frozen=True)
class Budget:
    """Tolerance on the relative gap, and limits per objective."""

    tolerance: float = 0.01
    max_boxes: int = 40_000
    max_seconds: float = 600.0  # a safety net: a run stopped by it depends on the machine's speed


DEFAULT_BUDGET = Budget()


def loop_of(
    family: PlantFamily, box: ParameterBox, R, S, delay: int, sampling_time: float, tail: float = TAIL_TOLERANCE
) -> LoopFamily:
    """The loop over every plant of ``box``, its aliasing tail bounded over the whole box (below
    ``tail`` times the nominal plant's peak, where the aliases summed allow it); a discrete
    family's own, with no aliases."""
    if family.sampling_time is not None:
        loop = DiscreteSampling(family.sampling_time)
        return LoopFamily(family, loop, np.asarray(R, float), np.asarray(S, float), int(delay))  # type: ignore[arg-type]
    box_factors = _box_factors(family, box)
    cover = _tail_cover(family, box, sampling_time, box_factors)
    scale = _plant_scale(family.plant_factors(box.nominal))
    sampled = sampled_family(box_factors, sampling_time, family.delay, tail * scale, cover)
    return LoopFamily(family, sampled, np.asarray(R, float), np.asarray(S, float), int(delay))


def _box_factors(family: PlantFamily, box: ParameterBox):
    balls = {n: ball(float(lo), float(hi)) for n, lo, hi in zip(box.names, box.lower, box.upper)}
    return family.factors(family.values(balls, arb))


def _tail_cover(family: PlantFamily, box: ParameterBox, sampling_time: float, factors, depth: int = 0) -> list:
    """The factors' enclosures over sub-boxes covering ``box`` (``factors``: over ``box``), halved
    (at most :data:`TAIL_SPLITS` times) where an enclosure is too wide to bound the aliasing tail."""
    if depth >= TAIL_SPLITS or tail_is_bounded(factors, sampling_time, family.delay):
        return [factors]
    return [
        piece
        for half in box.halves()
        for piece in _tail_cover(family, half, sampling_time, _box_factors(family, half), depth + 1)
    ]


def _plant_scale(factors) -> float:
    """|G| at its DC or, for a plant with a zero or pole at s = 0, its peak on a coarse grid."""
    w = np.logspace(-3, 3, 61)
    g = np.ones(w.size, complex)
    for num, den in factors:
        g *= np.polyval(np.asarray(num, float), 1j * w) / np.polyval(np.asarray(den, float), 1j * w)
    return float(np.max(np.abs(g[np.isfinite(g)]))) if np.any(np.isfinite(g)) else 1.0


def modulus_bounds(enclosure) -> tuple[float, float]:
    return enclosure.modulus_margin()


def modulus_at(N: complex, S: complex, R: complex) -> float:
    return abs(N) / abs(S) if S else math.inf


def negative_sup_bounds(enclosure) -> tuple[float, float]:
    low, high = enclosure.sup()
    return -high, -low


def negative_sup_at(N: complex, S: complex, R: complex) -> float:
    return -abs(R) / abs(N) if N else -math.inf


def critical_at(box: ParameterBox, parameters: np.ndarray, frequency: float | None) -> Critical:
    return Critical(box.named(parameters), frequency)


def relative_gap(lower: float, upper: float) -> float | None:
    return (upper - lower) / abs(upper) if upper and math.isfinite(upper) and math.isfinite(lower) else None


def sampled_plant(family: PlantFamily, point: np.ndarray, sampling_time: float) -> tuple[np.ndarray, np.ndarray]:
    """A and B (ascending q^-1, the plant's own delay in B) of the ZOH of the plant at ``point``
    (a discrete family's own polynomials)."""
    if family.sampling_time is not None:
        return discrete_polynomials(family.plant_factors(point))
    num, den = np.ones(1), np.ones(1)
    for n, d in family.plant_factors(point):
        num, den = np.polymul(num, np.asarray(n, float)), np.polymul(den, np.asarray(d, float))
    gd = zoh(TransferFunction.from_coefficients(num, den), sampling_time, family.delay, keep_coefficients=True,
             measure=False)  # fmt: skip
    return poly.plant_polynomials(gd)


def crossover(loop: LoopFamily, cell: Cell) -> tuple[float, float]:
    theta = cell.centre[0]
    return crossover_delay(lambda w: loop.at(theta, w), cell.w_lower, cell.w_upper)


def vertices(box: ParameterBox) -> list[np.ndarray]:
    """The box's vertices (none above 6 dimensions); a ball's axis ends."""
    if box.ellipsoid is not None:
        ends = [box.nominal + sign * (box.upper - box.nominal) * np.eye(box.nominal.size)[i] for i in
                range(box.nominal.size) for sign in (1.0, -1.0)]  # fmt: skip
        return ends
    if box.lower.size > 6:
        return []
    grids = np.meshgrid(*[[lo, hi] for lo, hi in zip(box.lower, box.upper)], indexing="ij")
    return [np.array(v) for v in zip(*(g.ravel() for g in grids))]
