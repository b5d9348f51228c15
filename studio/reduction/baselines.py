"""Reference reductions: balanced truncation, and the Hankel-singular-value lower bound."""

from __future__ import annotations

import numpy as np

from studio.plant.blocks import BlockModal
from studio.plant.transfer import TransferFunction


def balanced_truncation(system: BlockModal, order: int) -> TransferFunction:
    """Balanced truncation (slycot AB09AD, square-root B&T, as python-control's ``balred``) of a
    stable block-modal system, converted to num/den by slycot TB04AD (as ``control.ss2tf``).

    The ROM is strictly proper (the feedthrough is carried separately by the caller).

    Examples
    --------
    >>> from studio.plant.realisation import block_realisation
    >>> g = TransferFunction.from_coefficients([1.0, 5.0], [1.0, 6.0, 11.0, 6.0])
    >>> balanced_truncation(block_realisation(g), 1).order
    1
    """
    from slycot import ab09ad, tb04ad  # not python-control: importing it costs a second of start-up

    A, B, C, _ = (np.asarray(x, dtype=float) for x in system.state_space())
    n = A.shape[0]
    nr, Ar, Br, Cr, _hsv = ab09ad("C", "B", "N", n, 1, 1, A, B, C, nr=order, tol=0.0)
    out = tb04ad(nr, 1, 1, Ar, Br, Cr, np.zeros((1, 1)), tol1=0.0)
    return TransferFunction.from_coefficients(out[6][0, 0, :], out[5][0, :])


def hankel_lower_bound(hsv: np.ndarray, order: int) -> float:
    """sigma_{r+1}: no order-r model gets below it in H-infinity, hence nor in L1.

    sigma_{r+1} <= ||G - G_r||_inf <= ||g - g_r||_1 (Glover; the L1 norm of the impulse
    response bounds the H-infinity norm).
    """
    return float(hsv[order]) if order < hsv.size else 0.0
