"""Frequency grids for continuous models: logarithmic, packed around every resonance."""

from __future__ import annotations

import numpy as np


def resonance_grid(
    poles: np.ndarray,
    points: int,
    below: float = 100.0,
    above: float = 10.0,
    spread: float = 3.0,
    per_mode: int = 13,
    modes: int | None = None,
) -> np.ndarray:
    """0, a log grid of ``points`` from the slowest pole's frequency / ``below`` to the fastest's
    x ``above``, and ``per_mode`` points within ``spread`` half-bandwidths |Re p| of each complex
    pole's damped frequency |Im p| (``modes``: only that many, the least damped), sorted.

    A lightly damped mode's peak is |Re p| wide: a log grid alone steps over it.

    >>> w = resonance_grid(np.array([-0.01 + 10j, -0.01 - 10j]), 50)
    >>> bool(np.any(np.abs(w - 10.0) < 0.006)), bool(np.all(np.diff(w) > 0))
    (True, True)
    """
    poles = np.asarray(poles, complex)
    mags = np.abs(poles[poles != 0])
    lo, hi = (mags.min() / below, mags.max() * above) if mags.size else (1e-3, 1e3)
    resonant = poles[poles.imag > 0]
    if modes is not None and resonant.size > modes:
        resonant = resonant[np.argsort(np.abs(resonant.real) / np.abs(resonant))[:modes]]
    around = [abs(p.imag) + abs(p.real) * np.linspace(-spread, spread, per_mode) for p in resonant]
    extra = np.concatenate(around) if around else np.empty(0)
    return np.unique(np.concatenate([[0.0], np.logspace(np.log10(lo), np.log10(hi), points), extra[extra > 0]]))
