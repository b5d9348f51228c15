"""Reference reductions: balanced truncation, and the Hankel-singular-value lower bound."""

from __future__ import annotations

import control
import numpy as np

from studio.plant.blocks import BlockModal
from studio.plant.transfer import TransferFunction


def balanced_truncation(system: BlockModal, order: int) -> TransferFunction:
    """Balanced truncation (python-control ``balred``, slycot AB09AD) of a stable block-modal system.

    The ROM is strictly proper (the feedthrough is carried separately by the caller).

    Examples
    --------
    >>> from studio.plant.realisation import block_realisation
    >>> g = TransferFunction.from_coefficients([1.0, 5.0], [1.0, 6.0, 11.0, 6.0])
    >>> balanced_truncation(block_realisation(g), 1).order
    1
    """
    A, B, C, _ = system.state_space()
    reduced = control.balred(control.ss(A, B, C, np.zeros((1, 1))), order, method="truncate")
    tf = control.ss2tf(reduced)
    return TransferFunction.from_coefficients(np.ravel(tf.num[0][0]), np.ravel(tf.den[0][0]))


def hankel_lower_bound(hsv: np.ndarray, order: int) -> float:
    """sigma_{r+1}: no order-r model gets below it in H-infinity, hence nor in L1.

    sigma_{r+1} <= ||G - G_r||_inf <= ||g - g_r||_1 (Glover; the L1 norm of the impulse
    response bounds the H-infinity norm).
    """
    return float(hsv[order]) if order < hsv.size else 0.0
