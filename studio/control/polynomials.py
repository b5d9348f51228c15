"""Polynomials in the backward shift q^-1, ascending powers (Landau's convention).

``[1.0, -0.5]`` is 1 - 0.5 q^-1. A plant is G(q^-1) = q^-d B(q^-1)/A(q^-1), A monic
(A(0) = 1); B carries the ZOH's one-step delay, so B(0) = 0.
"""

from __future__ import annotations

import numpy as np

from studio.plant.discretise import DiscreteTransferFunction


def mul(*polys) -> np.ndarray:
    out = np.ones(1)
    for p in polys:
        out = np.convolve(out, np.asarray(p, dtype=float))
    return out


def add(a, b) -> np.ndarray:
    a, b = np.asarray(a, float), np.asarray(b, float)
    out = np.zeros(max(a.size, b.size))
    out[: a.size] += a
    out[: b.size] += b
    return out


def shift(p, d: int) -> np.ndarray:
    """q^-d p."""
    return np.concatenate([np.zeros(d), np.asarray(p, float)])


def at_one(p) -> float:
    """p(q^-1 = 1), the static gain."""
    return float(np.sum(p))


def frequency_response(p, w: np.ndarray, sampling_time: float) -> np.ndarray:
    """p(e^{-j w Ts}) at angular frequencies ``w`` (rad/s)."""
    q = np.exp(-1j * np.asarray(w) * sampling_time)
    return np.polyval(np.asarray(p, float)[::-1], q)


def frequency_response_error(p, w: np.ndarray) -> np.ndarray:
    """A bound of the rounding error of :func:`frequency_response` on the unit circle (Horner's:
    2n u sum |p_k|, Higham, Accuracy and Stability, eq. 5.3)."""
    p = np.asarray(p, float)
    return np.full(np.shape(w), 2 * max(p.size, 1) * np.finfo(float).eps * float(np.sum(np.abs(p))))


def roots_z(p) -> np.ndarray:
    """The z-plane roots of p(q^-1): the roots of z^n p(z^-1), i.e. of the same list read descending."""
    p = np.trim_zeros(np.asarray(p, float), "b")
    return np.roots(p).astype(complex) if p.size > 1 else np.empty(0, complex)


def root_error_bounds(p, roots: np.ndarray, magnitudes=None) -> np.ndarray:
    """First-order bounds of the rounding error of the z-plane roots of p(q^-1) (Wilkinson:
    |dz| <= 2n u sum m_k |z|^(n-k) / |p'(z)|, the polynomial read in descending z); infinite for
    a multiple root, whose computed copies rounding can split either way.

    ``magnitudes`` m_k are what each coefficient was computed from (for P = A S + B R:
    |A| * |S| + |B| * |R|, which a cancellation leaves large); |p_k| by default.
    """
    p = np.trim_zeros(np.asarray(p, float), "b")
    m = np.abs(p) if magnitudes is None else np.asarray(magnitudes, float)[: p.size]
    roots = np.asarray(roots, complex)
    if p.size < 2 or roots.size == 0:
        return np.zeros(roots.shape)
    n = p.size - 1
    size = np.polyval(m, np.abs(roots))
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = 2 * n * np.finfo(float).eps * size / np.abs(np.polyval(np.polyder(p), roots))
    return np.where(np.isfinite(bound), bound, np.inf)


def decided_roots(p, magnitudes=None) -> np.ndarray:
    """The z-plane roots of p(q^-1) with what rounding decides of them only: a root within its
    error bound of the real axis is real, one within it of z = 0 is 0 (for decisions such as
    where a frequency grid needs points; stability is read from the roots themselves)."""
    roots = roots_z(p)
    bound = root_error_bounds(p, roots, magnitudes)
    roots = np.where(np.abs(roots.imag) <= bound, roots.real + 0j, roots)
    return np.where(np.abs(roots) <= bound, 0j, roots)


def from_roots(roots) -> np.ndarray:
    """prod (1 - z_i q^-1): the monic polynomial with these z-plane roots (conjugates included)."""
    return np.real(np.poly(np.asarray(roots, complex))) if len(roots) else np.ones(1)


def plant_polynomials(g: DiscreteTransferFunction) -> tuple[np.ndarray, np.ndarray]:
    """A and B (ascending q^-1) of a discrete transfer function in descending z, padded."""
    return from_z_coefficients(g.num, g.den)


def from_z_coefficients(num, den) -> tuple[np.ndarray, np.ndarray]:
    """A (monic) and B in ascending powers of q^-1 from coefficients in descending powers of z.

    The numerator is padded on the left to the denominator's length (z^-n taken out of both).

    Examples
    --------
    >>> A, B = from_z_coefficients([0.5], [2.0, -1.0])
    >>> A.tolist(), B.tolist()
    ([1.0, -0.5], [0.0, 0.25])
    """
    num, den = np.asarray(num, float), np.asarray(den, float)
    num = np.pad(num, (den.size - num.size, 0)) if num.size < den.size else num
    return den / den[0], num / den[0]


def trim(p, tol: float = 0.0) -> np.ndarray:
    """Drop trailing (highest-power) coefficients not above ``tol`` in magnitude."""
    p = np.asarray(p, float)
    keep = np.nonzero(np.abs(p) > tol)[0]
    return p[: keep[-1] + 1] if keep.size else np.zeros(1)
