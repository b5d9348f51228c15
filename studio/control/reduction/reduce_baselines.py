"""The baselines a reduced controller is shown beside, each of the same shape (H_R, H_S kept).

* ``truncation``: R' and S' cut to the reduced degrees (the highest powers of q^-1 dropped:
  the small tail of a Youla controller's FIR part);
* ``balanced_truncation``: K' = R'/S' by SLICOT AB09MD (discrete, its unstable part kept);
* ``weighted_balanced_truncation``: Enns' frequency-weighted balanced truncation of K' with
  the closed-loop weights of the criterion (the method of SLICOT SB16AD, which slycot does not
  wrap): to first order, input matching changes Sup by -Syp^2 (H_R/H_S) dK', so the input
  weight is A H_R S'/P and the output weight Syp = A S/P; output matching changes Syp by
  -Syp^2 q^-d G (H_R/H_S) dK', so the input weight is q^-d B H_R S'/P (all on the criterion model).
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.linalg
import scipy.signal

from studio.control import polynomials as poly
from studio.control.analysis.closed_loop import controller_state_space
from studio.control.reduction.reduce_rst import Structure, Task

DIVISION_TOLERANCE = 1e-9  # relative remainder of R / H_R below which H_R divides R


class Unavailable(Exception):
    """A baseline that cannot be built for this controller (the reason is the message)."""


def free_part(P: np.ndarray, H: np.ndarray) -> np.ndarray:
    """P / H for P = H P' (ascending q^-1); ValueError where H does not divide P."""
    P, H = np.trim_zeros(np.asarray(P, float), "b"), np.asarray(H, float)
    if H.size == 1:
        return P / H[0]
    if P.size < H.size:
        raise ValueError("the fixed part is of higher degree than the polynomial")
    quotient, remainder = scipy.signal.deconvolve(P, H)
    if np.max(np.abs(remainder)) > DIVISION_TOLERANCE * np.max(np.abs(P)):
        raise ValueError("the fixed part does not divide the polynomial")
    return quotient


def baselines(task: Task, structure: Structure, R=None, S=None) -> dict[str, np.ndarray | str]:
    """Name -> free coefficients of each baseline of the controller (R, S) (default the full
    one), or the reason it is not available."""
    R = task.R if R is None else np.asarray(R, float)
    S = task.S if S is None else np.asarray(S, float)
    R1, S1 = free_part(R, task.H_R), free_part(S, task.H_S)
    out: dict[str, np.ndarray | str] = {"truncation": structure.coefficients(R1, S1)}
    k = min(structure.r_free - 1, structure.s_free)
    try:
        Rk, Sk = _balanced(R1, S1, k)
        out["balanced_truncation"] = structure.coefficients(Rk, Sk)
    except Unavailable as exc:
        out["balanced_truncation"] = str(exc)
    try:
        Rk, Sk = _balanced(R1, S1, k, _weights(task, R, S, S1))
        out["weighted_balanced_truncation"] = structure.coefficients(Rk, Sk)
    except Unavailable as exc:
        out["weighted_balanced_truncation"] = str(exc)
    return out


def _weights(task: Task, R: np.ndarray, S: np.ndarray, S1: np.ndarray) -> tuple[tuple, tuple]:
    """(input weight, output weight) as (numerator, denominator) pairs in ascending q^-1."""
    if task.target.polynomials is None:
        raise Unavailable("the criterion model (the HOM's state space) has no polynomials for the weights")
    A, B = task.target.polynomials
    P = poly.add(poly.mul(A, S), poly.shift(poly.mul(B, R), task.delay))
    if task.criterion == "input_matching":
        w_in = (poly.mul(A, task.H_R, S1), P)
    else:
        w_in = (poly.shift(poly.mul(B, task.H_R, S1), task.delay), P)
    return w_in, (poly.mul(A, S), P)


def _balanced(R1: np.ndarray, S1: np.ndarray, k: int, weights=None) -> tuple[np.ndarray, np.ndarray]:
    """K' = R1/S1 reduced to McMillan degree k: (numerator, denominator), ascending q^-1."""
    if k < 0:
        raise Unavailable("the order leaves no free coefficient")
    A, B, C, D = controller_state_space(R1, S1)
    n = A.shape[0]
    if k >= n:
        m = max(R1.size, S1.size)
        return np.pad(R1, (0, m - R1.size)), np.pad(S1, (0, m - S1.size))
    if weights is None:
        Ar, Br, Cr = _ab09md(A, B, C, k)
    else:
        Ar, Br, Cr = _enns(A, B, C, D, k, weights)
    if Ar.size and np.max(np.abs(np.linalg.eigvals(Ar))) >= 1 and weights is not None:
        raise Unavailable("the weighted truncation of K' is unstable")
    k = Ar.shape[0]
    num, den = scipy.signal.ss2tf(Ar, Br, Cr, np.array([[D]])) if k else (np.array([[D]]), np.ones(1))
    return np.ravel(num)[-(k + 1) :], np.ravel(den)


def _ab09md(A, B, C, k: int):
    from slycot import ab09md
    from slycot.exceptions import SlycotResultWarning

    try:
        with warnings.catch_warnings():  # an order above K's minimal one: AB09MD returns the minimal one, said
            warnings.simplefilter("ignore", SlycotResultWarning)
            nr, Ar, Br, Cr, _ns, _hsv = ab09md("D", "B", "N", A.shape[0], 1, 1, A, B, C, alpha=1.0, nr=k, tol=0.0)
    except (ValueError, ArithmeticError) as exc:
        raise Unavailable(f"AB09MD: {str(exc).strip().splitlines()[0]}") from None
    if nr > k:
        raise Unavailable(f"AB09MD kept {nr} states (K' has more unstable modes than order {k} holds)")
    return Ar[:nr, :nr], Br[:nr, :], Cr[:, :nr]


def _enns(A, B, C, D, k: int, weights):
    """Enns' weighted balanced truncation of the stable (A, B, C, D) to k states."""
    (num_i, den_i), (num_o, den_o) = weights
    if A.size and np.max(np.abs(np.linalg.eigvals(A))) >= 1:
        raise Unavailable("K' = R'/S' is unstable: frequency weighting needs a stable K'")
    Ai, Bi, Ci, Di = controller_state_space(num_i, den_i)
    Ao, Bo, Co, Do = controller_state_space(num_o, den_o)
    n, ni, no = A.shape[0], Ai.shape[0], Ao.shape[0]
    # the input weight first, then K': its controllability Gramian's K' block
    Aa = np.block([[A, B @ Ci], [np.zeros((ni, n)), Ai]])
    Ba = np.vstack([B * Di, Bi])
    P = scipy.linalg.solve_discrete_lyapunov(Aa, Ba @ Ba.T)[:n, :n]
    # K' then the output weight: its observability Gramian's K' block
    Ab = np.block([[A, np.zeros((n, no))], [Bo @ C, Ao]])
    Cb = np.hstack([Do * C, Co])
    Q = scipy.linalg.solve_discrete_lyapunov(Ab.T, Cb.T @ Cb)[:n, :n]
    Lp, Lq = _factor(P), _factor(Q)
    U, s, Vt = np.linalg.svd(Lq.T @ Lp)
    if s[k - 1] <= 0:
        raise Unavailable("the weighted Gramians are singular at this order")
    left = (U[:, :k] / np.sqrt(s[:k])).T @ Lq.T
    right = Lp @ (Vt[:k].T / np.sqrt(s[:k]))
    return left @ A @ right, left @ B, C @ right


def _factor(X: np.ndarray) -> np.ndarray:
    """L with X = L L^T for a symmetric positive semi-definite X (eigenvalues below 0 clipped)."""
    values, vectors = np.linalg.eigh((X + X.T) / 2)
    return vectors * np.sqrt(np.maximum(values, 0.0))
