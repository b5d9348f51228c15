"""Time and frequency responses of the models in results.json, for the figures."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from studio.plant.discrete import DiscretePlant, discrete_from_polynomials
from studio.plant.realisation import block_realisation
from studio.plant.transfer import TransferFunction


@dataclass(frozen=True)
class SampledModel:
    """A model given in discrete time, answering as the figures ask a continuous one: its response
    at s = jω is G(e^{jωTs}), its poles ln(z)/Ts, its impulse and step responses the sequences held
    over each sampling period."""

    plant: DiscretePlant

    def __call__(self, s) -> np.ndarray:
        return self.plant(np.exp(np.asarray(s, complex) * self.plant.sampling_time))

    def poles(self) -> np.ndarray:
        z = np.concatenate([self.plant.poles, np.zeros(self.plant.delay)])
        z = z[np.abs(z) > 0]
        return np.log(z.astype(complex)) / self.plant.sampling_time

    def held(self, sequence_of, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, float)
        k = np.floor(t / self.plant.sampling_time + 1e-9).astype(int)
        seq = sequence_of(int(k.max()) + 1 if k.size else 1)
        return seq[np.clip(k, 0, None)]


def tf_of(model):
    """studio's TransferFunction of a record with ``num`` and ``den`` (descending powers of s), or
    with ``zeros``, ``poles`` and ``gain`` where its coefficients are null (a high-order state space);
    a :class:`SampledModel` for a record with a ``sampling_time`` (a discrete plant's models)."""
    ts = getattr(model, "sampling_time", None)
    if ts is not None and model.num is not None:
        # descending powers of z, num padded to den's length: the same lists in ascending q^-1
        num = np.asarray(model.num, float)
        num = np.pad(num, (len(model.den) - num.size, 0)) if num.size < len(model.den) else num
        return SampledModel(discrete_from_polynomials(num, model.den, 0, ts))
    if model.num is None:
        return TransferFunction.from_zpk(model.zeros, model.poles, model.gain)
    return TransferFunction.from_coefficients(model.num, model.den)


def impulse(tf, t: np.ndarray) -> np.ndarray:
    if isinstance(tf, SampledModel):  # the sequence h_k, held
        return tf.held(tf.plant.impulse, t)
    return block_realisation(tf).impulse(t)


def step(tf, t: np.ndarray) -> np.ndarray:
    if isinstance(tf, SampledModel):
        return tf.held(lambda n: np.cumsum(tf.plant.impulse(n)), t)
    bm = block_realisation(tf)
    return bm.integral(t) + bm.D


def bode(tf, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    h = tf(1j * w)
    return 20 * np.log10(np.maximum(np.abs(h), 1e-300)), np.degrees(np.unwrap(np.angle(h)))
