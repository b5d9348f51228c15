"""First-order jets over complex balls: a value and its gradient, both python-flint ``acb``.

Evaluated on a cell (ball inputs), a jet's gradient encloses the derivatives at every point of
the cell, which is what the mean-value form needs:

    f(x) ∈ f(c) + Σ_i ∂f/∂x_i(cell) (x_i - c_i)   for every x in the cell,

whose width shrinks with the square of the cell's where the naive ball evaluation's shrinks
only linearly (the dependency problem: e^{-jωT} and G(jω) each widened by the same ω).
"""

from __future__ import annotations

from flint import acb, arb


class Jet:
    """``value`` and ``gradient`` (one acb per variable) of a complex function."""

    __slots__ = ("gradient", "value")

    def __init__(self, value, gradient: tuple):
        self.value = acb(value)
        self.gradient = gradient

    @classmethod
    def variable(cls, value, index: int, count: int) -> Jet:
        return cls(value, tuple(acb(1) if i == index else acb(0) for i in range(count)))

    def _lift(self, other) -> Jet:
        return other if isinstance(other, Jet) else Jet(other, tuple(acb(0) for _ in self.gradient))

    def __add__(self, other) -> Jet:
        if not isinstance(other, Jet):
            return Jet(self.value + other, self.gradient)
        return Jet(self.value + other.value, tuple(a + b for a, b in zip(self.gradient, other.gradient)))

    __radd__ = __add__

    def __neg__(self) -> Jet:
        return Jet(-self.value, tuple(-a for a in self.gradient))

    def __sub__(self, other) -> Jet:
        return self + (-self._lift(other))

    def __rsub__(self, other) -> Jet:
        return self._lift(other) - self

    def __mul__(self, other) -> Jet:
        if not isinstance(other, Jet):
            return Jet(self.value * other, tuple(a * other for a in self.gradient))
        return Jet(
            self.value * other.value,
            tuple(a * other.value + self.value * b for a, b in zip(self.gradient, other.gradient)),
        )

    __rmul__ = __mul__

    def __truediv__(self, other) -> Jet:
        if not isinstance(other, Jet):
            return Jet(self.value / other, tuple(a / other for a in self.gradient))
        inverse = 1 / other.value
        quotient = self.value * inverse
        return Jet(quotient, tuple((a - quotient * b) * inverse for a, b in zip(self.gradient, other.gradient)))

    def __rtruediv__(self, other) -> Jet:
        return self._lift(other) / self

    def __pow__(self, n: int) -> Jet:
        if not isinstance(n, int) or n < 0:
            raise TypeError("a jet takes non-negative integer powers only")
        out = self._lift(1)
        for _ in range(n):
            out = out * self
        return out


def real_part(x) -> arb:
    """The real ball of a real quantity held as acb (or arb)."""
    return x.real if isinstance(x, acb) else x


def expi(x):
    """e^{-j x} for a real x (arb or a real-valued Jet)."""
    if isinstance(x, Jet):
        v = real_part(x.value)
        e = acb(v.cos(), -v.sin())
        return Jet(e, tuple(acb(0, -1) * e * a for a in x.gradient))
    x = real_part(x)
    return acb(x.cos(), -x.sin())


def sinc(x):
    """sin(x)/x for a real x (arb or a real-valued Jet); the derivative (x cos x - sin x)/x^2 is
    enclosed near 0 by |sinc'(x)| <= |x|/3 (its alternating series' first term, for |x| <= 1)."""
    if not isinstance(x, Jet):
        return real_part(x).sinc()
    v = real_part(x.value)
    if v.contains(0) or abs(v).upper() < 1:
        reach = abs(v).upper()
        if reach <= 1:
            derivative = arb(0, reach / 3)
        else:
            derivative = arb(0, 0.5)  # |sinc'| <= 0.437 everywhere
    else:
        derivative = (v * v.cos() - v.sin()) / (v * v)
    return Jet(v.sinc(), tuple(a * derivative for a in x.gradient))


def hurwitz_zeta2(a):
    """ζ(2, a) for a real a (arb or a real-valued Jet); its derivative is -2 ζ(3, a)."""
    if not isinstance(a, Jet):
        return arb(2).zeta(real_part(a))
    v = real_part(a.value)
    slope = -2 * arb(3).zeta(v)
    return Jet(arb(2).zeta(v), tuple(g * slope for g in a.gradient))


def polynomial_on_circle(coefficients, angle):
    """Σ c_i e^{-j i x} (ascending powers of q^-1) for x = ωT in ``angle`` (a ball or a jet);
    a jet's derivative Σ -j i c_i e^{-j i x} summed in balls once, then times each gradient."""
    jet = isinstance(angle, Jet)
    x = angle.value.real if jet else angle
    out, slope = acb(0), acb(0)
    for i, c in enumerate(coefficients):
        if c:
            term = expi(x * i) * arb(float(c))
            out = out + term
            if jet:
                slope = slope + term * acb(0, -i)
    return Jet(out, tuple(slope * g for g in angle.gradient)) if jet else out
