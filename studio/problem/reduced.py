"""The ``reduced`` design: another design's R, S brought to a lower degree (issue 26)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field, field_validator

from studio.problem.reduction import GASettings
from studio.problem.types import ModelNames, Positive, Strict

# a small GA by default: a controller has a handful of free coefficients, and IPOPT finishes
CONTROLLER_GA = GASettings(population=60, generations=60, elite=3, stall_generations=15, function_tolerance=1e-6)


class KeepSpec(Strict):
    """Hard constraints on every model of ``robust_over``: the reduced loop is stable with these
    margins, its disturbance rejection and its integral action."""

    modulus_margin: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 0.5
    delay_margin: Positive | None = None  # s; default one sampling period
    # s: the unit output-disturbance step settled (±2 % of it, to its final value) on every model;
    # default: 10 % above the full design's on each model
    rejection_time: Positive | None = None
    # s: the reference step settled (±2 % of it, to its final value) on every model; default: 10 % above the full design's
    tracking: Positive | None = None
    # relative: the integral gain R(1)/(S/(1 - q^-1))(1) within this of the full design's (an integrator in S)
    integral_gain: Annotated[float, Field(gt=0, le=1, allow_inf_nan=False)] = 0.1


class ReducedDesign(Strict):
    """R and S of the design ``from`` reduced to degree ``order`` (their fixed parts kept exactly)
    by the GA then IPOPT, on the distance between the full and the reduced closed loops."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, populate_by_name=True, defer_build=True)

    type: Literal["reduced"]
    from_design: str = Field(alias="from")
    order: int | Literal["auto"] = "auto"
    # output matching by default: Syp is the disturbance response an RST design is made for; input
    # matching keeps Sup (the control effort, robustness to additive uncertainty) instead
    criterion: Literal["input_matching", "output_matching"] = "output_matching"
    norm: Literal["h2", "hinf"] = "h2"
    model: str | None = None  # the model the criterion is measured on; default the ``from`` design's model
    keep: KeepSpec = KeepSpec()
    criterion_budget: Positive | None = None  # with order auto: the least order within it (relative criterion)
    robust_over: ModelNames | None = Field(None, min_length=1, max_length=20)  # default: the ROM (if any) and the HOM
    scenarios: int = Field(20, ge=1, le=1000)  # of the problem's, where robust_over names uncertainty
    ga: GASettings = CONTROLLER_GA
    refine: bool = True  # IPOPT after the GA
    grid_points: int = Field(300, ge=20, le=5000)

    @field_validator("order")
    @classmethod
    def _positive_order(cls, order: int | str) -> int | str:
        if isinstance(order, int) and not 1 <= order <= 60:
            raise ValueError(f"order must be between 1 and 60 or 'auto', got {order}")
        return order
