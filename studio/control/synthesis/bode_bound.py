"""What no controller can reach: the discrete Bode sensitivity integral's bound on the modulus margin.

For a strictly proper loop L = q^-d B R / (A S) (d >= 1 or B(0) = 0) whose closed loop is
stable, the discrete Bode sensitivity integral reads

    (1/pi) int_0^pi ln |Syp(e^jw)| dw = sum ln |p_i|

over the unstable poles p_i of L, which hold every unstable pole of A (a stabilising
controller cannot cancel one). A modulus margin dM means |Syp| <= 1/dM at every frequency, so
no stabilising controller of any structure reaches dM > prod 1/|p_i| over A's unstable roots.
The roots are enclosed by python-flint's certified root finder, so the bound is rigorous.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BodeBound:
    """The modulus margin no stabilising controller exceeds on one model."""

    model: str
    unstable_poles: tuple[complex, ...]  # A's roots certainly outside the unit circle (their centres)
    integral: float  # a lower bound on sum ln |p_i| = (1/pi) int ln |Syp|
    modulus_margin: float  # an upper bound on the modulus margin: exp(-integral), rounded up


def modulus_margin_bound(model: str, A, B, delay: int) -> BodeBound | None:
    """The bound on ``model`` (A, B ascending q^-1), or None where the loop need not be strictly
    proper or A's roots cannot be enclosed (a repeated root)."""
    from flint import acb, acb_poly, arb, ctx, fmpq

    A, B = np.asarray(A, float), np.asarray(B, float)
    if delay == 0 and B.size and B[0] != 0:
        return None
    exact = lambda x: acb(arb(fmpq(*float(x).as_integer_ratio())))  # noqa: E731 - a float's exact value
    old = ctx.prec
    ctx.prec = 106
    try:
        try:
            roots = acb_poly([exact(a) for a in A[::-1]]).roots()  # z^n A(z^-1): A read in descending z
        except ValueError:
            return None
        total, unstable = arb(0), []
        for r in roots:
            low = abs(r).lower()
            if low > 1:
                total += low.log()
                imag = 0.0 if abs(float(r.imag.mid())) <= float(r.imag.rad()) else float(r.imag.mid())
                unstable.append(complex(float(r.real.mid()), imag))
        integral = float(total.lower())
        bound = math.nextafter(float((-total).exp().upper()), math.inf)
    finally:
        ctx.prec = old
    return BodeBound(model, tuple(unstable), integral, bound)


def tightest(models: dict[str, tuple], delay: int) -> BodeBound | None:
    """The smallest bound over ``models`` (name -> (A, B)), or None where none has one below 1."""
    bounds = [b for name, (A, B) in models.items() if (b := modulus_margin_bound(name, A, B, delay)) is not None]
    bounds = [b for b in bounds if b.unstable_poles]
    return min(bounds, key=lambda b: b.modulus_margin) if bounds else None


def infeasible_message(where: str, goal: float, bound: BodeBound) -> str:
    """The one line saying the modulus margin goal is infeasible, and why."""
    poles = ", ".join(
        f"{p.real:.4g}{p.imag:+.3g}j" if abs(p.imag) > 0 else f"{p.real:.4g}" for p in bound.unstable_poles
    )
    return (
        f"{where}.goals.modulus_margin: infeasible (got {goal:g}): on {bound.model} no stabilising controller of any "
        f"structure has a modulus margin above {bound.modulus_margin:.4g}, by the discrete Bode sensitivity integral "
        f"((1/pi) int ln|Syp| dw = sum ln|p| >= {bound.integral:.4g} over the unstable poles z = {poles}, enclosed "
        f"by certified root finding)"
    )
