"""The H-infinity norm of a stable block-modal system: SLICOT AB13DD, and a refined frequency
sweep beside it (a value attained, so a lower bound)."""

from __future__ import annotations

import numpy as np

from studio.errors import NumericalError
from studio.plant.blocks import BlockModal

HINF_TOLERANCE = 1e-10
HINF_AGREEMENT = 1e-6  # a refined sweep peak above AB13DD by more than this (relative) replaces it
REFINE_POINTS = 65  # frequencies per round of the peak's refinement


def hinf_norm(system: BlockModal, tolerance: float = HINF_TOLERANCE) -> tuple[float, float]:
    """Peak gain and its frequency (rad/s) by slycot AB13DD; an L-infinity norm if unstable."""
    import slycot

    A, B, C, D = system.state_space()
    n = A.shape[0]
    if n == 0:
        return abs(system.D), 0.0
    E = np.eye(n)
    try:
        gpeak, fpeak = slycot.ab13dd("C", "I", "N", "D", n, 1, 1, A, E, B, C, np.array([[D]]), tolerance)
    except (ValueError, ArithmeticError) as exc:
        raise NumericalError(f"H-infinity norm (AB13DD) failed: {exc.__class__.__name__}: {_first_line(exc)}") from None
    return float(gpeak), float(fpeak)


def _first_line(exc) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else ""


def hinf_sweep(system: BlockModal, points: int = 2000) -> tuple[float, float]:
    """max |E(jw)| on a log sweep through every pole's frequency, the peak refined between its
    grid neighbours (bounded scalar search): a value attained, so a lower bound on the
    H-infinity norm; and its frequency (rad/s)."""
    lam = system.eigenvalues
    mags = np.abs(lam[lam != 0])
    lo, hi = (mags.min() / 100, mags.max() * 100) if mags.size else (1e-3, 1e3)
    w = np.unique(np.concatenate([[0.0], np.logspace(np.log10(lo), np.log10(hi), points), np.abs(lam.imag), mags]))
    gains = np.abs(system(1j * w))
    k = int(np.argmax(gains))
    best, where = float(gains[k]), float(w[k])
    if 0 < k < w.size - 1:
        best, where = _refined_peak(system, w[k - 1], w[k + 1], best, where)
    return best, where


def _refined_peak(system: BlockModal, low: float, high: float, best: float, where: float) -> tuple[float, float]:
    """The peak between two grid neighbours, by nested grids: each round evaluates
    :data:`REFINE_POINTS` frequencies across the bracket and keeps the best's neighbours, so the
    bracket shrinks by (REFINE_POINTS - 1) / 2 a round down to a relative width of 1e-12 (no
    unimodality is assumed, as a bracketing scalar search would)."""
    while high - low > 1e-12 * high:
        w = np.linspace(low, high, REFINE_POINTS)
        gains = np.abs(system(1j * w))
        k = int(np.argmax(gains))
        if gains[k] > best:
            best, where = float(gains[k]), float(w[k])
        low, high = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
    return best, where
