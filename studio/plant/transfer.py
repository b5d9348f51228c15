"""Continuous transfer functions, coefficients in descending powers of s."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class TransferFunction:
    """A SISO rational transfer function N(s)/D(s), normalised so that D is monic.

    Parameters
    ----------
    num, den : array_like
        Coefficients in descending powers of s. Leading zeros of ``num`` are dropped.
    zpk : tuple or None
        (zeros, poles, gain) where the plant was given that way: realisations and
        frequency responses are then built from the factors, never from the expanded
        polynomials, which lose the poles of high-order plants.

    Examples
    --------
    >>> g = TransferFunction.from_coefficients([2.0], [1.0, 4.0])
    >>> g.dc_gain
    0.5
    """

    num: np.ndarray
    den: np.ndarray
    zpk: tuple | None = field(default=None, compare=False, repr=False)
    ss: tuple | None = field(default=None, compare=False, repr=False)  # (A, B, C, D) the plant was given as

    @classmethod
    def from_coefficients(cls, num, den) -> TransferFunction:
        num = np.trim_zeros(np.asarray(num, dtype=float), "f")
        den = np.trim_zeros(np.asarray(den, dtype=float), "f")
        if num.size == 0:
            num = np.zeros(1)
        lead = den[0]
        return cls(num=num / lead, den=den / lead)

    @classmethod
    def from_zpk(cls, zeros, poles, gain: float) -> TransferFunction:
        """G(s) = gain · prod(s - z) / prod(s - p); complex roots must come in conjugate pairs.

        Examples
        --------
        >>> g = TransferFunction.from_zpk([], [-1.0, -1.0], 3.0)
        >>> [float(c) for c in g.den], g.dc_gain
        ([1.0, 2.0, 1.0], 3.0)
        """
        z = np.asarray(zeros, dtype=complex).reshape(-1)
        p = np.asarray(poles, dtype=complex).reshape(-1)
        num = float(gain) * np.real(np.poly(z)) if z.size else np.array([float(gain)])
        den = np.real(np.poly(p)) if p.size else np.ones(1)
        return cls(num=num, den=den, zpk=(z, p, float(gain)))

    @property
    def order(self) -> int:
        return self.den.size - 1

    @property
    def relative_degree(self) -> int:
        return self.order - (self.num.size - 1)

    @property
    def gain(self) -> float:
        """k in G(s) = k prod(s - z) / prod(s - p) (the leading coefficient ratio)."""
        return float(self.zpk[2]) if self.zpk is not None else float(self.num[0])

    @property
    def coefficients_accurate(self) -> bool:
        """Whether num and den are exact data or an accurate expansion (finite, from at most 100 roots)."""
        finite = bool(np.all(np.isfinite(self.num)) and np.all(np.isfinite(self.den)))
        return finite and (self.ss is None or self.order <= 100)

    @property
    def dc_gain(self) -> float:
        """G(0); ``inf`` for a plant with a pole at the origin."""
        if self.zpk is not None:
            value = self(np.zeros(1))[0]
            return float(value.real) if np.isfinite(value) else float("inf")
        return float(self.num[-1] / self.den[-1]) if self.den[-1] != 0 else float("inf")

    def poles(self) -> np.ndarray:
        if self.zpk is not None:
            return self.zpk[1].copy()
        return np.roots(self.den).astype(complex)

    def zeros(self) -> np.ndarray:
        if self.zpk is not None:
            return self.zpk[0].copy()
        return np.roots(self.num).astype(complex) if self.num.size > 1 else np.empty(0, dtype=complex)

    def __call__(self, s) -> np.ndarray:
        """Evaluate G at the (complex) points ``s``, without overflow for high orders."""
        s = np.asarray(s, dtype=complex)
        realised = self.__dict__.get("_block_realisation") if self.ss is not None else None
        if realised is not None:  # a state space: from its matrices, not from a product of its roots
            return realised(s)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            if self.zpk is not None:
                return _zpk_value(self.zpk, s)
            return _ratio(self.num, self.den, s)

    def __mul__(self, other: TransferFunction) -> TransferFunction:
        return TransferFunction.from_coefficients(np.polymul(self.num, other.num), np.polymul(self.den, other.den))


def _ratio(num: np.ndarray, den: np.ndarray, s: np.ndarray) -> np.ndarray:
    """N(s)/D(s) by Horner in s where |s| <= 1 and in 1/s beyond (no overflow either way)."""
    big = np.abs(s) > 1
    out = np.empty(s.shape, dtype=complex)
    small = ~big
    out[small] = np.polyval(num, s[small]) / np.polyval(den, s[small])
    inv = 1 / s[big]
    shift = (den.size - 1) - (num.size - 1)
    out[big] = np.polyval(num[::-1], inv) / np.polyval(den[::-1], inv) * inv**shift
    return out


def _zpk_value(zpk, s: np.ndarray) -> np.ndarray:
    z, p, k = zpk
    out = np.full(s.shape, k, dtype=complex)
    # pair each zero with a pole so that no partial product overflows
    for i in range(max(z.size, p.size)):
        if i < z.size:
            out = out * (s - z[i])
        if i < p.size:
            out = out / (s - p[i])
    return out
