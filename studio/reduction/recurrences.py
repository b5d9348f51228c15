"""The GA's L1 recurrences in numpy: the compiled kernel's twin, for runs too short to compile.

:func:`studio.reduction.kernels.weighted_l1_of_recurrences` is compiled by numba, which costs a
process about 0.56 s on first use (0.21 s to import numba, 0.35 s to load the cached machine
code; measured on this project's 2-core machine) and then evaluates the paper's population of
150 in 1.5 ms; this numpy version steps the same recurrences in the same order, vectorised over
the population, in 14.6 ms (``benchmarks/start.py`` measures both). Below
:data:`COMPILE_BREAK_EVEN` evaluations (about 43 generations of 150) a run is faster without
the compiler.
"""

from __future__ import annotations

import numpy as np

COMPILE_BREAK_EVEN = 6_000  # evaluations: 0.56 s of numba start-up at 87 us saved per evaluation


def weighted_l1_of_recurrences_numpy(
    g_hom: np.ndarray, weights: np.ndarray, a1: np.ndarray, a2: np.ndarray, h0: np.ndarray, h1: np.ndarray
) -> np.ndarray:
    """sum_k w_k |g_hom[k] - sum_f h_f[k]| for every column of the (factors, N) recurrence data.

    Examples
    --------
    >>> a = np.full((1, 2), 0.5)  # h[k+1] = 0.5 h[k] + 0.5 h[k-1], from h[0] = h[1] = 1: h = 1
    >>> weighted_l1_of_recurrences_numpy(np.zeros(4), np.ones(4), a, a, np.ones((1, 2)), np.ones((1, 2))).tolist()
    [4.0, 4.0]
    """
    prev, cur = np.array(h0, float), np.array(h1, float)
    total = weights[0] * np.abs(g_hom[0] - prev.sum(axis=0))
    if g_hom.size > 1:
        total += weights[1] * np.abs(g_hom[1] - cur.sum(axis=0))
    for k in range(2, g_hom.size):
        prev, cur = cur, a1 * cur + a2 * prev
        total += weights[k] * np.abs(g_hom[k] - cur.sum(axis=0))
    return total
