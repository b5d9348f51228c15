"""The whole RST loop as one state space, from the reference r and an output disturbance d.

S u = T y* - R (y + d), y* = (Bm/Am) r, the plant x+ = Ap x + Bp u, y = Cp x + Dp u (its delay
in its states). The controller is realised in observable form, so that its two inputs y* and
y + d share one state: (A^T, C^T, B^T, D) of the companion form realises the same ratio. The
step responses of :meth:`RstLoop.tracking` (r -> y) and :meth:`RstLoop.rejection` (d -> y + d)
are what every time-domain figure is measured on (:mod:`studio.control.analysis.settling`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.settling import StepSystem
from studio.plant.realisation import controllable_canonical
from studio.plant.sampled import SampledStateSpace, with_input_delay


@dataclass(frozen=True)
class RstLoop:
    """z+ = M z + N [r, d]; y + d = C z + D [r, d]."""

    M: np.ndarray
    N: np.ndarray  # (n, 2)
    C: np.ndarray  # (n,)
    D: np.ndarray  # (2,)

    def tracking(self) -> StepSystem:
        """r -> y (no disturbance)."""
        return StepSystem(self.M, self.N[:, 0], self.C, float(self.D[0]))

    def rejection(self) -> StepSystem:
        """d -> y + d (no reference)."""
        return StepSystem(self.M, self.N[:, 1], self.C, float(self.D[1]))


def _observable(num, den) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """num/den (equal-length lists, descending z) in observable form: (A^T, C^T, B^T, D)."""
    A, B, C, D = controllable_canonical(num, den)
    return A.T, C.reshape(-1), B.reshape(-1), D


def padded(*polys) -> list[np.ndarray]:
    """The polynomials zero-padded on the right to one length."""
    m = max(len(p) for p in polys)
    return [np.pad(np.asarray(p, float), (0, m - len(p))) for p in polys]


def rst_loop(R, S, T, Am, Bm, plant: tuple) -> RstLoop:
    """The loop of the controller (R, S, T, Am, Bm; ascending q^-1) on ``plant`` = (Ap, Bp, Cp, Dp),
    delays included.

    Examples
    --------
    >>> plant = plant_from_polynomials([1.0, -0.5], [0.0, 0.5], 0)   # 0.5 q^-1 / (1 - 0.5 q^-1)
    >>> loop = rst_loop([0.5], [1.0, -1.0], [0.5], [1.0], [1.0], plant)
    >>> round(loop.tracking().final, 12), abs(round(loop.rejection().final, 12))   # integrator: y -> r, d -> 0
    (1.0, 0.0)
    """
    Ap, Bp, Cp = (np.atleast_2d(np.asarray(x, float)) for x in plant[:3])
    Dp = float(plant[3])
    Tz, Rz, Sz = padded(T, np.negative(R), S)
    Ak, bT, ck, dT = _observable(Tz, Sz)
    _, bR, _, dR = _observable(Rz, Sz)
    Amz, Bmz = padded(Am, Bm)
    Am_, bm, cm, dm = _observable(Bmz, Amz)
    n, m, q = Ap.shape[0], Ak.shape[0], Am_.shape[0]
    loop = 1.0 - dR * Dp
    if loop == 0:
        raise ValueError("1 + D_K D_G = 0: the loop is algebraically ill-posed")
    e = 1.0 / loop
    Cp, Bp = Cp.reshape(-1), Bp.reshape(-1)
    # u = e (dR Cp x + ck xk + dT cm xm + dT dm r + dR d)
    u_z = e * np.concatenate([dR * Cp, ck, dT * cm])
    u_in = e * np.array([dT * dm, dR])
    # y + d = Cp x + Dp u + d
    y_z = np.concatenate([Cp, np.zeros(m + q)]) + Dp * u_z
    y_in = Dp * u_in + np.array([0.0, 1.0])
    M = np.zeros((n + m + q, n + m + q))
    N = np.zeros((n + m + q, 2))
    M[:n] = np.outer(Bp, u_z)
    M[:n, :n] += Ap
    N[:n] = np.outer(Bp, u_in)
    # xk+ = Ak xk + bT y* + bR (y + d), y* = cm xm + dm r
    M[n : n + m] = np.outer(bR, y_z)
    M[n : n + m, n : n + m] += Ak
    M[n : n + m, n + m :] += np.outer(bT, cm)
    N[n : n + m] = np.outer(bR, y_in) + np.outer(bT, [dm, 0.0])
    M[n + m :, n + m :] = Am_
    N[n + m :, 0] = bm
    return RstLoop(M, N, y_z, y_in)


def plant_from_polynomials(A, B, delay: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """q^-delay B/A (ascending q^-1) as a state space (companion form)."""
    Bd = poly.shift(np.asarray(B, float), delay)
    num, den = padded(Bd, A)
    A_, B_, C_, D_ = controllable_canonical(num, den)
    return A_, B_, C_, D_


def plant_matrices(plant, delay: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """A model's state space with ``delay`` more samples of input delay: ``plant`` is its (A, B)
    polynomials (ascending q^-1) or its sampled state space."""
    if isinstance(plant, SampledStateSpace):
        return plant_from_state_space(plant, delay)
    A, B = plant
    return plant_from_polynomials(A, B, delay)


def plant_from_state_space(plant: SampledStateSpace, delay: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """A sampled state space with ``delay`` more samples of input delay."""
    return with_input_delay(*plant.matrices, delay)
