"""The RST loop as one state space: its eigenvalues are the closed-loop poles of any-order plants.

The roots of P = A S + q^-d B R are those eigenvalues in exact arithmetic; computed from a
polynomial in z they are not, once the plant's poles crowd near z = 1 (a fast sampling of slow
dynamics): an eigenvalue of a block-diagonal realisation keeps its own conditioning.
"""

from __future__ import annotations

import numpy as np

from studio.plant.realisation import controllable_canonical
from studio.plant.sampled import SampledStateSpace, with_input_delay


def controller_state_space(R, S) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """A realisation of K = R(q^-1)/S(q^-1) (u = -K y), S(0) != 0."""
    R, S = np.asarray(R, float), np.asarray(S, float)
    m = max(R.size, S.size)
    Rz, Sz = np.pad(R, (0, m - R.size)), np.pad(S, (0, m - S.size))  # the same lists, descending powers of z
    if Sz[0] == 0:
        raise ValueError("S(0) = 0: the controller is not causal")
    if m == 1:
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), float(Rz[0] / Sz[0])
    A, B, C, D = controllable_canonical(Rz, Sz)  # scipy's tf2ss would drop coefficients below 1e-14
    return A, B, C, D


def closed_loop_matrix(R, S, plant: SampledStateSpace, delay: int = 0) -> np.ndarray:
    """The state matrix of the plant (with ``delay`` more samples of input delay) under u = -(R/S) y.

    Examples
    --------
    >>> from studio.plant.transfer import TransferFunction
    >>> from studio.plant.discretise import zoh
    >>> ss = zoh(TransferFunction.from_coefficients([1.0], [1.0, 1.0]), 0.1).ss
    >>> bool(abs(np.linalg.eigvals(closed_loop_matrix([0.0], [1.0], ss))[0] - np.exp(-0.1)) < 1e-15)
    True
    """
    Ap, Bp, Cp, Dp = with_input_delay(*plant.matrices, delay)
    Ak, Bk, Ck, Dk = controller_state_space(R, S)
    loop = 1.0 + Dk * Dp
    if loop == 0:
        raise ValueError("1 + D_K D_G = 0: the loop is algebraically ill-posed")
    e = 1.0 / loop
    n, m = Ap.shape[0], Ak.shape[0]
    M = np.zeros((n + m, n + m))
    M[:n, :n] = Ap - e * Dk * (Bp @ Cp)
    M[:n, n:] = -e * (Bp @ Ck)
    M[n:, :n] = (1 - e * Dk * Dp) * (Bk @ Cp)
    M[n:, n:] = Ak - e * Dp * (Bk @ Ck)
    return M


def closed_loop_poles(R, S, plant: SampledStateSpace, delay: int = 0) -> np.ndarray:
    """Eigenvalues of :func:`closed_loop_matrix`."""
    M = closed_loop_matrix(R, S, plant, delay)
    return np.linalg.eigvals(M).astype(complex) if M.size else np.empty(0, complex)


def disturbance_system(R, S, plant: SampledStateSpace, delay: int = 0):
    """The loop from an output disturbance d, under u = -(R/S)(y + d): the state matrix, the
    input vector, and (C, D) of y + d (Syp) and of u (-Sup), as ``(M, N, (C_y, D_y), (C_u, D_u))``."""
    Ap, Bp, Cp, Dp = with_input_delay(*plant.matrices, delay)
    Ak, Bk, Ck, Dk = controller_state_space(R, S)
    e = 1.0 / (1.0 + Dk * Dp)
    M = closed_loop_matrix(R, S, plant, delay)
    n = Ap.shape[0]
    # u = e (-Dk Cp x - Ck xk - Dk d): the disturbance's own paths into the states and the output
    Bp, Cp, Bk, Ck = Bp.reshape(-1), Cp.reshape(-1), Bk.reshape(-1), Ck.reshape(-1)
    u_d = -e * Dk
    N = np.concatenate([Bp * u_d, Bk * (1 + Dp * u_d)])
    C = np.concatenate([(1 - e * Dk * Dp) * Cp, -e * Dp * Ck]) if n + Ak.shape[0] else np.zeros(0)
    C_u = np.concatenate([-e * Dk * Cp, -e * Ck]) if n + Ak.shape[0] else np.zeros(0)
    return M, N, (C, 1 + Dp * u_d), (C_u, u_d)


def closed_loop_radii(R: np.ndarray, S: np.ndarray, plant: SampledStateSpace, delay: int = 0) -> np.ndarray:
    """The largest |closed-loop pole| for each row of R and S (equal lengths, S[:, 0] != 0): the
    eigenvalues of every row's :func:`closed_loop_matrix` at once (one stacked LAPACK call).

    Examples
    --------
    >>> from studio.plant.transfer import TransferFunction
    >>> from studio.plant.discretise import zoh
    >>> ss = zoh(TransferFunction.from_coefficients([1.0], [1.0, 1.0]), 0.1).ss
    >>> R, S = np.array([[0.5, -0.3], [0.0, 0.0]]), np.array([[1.0, -1.0], [1.0, 0.0]])
    >>> one = [np.max(np.abs(closed_loop_poles(r, s, ss))) for r, s in zip(R, S)]
    >>> bool(np.allclose(closed_loop_radii(R, S, ss), one, rtol=1e-12))
    True
    """
    Ap, Bp, Cp, Dp = with_input_delay(*plant.matrices, delay)
    R, S = np.asarray(R, float), np.asarray(S, float)
    a, b = S / S[:, :1], R / S[:, :1]
    N, m = S.shape[0], S.shape[1] - 1
    n = Ap.shape[0]
    Dk = b[:, 0]
    Ck = b[:, 1:] - Dk[:, None] * a[:, 1:]  # the controllable canonical form's C, as controllable_canonical
    e = 1.0 / (1.0 + Dk * Dp)
    M = np.zeros((N, n + m, n + m))
    M[:, :n, :n] = Ap[None] - (e * Dk)[:, None, None] * (Bp @ Cp)[None]
    M[:, :n, n:] = -e[:, None, None] * Bp[None] * Ck[:, None, :]
    if m:
        M[:, n, :n] = (1 - e * Dk * Dp)[:, None] * Cp.reshape(1, -1)
        M[:, n, n:] = -a[:, 1:] - (e * Dp)[:, None] * Ck
        M[:, n + 1 :, n : n + m - 1] = np.eye(m - 1)[None]
    return np.max(np.abs(np.linalg.eigvals(M)), axis=1) if n + m else np.zeros(N)


def polynomial_radii(P: np.ndarray) -> np.ndarray:
    """The largest |z-root| of each row of P (ascending q^-1, P[:, 0] != 0): stacked companion
    matrices' eigenvalues (a trailing zero coefficient is a root at z = 0)."""
    P = np.asarray(P, float)
    n = P.shape[1] - 1
    if n == 0:
        return np.zeros(P.shape[0])
    C = np.zeros((P.shape[0], n, n))
    C[:, 0, :] = -P[:, 1:] / P[:, :1]
    C[:, 1:, :-1] = np.eye(n - 1)[None]
    return np.max(np.abs(np.linalg.eigvals(C)), axis=1)
