"""What a worst case looks like: the Nyquist curves of the nominal and the critical plant, and
ΔM over the two parameters that move it most (the report's worst-case figures).

These are sampled views, computed in floating point from each plant's ZOH: they show where
the worst case lies; the certified bounds are the worst case's own. A sampled value below a
certified lower bound would contradict it, and is reported as a failed check.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from studio.control import polynomials as poly
from studio.model.worst_case import CriticalNyquist, MarginMap, WorstCase
from studio.robustness.family import PlantFamily
from studio.robustness.objectives import sampled_plant

FREQUENCIES = 400  # the views' frequency grid, log-spaced up to the Nyquist frequency
MAP_POINTS = 15  # per axis of the two-parameter map
LINE_POINTS = 41  # along the one parameter of a one-parameter box
INFLUENCE_POINTS = 9  # along each parameter's range, to rank the parameters


def with_views(family: PlantFamily, R, S, delay: int, sampling_time: float, case: WorstCase) -> WorstCase:
    """``case`` with its Nyquist curves and ΔM map (none where the nominal loop is unstable)."""
    critical = case.modulus_margin.critical
    if critical is None or case.modulus_margin.upper is None:
        return case
    loop = _SampledLoop(family, np.asarray(R, float), np.asarray(S, float), int(delay), sampling_time)
    point = family.box.point_of(critical.parameters)
    loop.add_frequency(critical.frequency)
    nyquist = CriticalNyquist(loop.frequency, loop.response(family.box.nominal)[0], loop.response(point)[0])
    if not family.box.names:
        return replace(case, nyquist=nyquist)
    margin_map = _margin_map(loop, point)
    notes = case.notes
    lower = case.modulus_margin.lower
    least = float(np.nanmin(margin_map.modulus_margin))
    if lower is not None and least < lower * (1 - 1e-6):
        notes += (f"CHECK FAILED: a plant of the ΔM map has ΔM = {least:.6g}, below the certified bound {lower:.6g}",)
    return replace(case, nyquist=nyquist, margin_map=margin_map, notes=notes)


class _SampledLoop:
    """L(e^{jωT}) = q^-d B R / (A S) of the plants of a family, on one frequency grid."""

    def __init__(self, family: PlantFamily, R: np.ndarray, S: np.ndarray, delay: int, sampling_time: float):
        self.family, self.R, self.S, self.delay, self.sampling_time = family, R, S, delay, sampling_time
        nyquist = math.pi / sampling_time
        self.frequency = np.geomspace(1e-4 * nyquist, nyquist, FREQUENCIES)

    def add_frequency(self, w: float | None) -> None:
        if w is not None and 0 < w <= self.frequency[-1]:
            self.frequency = np.unique(np.append(self.frequency, w))

    def response(self, point: np.ndarray) -> tuple[np.ndarray, bool]:
        """(L on the grid, whether the closed loop is stable) on the plant at ``point``."""
        A, B = sampled_plant(self.family, point, self.sampling_time)
        B = poly.shift(B, self.delay)
        characteristic = poly.add(poly.mul(A, self.S), poly.mul(B, self.R))
        stable = bool(np.all(np.abs(poly.roots_z(characteristic)) < 1))
        value = lambda c: poly.frequency_response(c, self.frequency, self.sampling_time)  # noqa: E731
        return value(B) * value(self.R) / (value(A) * value(self.S)), stable

    def modulus_margin(self, point: np.ndarray) -> float:
        """ΔM of the plant at ``point`` (NaN for a point outside an ellipsoid's ball: not a plant of the set)."""
        if not self.family.box.holds(point, point):
            return math.nan
        L, stable = self.response(point)
        return float(np.min(np.abs(1 + L))) if stable else 0.0


def _margin_map(loop: _SampledLoop, critical: np.ndarray) -> MarginMap:
    box = loop.family.box
    influence = {}
    for i, name in enumerate(box.names):
        along = np.linspace(box.lower[i], box.upper[i], INFLUENCE_POINTS)
        spread = [loop.modulus_margin(_moved(critical, i, v)) for v in along]
        influence[name] = float(np.nanmax(spread) - np.nanmin(spread)) if np.any(np.isfinite(spread)) else 0.0
    ranked = sorted(range(len(box.names)), key=lambda i: -influence[box.names[i]])[:2]
    fixed = {n: float(critical[i]) for i, n in enumerate(box.names) if i not in ranked}
    points = {
        "critical": dict(zip(box.names, map(float, critical))),
        "nominal": dict(zip(box.names, map(float, box.nominal))),
    }
    axes = [np.linspace(box.lower[i], box.upper[i], MAP_POINTS if len(ranked) == 2 else LINE_POINTS) for i in ranked]
    if len(ranked) == 1:
        line = np.array([loop.modulus_margin(_moved(critical, ranked[0], v)) for v in axes[0]])
        return MarginMap((box.names[ranked[0]],), axes[0], np.empty(0), line, fixed, influence, **points)
    grid = np.array(
        [[loop.modulus_margin(_moved(_moved(critical, ranked[0], x), ranked[1], y)) for x in axes[0]] for y in axes[1]]
    )
    return MarginMap(tuple(box.names[i] for i in ranked), axes[0], axes[1], grid, fixed, influence, **points)


def _moved(point: np.ndarray, i: int, value: float) -> np.ndarray:
    out = point.copy()
    out[i] = value
    return out
