"""The ``synthesis`` design type: an RST design from goals."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from studio.problem.poles import Tracking
from studio.problem.types import Finite, ModelNames, Positive, Strict
from studio.problem.uncertainty import MAX_SAMPLES


class SynthesisGoals(Strict):
    """Hard goals, each met on the design model and on every model of ``robust_over``."""

    modulus_margin: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 0.5
    delay_margin: Positive | None = None  # s; default one sampling period
    sup_max_db: Finite | None = None  # bound on |Sup| (dB)


class SynthesisSearch(Strict):
    """The outer search: dominant pair (natural frequency x damping), auxiliary pole, FIR length.

    ``natural_frequencies`` (rad/s) default to 14 values, geometric, from a hundredth to 0.4 of
    the Nyquist frequency; every auxiliary pole of P sits at one of ``auxiliary``; the FIR length
    of Q grows through ``fir_lengths`` until the goals hold (the last is the cap).
    """

    natural_frequencies: list[Positive] | None = Field(None, min_length=1, max_length=200)
    dampings: list[Positive] = Field([0.7, 1.0], min_length=1, max_length=20)
    auxiliary: list[Annotated[float, Field(gt=-1, lt=1, allow_inf_nan=False)]] = Field(
        [0.2, 0.5], min_length=1, max_length=20
    )
    fir_lengths: list[Annotated[int, Field(ge=1, le=60)]] = Field([4, 8, 16], min_length=1, max_length=10)
    grid_points: int = Field(300, ge=20, le=20000)
    refine: bool = True  # a second pass at intermediate natural frequencies around the best


class SynthesisDesign(Strict):
    """An RST design synthesised from goals: outer search over P, inner convex Youla problem."""

    type: Literal["synthesis"]
    model: str = "rom"
    integrator: bool = True
    open_at_nyquist: bool = False  # H_R = 1 + q^-1: no controller gain at Ts/2 (no chattering u)
    goals: SynthesisGoals = SynthesisGoals()
    objective: Literal["disturbance_rejection", "sup_peak", "modulus_margin", "bandwidth"] = "disturbance_rejection"
    robust_over: ModelNames | None = Field(None, max_length=20)  # default: the ROM (if any) and the HOM
    scenarios: int = Field(200, ge=1, le=5000)
    certify_rounds: int = Field(3, ge=0, le=10)  # with uncertainty.worst_case: re-searches with the critical plants
    validation_samples: int = Field(2000, ge=0, le=MAX_SAMPLES)
    confidence: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 1e-6  # beta of the scenario bound
    tracking: Tracking = Tracking()
    search: SynthesisSearch = SynthesisSearch()
