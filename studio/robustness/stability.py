"""Stability of the loop on one plant (the argument principle) and on every plant of a box.

One plant: with every plant pole in the open left half-plane (its ZOH poles inside the unit
disc), N(z) = P(z^-1)/A(z^-1) has as many poles as zeros counted with the closed-loop poles
and N(∞) = S(0) ≠ 0, so the loop is stable iff the winding number of N(e^{jω}) about 0 over the
circle is 0 (no closed-loop pole outside). Over ω ∈ [0, π/T] (the other half is the conjugate)
each cell's enclosure of N excludes 0, so N stays in a half-plane there and its argument moves
by less than π: the increments between the cells' ends add up to exactly half the winding.

Every plant of a box: the continuous plants stable (:mod:`studio.robustness.hurwitz`), one
loop stable, and N ≠ 0 on the whole box × circle (zero exclusion: the closed-loop poles move
continuously with the parameters, and none crosses the circle).
"""

from __future__ import annotations

import numpy as np
from flint import arb

from studio.robustness.branch import Cell, LoopFamily
from studio.robustness.enclosure import ball
from studio.robustness.family import ParameterBox, PlantFamily
from studio.robustness.hurwitz import interval_hurwitz

MAX_WINDING_CELLS = 20_000
MAX_SPLITS = 6  # levels of box splitting for the plants' stability


def winding_number(loop: LoopFamily, point: np.ndarray, nyquist: float) -> int | None:
    """The winding number of N(e^{jω}) about 0 for the plant at ``point``, or None if undecided
    (N too close to 0 for the enclosures, or too many cells)."""
    stack = [(nyquist, 0.0)]  # intervals still to cover, the lowest on top
    total, cells = arb(0), 0
    previous = _value(loop, point, 0.0)
    while stack:
        b, a = stack.pop()
        cells += 1
        if cells > MAX_WINDING_CELLS:
            return None
        if all(N.contains(0) for N in loop.enclose(Cell(point, point, a, b)).N):
            if b - a < 1e-12 * max(nyquist, 1.0):
                return None
            mid = (a + b) / 2
            stack += [(b, mid), (mid, a)]
            continue
        value = _value(loop, point, b)
        total += _increment(previous, value)
        previous = value
    half = total / arb.pi()
    nearest = round(float(half.mid()))
    if not (half - nearest).contains(0) or (half - nearest).rad() > 0.25:
        return None
    return int(nearest)


def _value(loop: LoopFamily, point: np.ndarray, w: float):
    return loop.at_ball(point, w)[0]


def _increment(a, b) -> arb:
    """arg(b/a) in (-π, π): the argument's change between two values of one half-plane cell."""
    return (b / a).arg()


def plants_stable(family: PlantFamily, box: ParameterBox, depth: int = 0) -> bool | None:
    """True if every continuous plant of ``box`` is certainly stable (each factor's denominator
    Hurwitz over the box), None if undecided after :data:`MAX_SPLITS` levels of splitting.

    A discrete family needs no stable plant (:mod:`studio.robustness.discrete`), only a closed-loop
    polynomial whose leading coefficient A[0] S[0] + B[0] R[0] cannot vanish: True where B[0] does
    not vary over the box (A[0] is fixed), None where it does."""
    balls = {n: ball(float(lo), float(hi)) for n, lo, hi in zip(box.names, box.lower, box.upper)}
    factors = family.factors(family.values(balls, arb))
    if family.sampling_time is not None:
        ((B, _),) = factors
        return True if not B or arb(B[0]).rad() == 0 else None
    verdicts = [interval_hurwitz([arb(c) if not isinstance(c, arb) else c for c in den]) for _, den in factors]
    if all(v is True for v in verdicts):
        return True
    if depth >= MAX_SPLITS:
        return None
    results = [plants_stable(family, half, depth + 1) for half in box.halves()]
    return True if all(r is True for r in results) else None
