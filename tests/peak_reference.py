"""The tests' own reference for a peak of |F|: a dense grid, then bounded Brent (scipy) between
the grid maximum's neighbours: another evaluation order and another search than studio's nested
grids."""

from __future__ import annotations

import numpy as np
import scipy.optimize


def brent_peak(gain, grid: np.ndarray) -> tuple[float, float]:
    """max |F| over ``grid`` refined by bounded Brent, and its frequency; ``gain`` maps an array
    of frequencies to |F| there."""
    g = gain(grid)
    k = int(np.argmax(g))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    res = scipy.optimize.minimize_scalar(
        lambda x: -gain(np.array([x]))[0], bounds=(lo, hi), method="bounded", options={"xatol": 1e-15 * hi}
    )
    return (float(-res.fun), float(res.x)) if -res.fun > g[k] else (float(g[k]), float(grid[k]))
