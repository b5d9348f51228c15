"""The problem file's ``reduction`` section: the GA's and IPOPT's settings, published models,
and the order (or the error budget that chooses it)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from studio.problem.types import Coefficient, Finite, Fraction, NonNegative, Positive, Seed, Strict


class GASettings(Strict):
    """MATLAB ``ga`` options; the defaults are the paper's Table 1."""

    population: int = Field(150, ge=4, le=10_000)  # memory: population x modes x 1200 samples of complex
    generations: int = Field(1500, ge=1, le=1_000_000)
    elite: int = Field(10, ge=0)
    crossover_fraction: Fraction = 0.8
    mutation_rate: Fraction = 0.02
    mutation_scale: Positive = 1.0
    mutation_shrink: Fraction = 1.0
    selection: Literal["roulette", "stochastic_uniform", "tournament"] = "roulette"
    tournament_size: int = Field(4, ge=2, le=10_000)
    crossover: Literal["scattered"] = "scattered"
    mutation: Literal["gaussian"] = "gaussian"
    stall_generations: int = Field(1500, ge=1, le=1_000_000)
    function_tolerance: NonNegative = 1e-6
    seed: Seed = 0

    @model_validator(mode="after")
    def _elite_fits(self) -> GASettings:
        if self.elite >= self.population:
            raise ValueError(f"elite ({self.elite}) must be smaller than population ({self.population})")
        return self


class RefineSettings(Strict):
    enabled: bool = True
    max_iterations: int = Field(500, ge=1, le=100_000)
    tolerance: Positive = 1e-10


class PublishedModel(Strict):
    """A reduced model printed in the literature, evaluated like any other."""

    num: list[Coefficient] = Field(min_length=1, max_length=101)
    den: list[Coefficient] = Field(min_length=1, max_length=101)
    error: Finite | None = None
    criterion: Literal["l1", "ise", "h2", "hinf"] | None = None
    source: str = ""
    label: str | None = Field(None, max_length=200)  # its name in the report's legends and tables (default: its key)


AUTO_ORDERS = 12  # order: auto without orders tries at most this many orders above the unstable part's


class RelativeTolerance(Strict):
    """An error budget relative to the HOM's own norm in the criterion."""

    relative: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)]


Order = Annotated[int, Field(ge=1, le=99)]


class ReductionSpec(Strict):
    """``order``: the ROM's order, or ``auto``: the smallest order (of ``orders``, default every
    order above the unstable part's) whose error meets ``tolerance``; ``orders`` alone reduces at
    each listed order too, for the error-against-order table, and keeps ``order``."""

    order: Order | Literal["auto"]
    tolerance: Positive | RelativeTolerance | None = None
    orders: list[Order] | None = Field(None, min_length=1, max_length=20)
    criterion: Literal["l1", "ise", "h2", "hinf"] = "l1"
    horizon: Positive | None = None
    match_dc_gain: bool = False
    ga: GASettings = GASettings()
    refine: RefineSettings = RefineSettings()
    published: dict[str, PublishedModel] = {}

    @model_validator(mode="after")
    def _an_order_or_a_budget(self) -> ReductionSpec:
        if self.order == "auto" and self.tolerance is None:
            raise ValueError("order: auto needs a tolerance (absolute, or {relative: r} of the HOM's norm)")
        if self.order != "auto" and self.tolerance is not None:
            raise ValueError(f"tolerance is the budget of order: auto (got order {self.order})")
        if self.orders is not None and len(set(self.orders)) != len(self.orders):
            raise ValueError(f"orders: each order once (got {self.orders})")
        return self

    def candidate_orders(self, hom_order: int, unstable_order: int) -> list[int]:
        """The orders to reduce at, ascending: ``orders`` (with ``order`` if it is a number), or
        for ``auto`` every order from the unstable part's + 1 up to the HOM's − 1 (at most
        :data:`AUTO_ORDERS` of them)."""
        if self.orders is not None:
            return sorted(set(self.orders) | ({self.order} if isinstance(self.order, int) else set()))
        if self.order == "auto":
            return list(range(unstable_order + 1, min(hom_order, unstable_order + 1 + AUTO_ORDERS)))
        return [int(self.order)]
