"""What a synthesis search works on: the design problem as plain arrays (shipped to workers)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from studio.control import polynomials as poly
from studio.plant.sampled import SampledStateSpace


@dataclass(frozen=True)
class SynthesisData:
    """Everything the search needs, as plain arrays (shipped to sweep workers as is)."""

    A: np.ndarray
    B: np.ndarray
    delay: int
    sampling_time: float
    H_S: np.ndarray
    H_R: np.ndarray
    w: np.ndarray  # the design grid, rad/s, 0 < w <= Nyquist
    modulus_margin: float
    delay_margin: float  # s
    sup_max: float | None  # linear
    objective: str
    labels: tuple[str, ...]  # the mismatch models, in the rows of ``delta``
    delta: np.ndarray  # (models, points) complex: G_M/G - 1 on w
    hom_polynomials: tuple[np.ndarray, np.ndarray] | None  # (A, B) of the sampled HOM, for the objective
    hom_response: np.ndarray | None  # G_HOM(e^{jw Ts}) q^-d on w (where its coefficients are not kept)
    hom_system: SampledStateSpace | None = None  # the HOM when it has no coefficient list
    fir_lengths: tuple[int, ...] = (4, 8, 16)
    horizon: int = 400  # samples of the disturbance step response

    @property
    def degree_of_P(self) -> int:
        """The largest degree of P the minimal Bezout solution reaches."""
        A1 = poly.trim(poly.mul(self.A, self.H_S))
        B1 = poly.trim(poly.shift(poly.mul(self.B, self.H_R), self.delay))
        return A1.size + B1.size - 3

    def design_response(self) -> np.ndarray:
        fr = lambda p: poly.frequency_response(p, self.w, self.sampling_time)  # noqa: E731
        return fr(poly.shift(self.B, self.delay)) / fr(self.A)

    def envelopes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """max over models of |Delta| and of |1 + Delta| g + |Delta|, and which model sets each."""
        if not self.labels:
            zero = np.zeros(self.w.size)
            return zero, zero, np.zeros(self.w.size, int), np.zeros(self.w.size, int)
        mag = np.abs(self.delta)
        delay_term = np.abs(1 + self.delta) * self.delay_gap() + mag
        return mag.max(axis=0), delay_term.max(axis=0), mag.argmax(axis=0), delay_term.argmax(axis=0)

    def delay_gap(self) -> np.ndarray:
        """max over delays up to tau of |e^{-jw theta} - 1| = 2 sin(min(w tau, pi)/2)."""
        return 2 * np.sin(np.minimum(self.w * self.delay_margin, np.pi) / 2)
