"""Records of the high-order model (results.json ``hom`` and ``physical``)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from studio.model.codec import OPTIONAL, Complex, Real


def transfer_function(num, den, dt=None):
    """A python-control TransferFunction (continuous unless ``dt`` is given)."""
    import control

    num, den = np.asarray(num, float), np.asarray(den, float)
    return control.tf(num, den) if dt is None else control.tf(num, den, dt)


@dataclass(frozen=True)
class Polynomials:
    """A continuous transfer function by its coefficients (descending powers of s)."""

    num: Real
    den: Real

    @property
    def tf(self):
        """As a continuous control.TransferFunction."""
        return transfer_function(self.num, self.den)


@dataclass(frozen=True)
class Mode:
    """One pole with its natural frequency (rad/s) and damping."""

    pole: complex
    natural_frequency: float
    damping: float


@dataclass(frozen=True)
class Minimality:
    """The minimality verdict and the numbers behind it."""

    minimal: bool
    verdict: str
    pole_zero_distance: Real
    hsv_ratio: float | None
    gramian_condition: float | None
    naive_ctrb_rank: int | None
    naive_ctrb_condition: float | None


@dataclass(frozen=True)
class Hom:
    """The high-order model and its analysis (results.json ``hom``).

    ``num``/``den`` are null where they are not accurate (a state-space plant of high order:
    its polynomial coefficients would overflow or lose the roots); ``poles``, ``zeros`` and
    ``gain`` (G = gain prod(s - z) / prod(s - p)) are always given.
    """

    num: Real | None
    den: Real | None
    order: int
    poles: Complex
    zeros: Complex
    dc_gain: float | None
    stable: bool
    modes: tuple[Mode, ...]
    hankel_singular_values: Real | None
    realisation: str
    realisation_condition: float | None
    delay: float
    unstable_order: int
    minimality: Minimality
    gain: float | None = field(default=None, metadata=OPTIONAL)
    form: str | None = field(default=None, metadata=OPTIONAL)  # how the plant was given
    sampling_time: float | None = field(default=None, metadata=OPTIONAL)  # a discrete plant's, s
    delay_samples: int | None = field(default=None, metadata=OPTIONAL)  # a discrete plant's whole-sample delay

    @property
    def tf(self):
        """The HOM as a control.TransferFunction (from its roots where the coefficients are null),
        discrete with its ``sampling_time`` for a discrete plant."""
        if self.num is None or self.den is None:
            import control

            if self.sampling_time is None:
                return control.zpk(self.zeros, self.poles, self.gain)
            poles = np.concatenate([np.asarray(self.poles, complex), np.zeros(self.delay_samples or 0)])
            return control.zpk(self.zeros, poles, self.gain, self.sampling_time)
        return transfer_function(self.num, self.den, self.sampling_time)
