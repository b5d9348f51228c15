"""Time and frequency responses of the models in results.json, for the figures."""

from __future__ import annotations

import numpy as np

from studio.plant.realisation import block_realisation
from studio.plant.transfer import TransferFunction


def tf_of(model) -> TransferFunction:
    """studio's TransferFunction of a record with ``num`` and ``den`` (descending powers of s), or
    with ``zeros``, ``poles`` and ``gain`` where its coefficients are null (a high-order state space)."""
    if model.num is None:
        return TransferFunction.from_zpk(model.zeros, model.poles, model.gain)
    return TransferFunction.from_coefficients(model.num, model.den)


def impulse(tf: TransferFunction, t: np.ndarray) -> np.ndarray:
    return block_realisation(tf).impulse(t)


def step(tf: TransferFunction, t: np.ndarray) -> np.ndarray:
    bm = block_realisation(tf)
    return bm.integral(t) + bm.D


def bode(tf: TransferFunction, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    h = tf(1j * w)
    return 20 * np.log10(np.maximum(np.abs(h), 1e-300)), np.degrees(np.unwrap(np.angle(h)))
