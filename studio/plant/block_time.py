"""Time responses of a dense block: matrix exponentials, direct or propagated on uniform runs."""

from __future__ import annotations

import numpy as np
import scipy.linalg


def block_response(blk, t: np.ndarray, kind: str) -> np.ndarray:
    """c exp(A t) b (impulse), c A exp(A t) b (derivative) or c ∫0^t exp(A τ) b dτ (integral).

    On the uniformly spaced runs of a sorted ``t`` (the grids of the norms are piecewise
    uniform) the state is propagated by powers of exp(A h), built by doubling; elsewhere one
    matrix exponential per time.
    """
    m = blk.A.shape[0]
    if kind == "integral":
        M = np.zeros((m + 1, m + 1))
        M[:m, :m], M[:m, m] = blk.A, blk.b
        v0 = np.zeros(m + 1)
        v0[m] = 1.0
        readout = np.concatenate([blk.c, [0.0]])
    else:
        M, v0 = blk.A, blk.b
        readout = blk.A.T @ blk.c if kind == "derivative" else blk.c
    if t.size < 16 or np.any(np.diff(t) <= 0):
        return expm_response(M, v0, t) @ readout
    out = np.empty(t.shape)
    for start, stop in _uniform_runs(t):
        seg = t[start:stop]
        if seg.size < 16:
            out[start:stop] = expm_response(M, v0, seg) @ readout
        else:
            out[start:stop] = _propagate(M, v0, seg[0], seg[1] - seg[0], seg.size) @ readout
    return out


def expm_response(M, v0, t, chunk: int = 4096) -> np.ndarray:
    """exp(M t_i) v0 for every time t_i (rows), by batched matrix exponentials."""
    """exp(M t_k) v0 by one matrix exponential per time, in chunks (bounded memory)."""
    parts = [scipy.linalg.expm(M[None] * t[i : i + chunk, None, None]) @ v0 for i in range(0, t.size, chunk)]
    return np.concatenate(parts) if parts else np.empty((0, v0.size))


def _uniform_runs(t: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) index ranges of an increasing ``t`` over which the spacing is constant (to 1e-9)."""
    n = t.size
    d = np.diff(t)
    scale = np.max(np.abs(t)) or 1.0
    change = np.nonzero(np.abs(np.diff(d)) > 1e-9 * scale)[0] + 1  # d[i] differs from d[i-1]
    runs, start = [], 0
    for k in change:
        # points start..k share the step d[start]; point k+1 begins a new step
        runs.append((start, k + 1))
        start = k + 1
    runs.append((start, n))
    return [r for r in runs if r[1] > r[0]]


def _propagate(M, v0, t0, h, count) -> np.ndarray:
    """States exp(M (t0 + k h)) v0 for k = 0..count-1, by doubling: log2(count) products."""
    X = np.empty((count, v0.size))
    X[0] = scipy.linalg.expm(M * t0) @ v0
    power = scipy.linalg.expm(M * h)  # exp(M h 2^j) after j squarings
    filled = 1
    while filled < count:
        take = min(filled, count - filled)
        X[filled : filled + take] = X[:take] @ power.T
        filled += take
        power = power @ power
    return X
