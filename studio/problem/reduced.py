"""The ``reduced`` design: another design's R, S brought to a lower degree."""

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
    """The least modulus margin on every model of ``robust_over``."""
    delay_margin: Positive | None = None
    """The least delay margin on every model of ``robust_over``, s. Default: one sampling period."""
    # s: the unit output-disturbance step settled (±2 % of it, to its final value) on every model;
    # default: 10 % above the full design's on each model
    rejection_time: Positive | None = None
    """The latest time, s, by which a unit output-disturbance step has settled (within 2 % of it, about its final
    value) on every model of ``robust_over``. Default: 1.1 times the full design's on each model."""
    # s: the reference step settled (±2 % of it, to its final value) on every model; default: 10 % above the full design's
    tracking: Positive | None = None
    """The latest settling time, s, of the unit reference step on every model of ``robust_over``. Default: 1.1
    times the full design's on each model."""
    # relative: the integral gain R(1)/(S/(1 - q^-1))(1) within this of the full design's (an integrator in S)
    integral_gain: Annotated[float, Field(gt=0, le=1, allow_inf_nan=False)] = 0.1
    """Relative tolerance of the integral gain R(1) / (S/(1 - q^-1))(1) against the full design's, where S holds
    an integrator."""


class ReducedDesign(Strict):
    """R and S of the design ``from`` reduced to degree ``order`` (their fixed parts kept exactly)
    by the GA then IPOPT, on the distance between the full and the reduced closed loops."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, populate_by_name=True, defer_build=True)

    type: Literal["reduced"]
    """``reduced``: another design's R and S brought to a lower degree."""
    from_design: str = Field(alias="from")
    """The design reduced (key ``from``): a design of the file that is not itself ``reduced``."""
    order: int | Literal["auto"] = "auto"
    """deg R = deg S, fixed parts included; ``auto``: the least order that meets ``keep`` (and
    ``criterion_budget``)."""
    # output matching by default: Syp is the disturbance response an RST design is made for; input
    # matching keeps Sup (the control effort, robustness to additive uncertainty) instead
    criterion: Literal["input_matching", "output_matching"] = "output_matching"
    """The closed-loop function matched: ``output_matching`` compares Syp, ``input_matching`` compares Sup."""
    norm: Literal["h2", "hinf"] = "h2"
    """The norm of the difference: an H2 over log frequency (``h2``) or the peak (``hinf``), relative to the full
    loop's."""
    model: str | None = None
    """The model the criterion and T are computed on. Default: the ``from`` design's model."""
    keep: KeepSpec = KeepSpec()
    """What the reduced controller must keep on every model of ``robust_over``."""
    criterion_budget: Positive | None = None
    """With ``order: auto``: the relative criterion an order must also be within."""
    robust_over: ModelNames | None = None
    """The models ``keep`` must hold on: ``rom``, ``hom``, published names, ``uncertainty``. Default: the ROM (if
    any) and the HOM."""
    scenarios: int = Field(20, ge=1, le=1000)
    """With ``uncertainty`` in ``robust_over``: how many of the uncertainty section's plants are checked."""
    ga: GASettings = CONTROLLER_GA
    """The genetic algorithm of the search at each order; its ``seed`` makes the run reproducible."""
    refine: bool = True
    """Run IPOPT after the GA."""
    grid_points: int = Field(300, ge=20, le=5000)
    """The criterion's frequency grid (densified at the full loop's modes)."""

    @field_validator("order")
    @classmethod
    def _positive_order(cls, order: int | str) -> int | str:
        if isinstance(order, int) and not 1 <= order <= 60:
            raise ValueError(f"order must be between 1 and 60 or 'auto', got {order}")
        return order
