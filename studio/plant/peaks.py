"""A peak of |F| on a frequency axis: refined by nested grids, and resolved between methods.

:func:`resolve_peak` takes each method's (value, frequency), evaluates |F| directly at that
frequency and refines about it; the largest value attained is the peak reported, and the
record (:class:`studio.model.peaks.PeakResolution`) says which method missed and whether every
method's value is reproduced at its own frequency.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from studio.errors import NumericalError
from studio.model.peaks import EVALUATION_ACCURACY, PeakEstimate, PeakResolution

REFINE_POINTS = 65  # frequencies per round of a refinement
ROUNDING = 1e-12  # a rise of |F| below this (relative) is the evaluation's rounding: it does not move the peak
BRACKET = 1e-3  # half-width of the bracket about a method's frequency, relative to it

# AB13DD's tolerance, tightest first: where its iteration does not converge at one, the next is tried
TOLERANCES = (1e-10, 1e-8, 1e-6)

Gain = Callable[[np.ndarray], np.ndarray]  # frequencies (rad/s) -> |F| there


def refined_peak(gain: Gain, low: float, high: float, best: float, where: float) -> tuple[float, float]:
    """The largest |F| in [low, high] by nested grids, starting from (best, where).

    Each round evaluates :data:`REFINE_POINTS` frequencies across the bracket and keeps the
    best's neighbours, so the bracket shrinks by (REFINE_POINTS - 1) / 2 a round down to a
    relative width of 1e-12; no unimodality is assumed, as a bracketing scalar search would.

    Examples
    --------
    >>> gain = lambda w: 1 / np.abs(1 - w**2 + 0.02j * w)   # a resonance at 1 rad/s, zeta 0.01
    >>> peak, where = refined_peak(gain, 0.5, 1.5, 0.0, 0.5)
    >>> bool(abs(peak - 1 / (0.02 * np.sqrt(1 - 1e-4))) < 1e-9), bool(abs(where - np.sqrt(1 - 2e-4)) < 1e-6)  # closed form
    (True, True)
    """
    while high - low > 1e-12 * max(abs(high), 1e-300):
        w = np.linspace(low, high, REFINE_POINTS)
        with np.errstate(all="ignore"):
            gains = gain(w)
        gains = np.where(np.isfinite(gains), gains, -np.inf)
        k = int(np.argmax(gains))
        if gains[k] > best * (1 + ROUNDING):  # not a rounding-level rise (a flat peak at DC stays at 0)
            best, where = float(gains[k]), float(w[k])
        low, high = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
    return best, where


def resolve_peak(
    gain: Gain,
    estimates: Sequence[tuple[str, float, float]],
    upper: float | None = None,
    accuracy: float = EVALUATION_ACCURACY,
) -> PeakResolution:
    """Each method's (name, value, frequency) evaluated at its frequency and refined about it.

    ``upper`` bounds the frequency axis (Nyquist, for a discrete F). The peak reported is the
    largest |F| attained, which no method's value should exceed.

    Examples
    --------
    >>> gain = lambda w: 1 / np.abs(1 - w**2 + 0.02j * w)
    >>> coarse = float(gain(np.array([0.995]))[0])           # a grid's best point, below the top
    >>> r = resolve_peak(gain, [("grid", coarse, 0.995), ("refined", 50.0025001875, 0.99989999)])
    >>> r.passed, r.missed, round(r.value, 7)
    (True, ('grid',), 50.0025002)
    >>> resolve_peak(gain, [("grid", coarse, 0.995), ("wrong", 50.1, 0.99989999)]).passed   # 50.1 is attained nowhere
    False
    """
    found = []
    best, where = -np.inf, float("nan")
    for method, value, frequency in estimates:
        with np.errstate(all="ignore"):
            evaluated = float(gain(np.array([float(frequency)]))[0])
        found.append(PeakEstimate(method, float(value), float(frequency), evaluated))
        low = max(frequency * (1 - BRACKET), 0.0)
        high = frequency * (1 + BRACKET) if frequency > 0 else BRACKET
        if upper is not None:
            high = min(high, upper)
        start = evaluated if np.isfinite(evaluated) else -np.inf
        value_here, at = refined_peak(gain, low, high, start, float(frequency)) if high > low else (start, frequency)
        if value_here > best * (1 + ROUNDING):
            best, where = value_here, at
    return PeakResolution(float(best), float(where), accuracy, tuple(found))


def ab13dd_peak(kind: str, A, B, C, D, tolerance: float = TOLERANCES[0]) -> tuple[float, float]:
    """SLICOT AB13DD's peak gain and frequency (rad/s; for ``kind`` "D", rad/sample) of a SISO
    state space, at ``tolerance`` or, where its iteration does not converge there, at the next
    of :data:`TOLERANCES`; inf where the system has a pole on the axis."""
    import slycot

    n = A.shape[0]
    tried = [t for t in TOLERANCES if t >= tolerance] or [tolerance]
    for k, tol in enumerate(tried):
        try:
            gpeak, fpeak = slycot.ab13dd(kind, "I", "N", "D", n, 1, 1, A, np.eye(n), B, C, np.array([[D]]), tol)
        except (ValueError, ArithmeticError) as exc:
            if k + 1 < len(tried) and "did not converge" in str(exc):
                continue
            raise NumericalError(
                f"H-infinity norm (AB13DD) failed: {exc.__class__.__name__}: {_first_line(exc)}"
            ) from None
        break
    return float(gpeak), float(fpeak)


def _first_line(exc) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else ""
