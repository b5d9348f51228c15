"""Complex interval arithmetic on numpy arrays, outward rounded, and first-order jets over it.

Every operation is a correctly rounded IEEE operation (+, -, ×, ÷, √) whose result is moved at
least one ulp outward (:func:`down`, :func:`up`), so each interval holds the exact result of the exact inputs: the
enclosures are as rigorous as python-flint's balls, without their per-number cost, for many cells
at once. No transcendental function is evaluated here: the callers enclose those (with flint)
and pass them in. A NaN bound (0·∞) stands for "unbounded": every test on it fails.

A complex interval is a rectangle ``[re_lo, re_hi] + j[im_lo, im_hi]``; a :class:`Jet` holds a
value and its gradient (the derivatives enclosed over the whole cell), the gradient's arrays one
axis longer (the variables first).
"""

from __future__ import annotations

import numpy as np
from flint import acb, arb

INF = np.inf
EPSILON = 2.0**-52  # |x|·EPSILON >= ulp(x) for a normal x (and is exact: a power of two)
TINY = 2.0**-1022  # the least normal: above the error of any op even where subnormals flush to 0


def down(x):
    """A float at or below the exact value that rounded to nearest gave ``x``: x - u with
    u >= ulp(x) rounds to at most x's predecessor, which is at or below that value (four times
    cheaper than ``np.nextafter``). An overflowed +inf becomes NaN: unbounded."""
    return x - (np.abs(x) * EPSILON + TINY)


def up(x):
    """A float at or above the exact value that rounded to nearest gave ``x`` (see :func:`down`)."""
    return x + (np.abs(x) * EPSILON + TINY)


def _mul(al, ah, bl, bh):
    """[al, ah]·[bl, bh], outward rounded (two products where a factor is one float)."""
    if isinstance(bl, float) and bl == bh:  # a point (NaN is never equal to itself)
        return (down(al * bl), up(ah * bl)) if bl >= 0 else (down(ah * bl), up(al * bl))
    if isinstance(al, float) and al == ah:
        return _mul(bl, bh, al, ah)
    p, q, r, s = al * bl, al * bh, ah * bl, ah * bh
    return down(np.minimum(np.minimum(p, q), np.minimum(r, s))), up(np.maximum(np.maximum(p, q), np.maximum(r, s)))


def _square(lo, hi):
    """[lo, hi]^2 (tight where the interval holds 0)."""
    a, b = lo * lo, hi * hi
    low = np.where((lo <= 0) & (hi >= 0), 0.0, down(np.minimum(a, b)))
    return low, up(np.maximum(a, b))


class Interval:
    """A complex interval (rectangle) over arrays that broadcast together."""

    __slots__ = ("ih", "il", "rh", "rl")

    def __init__(self, rl, rh, il=0.0, ih=0.0):
        self.rl, self.rh, self.il, self.ih = rl, rh, il, ih

    @classmethod
    def of(cls, x) -> Interval:
        """``x`` (a float, an arb or acb ball, or an Interval) as an Interval containing it."""
        if isinstance(x, Interval):
            return x
        if isinstance(x, acb):
            re, im = cls.of(x.real), cls.of(x.imag)
            return cls(re.rl, re.rh, im.rl, im.rh)
        if isinstance(x, arb):
            if x.rad() == 0:
                value = float(x.mid())
                if arb(value) == x:
                    return cls(value, value)
            return cls(float(down(float(x.lower()))), float(up(float(x.upper()))))
        return cls(float(x), float(x))

    @property
    def real(self) -> bool:
        return np.isscalar(self.il) and self.il == 0 and self.ih == 0

    def __add__(self, other) -> Interval:
        if isinstance(other, Jet):
            return NotImplemented
        o = Interval.of(other)
        if self.real and o.real:
            return Interval(down(self.rl + o.rl), up(self.rh + o.rh))
        return Interval(down(self.rl + o.rl), up(self.rh + o.rh), down(self.il + o.il), up(self.ih + o.ih))

    __radd__ = __add__

    def __neg__(self) -> Interval:
        return Interval(-self.rh, -self.rl, -self.ih, -self.il)

    def __sub__(self, other) -> Interval:
        if isinstance(other, Jet):
            return NotImplemented
        return self + (-Interval.of(other))

    def __rsub__(self, other) -> Interval:
        return Interval.of(other) + (-self)

    def __mul__(self, other) -> Interval:
        if isinstance(other, Jet):
            return NotImplemented
        o = Interval.of(other)
        if o.real:
            rl, rh = _mul(self.rl, self.rh, o.rl, o.rh)
            if self.real:
                return Interval(rl, rh)
            il, ih = _mul(self.il, self.ih, o.rl, o.rh)
            return Interval(rl, rh, il, ih)
        if self.real:
            return o * self
        a, b = _mul(self.rl, self.rh, o.rl, o.rh), _mul(self.il, self.ih, o.il, o.ih)
        c, d = _mul(self.rl, self.rh, o.il, o.ih), _mul(self.il, self.ih, o.rl, o.rh)
        return Interval(down(a[0] - b[1]), up(a[1] - b[0]), down(c[0] + d[0]), up(c[1] + d[1]))

    __rmul__ = __mul__

    def reciprocal(self) -> Interval:
        """1/z: conj(z)/|z|^2, unbounded (NaN) where the rectangle holds 0."""
        if self.real:
            with np.errstate(all="ignore"):
                apart = (self.rl > 0) | (self.rh < 0)
                return Interval(
                    np.where(apart, down(1.0 / self.rh), np.nan), np.where(apart, up(1.0 / self.rl), np.nan)
                )
        low, high = self.norm_squared()
        with np.errstate(all="ignore"):
            inv_lo = np.where(low > 0, down(1.0 / high), np.nan)
            inv_hi = np.where(low > 0, up(1.0 / low), np.nan)
            wide = Interval(self.rl, self.rh, -self.ih, -self.il) * Interval(inv_lo, inv_hi)
            return wide.intersect(self._centred_reciprocal())

    def _centred_reciprocal(self) -> Interval:
        """1/z for z = m + e, |e| <= ρ (m the rectangle's centre): 1/m + a disc of radius
        ρ/(|m|(|m| - ρ)), as a square; tight where the rectangle is small beside |m|."""
        mr, mi = (self.rl + self.rh) / 2, (self.il + self.ih) / 2
        dx = up(np.maximum(self.rh - mr, mr - self.rl))
        dy = up(np.maximum(self.ih - mi, mi - self.il))
        rho = up(np.sqrt(up(up(dx * dx) + up(dy * dy))))
        centre = Interval(mr, mr, mi, mi)
        modulus = centre.abs_lower()
        gap = down(modulus - rho)
        inverse = Interval(mr, mr, -mi, -mi) * Interval(1.0, 1.0) / centre.norm_squared_interval()
        radius = np.where(gap > 0, up(rho / down(modulus * gap)), np.nan)
        return inverse + Interval(-radius, radius, -radius, radius)

    def norm_squared_interval(self) -> Interval:
        return Interval(*self.norm_squared())

    def intersect(self, other: Interval) -> Interval:
        """The intersection of two enclosures of one quantity (NaN bounds give way to the other's)."""
        return Interval(np.fmax(self.rl, other.rl), np.fmin(self.rh, other.rh),
                        np.fmax(self.il, other.il), np.fmin(self.ih, other.ih))  # fmt: skip

    def __truediv__(self, other) -> Interval:
        if isinstance(other, Jet):
            return NotImplemented
        return self * Interval.of(other).reciprocal()

    def __rtruediv__(self, other) -> Interval:
        return Interval.of(other) * self.reciprocal()

    def __pow__(self, n: int) -> Interval:
        out = Interval(1.0, 1.0)
        for _ in range(n):
            out = out * self
        return out

    def norm_squared(self) -> tuple:
        a, b = _square(self.rl, self.rh)
        c, d = _square(self.il, self.ih)
        return down(a + c), up(b + d)

    def abs_lower(self):
        """A lower bound of |z| over the rectangle (0 where it holds 0)."""
        x = np.maximum(np.maximum(self.rl, -self.rh), 0.0)
        y = np.maximum(np.maximum(self.il, -self.ih), 0.0)
        return np.maximum(down(np.sqrt(np.maximum(down(down(x * x) + down(y * y)), 0.0))), 0.0)

    def abs_upper(self):
        """An upper bound of |z| over the rectangle."""
        x = np.maximum(np.abs(self.rl), np.abs(self.rh))
        y = np.maximum(np.abs(self.il), np.abs(self.ih))
        return up(np.sqrt(up(up(x * x) + up(y * y))))

    def times_radius(self, r) -> Interval:
        """The set z·t for z in the rectangle, t in [-r, r] (r >= 0)."""
        x = up(np.maximum(np.abs(self.rl), np.abs(self.rh)) * r)
        y = up(np.maximum(np.abs(self.il), np.abs(self.ih)) * r)
        return Interval(-x, x, -y, y)


class Jet:
    """A value (an Interval over the cells) and its gradient (an Interval, variables first)."""

    __slots__ = ("gradient", "value")

    def __init__(self, value: Interval, gradient: Interval):
        self.value, self.gradient = value, gradient

    @classmethod
    def variable(cls, lower, upper, index: int, count: int) -> Jet:
        unit = np.zeros((count, *np.shape(lower)))
        unit[index] = 1.0
        return cls(Interval(lower, upper), Interval(unit, unit))

    @staticmethod
    def _parts(x) -> tuple[Interval, Interval | None]:
        if isinstance(x, Jet):
            return x.value, x.gradient
        return Interval.of(x), None

    def __add__(self, other) -> Jet:
        value, gradient = Jet._parts(other)
        return Jet(self.value + value, self.gradient if gradient is None else self.gradient + gradient)

    __radd__ = __add__

    def __neg__(self) -> Jet:
        return Jet(-self.value, -self.gradient)

    def __sub__(self, other) -> Jet:
        return self + (-other if isinstance(other, Jet) else -Interval.of(other))

    def __rsub__(self, other) -> Jet:
        return (-self) + other

    def __mul__(self, other) -> Jet:
        value, gradient = Jet._parts(other)
        if gradient is None:
            return Jet(self.value * value, self.gradient * value)
        return Jet(self.value * value, self.gradient * value + gradient * self.value)

    __rmul__ = __mul__

    def reciprocal(self) -> Jet:
        inverse = self.value.reciprocal()
        return Jet(inverse, -(self.gradient * (inverse * inverse)))

    def __truediv__(self, other) -> Jet:
        if isinstance(other, Jet):  # (a/b)' = (a' - (a/b) b')/b: tighter than a' (1/b) + a (1/b)'
            inverse = other.value.reciprocal()
            quotient = self.value * inverse
            return Jet(quotient, (self.gradient - other.gradient * quotient) * inverse)
        return self * Interval.of(other).reciprocal()

    def __rtruediv__(self, other) -> Jet:
        return self.reciprocal() * other

    def __pow__(self, n: int) -> Jet:
        out = self
        for _ in range(n - 1):
            out = out * self
        return out if n >= 1 else Jet(Interval(1.0, 1.0), self.gradient * 0.0)


def value_of(x) -> Interval:
    """A jet's value, or the interval itself."""
    return x.value if isinstance(x, Jet) else Interval.of(x)
