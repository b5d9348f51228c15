"""The Bezout (Diophantine) equation of RST pole placement, solved with the Sylvester matrix.

    A H_S S' + q^-d B H_R R' = P

with deg S' = deg(q^-d B H_R) - 1 and deg R' = deg(A H_S) - 1, the minimal-degree solution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from studio.control import polynomials as poly
from studio.errors import ProblemError

COMMON_ROOT = 1e-6  # relative root distance that counts as a common factor of A' and B'
MAX_CONDITION = 1e12  # beyond it the Sylvester solve has no correct digits worth a design


@dataclass(frozen=True)
class BezoutSolution:
    R: np.ndarray  # H_R R'
    S: np.ndarray  # H_S S'
    R_prime: np.ndarray
    S_prime: np.ndarray
    condition_number: float
    residual: float  # max |A S + q^-d B R - P|


def solve_bezout(A, B, delay: int, H_S, H_R, P, where: str = "control") -> BezoutSolution:
    """Solve for R and S; raise :class:`ProblemError` for a common root or an unreachable P.

    Examples
    --------
    >>> sol = solve_bezout([1, -0.5], [0, 1], 0, [1, -1], [1], [1, -0.4, 0.04])
    >>> bool(sol.residual < 1e-12)
    True
    """
    A1 = poly.trim(poly.mul(A, H_S))
    B1 = poly.shift(poly.mul(B, H_R), delay)
    B1 = poly.trim(B1)
    nA, nB = A1.size - 1, B1.size - 1
    if nB < 1:
        raise ProblemError(f"{where}: the plant numerator B is zero")
    if not np.any(B1):
        raise ProblemError(f"{where}: the plant numerator B is zero")
    common = _common_roots(A1, B1)
    if common.size:
        raise ProblemError(
            f"{where}: A·H_S and q^-d·B·H_R have a common root at z = {_fmt(common[0])}, "
            "so the closed-loop poles cannot all be placed"
        )
    n = nA + nB
    P = poly.trim(np.asarray(P, float))
    if P.size - 1 > n - 1:
        raise ProblemError(
            f"{where}: unreachable pole placement: P has degree {P.size - 1}, at most {n - 1} "
            f"with deg(A·H_S) = {nA} and deg(q^-d·B·H_R) = {nB}"
        )
    # B scaled to unit size: the plant's gain (its units) must not decide whether the solve is
    # trusted; R is scaled back afterwards
    beta = float(np.max(np.abs(B1)))
    M = np.zeros((n, n))
    for j in range(nB):  # columns for S' coefficients
        M[j : j + nA + 1, j] = A1
    for j in range(nA):  # columns for R' coefficients
        M[j : j + nB + 1, nB + j] = B1 / beta
    rhs = np.zeros(n)
    rhs[: P.size] = P
    condition = float(np.linalg.cond(M))
    if not np.isfinite(condition) or condition > MAX_CONDITION:
        raise ProblemError(
            f"{where}: A·H_S and q^-d·B·H_R are nearly coprime only: the Sylvester matrix has condition "
            f"number {condition:.3g} (> {MAX_CONDITION:g}), a near-common root"
        )
    x = scipy.linalg.solve(M, rhs)
    S1, R1 = x[:nB], x[nB:] / beta
    S, R = poly.mul(H_S, S1), poly.mul(H_R, R1)
    achieved = poly.add(poly.mul(A, S), poly.shift(poly.mul(B, R), delay))
    residual = float(np.max(np.abs(poly.add(achieved, -np.pad(P, (0, max(0, achieved.size - P.size)))))))
    return BezoutSolution(R=R, S=S, R_prime=R1, S_prime=S1, condition_number=condition, residual=residual)


def _common_roots(a, b) -> np.ndarray:
    ra, rb = poly.roots_z(a), poly.roots_z(b)
    if not ra.size or not rb.size:
        return np.empty(0, complex)
    dist = np.abs(ra[:, None] - rb[None, :]) / np.maximum(np.abs(ra[:, None]), 1.0)
    i, _ = np.nonzero(dist < COMMON_ROOT)
    return ra[np.unique(i)]


def _fmt(z: complex) -> str:
    return f"{z.real:.6g}{z.imag:+.6g}j" if abs(z.imag) > 0 else f"{z.real:.6g}"
