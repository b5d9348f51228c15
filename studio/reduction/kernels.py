"""Compiled inner loop of the GA's L1 fitness.

Each ROM factor's impulse response, sampled on a uniform grid, obeys a real two-term
recurrence: for the poles p1, p2 of a quadratic factor, z_i = exp(p_i dt) and

    h[k+1] = (z1 + z2) h[k] - z1 z2 h[k-1],

which holds for real, complex and repeated roots alike (a linear factor is the case z2 = 0).
The kernel steps these recurrences for the whole population at once, one sample at a time, and
accumulates the weighted absolute error on the fly, so no (population x modes x samples) array
is ever built and all arithmetic is real.

The kernel is compiled by numba on first use and cached next to this file (or in numba's
user-wide cache where the installed package is read-only), so later processes load it.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def weighted_l1_of_recurrences(
    g_hom: np.ndarray, weights: np.ndarray, a1: np.ndarray, a2: np.ndarray, h0: np.ndarray, h1: np.ndarray
) -> np.ndarray:  # pragma: no cover - compiled; tested through BatchFitness against numpy
    """sum_k w_k |g_hom[k] - sum_f h_f[k]| for every column of the (factors, N) recurrence data.

    The individuals are the inner loop: the recurrence is sequential in k, but independent
    across individuals, so that loop vectorises.
    """
    n_fac, n_ind = a1.shape
    total = np.zeros(n_ind)
    if n_fac == 0:  # no factor: the error is the HOM's response itself
        total += np.sum(weights * np.abs(g_hom))
        return total
    prev = h0.copy()
    cur = h1.copy()
    g = np.empty(n_ind)
    _add_sample(total, weights[0], g_hom[0], prev, g)
    if g_hom.size > 1:
        _add_sample(total, weights[1], g_hom[1], cur, g)
    last = n_fac - 1
    for k in range(2, g_hom.size):
        # one pass per factor, the sum of the factors carried in g and the last factor's pass
        # adding the weighted error: the same sums in the same order as the numpy twin
        for f in range(last):
            for i in range(n_ind):
                nxt = a1[f, i] * cur[f, i] + a2[f, i] * prev[f, i]
                prev[f, i] = cur[f, i]
                cur[f, i] = nxt
                g[i] = nxt if f == 0 else g[i] + nxt
        w, target = weights[k], g_hom[k]
        for i in range(n_ind):
            nxt = a1[last, i] * cur[last, i] + a2[last, i] * prev[last, i]
            prev[last, i] = cur[last, i]
            cur[last, i] = nxt
            total[i] += w * abs(target - (nxt if last == 0 else g[i] + nxt))
    return total


@numba.njit(cache=True, nogil=True, inline="always")
def _add_sample(total, weight, target, rows, g):  # pragma: no cover - compiled
    """total += weight |target - sum_f rows[f]|, per individual (g: scratch)."""
    n_fac, n_ind = rows.shape
    for i in range(n_ind):
        g[i] = 0.0
    for f in range(n_fac):
        for i in range(n_ind):
            g[i] += rows[f, i]
    for i in range(n_ind):
        total[i] += weight * abs(target - g[i])
