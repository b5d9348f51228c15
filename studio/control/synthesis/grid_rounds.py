"""A synthesised controller checked between its design grid's points.

The convex problem imposes the goals at the grid's frequencies only; a lightly damped model's
loop can dip between two of them. The chosen controller's loops are evaluated on a grid ten
times denser, on the design model and every mismatch model, and the frequencies where a goal
dips below its value (the deepest point of each dip) join the design grid for another solve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from studio.control import polynomials as poly
from studio.control.synthesis.synthesis_data import SynthesisData, plant_response
from studio.control.synthesis.templates import Template, closed_loop_function

# the goals are imposed on the design grid 0.2 % tighter than asked: between grid points a
# binding constraint dips by up to ~1e-4 (measured on the test corpus), and the exact check
# afterwards, on every model, must find the goal met
GRID_ALLOWANCE = 2e-3
DENSITY = 10  # points of the check between two of the design grid's
ROUNDS = 3  # re-solves at most
MOST_ADDED = 60  # frequencies added per round, the deepest dips first


@dataclass(frozen=True)
class Goals:
    """The goals as asked (the design grid's are tightened): dM, tau in s, the templates."""

    modulus_margin: float
    delay_margin: float
    templates: tuple[Template, ...] = ()


def denser(w: np.ndarray, density: int = DENSITY) -> np.ndarray:
    """``w`` with ``density - 1`` points between each two of its neighbours."""
    index = np.linspace(0, w.size - 1, (w.size - 1) * density + 1)
    return np.interp(index, np.arange(w.size), w)


def missed_frequencies(data: SynthesisData, R, S, goals: Goals) -> np.ndarray:
    """The deepest point of every dip of a goal below its value, between the design grid's points."""
    w = denser(data.w)
    fr = lambda p: poly.frequency_response(p, w, data.sampling_time)  # noqa: E731
    K = fr(R) / fr(S)
    violation = np.full(w.size, -np.inf)
    g = 2 * np.sin(np.minimum(w * goals.delay_margin, np.pi) / 2)
    for G in _responses(data, w):
        one = 1 + G * K
        need = [goals.modulus_margin / np.abs(one), g * np.abs(G * K / one)]
        for t in goals.templates:
            need.append(np.where(t.mask(w), closed_loop_function(t.function, G, K) / t.bound, 0.0))
        violation = np.maximum(violation, np.max(need, axis=0) - 1)
    return _deepest(w, violation, data.w)


def _responses(data: SynthesisData, w: np.ndarray) -> list[np.ndarray]:
    """G q^-d on ``w`` of the design model and of each mismatch model."""
    plants = [(data.A, data.B), *data.plants]
    return [plant_response(p, w, data.sampling_time, data.delay) for p in plants]


def _deepest(w: np.ndarray, violation: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """The frequency of largest violation in each run of violated points, not already on ``grid``."""
    bad = violation > 0
    if not bad.any():
        return np.empty(0)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], bad.astype(int), [0]])))
    runs = [
        (float(np.max(violation[a:b])), float(w[a + int(np.argmax(violation[a:b]))]))
        for a, b in zip(edges[::2], edges[1::2])
    ]
    runs.sort(reverse=True)
    found = np.array([f for _, f in runs[:MOST_ADDED]])
    return found[~np.isin(found, grid)]


def checked_between_points(goals: Goals, data: SynthesisData, best, on_grid):
    """``best`` (an :class:`~studio.control.synthesis.inner.Outcome`) re-solved, a few times at most, with
    the frequencies where a goal dips between the grid's points added to the grid (``on_grid``
    builds the data on a grid); the data and the outcome of the last solve that met the goals."""
    from studio.control.synthesis.inner import closed_loop_for, controller_of, evaluate, polished

    for _ in range(ROUNDS):
        R, S = controller_of(data, closed_loop_for(data, best.candidate), best.q)
        added = missed_frequencies(data, R, S, goals)
        if not added.size:
            break
        finer = on_grid(np.unique(np.concatenate([data.w, added])))
        again = polished(finer, evaluate(finer, [best.candidate])[0])
        if again.q is None or not again.meets_time_goals:
            break
        data, best = finer, again
    return data, best
