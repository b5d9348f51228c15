"""The problem file's ``reduction`` section: the GA's and IPOPT's settings, published models,
and the order (or the error budget that chooses it)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from studio.problem.types import Coefficient, Finite, Fraction, NonNegative, Positive, Seed, Strict


class GASettings(Strict):
    """MATLAB ``ga`` options; the defaults are the paper's Table 1."""

    population: int = Field(150, ge=4, le=10_000)
    """Population size. Memory grows as population x modes x 1200 complex samples."""
    generations: int = Field(1500, ge=1, le=1_000_000)
    """Maximum number of generations."""
    elite: int = Field(10, ge=0)
    """Elite count, below the population."""
    crossover_fraction: Fraction = 0.8
    """Fraction of the non-elite children made by crossover."""
    mutation_rate: Fraction = 0.02
    """The paper's 'mutation fraction': recorded, unused by Gaussian mutation (MATLAB's ``mutationgaussian``
    mutates every gene)."""
    mutation_scale: Positive = 1.0
    """Scale of the Gaussian mutation."""
    mutation_shrink: Fraction = 1.0
    """Shrink of the Gaussian mutation over the generations."""
    selection: Literal["roulette", "stochastic_uniform", "tournament"] = "roulette"
    """Parent selection on rank-scaled fitness."""
    tournament_size: int = Field(4, ge=2, le=10_000)
    """Players per tournament, for ``tournament`` selection."""
    crossover: Literal["scattered"] = "scattered"
    """Crossover function."""
    mutation: Literal["gaussian"] = "gaussian"
    """Mutation function."""
    stall_generations: int = Field(1500, ge=1, le=1_000_000)
    """Stall generations limit."""
    function_tolerance: NonNegative = 1e-6
    """Tolerance of the stall test."""
    seed: Seed = 0
    """Seed of the run's ``np.random.Generator``."""

    @model_validator(mode="after")
    def _elite_fits(self) -> GASettings:
        if self.elite >= self.population:
            raise ValueError(f"elite ({self.elite}) must be smaller than population ({self.population})")
        return self


class RefineSettings(Strict):
    enabled: bool = True
    """Run IPOPT after the GA (the hybrid)."""
    max_iterations: int = Field(500, ge=1, le=100_000)
    """IPOPT iterations per solve."""
    tolerance: Positive = 1e-10
    """IPOPT's ``tol``, and the relative predicted decrease at which the L1 trust-region loop stops."""


class PublishedModel(Strict):
    """A reduced model printed in the literature, evaluated like any other."""

    num: list[Coefficient] = Field(min_length=1, max_length=101)
    """Numerator: descending powers of s (ascending powers of q^-1 for a discrete plant)."""
    den: list[Coefficient] = Field(min_length=1, max_length=101)
    """Denominator, as ``num``."""
    error: Finite | None = None
    """The printed error figure, or null."""
    criterion: Literal["l1", "ise", "h2", "hinf"] | None = None
    """The printed figure's criterion. Default: the problem's."""
    source: str = ""
    """Citation."""
    label: str | None = Field(None, max_length=200)
    """Its name in the report's legends and tables. Default: its key."""


AUTO_ORDERS = 12  # order: auto without orders tries at most this many orders above the unstable part's


class RelativeTolerance(Strict):
    """An error budget relative to the HOM's own norm in the criterion."""

    relative: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)]
    """Relative to the norm of the HOM's stable part in the criterion."""


Order = Annotated[int, Field(ge=1, le=99)]


class ReductionSpec(Strict):
    """``order``: the ROM's order, or ``auto``: the smallest order (of ``orders``, default every
    order above the unstable part's) whose error meets ``tolerance``; ``orders`` alone reduces at
    each listed order too, for the error-against-order table, and keeps ``order``."""

    order: Order | Literal["auto"]
    """Reduced order, below the HOM's and above its number of unstable or marginal poles; ``auto``: the first
    order whose error meets ``tolerance``."""
    tolerance: Positive | RelativeTolerance | None = None
    """``auto``'s error budget: absolute (the criterion's units) or ``{relative: r}``. Only with ``order: auto``."""
    orders: list[Order] | None = Field(None, min_length=1, max_length=20)
    """The orders to reduce at: ``auto``'s candidates, or, beside a numeric ``order``, the error-against-order
    table."""
    criterion: Literal["l1", "ise", "h2", "hinf"] = "l1"
    """Error norm: ``l1`` (integral of the impulse-response error's modulus), ``ise`` (its square), ``h2``,
    ``hinf``. ``l1``, ``ise`` and ``h2`` need a stable HOM."""
    horizon: Positive | None = None
    """Integration horizon of the time-domain norms, s. Default: automatic, with a rigorous tail bound."""
    match_dc_gain: bool = False
    """Constrain the ROM's DC gain to the HOM's."""
    ga: GASettings = GASettings()
    """The genetic algorithm (MATLAB ``ga`` semantics); defaults are the paper's Table 1."""
    refine: RefineSettings = RefineSettings()
    """The gradient refinement by IPOPT."""
    published: dict[str, PublishedModel] = {}
    """Reduced models from the literature, by name, compared with studio's."""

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
