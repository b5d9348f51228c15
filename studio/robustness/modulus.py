"""Branch and bound on batched enclosures (:mod:`studio.robustness.batch`): the modulus margin
and the delay margin.

The same search as :func:`studio.robustness.branch.minimise`, for min |N/S| = min |1 + L| and
for the least PM/ω over the gain crossovers (:func:`~studio.robustness.delay.batched_delay_lower`),
over the box and the frequency range: the cells whose lower bound is not yet within the
tolerance of the best attained value are split (across the dimension that widens N/S's
mean-value form most) and their children enclosed together in one array pass; each child gives
an attained value in floating point (the modulus at its centre, polished by a bounded local
search every :data:`~studio.robustness.branch.POLISH_EVERY` boxes; the delay at a crossover of
its centre plant, found by root finding). The least lower bound of the cells left is the
certified value.
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Callable

import numpy as np

from studio.robustness.batch import Exclusion, exclude_cells, split_dimension
from studio.robustness.branch import FREQUENCY_CELLS, POLISH_EVERY, Cell, LoopFamily, Minimum, enclosed_value, polish
from studio.robustness.delay import batched_delay_lower
from studio.robustness.family import ParameterBox
from studio.robustness.objectives import crossover, modulus_at, modulus_bounds

BATCH = 256  # cells split together

Lower = Callable[[Exclusion, np.ndarray, np.ndarray], np.ndarray]  # (enclosure, w_lower, w_upper) -> bounds
Attain = Callable[[LoopFamily, Cell], tuple[float, float]]  # a cell -> (attained value, its frequency)


def minimise_modulus(loop: LoopFamily, box: ParameterBox, tolerance: float, max_boxes: int, max_seconds: float,
                     frequency_range: tuple[float, float]) -> Minimum:  # fmt: skip
    """The modulus margin's certified lower bound over ``box`` and ``frequency_range``, and the
    attained value with its plant and frequency (see the module's docstring)."""

    def attain(loop: LoopFamily, cell: Cell) -> tuple[float, float]:
        theta, w = cell.centre
        return modulus_at(*loop.at(theta, w)), w

    return _minimise(loop, box, lambda e, lo, hi: e.modulus_low, attain, True, tolerance, max_boxes, max_seconds,
                     frequency_range, None)  # fmt: skip


def minimise_delay(loop: LoopFamily, box: ParameterBox, tolerance: float, max_boxes: int, max_seconds: float,
                   frequency_range: tuple[float, float], start=None) -> Minimum:  # fmt: skip
    """The delay margin's certified lower bound (the least PM/ω over every plant's gain
    crossovers; +∞ where no plant has one) and the attained value with its plant and crossover;
    ``start``: a known (value, plant, ω)."""
    return _minimise(loop, box, batched_delay_lower, crossover, False, tolerance, max_boxes, max_seconds,
                     frequency_range, start)  # fmt: skip


def _minimise(loop: LoopFamily, box: ParameterBox, lower: Lower, attain: Attain, modulus: bool, tolerance: float,
              max_boxes: int, max_seconds: float, frequency_range: tuple[float, float], start) -> Minimum:  # fmt: skip
    """The batched branch and bound; ``modulus``: polish the best point on the modulus margin
    and take its enclosure's upper end as the attained value. An ellipsoid's cells outside its ball are discarded and
    its values attained inside it only."""
    t0 = time.perf_counter()
    heap: list[tuple[float, int, Cell, int]] = []
    edges = np.linspace(*frequency_range, FREQUENCY_CELLS + 1)
    best: tuple[float, np.ndarray, float] = start or (math.inf, box.nominal, float(edges[0]))
    boxes = 0

    def examine(cells: list[Cell]) -> None:
        nonlocal best, boxes
        cells = [c for c in cells if box.holds(c.lower, c.upper)]
        if not cells:
            return
        e = exclude_cells(loop, cells, 0.0)
        lows = lower(e, np.array([c.w_lower for c in cells]), np.array([c.w_upper for c in cells]))
        # N/S's shares where its form is bounded, else N's (near ω = 0, where S holds 0 on the cell)
        ratio_bounded = np.all(np.isfinite(e.modulus_shares), axis=1, keepdims=True)
        for cell, low, shares in zip(cells, lows.tolist(), np.where(ratio_bounded, e.modulus_shares, e.shares)):
            boxes += 1
            theta = box.into(cell.centre[0])
            value, w = attain(loop, Cell(theta, theta, cell.w_lower, cell.w_upper))
            if value < best[0]:
                best = (value, theta, w)
            if low < best[0]:  # else it cannot hold a value below the best: dropped
                heapq.heappush(heap, (low, boxes, cell, split_dimension(loop, cell, shares)))

    def open_(low: float) -> bool:
        return not math.isfinite(best[0]) or best[0] - low > tolerance * abs(best[0])

    examine([Cell(box.lower.copy(), box.upper.copy(), float(a), float(b)) for a, b in zip(edges[:-1], edges[1:])])
    if modulus:
        best = polish(loop, modulus_at, best, box, frequency_range)
    polished, reached = boxes, False
    while heap:
        if not open_(heap[0][0]):
            reached = True
            break
        if boxes >= max_boxes or time.perf_counter() - t0 > max_seconds:
            break
        if modulus and boxes - polished >= POLISH_EVERY:
            best, polished = polish(loop, modulus_at, best, box, frequency_range), boxes
        popped: list[tuple[float, int, Cell, int]] = []
        while heap and open_(heap[0][0]) and len(popped) < BATCH:
            popped.append(heapq.heappop(heap))
        examine([child for _, _, cell, dim in popped for child in cell.split(dim)])
    if modulus:
        if not reached:
            best = polish(loop, modulus_at, best, box, frequency_range)
        best = enclosed_value(loop, modulus_bounds, best)
    low = min(heap[0][0] if heap else best[0], best[0])
    return Minimum(low, best[0], best[1], best[2], boxes, reached or not heap, time.perf_counter() - t0)
