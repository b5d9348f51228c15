"""The H-infinity norm of a stable block-modal system: SLICOT AB13DD, and a refined frequency
sweep beside it (a value attained, so a lower bound); :func:`resolved_hinf` sets the two side by
side by evaluating |E(jw)| at each one's frequency (:mod:`studio.plant.peaks`)."""

from __future__ import annotations

import numpy as np

from studio.model.peaks import PeakResolution
from studio.plant.blocks import BlockModal
from studio.plant.peaks import ab13dd_peak, refined_peak, resolve_peak

HINF_TOLERANCE = 1e-10


def hinf_norm(system: BlockModal, tolerance: float = HINF_TOLERANCE) -> tuple[float, float]:
    """Peak gain and its frequency (rad/s) by slycot AB13DD; an L-infinity norm if unstable."""
    A, B, C, D = system.state_space()
    if A.shape[0] == 0:
        return abs(system.D), 0.0
    return ab13dd_peak("C", A, B, C, D, tolerance)


def resolved_hinf(system: BlockModal, ab13dd: tuple[float, float] | None, sweep: tuple[float, float]) -> PeakResolution:
    """AB13DD's and the refined sweep's peaks of |E(jw)|, each evaluated at its own frequency
    and refined about it (a failed AB13DD leaves the sweep alone)."""
    estimates = [("refined sweep", *sweep)]
    if ab13dd is not None:
        estimates.insert(0, ("AB13DD", *ab13dd))
    return resolve_peak(lambda w: np.abs(system(1j * w)), estimates)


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
        best, where = refined_peak(lambda x: np.abs(system(1j * x)), w[k - 1], w[k + 1], best, where)
    return best, where
