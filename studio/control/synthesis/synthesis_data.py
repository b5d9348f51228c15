"""What a synthesis search works on: the design problem as plain arrays (shipped to workers)."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from studio.control import polynomials as poly
from studio.control.synthesis.templates import Template
from studio.control.synthesis.time_goals import TimeGoals
from studio.plant.sampled import SampledStateSpace


def plant_response(plant, w: np.ndarray, sampling_time: float, delay: int) -> np.ndarray:
    """G q^-d on ``w`` of a plant given as (A, B) ascending q^-1 or as a SampledStateSpace."""
    if isinstance(plant, tuple):
        A, B = plant
        fr = lambda p: poly.frequency_response(p, w, sampling_time)  # noqa: E731
        return fr(poly.shift(B, delay)) / fr(A)
    return plant.frequency_response(w) * np.exp(-1j * w * sampling_time * delay)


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
    templates: tuple[Template, ...]  # |Syp|, |Sup|, |Typ| bounds on bands (sup_max_db: the full-band Sup one)
    objective: str
    labels: tuple[str, ...]  # the mismatch models, in the rows of ``delta``
    delta: np.ndarray  # (models, points) complex: G_M/G - 1 on w
    hom_polynomials: tuple[np.ndarray, np.ndarray] | None  # (A, B) of the sampled HOM, for the objective
    hom_response: np.ndarray | None  # G_HOM(e^{jw Ts}) q^-d on w (where its coefficients are not kept)
    hom_system: SampledStateSpace | None = None  # the HOM when it has no coefficient list
    fir_lengths: tuple[int, ...] = (4, 8, 16)
    horizon: int = 400  # samples of the disturbance step response
    conditions: str = "exact"  # named models' goals: each model's own loop ("exact") or the small-gain envelope
    plants: tuple = ()  # each mismatch model's (A, B) or SampledStateSpace, in the rows of ``delta``
    scenario_rows: tuple[bool, ...] = ()  # which rows are scenario plants (the envelope's, with exact conditions)
    time_goals: TimeGoals | None = None  # the time-domain goals, checked on each candidate's loops

    @property
    def degree_of_P(self) -> int:
        """The largest degree of P the minimal Bezout solution reaches."""
        A1 = poly.trim(poly.mul(self.A, self.H_S))
        B1 = poly.trim(poly.shift(poly.mul(self.B, self.H_R), self.delay))
        return A1.size + B1.size - 3

    def design_response(self) -> np.ndarray:
        """G q^-d of the design model on the grid."""
        return plant_response((self.A, self.B), self.w, self.sampling_time, self.delay)

    def model_responses(self) -> np.ndarray:
        """G_M q^-d on the grid of every mismatch model (rows)."""
        return self.design_response()[None, :] * (1 + self.delta)

    def restricted(self, rows) -> SynthesisData:
        """The same problem with only these mismatch models."""
        rows = [int(r) for r in rows]
        return replace(
            self,
            labels=tuple(self.labels[r] for r in rows),
            delta=self.delta[rows],
            plants=tuple(self.plants[r] for r in rows) if self.plants else (),
            scenario_rows=tuple(self.scenario_rows[r] for r in rows) if self.scenario_rows else (),
        )

    def exact_rows(self) -> np.ndarray:
        """Indices of the models whose goals enter by their own loop (the others: by the envelope)."""
        if self.conditions != "exact":
            return np.empty(0, int)
        return np.array(
            [m for m in range(len(self.labels)) if not self.scenario_rows or not self.scenario_rows[m]], int
        )

    def envelope_rows(self) -> np.ndarray:
        """Indices of the models whose goals enter by the small-gain envelope."""
        return np.setdiff1d(np.arange(len(self.labels)), self.exact_rows())

    def envelopes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """max over the envelope's models of |Delta| and of |1 + Delta| g + |Delta|, and which model sets each."""
        rows = self.envelope_rows()
        if not rows.size:
            zero = np.zeros(self.w.size)
            return zero, zero, np.zeros(self.w.size, int), np.zeros(self.w.size, int)
        mag = np.abs(self.delta[rows])
        delay_term = np.abs(1 + self.delta[rows]) * self.delay_gap() + mag
        return mag.max(axis=0), delay_term.max(axis=0), rows[mag.argmax(axis=0)], rows[delay_term.argmax(axis=0)]

    def typ_envelope(self, bound: float) -> tuple[np.ndarray, np.ndarray]:
        """max over the envelope's models of |1 + Delta|/bound + |Delta| (|Typ_M| <= bound holds where |Typ|
        times it is at most 1) and which model sets it."""
        rows = self.envelope_rows()
        if not rows.size:
            return np.zeros(self.w.size), np.zeros(self.w.size, int)
        term = np.abs(1 + self.delta[rows]) / bound + np.abs(self.delta[rows])
        return term.max(axis=0), rows[term.argmax(axis=0)]

    def delay_gap(self) -> np.ndarray:
        """max over delays up to tau of |e^{-jw theta} - 1| = 2 sin(min(w tau, pi)/2)."""
        return 2 * np.sin(np.minimum(self.w * self.delay_margin, np.pi) / 2)
