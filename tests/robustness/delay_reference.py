"""The delay margin of one loop computed here, independently of studio's: the least PM/ω over
the gain crossovers, bracketed on a dense linear grid and refined by root finding."""

from __future__ import annotations

import numpy as np
import scipy.optimize


def least_crossover_delay(loop, w_max: float, points: int) -> float:
    """min over the crossovers (|L| = 1) of (arg L + π)/ω, ``loop(w)`` giving L on (0, ``w_max``]."""
    w = np.linspace(1e-6, w_max, points)
    f = np.abs(loop(w)) - 1
    delays = [np.inf]
    for i in np.flatnonzero(np.sign(f[:-1]) != np.sign(f[1:])):
        wc = scipy.optimize.brentq(lambda x: abs(loop(x)) - 1, w[i], w[i + 1], xtol=1e-14)
        delays.append((np.angle(loop(wc)) + np.pi) / wc)
    return float(min(delays))
