"""Every plant of a box stable: Kharitonov's theorem on interval polynomials, Routh in balls.

A factor's denominator over a box of parameters is enclosed coefficient by coefficient (balls);
the interval polynomial so obtained contains every denominator of the box, and it is Hurwitz for
all its members iff its four Kharitonov polynomials are (Kharitonov, 1978), each decided by the
Routh array computed in ball arithmetic: a sign is taken only where the ball excludes 0.
Where the enclosure is too loose (or a test undecided), the box is split; a box left undecided
is reported as such, never as stable.
"""

from __future__ import annotations

from flint import arb

# per coefficient, ascending powers: which end (False: lower, True: upper) each Kharitonov polynomial takes
_PATTERNS = ((0, 0, 1, 1), (1, 1, 0, 0), (0, 1, 1, 0), (1, 0, 0, 1))


def kharitonov_polynomials(den: list[arb]) -> list[list[arb]]:
    """The four Kharitonov polynomials (descending coefficients, exact ends) of the interval
    polynomial whose descending coefficients are the balls ``den``, normalised to a positive
    leading coefficient; empty if the leading ball contains 0."""
    lead = den[0]
    if not (lead > 0 or lead < 0):
        return []
    coefficients = [c if lead > 0 else -c for c in den]
    ascending = coefficients[::-1]
    out = []
    for pattern in _PATTERNS:
        ends = [arb(c.upper()) if pattern[i % 4] else arb(c.lower()) for i, c in enumerate(ascending)]
        out.append(ends[::-1])
    return out


def routh_hurwitz(den: list[arb]) -> bool | None:
    """True if the polynomial (descending ball coefficients, leading > 0) is certainly Hurwitz,
    False if certainly not, None if the balls cannot decide."""
    n = len(den) - 1
    if n == 0:
        return True
    rows = [den[0::2], den[1::2]]
    while len(rows[1]) < len(rows[0]):
        rows[1] = [*rows[1], arb(0)]
    first = [rows[0][0], rows[1][0]]
    for _ in range(n - 1):
        upper, lower = rows[-2], rows[-1]
        pivot = lower[0]
        if not (pivot > 0 or pivot < 0):
            return None
        new = [(pivot * upper[i + 1] - upper[0] * lower[i + 1]) / pivot for i in range(len(upper) - 1)]
        new = new + [arb(0)] * (len(lower) - len(new))
        rows.append(new)
        first.append(new[0])
    for c in first:
        if c > 0:
            continue
        if c < 0:
            return False
        return None
    return True


def interval_hurwitz(den: list[arb]) -> bool | None:
    """True if every polynomial with coefficients in the balls ``den`` is Hurwitz (degree fixed),
    False if one of Kharitonov's four is certainly not, None if undecided."""
    polynomials = kharitonov_polynomials(den)
    if not polynomials:
        return None
    verdicts = [routh_hurwitz(p) for p in polynomials]
    if all(v is True for v in verdicts):
        return True
    if any(v is False for v in verdicts):
        return False
    return None
