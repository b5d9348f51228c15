"""Gramians and Hankel singular values by the square-root method on Cholesky factors, with a second method."""

from __future__ import annotations

import numpy as np
import scipy.linalg
from slycot import sb03md57, sb03od

from studio.model.check import Check
from studio.plant.realisation import StateSpace

HSV_AGREEMENT = 1e-6  # |sigma_i - sigma_i'| / sigma_1 allowed between the two methods


def gramian_factors(ss: StateSpace, dico: str = "C") -> tuple[np.ndarray, np.ndarray]:
    """Cholesky factors of the Gramians of a stable continuous (``dico="C"``) or discrete (``"D"``)
    realisation, by Hammarling's method (SLICOT SB03OD): P = U_P U_P^T, Q = U_Q^T U_Q, never forming
    P or Q first (solved once per realisation object: a 1000-state solve takes seconds)."""
    cached = ss.__dict__.get(f"_factors_{dico}")
    if cached is not None:
        return cached
    cached = (_cholesky_factor(ss.A, ss.B, "T", dico), _cholesky_factor(ss.A, ss.C, "N", dico))
    object.__setattr__(ss, f"_factors_{dico}", cached)
    return cached


def gramians(ss: StateSpace) -> tuple[np.ndarray, np.ndarray]:
    """Controllability and observability Gramians, from their Cholesky factors."""
    cached = ss.__dict__.get("_gramians")
    if cached is None:
        up, uq = gramian_factors(ss)
        cached = (up @ up.T, uq.T @ uq)
        object.__setattr__(ss, "_gramians", cached)
    return cached


def hankel_singular_values(ss: StateSpace, dico: str = "C") -> np.ndarray:
    """Hankel singular values, descending: the singular values of U_Q U_P (Hammarling's
    Cholesky factors), the square-root method.

    Forming P and Q and taking their eigenvalues loses every HSV below about sqrt(eps) of the
    largest (their eigenvalues are known to eps of the largest only); the factors keep them.

    Examples
    --------
    >>> from studio.plant.transfer import TransferFunction
    >>> from studio.plant.realisation import modal_realisation
    >>> g = TransferFunction.from_coefficients([1.0], [1.0, 1.0])
    >>> round(float(hankel_singular_values(modal_realisation(g))[0]), 12)  # b/(2a) for 1/(s+1)
    0.5
    """
    up, uq = gramian_factors(ss, dico)
    return scipy.linalg.svdvals(uq @ up)


def hsv_second_method(ss: StateSpace, dico: str = "C") -> np.ndarray | None:
    """HSV of the same realisation by another route: the Gramians themselves solved by
    Bartels-Stewart (scipy), their square roots from symmetric eigendecompositions, and the SVD
    of their product. It agrees with :func:`hankel_singular_values` to about sqrt(eps) of the
    largest HSV (its own accuracy), which is what the check asks of both."""
    if ss.A.shape[0] == 0:
        return None
    if dico == "D":  # A P A' - P + B B' = 0 and A' Q A - Q + C' C = 0, by Bartels-Stewart (SLICOT SB03MD)
        P = _discrete_bartels_stewart(ss.A, ss.B @ ss.B.T, "T")
        Q = _discrete_bartels_stewart(ss.A, ss.C.T @ ss.C, "N")
    else:
        P = scipy.linalg.solve_continuous_lyapunov(ss.A, -ss.B @ ss.B.T)
        Q = scipy.linalg.solve_continuous_lyapunov(ss.A.T, -ss.C.T @ ss.C)
    if not (np.all(np.isfinite(P)) and np.all(np.isfinite(Q))):
        return None
    values = scipy.linalg.svdvals(_square_root((Q + Q.T) / 2).T @ _square_root((P + P.T) / 2))
    if dico == "D":  # its own error bound, relative to sigma_1: the square roots of P Q lose eps ‖P‖ ‖Q‖
        bound = ss.A.shape[0] * np.finfo(float).eps * np.linalg.norm(P, 2) * np.linalg.norm(Q, 2) / values[0] ** 2
        object.__setattr__(ss, "_second_method_bound", float(bound) if values[0] > 0 else 0.0)
    return values


def hsv_check(first: np.ndarray, second: np.ndarray | None, allowance: float = 0.0) -> Check:
    """The agreement of the two HSV computations, within ``HSV_AGREEMENT`` plus ``allowance`` (the
    second method's own error bound relative to sigma_1, where it is known)."""
    if second is None or first.size == 0:
        return Check("hsv_two_methods", None, "second method not available")
    n = min(first.size, second.size)
    gap = float(np.max(np.abs(first[:n] - second[:n])) / first[0]) if first[0] > 0 else 0.0
    limit = HSV_AGREEMENT + allowance
    within = f"; allowed {limit:.3g}: the second method's error bound n eps ‖P‖‖Q‖/sigma_1^2 added" if allowance else ""
    return Check(
        "hsv_two_methods",
        bool(gap <= limit),
        "max |sigma_i - sigma_i'| / sigma_1 between Hammarling's Cholesky factors (SLICOT SB03OD) and "
        "Bartels-Stewart Gramians with symmetric square roots, on the block-diagonal realisation" + within,
        value=gap,
        limit=limit,
    )


def _cholesky_factor(A: np.ndarray, M: np.ndarray, trans: str, dico: str = "C") -> np.ndarray:
    """U with A U U^T + U U^T A^T = -M M^T (``trans="T"``, M a column block) or U^T U with
    A^T U^T U + U^T U A = -M^T M (``"N"``, M a row block), by SLICOT SB03OD."""
    n = A.shape[0]
    if n == 0:
        return np.zeros((0, 0))
    if trans == "T":
        m = M.shape[1]
        padded = np.zeros((n, max(n, m)))
        padded[:, :m] = M
    else:
        m = M.shape[0]
        padded = np.zeros((max(n, m), n))
        padded[:m, :] = M
    U, scale, _ = sb03od(n, m, np.array(A, float), np.zeros((n, n)), padded, dico, trans=trans)
    return np.triu(U[:n, :n]) / scale


def _discrete_bartels_stewart(A: np.ndarray, M: np.ndarray, trana: str) -> np.ndarray:
    """X with op(A)' X op(A) - X = -M (op(A) = A' for ``trana="T"``), by SLICOT SB03MD (scipy's
    solver takes a bilinear transformation from order 10 up, which loses digits near |z| = 1)."""
    _, _, X, scale, _, _, _ = sb03md57(np.array(A, float), C=-np.array(M, float), dico="D", trana=trana)
    return X / scale


def _square_root(M: np.ndarray) -> np.ndarray:
    w, V = np.linalg.eigh(M)
    return V * np.sqrt(np.clip(w, 0.0, None))
