"""Gramians and Hankel singular values by the square-root method, with a second method."""

from __future__ import annotations

import numpy as np
import scipy.linalg

from studio.model.check import Check
from studio.plant.blocks import BlockModal
from studio.plant.realisation import StateSpace

HSV_AGREEMENT = 1e-6  # |sigma_i - sigma_i'| / sigma_1 allowed between the two methods


def gramians(ss: StateSpace) -> tuple[np.ndarray, np.ndarray]:
    """Controllability and observability Gramians of a stable continuous realisation (solved
    once per realisation object: a 1000-state Lyapunov solve takes seconds)."""
    cached = ss.__dict__.get("_gramians")
    if cached is not None:
        return cached
    P = scipy.linalg.solve_continuous_lyapunov(ss.A, -ss.B @ ss.B.T)
    Q = scipy.linalg.solve_continuous_lyapunov(ss.A.T, -ss.C.T @ ss.C)
    cached = ((P + P.T) / 2, (Q + Q.T) / 2)
    object.__setattr__(ss, "_gramians", cached)
    return cached


def hankel_singular_values(ss: StateSpace) -> np.ndarray:
    """Hankel singular values, descending, from SVD of the Gramians' square-root factors.

    Taking the SVD of L_Q^T L_P rather than the eigenvalues of P Q keeps the small values
    real and accurate to about eps times the largest.

    Examples
    --------
    >>> from studio.plant.transfer import TransferFunction
    >>> from studio.plant.realisation import modal_realisation
    >>> g = TransferFunction.from_coefficients([1.0], [1.0, 1.0])
    >>> round(float(hankel_singular_values(modal_realisation(g))[0]), 12)  # b/(2a) for 1/(s+1)
    0.5
    """
    P, Q = gramians(ss)
    return scipy.linalg.svdvals(_square_root(Q).T @ _square_root(P))


def hsv_second_method(bm: BlockModal) -> np.ndarray | None:
    """HSV of the orthogonal Schur form (before any decoupling), by sqrt(eig(P Q)).

    A different realisation and a different formula: agreement with
    :func:`hankel_singular_values` on the block-diagonal form checks both.
    """
    if bm.schur is None:
        return None
    T, b, c = bm.schur
    P = scipy.linalg.solve_continuous_lyapunov(T, -np.outer(b, b))
    Q = scipy.linalg.solve_continuous_lyapunov(T.T, -np.outer(c, c))
    values = np.sqrt(np.abs(np.linalg.eigvals(P @ Q)))
    return np.sort(values)[::-1]


def hsv_check(first: np.ndarray, second: np.ndarray | None) -> Check:
    """The agreement of the two HSV computations."""
    if second is None or first.size == 0:
        return Check("hsv_two_methods", None, "second method not available")
    n = min(first.size, second.size)
    gap = float(np.max(np.abs(first[:n] - second[:n])) / first[0]) if first[0] > 0 else 0.0
    return Check(
        "hsv_two_methods",
        bool(gap <= HSV_AGREEMENT),
        "max |sigma_i - sigma_i'| / sigma_1 between the square-root method on the block-diagonal "
        "realisation and sqrt(eig(PQ)) on the Schur form",
        value=gap,
        limit=HSV_AGREEMENT,
    )


def _square_root(M: np.ndarray) -> np.ndarray:
    w, V = np.linalg.eigh(M)
    return V * np.sqrt(np.clip(w, 0.0, None))
