"""Branch and bound over (parameters × frequency) on enclosures of the loop.

A cell is a sub-box of the parameters and an interval of frequencies. Its enclosure bounds the
objective over the whole cell (the certified side); its centre is one plant at one frequency,
whose value is attained (the other side). The cell of least lower bound is split (along the
dimension whose interval alone widens the enclosure most) until the best attained value is
within the tolerance of the least lower bound, or the budget ends: the least lower bound of the
cells left is then the certified value.
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import scipy.optimize
from flint import arb

from studio.robustness.enclosure import (
    LoopEnclosure,
    SampledFamily,
    above,
    ball,
    centred_enclosure,
    loop_at_point,
    loop_enclosure,
    loop_parts,
    loop_values,
)
from studio.robustness.family import ParameterBox, PlantFamily
from studio.robustness.jet import Jet

FREQUENCY_CELLS = 32  # the frequency axis starts in this many equal cells
POLISH_EVERY = 2000  # boxes between two local searches from the best attained point
PROBE_EVERY = 3  # levels between two measurements of which parameter widens a cell's enclosure most


@dataclass(frozen=True)
class Cell:
    lower: np.ndarray  # parameters, box.names order
    upper: np.ndarray
    w_lower: float  # rad/s
    w_upper: float

    @property
    def centre(self) -> tuple[np.ndarray, float]:
        return (self.lower + self.upper) / 2, (self.w_lower + self.w_upper) / 2

    def split(self, dim: int) -> tuple[Cell, Cell]:
        """Halves along ``dim`` (the frequency is the last dimension)."""
        if dim == self.lower.size:
            mid = (self.w_lower + self.w_upper) / 2
            return Cell(self.lower, self.upper, self.w_lower, mid), Cell(self.lower, self.upper, mid, self.w_upper)
        return self.cut(dim, (self.lower[dim] + self.upper[dim]) / 2)

    def cut(self, dim: int, at: float) -> tuple[Cell, Cell]:
        """The two parts of the cell on either side of parameter ``dim`` = ``at``."""
        upper, lower = self.upper.copy(), self.lower.copy()
        upper[dim], lower[dim] = at, at
        return Cell(self.lower, upper, self.w_lower, self.w_upper), Cell(lower, self.upper, self.w_lower, self.w_upper)

    def only(self, dim: int) -> Cell:
        """The cell collapsed to its centre in every dimension but ``dim``."""
        theta, w = self.centre
        if dim == self.lower.size:
            return Cell(theta, theta, self.w_lower, self.w_upper)
        lower, upper = theta.copy(), theta.copy()
        lower[dim], upper[dim] = self.lower[dim], self.upper[dim]
        return Cell(lower, upper, w, w)


@dataclass(frozen=True)
class LoopFamily:
    """The loop (R, S, ``delay`` samples) closed on every plant of ``family``, sampled as ``sampled``."""

    family: PlantFamily
    sampled: SampledFamily
    R: np.ndarray
    S: np.ndarray
    delay: int

    def enclose(self, cell: Cell) -> LoopEnclosure:
        """N, S, R over the cell: the naive ball, and the mean-value form about its centre,
        N(c) + Σ_i ∂N/∂x_i(cell)·[-r_i, r_i] over the parameters and the frequency."""
        names = self.family.box.names
        count = len(names) + 1
        jets = {
            n: Jet.variable(ball(float(lo), float(hi)), i, count)
            for i, (n, lo, hi) in enumerate(zip(names, cell.lower, cell.upper))
        }
        omega = Jet.variable(ball(cell.w_lower, cell.w_upper), count - 1, count)
        factors = self.family.factors(self.family.values(jets, arb))
        parts = loop_parts(self.sampled, factors, self.R, self.S, self.delay, omega)
        theta, w = cell.centre
        radii = [_radius(lo, c, hi) for lo, c, hi in zip(cell.lower, theta, cell.upper)]
        radii.append(_radius(cell.w_lower, w, cell.w_upper))
        centre = loop_parts(self.sampled, self._point(theta), self.R, self.S, self.delay, arb(float(w)))
        return replace(centred_enclosure(centre, parts, radii), frequency=(cell.w_lower, cell.w_upper))

    def naive(self, cell: Cell) -> LoopEnclosure:
        """N, S, R over the cell by plain ball evaluation."""
        factors = self._balls(cell.lower, cell.upper)
        e = loop_enclosure(self.sampled, factors, self.R, self.S, self.delay, ball(cell.w_lower, cell.w_upper))
        return replace(e, frequency=(cell.w_lower, cell.w_upper))

    def _balls(self, lower: np.ndarray, upper: np.ndarray):
        names = self.family.box.names
        balls = {n: ball(float(lo), float(hi)) for n, lo, hi in zip(names, lower, upper)}
        return self.family.factors(self.family.values(balls, arb))

    def at_ball(self, theta: np.ndarray, w: float) -> tuple:
        """(N, S, R) enclosed at one plant and frequency."""
        return loop_values(self.sampled, self._point(theta), self.R, self.S, self.delay, arb(float(w)))

    def _point(self, theta: np.ndarray):
        """The factors of the plant ``theta``, as exact balls."""
        return self.family.factors(
            self.family.values({n: arb(float(v)) for n, v in zip(self.family.box.names, theta)}, arb)
        )

    def at(self, theta: np.ndarray, w: float) -> tuple[complex, ...]:
        """(N, S, R) of the plant ``theta`` at ``w``, in floating point."""
        return loop_at_point(self.sampled, self.family.plant_factors(theta), self.R, self.S, self.delay, w)


Bounds = Callable[[LoopEnclosure], tuple[float, float]]  # (lower, upper) of the objective on a cell
Objective = Callable[[complex, complex, complex], float]  # its value at one point, from (N, S, R)
Attain = Callable[["LoopFamily", Cell], tuple[float, float]]  # a value attained in a cell, and where (ω)


@dataclass(frozen=True)
class Minimum:
    """The certified ``lower`` bound of the objective's minimum, the ``attained`` value at
    ``parameters`` and ``frequency``, the cells examined and whether ``tolerance`` was reached."""

    lower: float
    attained: float
    parameters: np.ndarray
    frequency: float
    boxes: int
    reached: bool
    seconds: float


def minimise(
    loop: LoopFamily,
    box: ParameterBox,
    bounds: Bounds,
    objective: Objective | None,
    tolerance: float,
    max_boxes: int,
    max_seconds: float,
    frequency_range: tuple[float, float],
    target: float | None = None,
    attain: Attain | None = None,
    refine: bool = True,
    start: tuple[float, np.ndarray, float] | None = None,
) -> Minimum:
    """The minimum over the box and the frequency range of the objective ``bounds`` encloses.

    With a ``target``, only which side of it the minimum lies on: the search stops once every
    cell's lower bound is above it (``reached``) or a point below it is found (not ``reached``).
    ``attain`` gives the attained value in a cell (default: ``objective`` at its centre);
    ``refine`` polishes the best point by a local search on ``objective`` and replaces its value
    by its enclosure's upper end (for an objective defined at every point); ``start`` is a
    known attained (value, parameters, frequency).
    """
    t0 = time.perf_counter()
    if attain is None:
        assert objective is not None, "an objective or an attain function"
        attain = _centre_value(objective)
    refine = refine and objective is not None
    edges = np.linspace(*frequency_range, FREQUENCY_CELLS + 1)
    heap: list[tuple[float, int, Cell, np.ndarray, int]] = []
    best = start or (math.inf, box.nominal, float(edges[0]))
    boxes = 0
    for a, b in zip(edges[:-1], edges[1:]):
        cell = Cell(box.lower.copy(), box.upper.copy(), float(a), float(b))
        low, best = _examine(loop, cell, bounds, attain, best)
        boxes += 1
        if low < math.inf:
            heapq.heappush(heap, (low, boxes, cell, enclosure_spread(loop, cell, bounds), 0))
    if refine:
        best = polish(loop, objective, best, box, frequency_range)
    polished = boxes
    reached = False
    while heap:
        low, _, cell, spread, age = heap[0]
        if target is not None and (low > target or best[0] < target):
            reached = low > target
            break
        if target is None and math.isfinite(best[0]) and best[0] - low <= tolerance * abs(best[0]):
            reached = True
            break
        if boxes >= max_boxes or time.perf_counter() - t0 > max_seconds:
            break
        heapq.heappop(heap)
        if refine and boxes - polished >= POLISH_EVERY:
            best, polished = polish(loop, objective, best, box, frequency_range), boxes
        children, inherited, age = bisect_cell(loop, cell, bounds, spread, age)
        for child in children:
            child_low, best = _examine(loop, child, bounds, attain, best)
            boxes += 1
            if child_low < best[0]:
                heapq.heappush(heap, (child_low, boxes, child, inherited, age))
    if refine and (target is None or not reached):
        best = polish(loop, objective, best, box, frequency_range)
    if refine:
        best = enclosed_value(loop, bounds, best)
    lower = min(heap[0][0] if heap else best[0], best[0])
    if not heap:  # every cell proved above the best point (or free of the objective)
        reached = lower > target if target is not None else True
    return Minimum(lower, best[0], best[1], best[2], boxes, reached, time.perf_counter() - t0)


def polish(loop: LoopFamily, objective: Objective | None, best, box: ParameterBox, frequency_range):
    """The best attained point improved by a bounded local search (Powell) on the objective."""
    value, theta, w = best
    if objective is None or not math.isfinite(value):
        return best
    span = np.append(box.upper - box.lower, frequency_range[1] - frequency_range[0])
    span = np.where(span > 0, span, 1.0)
    origin = np.append(box.lower, frequency_range[0])
    bounds = [(0.0, 1.0)] * span.size

    def point(x):
        y = origin + np.clip(x, 0.0, 1.0) * span
        return loop.family.box.into(y[:-1]), float(y[-1])  # an ellipsoid's plants only

    def f(x):
        out = objective(*loop.at(*point(x)))
        return out if math.isfinite(out) else 1e300

    x0 = (np.append(theta, w) - origin) / span
    result = scipy.optimize.minimize(f, x0, method="Powell", bounds=bounds, options={"xtol": 1e-6, "maxfev": 400})
    if result.fun < value:
        at, frequency = point(result.x)
        return float(result.fun), at, frequency
    return best


def enclosed_value(loop: LoopFamily, bounds: Bounds, best):
    """The best point's value replaced by the upper end of its enclosure: still attained there
    (at or above the exact value at that point), and free of the floating sum's truncation."""
    value, theta, w = best
    if not math.isfinite(value):
        return best
    return bounds(loop.enclose(Cell(theta, theta, w, w)))[1], theta, w


def _centre_value(objective: Objective) -> Attain:
    def attain(loop: LoopFamily, cell: Cell) -> tuple[float, float]:
        theta, w = cell.centre
        return float(objective(*loop.at(theta, w))), w

    return attain


def _examine(loop: LoopFamily, cell: Cell, bounds: Bounds, attain: Attain, best):
    """The cell's lower bound; the best attained value updated with the cell's (at its centre, or
    for an ellipsoid's ball at the centre drawn into the ball; a cell outside the ball is
    discarded: no plant of the set is in it)."""
    box = loop.family.box
    if not box.holds(cell.lower, cell.upper):
        return math.inf, best
    low, _ = bounds(loop.enclose(cell))
    theta = box.into(cell.centre[0])
    value, w = attain(loop, Cell(theta, theta, cell.w_lower, cell.w_upper))
    if value < best[0]:
        best = (value, theta, w)
    return low, best


def bisect_cell(
    loop: LoopFamily, cell: Cell, bounds: Bounds, spread: np.ndarray, age: int
) -> tuple[tuple[Cell, Cell], np.ndarray, int]:
    """The cell's halves across the dimension whose interval widens its enclosure most (the
    spread measured again every :data:`PROBE_EVERY` levels, inherited halved between), the
    children's spread and their age."""
    if age >= PROBE_EVERY:
        spread, age = enclosure_spread(loop, cell, bounds), 0
    dim = int(np.argmax(spread))
    inherited = spread.copy()
    inherited[dim] /= 2  # an enclosure's width is about proportional to its intervals'
    return cell.split(dim), inherited, age + 1


def enclosure_spread(loop: LoopFamily, cell: Cell, bounds: Bounds) -> np.ndarray:
    """Per dimension (the parameters, then the frequency), how much that dimension's interval
    alone widens the objective's enclosure; where that is unbounded in some dimension (|S| -> 0
    at ω = 0), how much it widens N's."""
    probes = [loop.naive(cell.only(dim)) for dim in range(cell.lower.size + 1)]
    widths = []
    for e in probes:
        low, high = bounds(e)
        widths.append(high - low)
    if all(math.isfinite(w) for w in widths):
        return np.array(widths)
    return np.array([_radius_of(e.N[0]) for e in probes])


def _radius_of(z) -> float:
    return float(max(z.real.rad(), z.imag.rad()))


def _radius(lower: float, centre: float, upper: float) -> float:
    """An upper bound of the distance from ``centre`` to either end."""
    return max(above(arb(upper) - arb(centre)), above(arb(centre) - arb(lower)), 0.0)
