"""Enclosures of the loop on a family of discrete plants q^-d B(q^-1)/A(q^-1), uncertain coefficients.

A discrete plant needs no ZOH: at q^-1 = e^{-jωT} its response is a ratio of polynomials in its
coefficients. The loop's quantities are carried multiplied by A,

    N̂ = A S + q^-d B R = P,    Ŝ = A S,    R̂ = A R,

so that N̂/Ŝ = 1 + L and R̂/N̂ = Sup as for a continuous family, while no quantity holds 1/A: a
plant with a pole on the circle (an integrator) keeps every enclosure finite. N̂ is the
closed-loop characteristic polynomial P itself, so its winding number about 0 over the circle
is minus its roots outside (the loop is stable iff it is 0, whatever A's roots), and N̂ ≠ 0 on
the whole box × circle proves every loop of the box stable, provided that P's leading
coefficient (A[0] S[0], plus B[0] R[0] without delay) stays away from 0: no root leaves through
infinity (:func:`studio.robustness.stability.plants_stable`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from flint import acb, arb

from studio.robustness.jet import expi, polynomial_on_circle


@dataclass(frozen=True)
class DiscreteSampling:
    """The sampling of a discrete family: its own (no aliases, no continuous delay, no tail)."""

    sampling_time: float
    delay: float = 0.0
    terms: int = 0
    tail: float = 0.0
    integrator_tail: bool = False


def coefficients_on_circle(coefficients, angle):
    """Σ c_i e^{-j i x} (ascending powers of q^-1) for x = ωT in ``angle``, where the coefficients
    may be balls or jets (uncertain) and ``angle`` a ball or a jet."""
    out = acb(0)
    for i, c in enumerate(coefficients):
        if isinstance(c, (int, float)) and c == 0:
            continue
        out = out + (expi(angle * i) * c if i else c)
    return out


def discrete_loop_parts(sampling: DiscreteSampling, factors, R, S, delay: int, omega):
    """(N̂, Ŝ, R̂, 0): the loop's quantities times A over the cell (jets where the inputs are)."""
    ((B, A),) = factors
    angle = omega * arb(sampling.sampling_time)
    a = coefficients_on_circle(A, angle)
    b = coefficients_on_circle(B, angle)
    s_value = polynomial_on_circle(S, angle)
    r_value = polynomial_on_circle(R, angle)
    shift = expi(angle * delay) if delay else acb(1)
    a_s, a_r = a * s_value, a * r_value
    return a_s + shift * b * r_value, a_s, a_r, acb(0)


def discrete_loop_at_point(sampling: DiscreteSampling, factors, R, S, delay: int, omega: float) -> tuple:
    """(N̂, Ŝ, R̂) of one plant (float coefficients) at one frequency, in floating point."""
    ((B, A),) = factors
    q = np.exp(-1j * omega * sampling.sampling_time)
    value = lambda c: complex(np.polyval(np.asarray(c, float)[::-1], q))  # noqa: E731
    a, s_value, r_value = value(A), value(S), value(R)
    return a * s_value + q**delay * value(B) * r_value, a * s_value, a * r_value


def discrete_polynomials(factors) -> tuple[np.ndarray, np.ndarray]:
    """A (monic) and B in ascending powers of q^-1 (the plant's delay in B) from float factors."""
    ((B, A),) = factors
    A, B = np.asarray(A, float), np.asarray(B, float)
    return A / A[0], B / A[0]
