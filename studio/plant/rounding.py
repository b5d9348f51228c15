"""Bounds of rounding errors, for the decisions that rounding could otherwise take.

A decision such as "Im L changes sign here" or "this root is real" is taken only where the
computed value exceeds its error bound; where it does not, the two answers are both possible
on another machine (other BLAS kernels round differently), and studio claims neither.
"""

from __future__ import annotations

import numpy as np

ROUNDING = 4 * np.finfo(float).eps  # per row of a small solve, in the rounding-error bounds
LARGE_BLOCK = 64  # above this size a block's frequency response goes through its complex Schur form


def solve_response_error(
    A: np.ndarray, b: np.ndarray, c: np.ndarray, s: np.ndarray, eigenvalues: np.ndarray
) -> np.ndarray:
    """A first-order bound of the rounding error of c (sI - A)^-1 b at the points ``s``.

    Componentwise (Skeel): a solve of M x = b, M = sI - A, is exact for M + dM, b + db with
    |dM| <= u(|s| I + |A|) (forming sI - A near an eigenvalue loses |A|, not |M|, to
    rounding), |db| <= u|b|; then |c dx| <= u |c| |M^-1| ((|s| I + |A|) |x| + |b|), with u a
    multiple of the unit roundoff. Large blocks take the normwise form of the same bound.
    """
    m = A.shape[0]
    u = ROUNDING * m
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if m <= LARGE_BLOCK:
            M = s[:, None, None] * np.eye(m)[None] - A[None]
            try:
                Minv = np.linalg.inv(M)
            except np.linalg.LinAlgError:
                return np.full(s.size, np.inf)
            x = Minv @ b.astype(complex)
            formed = np.abs(s)[:, None, None] * np.eye(m)[None] + np.abs(A)[None]
            size = formed @ np.abs(x)[..., None] + np.abs(b)[None, :, None]
            bound = u * (np.abs(Minv) @ size)[..., 0] @ np.abs(c)
            # a first-order bound holds while the perturbation cannot make M singular
            skeel = np.max(np.sum(np.abs(Minv) @ formed, axis=2), axis=1)
            return np.where(u * skeel < 0.5, bound, np.inf)
        distance = np.min(np.abs(s[:, None] - eigenvalues[None, :]), axis=1)
        scale = np.linalg.norm(A, 2) + np.abs(s)
        bound = u * np.linalg.norm(c) * np.linalg.norm(b) * scale / distance**2
        return np.where(u * scale < 0.5 * distance, bound, np.inf)
