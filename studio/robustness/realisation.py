"""A state-space plant as one rational factor whose coefficients are balls enclosing its exact
transfer function, for the worst case's enclosures.

For a SISO realisation (A, B, C, D), the matrix determinant lemma gives

    det(sI - A + BC) = det(sI - A) (1 + C (sI - A)^-1 B),

so G(s) = C (sI - A)^-1 B + D = [det(sI - (A - BC)) - det(sI - A)] / det(sI - A) + D. Both
characteristic polynomials are enclosed by python-flint's ``arb_mat.charpoly`` from the float
matrices taken as exact, at :data:`PRECISION` bits: each coefficient ball holds the exact
coefficient of the given realisation. A numerator coefficient that is exactly zero (a structural
zero of the realisation, such as CB = 0) stays exactly zero and is dropped; one that is only
enclosed near zero is kept, so the relative degree the enclosures assume is never too high.
"""

from __future__ import annotations

import numpy as np
from flint import arb, arb_mat, ctx

PRECISION = 212  # bits: the products of doubles are exact and the sums lose little
MAX_ORDER = 40  # above, the coefficients' balls grow too wide for useful enclosures


def enclosed_transfer_function(A, B, C, D: float = 0.0) -> tuple[list[arb], list[arb]]:
    """Balls around the descending coefficients (num, den) of C (sI - A)^-1 B + D, den monic.

    Examples
    --------
    >>> num, den = enclosed_transfer_function(np.array([[-1.0, 0.0], [1.0, -2.0]]), np.array([[1.0], [0.0]]),
    ...     np.array([[0.0, 3.0]]))
    >>> [float(c.mid()) for c in num], [float(c.mid()) for c in den]
    ([3.0], [1.0, 3.0, 2.0])
    """
    A, B, C = (np.asarray(m, float) for m in (A, B, C))
    with ctx.workprec(PRECISION):
        a = arb_mat(A.tolist())
        bc = arb_mat(B.tolist()) * arb_mat(C.tolist())
        den = a.charpoly().coeffs()[::-1]
        shifted = (a - bc).charpoly().coeffs()[::-1]
        num = [p - q + arb(D) * q for p, q in zip(shifted, den)]
    while len(num) > 1 and num[0].is_exact() and num[0] == 0:
        num = num[1:]
    return num, den


def midpoints(coefficients: list[arb]) -> list[float]:
    """The balls' centres as floats (a plant within the balls' radii of the exact one)."""
    return [float(c.mid()) for c in coefficients]
