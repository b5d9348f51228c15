"""The modulus margin's branch and bound on batched enclosures (:mod:`studio.robustness.batch`).

The same search as :func:`studio.robustness.branch.minimise` for min |N/S| = min |1 + L| over
the box and the frequency range: the cells whose lower bound is not yet within the tolerance of
the best attained value are split (across the dimension that widens N/S's mean-value form
most) and their children enclosed together in one array pass; each child's centre gives an attained
value (studio's floating-point loop), polished by a bounded local search every
:data:`~studio.robustness.branch.POLISH_EVERY` boxes. The least lower bound of the cells left
is the certified value.
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np

from studio.robustness.batch import exclude_cells, split_dimension
from studio.robustness.branch import FREQUENCY_CELLS, POLISH_EVERY, Cell, LoopFamily, Minimum, enclosed_value, polish
from studio.robustness.family import ParameterBox
from studio.robustness.objectives import modulus_at, modulus_bounds

BATCH = 256  # cells split together


def minimise_modulus(loop: LoopFamily, box: ParameterBox, tolerance: float, max_boxes: int, max_seconds: float,
                     frequency_range: tuple[float, float]) -> Minimum:  # fmt: skip
    """The modulus margin's certified lower bound over ``box`` and ``frequency_range``, and the
    attained value with its plant and frequency (see the module's docstring)."""
    t0 = time.perf_counter()
    heap: list[tuple[float, int, Cell, int]] = []
    edges = np.linspace(*frequency_range, FREQUENCY_CELLS + 1)
    best: tuple[float, np.ndarray, float] = (math.inf, box.nominal, float(edges[0]))
    boxes = 0

    def examine(cells: list[Cell]) -> None:
        nonlocal best, boxes
        e = exclude_cells(loop, cells, 0.0)
        # N/S's shares where its form is bounded, else N's (near ω = 0, where S holds 0 on the cell)
        ratio_bounded = np.all(np.isfinite(e.modulus_shares), axis=1, keepdims=True)
        for cell, low, shares in zip(
            cells, e.modulus_low.tolist(), np.where(ratio_bounded, e.modulus_shares, e.shares)
        ):
            boxes += 1
            theta, w = cell.centre
            value = modulus_at(*loop.at(theta, w))
            if value < best[0]:
                best = (value, theta, w)
            if low < best[0]:  # else it cannot hold a value below the best: dropped
                heapq.heappush(heap, (low, boxes, cell, split_dimension(loop, cell, shares)))

    examine([Cell(box.lower.copy(), box.upper.copy(), float(a), float(b)) for a, b in zip(edges[:-1], edges[1:])])
    best, polished = polish(loop, modulus_at, best, box, frequency_range), boxes
    reached = False
    while heap:
        margin = tolerance * abs(best[0])
        if math.isfinite(best[0]) and best[0] - heap[0][0] <= margin:
            reached = True
            break
        if boxes >= max_boxes or time.perf_counter() - t0 > max_seconds:
            break
        if boxes - polished >= POLISH_EVERY:
            best, polished = polish(loop, modulus_at, best, box, frequency_range), boxes
        popped: list[tuple[float, int, Cell, int]] = []
        while heap and best[0] - heap[0][0] > margin and len(popped) < BATCH:
            popped.append(heapq.heappop(heap))
        examine([child for _, _, cell, dim in popped for child in cell.split(dim)])
    if not reached:
        best = polish(loop, modulus_at, best, box, frequency_range)
    best = enclosed_value(loop, modulus_bounds, best)
    lower = min(heap[0][0] if heap else best[0], best[0])
    return Minimum(lower, best[0], best[1], best[2], boxes, reached or not heap, time.perf_counter() - t0)
