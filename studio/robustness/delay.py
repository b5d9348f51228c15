"""The delay margin over a box: enclosures of the delay at which each gain crossover reaches -1.

A delay τ rotates the loop L(e^{jωT}) by e^{-jωτ}. At a gain crossover (|L| = 1) it reaches -1
once ωτ = PM with PM = π + arg L in (0, 2π] (arg in (-π, π]), so the delay margin of a plant
is the least PM/ω over its crossovers, as studio's loop analysis defines it. Over the pairs
(plant, ω) of a cell the quantity to minimise is

    g(θ, ω) = PM(θ, ω)/ω where |L(θ, ω)| = 1,   +∞ elsewhere,

and its minimum over the box is the worst delay margin. A cell on which |L| is enclosed away
from 1 holds no crossover (g = +∞ there: the branch and bound drops it); on the others
g ≥ lower(PM)/upper(ω). The nominal loop stable and every plant of the box stable in it (zero
exclusion of N) and no crossover reaching -1 for τ below that bound: by continuity of the
Nyquist curve in τ, every plant keeps its loop stable under every delay below it.
"""

from __future__ import annotations

import cmath
import math

import numpy as np
import scipy.optimize
from flint import arb

from studio.robustness.batch import Exclusion
from studio.robustness.enclosure import LoopEnclosure, above, below
from studio.robustness.intervals import down, up

TWO_PI = 2 * math.pi


def delay_bounds(enclosure: LoopEnclosure) -> tuple[float, float]:
    """(lower, upper) floats bounding g over the enclosure's cell (both +∞ without a crossover)."""
    w_lower, w_upper = enclosure.frequency
    low, high, forms = _loop_gain(enclosure)
    if low > 1 or high < 1:
        return math.inf, math.inf
    pm_low, pm_high = arb(0), arb(TWO_PI)
    for form in forms:
        pm = form.arg() + arb.pi()
        if pm.lower() > pm_low:
            pm_low = pm.lower()
        if pm.upper() < pm_high:
            pm_high = pm.upper()
    distance = enclosure.modulus_margin()[0]  # |1 + L| >= this on the cell: at |L| = 1, |1 + L| = 2 sin(PM/2)
    if distance > 0:
        from_distance = (2 * (arb(min(distance, 2.0)) / 2).asin()).lower()
        if from_distance > pm_low:
            pm_low = from_distance
    if w_upper <= 0:
        return (math.inf, math.inf) if pm_low > 0 else (0.0, math.inf)
    lower = max(below(pm_low / arb(w_upper)), 0.0)
    upper = above(pm_high / arb(w_lower)) if w_lower > 0 else math.inf
    return lower, upper


def batched_delay_lower(e: Exclusion, w_lower: np.ndarray, w_upper: np.ndarray) -> np.ndarray:
    """The lower bound of :func:`delay_bounds` on every cell of a batched enclosure
    (:func:`studio.robustness.batch.exclude_zero`): +∞ where |L| is enclosed away from 1."""
    forms = [f - 1.0 for f in e.ratio_forms]  # L = N/S - 1
    with np.errstate(all="ignore"):
        low = np.nan_to_num(down(e.difference.abs_lower() / e.s_high), nan=0.0)
        high = np.where(e.s_low > 0, up(e.difference.abs_upper() / e.s_low), np.inf)
        for f in forms:
            low = np.fmax(low, np.nan_to_num(f.abs_lower(), nan=0.0))
            high = np.fmin(high, np.nan_to_num(f.abs_upper(), nan=np.inf))
        crossing = (low <= 1) & (high >= 1)
        # |1 + L| >= modulus_low on the cell, and at |L| = 1 |1 + L| = 2 sin(PM/2): PM >= 2 asin(modulus_low/2)
        # (numpy's arcsin is within an ulp or two: a relative 1e-12 below covers it)
        distance = np.minimum(np.nan_to_num(e.modulus_low, nan=0.0), 2.0)
        pm_low = np.maximum(down(2 * np.arcsin(distance / 2) * (1 - 1e-12)), 0.0)
        for n in np.flatnonzero(crossing):
            for f in forms:
                pm_low[n] = max(pm_low[n], _phase_margin_lower(f.rl[n], f.rh[n], f.il[n], f.ih[n]))
        at_zero = np.where(pm_low > 0, np.inf, 0.0)  # a cell at ω = 0 alone: no delay moves it
        lower = np.where(w_upper > 0, np.maximum(down(pm_low / w_upper), 0.0), at_zero)
    return np.where(crossing, lower, np.inf)


def _phase_margin_lower(rl: float, rh: float, il: float, ih: float) -> float:
    """A lower bound of PM = π + arg z over the rectangle (arg in (-π, π]): 0 where the rectangle
    holds 0 or meets the negative real axis from below (arg jumps there), else the least of the
    corners' arguments, each enclosed by python-flint (arg's extremes over a convex set that
    keeps away from 0 and from the cut lie at its corners)."""
    if not all(math.isfinite(x) for x in (rl, rh, il, ih)):
        return 0.0
    if (rl <= 0 <= rh and il <= 0 <= ih) or (rl < 0 and il < 0 <= ih):
        return 0.0
    return max(min(below(arb.atan2(arb(y), arb(x)) + arb.pi()) for x in (rl, rh) for y in (il, ih)), 0.0)


def _loop_gain(enclosure: LoopEnclosure) -> tuple[arb, arb, list]:
    """Bounds of |L| over the cell and L's enclosures: the tighter of L = (1 + L) - 1 from the
    return difference's own forms and |N - S|/|S| from the parts (which only bounds |L|, and
    is the tighter near a zero of S, where the ratio's forms widen as 1/S²)."""
    forms = [e - 1 for e in enclosure.return_difference]
    x_low = max(((n - s).abs_lower() for n in enclosure.N for s in enclosure.S), key=float)
    x_high = min(((n - s).abs_upper() for n in enclosure.N for s in enclosure.S), key=float)
    s_low = max((s.abs_lower() for s in enclosure.S), key=float)
    s_high = min((s.abs_upper() for s in enclosure.S), key=float)
    low, high = x_low / s_high, x_high / s_low if s_low > 0 else arb("inf")
    for f in forms:
        if f.abs_lower() > low:
            low = f.abs_lower()
        if f.abs_upper() < high:
            high = f.abs_upper()
    return low, high, forms


def crossover_delay(at, w_lower: float, w_upper: float) -> tuple[float, float]:
    """(PM/ω, ω) at a gain crossover of one plant inside [w_lower, w_upper], found by root
    finding on log|L| between the ends (floating point; ``at(ω)`` gives (N, S, R)); (+∞, centre)
    where |L| - 1 does not change sign between the ends."""

    def log_gain(w: float) -> float:
        N, S, _ = at(w)
        if S == 0:
            return math.inf
        value = abs((N - S) / S)
        return math.log(value) if value > 0 else -math.inf

    a, b = log_gain(w_lower), log_gain(w_upper)
    if not (np.isfinite(a) or np.isfinite(b)) or (a > 0) == (b > 0) or a == 0 or b == 0:
        return math.inf, (w_lower + w_upper) / 2
    w = scipy.optimize.brentq(lambda x: _finite(log_gain(x)), w_lower, w_upper, xtol=1e-13 * w_upper)
    N, S, _ = at(w)
    pm = cmath.phase((N - S) / S) + math.pi
    return (pm / w if w > 0 else math.inf), w


def _finite(x: float) -> float:
    return float(np.clip(x, -1e300, 1e300))
