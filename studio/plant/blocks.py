"""Block-diagonal realisations that stay accurate for repeated and clustered poles.

A realisation is reduced to real Schur form (orthogonal, backward stable), then split into
diagonal blocks by Sylvester decoupling (Bavely and Stewart): a leading group of eigenvalues
is moved to the top of the Schur form (LAPACK ``trsen``), the coupling T12 removed by solving
T11 X - X T22 = -T12 (``trsyl``), and the group accepted only if the decoupling is well
conditioned (‖X‖ ≤ ``SEPARATION``); otherwise the nearest remaining eigenvalue joins the group
and the split is tried again. A Jordan-like cluster therefore stays one dense block.

Isolated real poles and well-conditioned complex pairs become modes (pole, residue); everything
else stays a dense real block (A_k, b_k, c_k), whose responses come from matrix exponentials,
never from residues of nearly equal poles.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.linalg
import scipy.linalg.lapack as lapack

from studio.plant.block_time import (
    block_response,
    expm_response,
    modes_impulse_and_derivative,
    modes_response,
    real_modes,
)
from studio.plant.rounding import LARGE_BLOCK, solve_response_error

SEPARATION = 100.0  # largest ‖X‖ of an accepted decoupling: the split costs at most ~4 digits
MAX_CONDITION = 1e6  # bound on the product of the splits' condition numbers: beyond it the rest stays one block
PAIR_CONDITION = 100.0  # a 2x2 block whose eigenvectors are worse conditioned stays dense


CANCELLATION = 1e4  # parts' responses this much larger than their sum (geometric mean): cancelling residues


@dataclass(frozen=True)
class Block:
    """A dense real block of a block-diagonal realisation: y = c exp(A t) b."""

    A: np.ndarray
    b: np.ndarray
    c: np.ndarray

    @cached_property
    def eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)

    def response(self, s: np.ndarray) -> np.ndarray:
        """c (sI - A)^-1 b at the points ``s`` (1-D): batched solves for small blocks; for large
        ones triangular solves on the complex Schur form, O(m^2) per point instead of O(m^3)."""
        m = self.A.shape[0]
        if m <= LARGE_BLOCK:
            M = s[:, None, None] * np.eye(m)[None] - self.A[None]
            rhs = np.broadcast_to(self.b.astype(complex), (s.size, m))[..., None]
            try:
                return np.linalg.solve(M, rhs)[..., 0] @ self.c
            except np.linalg.LinAlgError:  # a point on an eigenvalue itself (an integrator at DC): infinite there
                out = np.full(s.size, complex(np.inf, 0.0))
                for i in range(s.size):
                    try:
                        out[i] = np.linalg.solve(M[i], rhs[i])[:, 0] @ self.c
                    except np.linalg.LinAlgError:
                        pass
                return out
        T, bt, ct = self.complex_schur
        out = np.empty(s.size, complex)
        eye = np.eye(m)
        for i, si in enumerate(s):
            out[i] = ct @ scipy.linalg.solve_triangular(si * eye - T, bt, check_finite=False)
        return out

    def response_error(self, s: np.ndarray) -> np.ndarray:
        """A first-order bound of the rounding error of :meth:`response` at the points ``s``
        (:func:`studio.plant.rounding.solve_response_error`)."""
        return solve_response_error(self.A, self.b, self.c, s, self.eigenvalues)

    @cached_property
    def complex_schur(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(T, U^H b, c U) with A = U T U^H, T upper triangular."""
        T, U = scipy.linalg.schur(self.A.astype(complex), output="complex")
        return T, U.conj().T @ self.b, self.c @ U

    @cached_property
    def tail_gramian(self) -> tuple[float, np.ndarray]:
        """(eps, Q) with (A + eps/2)' Q + Q (A + eps/2) = -c c', eps the block's decay rate.

        Then ∫_T^∞ |c e^{At} b| dt ≤ sqrt(x_T' Q x_T / eps), x_T = e^{AT} b (Cauchy-Schwarz with
        the weight e^{eps (t - T)}): the tail bound of a dense block, for any T.
        """
        eps = -float(np.max(self.eigenvalues.real))
        shifted = self.A + 0.5 * eps * np.eye(self.A.shape[0])
        return eps, scipy.linalg.solve_continuous_lyapunov(shifted.T, -np.outer(self.c, self.c))


@dataclass(frozen=True)
class BlockModal:
    """G(s) = D + sum_i r_i/(s - p_i) + sum_k c_k (sI - A_k)^-1 b_k.

    ``poles``/``residues`` are the isolated modes (a complex pair appears with both members);
    ``blocks`` the clusters kept dense. ``condition`` bounds the condition number of the whole
    similarity transformation (1 means orthogonal).
    """

    poles: np.ndarray
    residues: np.ndarray
    blocks: tuple[Block, ...] = ()
    D: float = 0.0
    condition: float = 1.0
    schur: tuple | None = field(default=None, compare=False, repr=False)  # (T, b, c) before decoupling

    @property
    def order(self) -> int:
        return int(self.poles.size + sum(b.A.shape[0] for b in self.blocks))

    def cancellation(self, s: np.ndarray) -> float:
        """Geometric mean over the points ``s`` of sum |part(s)| / |G(s)|: 1 when no part cancels another."""
        s = np.asarray(s, complex)
        with np.errstate(divide="ignore", invalid="ignore"):
            parts = [np.full(s.size, complex(self.D))]
            if self.poles.size:
                parts += list((self.residues[None, :] / (s[:, None] - self.poles[None, :])).T)
            parts += [blk.response(s) for blk in self.blocks]
            terms = np.array(parts)
            ratio = np.sum(np.abs(terms), axis=0) / np.abs(np.sum(terms, axis=0))
        ratio = ratio[np.isfinite(ratio) & (ratio > 0)]
        return float(np.exp(np.mean(np.log(ratio)))) if ratio.size else 1.0

    @property
    def eigenvalues(self) -> np.ndarray:
        parts = [self.poles] + [b.eigenvalues for b in self.blocks]
        return np.concatenate(parts).astype(complex) if parts else np.empty(0, complex)

    def __neg__(self) -> BlockModal:
        return BlockModal(
            self.poles, -self.residues, tuple(Block(b.A, b.b, -b.c) for b in self.blocks), -self.D, self.condition
        )

    def __add__(self, other: BlockModal) -> BlockModal:
        """Parallel connection (the blocks side by side)."""
        return BlockModal(
            np.concatenate([self.poles, other.poles]),
            np.concatenate([self.residues, other.residues]),
            self.blocks + other.blocks,
            self.D + other.D,
            max(self.condition, other.condition),
        )

    def __sub__(self, other: BlockModal) -> BlockModal:
        return self + (-other)

    def __call__(self, s) -> np.ndarray:
        """Frequency response at the complex points ``s`` (any shape)."""
        s = np.asarray(s, dtype=complex)
        flat = s.ravel()
        out = np.full(flat.shape, self.D, dtype=complex)
        with np.errstate(divide="ignore", invalid="ignore"):
            if self.poles.size:
                out += np.sum(self.residues[None, :] / (flat[:, None] - self.poles[None, :]), axis=1)
            for blk in self.blocks:
                out += blk.response(flat)
        return out.reshape(s.shape)

    def impulse(self, t) -> np.ndarray:
        """g(t) without the feedthrough's impulse, t ≥ 0 (any shape)."""
        return self._time(t, "impulse")

    def derivative(self, t) -> np.ndarray:
        return self._time(t, "derivative")

    def integral(self, t) -> np.ndarray:
        """The integral of g from 0 to t (the step response less D)."""
        return self._time(t, "integral")

    def impulse_and_derivative(self, t) -> tuple[np.ndarray, np.ndarray]:
        """g(t) and g'(t) from one set of matrix exponentials (Newton steps need both)."""
        t = np.asarray(t, dtype=float).ravel()
        g, dg = modes_impulse_and_derivative(self.poles, self.residues, *self._modes, t)
        for blk in self.blocks:
            X = expm_response(blk.A, blk.b, t)
            g += X @ blk.c
            dg += X @ (blk.A.T @ blk.c)
        return g, dg

    @cached_property
    def _modes(self) -> tuple[np.ndarray, np.ndarray]:
        return real_modes(self.poles, self.residues)

    def _time(self, t, kind: str) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        out = np.zeros(flat.shape)
        if self.poles.size:
            p, r = self.poles, self.residues
            if kind == "impulse":
                w = r
            elif kind == "derivative":
                w = r * p
            else:
                origin = p == 0
                w = np.where(origin, 0.0, r / np.where(origin, 1.0, p))
                out += np.real(np.sum(r[origin])) * flat  # integrators: the integral of r is r t
            out += modes_response(p, w, *self._modes, flat)
            if kind == "integral":
                out -= np.real(np.sum(w))
        for blk in self.blocks:
            out += block_response(blk, flat, kind)
        return out.reshape(t.shape)

    def state_space(self):
        """The real block-diagonal realisation (A, B, C, D), each block's b and c of equal norm."""
        blocks, bs, cs = [], [], []
        upper = [i for i in range(self.poles.size) if self.poles[i].imag > 0]
        real = [i for i in range(self.poles.size) if self.poles[i].imag == 0]
        for i in real:
            r = self.residues[i].real
            w = np.sqrt(abs(r)) or 1.0
            blocks.append(np.array([[self.poles[i].real]]))
            bs.append([w])
            cs.append([r / w])
        for i in upper:
            p, r = self.poles[i], self.residues[i]
            c = np.array([2 * r.real, -2 * r.imag])
            scale = np.sqrt(np.linalg.norm(c)) or 1.0
            blocks.append(np.array([[p.real, -p.imag], [p.imag, p.real]]))
            bs.append(np.array([1.0, 0.0]) * scale)
            cs.append(c / scale)
        for blk in self.blocks:
            blocks.append(blk.A)
            bs.append(blk.b)
            cs.append(blk.c)
        if not blocks:
            return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), self.D
        A = scipy.linalg.block_diag(*blocks)
        return A, np.concatenate(bs).reshape(-1, 1), np.concatenate(cs).reshape(1, -1), self.D


def block_modal(A, B, C, D: float = 0.0) -> BlockModal:
    """Split a realisation into modes and dense clusters; see the module docstring.

    Examples
    --------
    >>> A = np.array([[-1.0, 1.0], [0.0, -1.0]])  # a Jordan block: stays one dense block
    >>> bm = block_modal(A, np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]]))
    >>> len(bm.blocks), bm.poles.size
    (1, 0)
    >>> round(float(bm.impulse(np.array([1.0]))[0]), 12)  # t exp(-t)
    0.367879441171
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(-1)
    C = np.asarray(C, dtype=float).reshape(-1)
    n = A.shape[0]
    if n == 0:
        return BlockModal(np.empty(0, complex), np.empty(0, complex), (), float(D))
    balanced = _decompose(A, B, C, D, balance=True)
    if balanced.condition <= MAX_CONDITION:
        return balanced
    # the bound is pessimistic (a power-of-two scaling is exact), but balancing ignores B and C
    # and can shrink the couplings of a defective (Jordan-like) eigenvalue until its
    # rounding-split copies look separated, with huge cancelling residues: then the parts'
    # responses are far larger than their sum, and the unbalanced form may do better
    points = _test_points(balanced.eigenvalues)
    cancelled = balanced.cancellation(points)
    if cancelled <= CANCELLATION:
        return balanced
    plain = _decompose(A, B, C, D, balance=False)
    return plain if plain.cancellation(points) < cancelled / 100 else balanced


def _test_points(eigenvalues: np.ndarray) -> np.ndarray:
    """Points on a ray in the left-free half plane spanning the eigenvalues' magnitudes."""
    mags = np.abs(eigenvalues)
    mags = mags[mags > 0]
    lo, hi = (float(np.min(mags)), float(np.max(mags))) if mags.size else (1.0, 1.0)
    return np.exp(0.4j * np.pi) * np.geomspace(lo / 10, hi * 10, 12)


def _decompose(A, B, C, D: float, balance: bool) -> BlockModal:
    if balance:
        A, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
        B, C = B / scale, C * scale
    else:
        scale = np.ones(A.shape[0])
    T, Z = scipy.linalg.schur(A, output="real")
    b, c = Z.T @ B, C @ Z
    schur = (T.copy(), b.copy(), c.copy())
    groups, condition = [], 1.0
    while T.shape[0]:
        T_new, b_new, c_new, size, x_norm = _split_leading_group(T, b, c)
        if condition * (1 + x_norm) ** 2 > MAX_CONDITION:
            # many splits compound: keep what is left as one dense block rather than lose digits
            T_new, b_new, c_new, size, x_norm = T, b, c, T.shape[0], 0.0
        T, b, c = T_new, b_new, c_new
        groups.append((T[:size, :size].copy(), b[:size].copy(), c[:size].copy()))
        condition *= (1 + x_norm) ** 2
        T, b, c = T[size:, size:], b[size:], c[size:]
    poles, residues, blocks = [], [], []
    for Tk, bk, ck in groups:
        modes = _as_modes(Tk, bk, ck)
        if modes is None:
            if not balance:  # the block alone is balanced: a diagonal similarity that cannot split it
                Tk, (sk, _) = scipy.linalg.matrix_balance(Tk, permute=False, separate=True)
                bk, ck = bk / sk, ck * sk
            blocks.append(_balanced_block(Tk, bk, ck))
        else:
            poles += list(modes[0])
            residues += list(modes[1])
    return BlockModal(
        np.asarray(poles, dtype=complex),
        np.asarray(residues, dtype=complex),
        tuple(blocks),
        float(D),
        float(condition * np.max(scale) / np.min(scale)),
        schur=schur,
    )


def _split_leading_group(T, b, c):
    """Reorder and decouple the smallest well-separated group containing T's first eigenvalue."""
    n = T.shape[0]
    lam = _schur_eigenvalues(T)
    group = _pair_of(T, 0)
    while True:
        if len(group) == n:
            return T, b, c, n, 0.0
        m = len(group)
        if group == set(range(m)):  # already the leading block: no reordering (dtrsen would return Q = I)
            Tr, Q, info = T, None, 0
        else:
            select = np.zeros(n, dtype=np.int32)
            select[list(group)] = 1
            Tr, Q, _, _, m, _, _, info = lapack.dtrsen(select, T, np.eye(n), job="N")
        if info == 0:
            T11, T12, T22 = Tr[:m, :m], Tr[:m, m:], Tr[m:, m:]
            X, scale, info = lapack.dtrsyl(T11, T22, -T12, isgn=-1)
            x_norm = float(np.linalg.norm(X) / scale) if scale > 0 else np.inf
            if info == 0 and np.isfinite(x_norm) and x_norm <= SEPARATION:
                X = X / scale
                bq, cq = (b, c) if Q is None else (Q.T @ b, c @ Q)
                b_new = np.concatenate([bq[:m] - X @ bq[m:], bq[m:]])
                c_new = np.concatenate([cq[:m], cq[:m] @ X + cq[m:]])
                return Tr, b_new, c_new, m, x_norm  # the caller keeps Tr[:m, :m] and Tr[m:, m:] only
        # ill-separated: the nearest eigenvalue outside the group joins it (with its conjugate)
        outside = [i for i in range(n) if i not in group]
        dist = [min(abs(lam[i] - lam[j]) for j in group) for i in outside]
        group = group | _pair_of(T, outside[int(np.argmin(dist))])


def _schur_eigenvalues(T) -> np.ndarray:
    n = T.shape[0]
    lam = np.diag(T).astype(complex)
    for i in range(n - 1):
        if T[i + 1, i] != 0.0:
            d = np.sqrt(complex(T[i, i + 1] * T[i + 1, i]))
            lam[i], lam[i + 1] = T[i, i] + d, T[i, i] - d
    return lam


def _pair_of(T, i) -> set[int]:
    """Index i and, inside a 2x2 diagonal block of the real Schur form, its partner."""
    n = T.shape[0]
    if i + 1 < n and T[i + 1, i] != 0.0:
        return {i, i + 1}
    if i > 0 and T[i, i - 1] != 0.0:
        return {i - 1, i}
    return {i}


def _as_modes(T, b, c):
    """(poles, residues) of a 1x1 block or a well-conditioned complex 2x2 block; else None."""
    if T.shape[0] == 1:
        return np.array([T[0, 0] + 0j]), np.array([c[0] * b[0] + 0j])
    if T.shape[0] != 2:
        return None
    lam, V = np.linalg.eig(T)
    if np.all(lam.imag == 0) or np.linalg.cond(V) > PAIR_CONDITION:
        return None
    w = np.linalg.solve(V, b.astype(complex))
    res = (c @ V) * w
    order = np.argsort(-lam.imag)
    lam, res = lam[order], res[order]
    # exact conjugate symmetry: a real system's pair has conjugate residues
    return np.array([lam[0], np.conj(lam[0])]), np.array([res[0], np.conj(res[0])])


def _balanced_block(T, b, c) -> Block:
    nb, nc = np.linalg.norm(b), np.linalg.norm(c)
    w = np.sqrt(nc / nb) if nb > 0 and nc > 0 else 1.0
    return Block(T.copy(), b * w, c / w)
