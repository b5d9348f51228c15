"""The ``uncertainty`` section of a problem file (keys are a public contract)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Discriminator, Field, Tag, field_validator, model_validator

from studio.model.rules import WORST_CASE_REACH
from studio.problem.types import Finite, Seed, Strict


class RelativeRange(Strict):
    """Uniform within ±``relative`` (a fraction) of the nominal value."""

    relative: Annotated[float, Field(gt=0, allow_inf_nan=False)]
    """Uniform within +-r of the nominal value."""


class UniformRange(Strict):
    uniform: Annotated[list[Finite], Field(min_length=2, max_length=2)]
    """Uniform within ``[low, high]``."""

    @model_validator(mode="after")
    def _ordered(self) -> UniformRange:
        if not self.uniform[0] < self.uniform[1]:
            raise ValueError(f"uniform: the lower end must be below the upper, got {self.uniform}")
        return self


class NormalParameters(Strict):
    mean: Finite
    """Mean."""
    std: Annotated[float, Field(gt=0, allow_inf_nan=False)]
    """Standard deviation, positive."""


class NormalDistribution(Strict):
    normal: NormalParameters
    """A normal distribution ``{mean, std}``."""


def _distribution(value) -> str | None:
    if isinstance(value, dict):
        return next((k for k in ("relative", "uniform", "normal") if k in value), None)
    kinds: dict[type, str] = {RelativeRange: "relative", UniformRange: "uniform", NormalDistribution: "normal"}
    return kinds.get(type(value))


UncertainParameter = Annotated[
    Annotated[RelativeRange, Tag("relative")]
    | Annotated[UniformRange, Tag("uniform")]
    | Annotated[NormalDistribution, Tag("normal")],
    Discriminator(
        _distribution,
        custom_error_type="distribution",
        custom_error_message="give one of {relative: r}, {uniform: [low, high]} or {normal: {mean, std}}",
    ),
]
MAX_SAMPLES = 10_000_000


class WorstCaseSpec(Strict):
    """``uncertainty.worst_case``: certified worst-case margins of every design over the box
    (``true`` for these defaults). ``tolerance``: the relative gap to reach between the certified
    and the attained bound; ``max_boxes`` (which binds first by default, so that a run is
    reproducible), ``max_seconds`` (a safety net): the branch and bound's limits per
    bound; ``reach``: a ``normal`` range is taken as mean ± this many standard deviations."""

    tolerance: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 0.01
    """The relative gap to reach between each margin's certified and attained bounds."""
    max_boxes: int = Field(40_000, ge=100, le=10_000_000)
    """The branch and bound's limit of boxes per bound, so that a run gives the same bounds on any machine."""
    max_seconds: Annotated[float, Field(gt=0, le=86_400, allow_inf_nan=False)] = 600.0
    """A safety net on the time per bound, s (``max_boxes`` binds first by default)."""
    reach: Annotated[float, Field(gt=0, le=10, allow_inf_nan=False)] = WORST_CASE_REACH
    """A ``normal`` range is taken as mean +- reach standard deviations."""


class UncertaintySpec(Strict):
    """Parameter uncertainty for ``studio sweep``; every sample's parameters are drawn from ``seed``
    up front. ``grid`` takes ``points`` per parameter (a number for all, or one per name) and
    then has the product of the points as its samples."""

    samples: int = Field(1000, ge=1, le=MAX_SAMPLES)
    """Number of samples (``--samples N`` overrides); a grid has the product of its points."""
    seed: Seed = 0
    """The seed of every draw."""
    sampling: Literal["latin_hypercube", "monte_carlo", "grid"] = "latin_hypercube"
    """scipy's Latin hypercube, plain Monte Carlo draws, or the full grid of stratum midpoints."""
    points: int | dict[str, Annotated[int, Field(ge=1, le=MAX_SAMPLES)]] | None = None
    """Grid points per parameter (``grid`` only, and required there)."""
    parameters: dict[str, UncertainParameter] = Field(min_length=1, max_length=50)
    """What varies, by name: a distribution for each."""
    redesign: bool = False
    """Also re-reduce and re-design every sample (the whole pipeline per sample)."""
    worst_case: WorstCaseSpec | None = None
    """``studio solve`` also bounds every design's margins over the whole box, with certified bounds; ``true``
    takes the defaults."""

    @field_validator("worst_case", mode="before")
    @classmethod
    def _worst_case_switch(cls, value):
        """``true`` asks for the defaults, ``false`` for none."""
        if value is True:
            return {}
        return None if value is False else value

    @model_validator(mode="after")
    def _grid_points(self) -> UncertaintySpec:
        if self.sampling != "grid":
            if self.points is not None:
                raise ValueError(f"points is for sampling: grid only (sampling is {self.sampling})")
            return self
        if self.points is None:
            raise ValueError("sampling: grid needs points (a number per parameter, or one for all)")
        if isinstance(self.points, dict):
            missing = [k for k in self.parameters if k not in self.points]
            extra = [k for k in self.points if k not in self.parameters]
            if missing or extra:
                raise ValueError(f"points must name every parameter once (missing {missing}, unknown {extra})")
        elif self.points < 1:
            raise ValueError(f"points must be at least 1, got {self.points}")
        total = self._grid_points_product()
        if total > MAX_SAMPLES:
            raise ValueError(f"the grid has {total} points, above the {MAX_SAMPLES} samples supported")
        if "samples" in self.model_fields_set and self.samples != total:
            raise ValueError(f"samples ({self.samples}) differs from the grid's {total} points: give one or the other")
        return self

    def _grid_points_product(self) -> int:
        total = 1
        for name in self.parameters:
            total *= self.points[name] if isinstance(self.points, dict) else (self.points or 1)
        return total

    @property
    def sample_count(self) -> int:
        return self._grid_points_product() if self.sampling == "grid" else self.samples
