"""The ``synthesis`` design type: an RST design from goals."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field, model_validator

from studio.problem.poles import Tracking
from studio.problem.types import Finite, ModelNames, NonNegative, Positive, Strict
from studio.problem.uncertainty import MAX_SAMPLES


class BandTemplate(Strict):
    """An upper bound on one closed-loop function's gain over a band of frequencies."""

    model_config = ConfigDict(
        extra="forbid", strict=True, frozen=True, populate_by_name=True, defer_build=True, use_attribute_docstrings=True
    )

    function: Literal["Syp", "Sup", "Typ"]
    """The function bounded: ``Syp`` (output sensitivity), ``Sup`` (input sensitivity: control effort, noise) or
    ``Typ`` (complementary sensitivity)."""
    max_db: Finite
    """Its bound over the band, dB."""
    low: NonNegative = Field(0.0, alias="from")
    """The band's lower edge (key ``from``), rad/s."""
    high: Positive | None = Field(None, alias="to")
    """The band's upper edge (key ``to``), rad/s; null: the Nyquist frequency."""

    @model_validator(mode="after")
    def _band_not_empty(self) -> BandTemplate:
        if self.high is not None and self.high <= self.low:
            raise ValueError(f"the band is empty: to ({self.high:g}) must be above from ({self.low:g})")
        return self


class SynthesisGoals(Strict):
    """Hard goals, each met on the design model and on every model of ``robust_over``."""

    modulus_margin: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 0.5
    """Hard goal: the least modulus margin, on the design model and every model of ``robust_over``."""
    delay_margin: Positive | None = None
    """Hard goal: the least delay margin, s. Default: one sampling period."""
    sup_max_db: Finite | None = None
    """Hard bound on the peak of |Sup| (actuator effort, noise), dB, over every frequency: the full-band ``Sup``
    template; null: none."""
    templates: list[BandTemplate] = Field([], max_length=20)
    """Hard bounds on |Syp|, |Sup| or |Typ| over bands of frequencies."""
    settling_time: Positive | None = None
    """The latest settling time of the reference step, s: its last exit from ±``settling_band`` of the step about
    its final value, at the sampling instants."""
    settling_band: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 0.1
    """The band of ``settling_time``, a fraction of the step."""
    overshoot: NonNegative | None = None
    """The largest overshoot of the reference step about its final value, a fraction (0.1: 10 %)."""
    rejection_time: Positive | None = None
    """The latest time, s, after which a unit step disturbance's effect on the output stays within 10 % of its
    peak about its final value; the step enters as ``simulation.disturbance.through`` says."""


class SynthesisSearch(Strict):
    """The outer search: dominant pair (natural frequency x damping), auxiliary pole, FIR length.

    ``natural_frequencies`` (rad/s) default to 14 values, geometric, from a hundredth to 0.4 of
    the Nyquist frequency; every auxiliary pole of P sits at one of ``auxiliary``; the FIR length
    of Q grows through ``fir_lengths`` until the goals hold (the last is the cap).
    """

    natural_frequencies: list[Positive] | None = Field(None, min_length=1, max_length=200)
    """The dominant pair's natural frequencies, rad/s. Default: 14 values, geometric, from a hundredth to 0.4 of
    the Nyquist frequency."""
    dampings: list[Positive] = Field([0.7, 1.0], min_length=1, max_length=20)
    """The dominant pair's dampings (1 or more: two real poles)."""
    auxiliary: list[Annotated[float, Field(gt=-1, lt=1, allow_inf_nan=False)]] = Field(
        [0.2, 0.5], min_length=1, max_length=20
    )
    """The value of every auxiliary pole of P, inside the unit circle."""
    fir_lengths: list[Annotated[int, Field(ge=1, le=60)]] = Field([4, 8, 16], min_length=1, max_length=10)
    """Q's length grows through these until the goals hold; the last is the cap."""
    grid_points: int = Field(300, ge=20, le=20000)
    """The design grid, densified at every resonance of the models."""
    refine: bool = True
    """A second pass at natural frequencies between the best and its neighbours."""
    conditions: Literal["exact", "envelope"] = "exact"
    """How the goals enter on each model of ``robust_over``: ``exact``, each model's own closed loop (a
    convex-concave procedure); ``envelope``, the small-gain condition on the largest mismatch |G_M/G - 1| (one
    convex problem, conservative where resonances move)."""


class SynthesisDesign(Strict):
    """An RST design synthesised from goals: outer search over P, inner convex Youla problem."""

    type: Literal["synthesis"]
    """``synthesis``: an RST design synthesised from goals."""
    model: str = "rom"
    """The design model: ``rom``, ``hom`` or a ``reduction.published`` name."""
    integrator: bool = True
    """H_S = 1 - q^-1 (no steady-state error)."""
    open_at_nyquist: bool = False
    """H_R = 1 + q^-1: no controller gain at half the sampling frequency (no chattering u)."""
    goals: SynthesisGoals = SynthesisGoals()
    """Hard goals, met on the design model and every model of ``robust_over``."""
    objective: Literal["disturbance_rejection", "sup_peak", "modulus_margin", "bandwidth"] = "disturbance_rejection"
    """What the search optimises once the goals hold: the output disturbance's settling time, the peak of |Sup|,
    the worst modulus margin, or the bandwidth of |Syp|."""
    robust_over: ModelNames | None = None
    """The models every goal must hold on: ``rom``, ``hom``, published names, ``uncertainty``. Default: the ROM
    (if any) and the HOM."""
    scenarios: int = Field(200, ge=1, le=5000)
    """Plants drawn from the ``uncertainty`` section and imposed as constraints."""
    certify_rounds: int = Field(3, ge=0, le=10)
    """With ``uncertainty.worst_case``: re-searches with the plants where a certified bound misses a goal."""
    validation_samples: int = Field(2000, ge=0, le=MAX_SAMPLES)
    """Held-out plants checked after the design: P(stable), P(all goals) with 95 % Wilson intervals."""
    confidence: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 1e-6
    """beta of the Campi-Garatti scenario bound."""
    tracking: Tracking = Tracking()
    """The reference model."""
    search: SynthesisSearch = SynthesisSearch()
    """The outer search over the closed-loop polynomial P and Q's length."""
