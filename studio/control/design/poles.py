"""Desired closed-loop polynomials from specifications."""

from __future__ import annotations

import numpy as np

from studio.control import polynomials as poly
from studio.problem.schema import ClosedLoopPoles


def continuous_pair_to_discrete(natural_frequency: float, damping: float, sampling_time: float) -> np.ndarray:
    """The two z-plane poles exp(s Ts) of s^2 + 2 zeta w s + w^2."""
    w, z = natural_frequency, damping
    root = np.sqrt(complex(z * z - 1))
    s = np.array([-z * w + w * root, -z * w - w * root])
    return np.exp(s * sampling_time)


def closed_loop_polynomial(spec: ClosedLoopPoles, A_model, sampling_time: float) -> tuple[np.ndarray, np.ndarray]:
    """P (ascending q^-1) and its z-plane roots.

    Examples
    --------
    >>> from studio.problem.schema import ClosedLoopPoles
    >>> P, _ = closed_loop_polynomial(ClosedLoopPoles(auxiliary=[0.5]), [1.0, -0.9], 0.1)
    >>> P.tolist()
    [1.0, -0.5]
    """
    roots: list[complex] = []
    for pair in spec.continuous:
        roots += list(continuous_pair_to_discrete(pair.natural_frequency, pair.damping, sampling_time))
    for p in spec.poles:
        if isinstance(p, list):
            z = complex(p[0], p[1])
            roots += [z, z.conjugate()] if z.imag else [z]
        else:
            roots.append(complex(p))
    roots += [complex(p) for p in spec.auxiliary]
    P = poly.from_roots(roots)
    if spec.plant_poles:
        P = poly.mul(A_model, P)
    return P, poly.roots_z(P)
