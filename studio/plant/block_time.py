"""Time responses of a dense block: matrix exponentials, direct or propagated on uniform runs."""

from __future__ import annotations

import numpy as np
import scipy.linalg


def real_modes(poles: np.ndarray, residues: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The modes a real response sums, and their weights: a complex pair (pole and residue
    exactly conjugate) once, weighted 2, its lower member left out; every other mode once."""
    modes = list(zip(poles.tolist(), residues.tolist()))
    present = set(modes)  # exact equality, as ==, in O(1) per lookup: large plants keep thousands of modes
    keep, weight = [], []
    for i, (p, r) in enumerate(modes):
        partner = p.imag != 0 and (p.conjugate(), r.conjugate()) in present
        if partner and p.imag < 0:
            continue
        keep.append(i)
        weight.append(2.0 if partner else 1.0)
    return np.array(keep, dtype=int), np.array(weight)


def modes_response(poles, w, index, weight, t: np.ndarray) -> np.ndarray:
    """Σ m Re(w e^{p t}) over the modes ``index`` (weights ``weight``, from :func:`real_modes`):
    a loop over modes, vectorised in t, one (modes x times) temporary at most; a real pole's
    exponential in real arithmetic."""
    out = np.zeros(t.shape)
    for i, m in zip(index, weight):
        if poles[i].imag == 0:
            out += m * w[i].real * np.exp(poles[i].real * t)
        else:
            out += m * np.real(w[i] * np.exp(poles[i] * t))
    return out


def modes_impulse_and_derivative(poles, residues, index, weight, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """g(t) and g'(t) of the modes ``index`` (weights ``weight``, from :func:`real_modes`)."""
    if index.size and index.size * t.size <= 1_000_000:
        p = poles[index]
        z = (weight * residues[index])[:, None] * np.exp(p[:, None] * t[None, :])
        return np.real(z).sum(axis=0), np.real(z * p[:, None]).sum(axis=0)
    g, dg = np.zeros(t.shape), np.zeros(t.shape)
    for i, m in zip(index, weight):
        z = m * residues[i] * np.exp(poles[i] * t)
        g += np.real(z)
        dg += np.real(z * poles[i])
    return g, dg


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
    """exp(M t_k) v0 for every time t_k (rows): one matrix exponential per time, in chunks
    (bounded memory); a 1x1 or 2x2 block by its closed form, vectorised over the times (scipy's
    expm of a stack runs its Pade selection matrix by matrix)."""
    if M.shape[0] <= 2:
        return _small_expm_response(np.asarray(M, float), np.asarray(v0, float), np.asarray(t, float))
    parts = [scipy.linalg.expm(M[None] * t[i : i + chunk, None, None]) @ v0 for i in range(0, t.size, chunk)]
    return np.concatenate(parts) if parts else np.empty((0, v0.size))


def _uniform_runs(t: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) index ranges of an increasing ``t`` over which the spacing is constant (to 1e-9)."""
    n = t.size
    d = np.diff(t)
    scale = np.max(np.abs(t)) or 1.0
    change = np.nonzero(np.abs(np.diff(d)) > 1e-9 * scale)[0] + 1  # d[i] differs from d[i-1]
    runs: list[tuple[int, int]] = []
    start = 0
    for k in change.tolist():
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


def _small_expm_response(M, v0, t) -> np.ndarray:
    """exp(M t) v0 for a 1x1 or 2x2 M, every t at once.

    With mu = tr(M)/2 and delta^2 = ((a - d)/2)^2 + b c (Re delta >= 0),
    exp(M t) = e^{(mu + delta) t} [(1 + e^{-2 delta t})/2 I + (-expm1(-2 delta t))/(2 delta) (M - mu I)]:
    no eigenvectors (a defective or nearly defective block is fine: the second factor tends to t),
    and no overflow of cosh/sinh for a fast pair of real poles.
    """
    if M.shape[0] == 1:
        return (np.exp(M[0, 0] * t) * v0[0])[:, None]
    (a, b), (c, d) = M
    mu = (a + d) / 2
    delta = np.sqrt(complex(((a - d) / 2) ** 2 + b * c))
    if delta.real < 0:
        delta = -delta
    lead = np.exp((mu + delta) * t)
    even = lead * (1 + np.exp(-2 * delta * t)) / 2
    odd = lead * (t if delta == 0 else -np.expm1(-2 * delta * t) / (2 * delta))
    shifted = (M - mu * np.eye(2)) @ v0
    return np.real(even[:, None] * v0[None, :] + odd[:, None] * shifted[None, :])
