"""The ``uncertainty`` section of a problem file (keys are a public contract)."""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Discriminator, Field, Tag, field_validator, model_validator

from studio.model.rules import WORST_CASE_REACH
from studio.problem.types import Finite, NonNegative, Seed, Strict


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
MAX_COEFFICIENTS = 200  # the free coefficients of a discrete plant an uncertainty section may cover


class CoefficientDeviations(Strict):
    """One standard deviation per coefficient of the discrete plant's ``A`` and ``B``, in their order
    (ascending powers of q^-1); a fixed coefficient (A's leading one, B's structural zeros) has 0."""

    A: list[NonNegative] = Field(min_length=1, max_length=MAX_COEFFICIENTS + 1)
    """Standard deviations of A's coefficients, one per coefficient of ``plant.discrete.A``."""
    B: list[NonNegative] = Field(min_length=1, max_length=MAX_COEFFICIENTS + 1)
    """Standard deviations of B's coefficients, one per coefficient of ``plant.discrete.B``."""


class CovarianceFile(Strict):
    """A covariance matrix read from a numpy ``.npz`` or MATLAB ``.mat`` file (relative to the problem
    file's folder), under the name ``name``."""

    file: Annotated[str, Field(min_length=1, max_length=4096)]
    """The file: ``.npz`` (no pickles) or ``.mat`` (v4-v7), at most 512 MB."""
    name: Annotated[str, Field(min_length=1, max_length=100)] = "covariance"
    """The array's name in the file."""


SYMMETRY_TOLERANCE = 1e-10  # |C - C^T| allowed, relative to max |C|: a matrix written with ten digits
PSD_TOLERANCE = 1e-10  # eigenvalues down to -this times the largest are rounding, not indefiniteness


def checked_covariance(rows, key: str) -> np.ndarray:
    """``rows`` as a symmetric positive semi-definite matrix; ValueError naming ``key`` otherwise.

    Examples
    --------
    >>> checked_covariance([[1.0, 0.5], [0.5, 1.0]], "covariance").shape
    (2, 2)
    """
    sizes = {len(r) for r in rows} if isinstance(rows, list) else set()
    C = np.asarray(rows, float) if isinstance(rows, np.ndarray) or len(sizes) == 1 else None
    if C is None or C.ndim != 2 or C.shape[0] != C.shape[1]:
        shape = C.shape if C is not None else f"rows of lengths {sorted(sizes)}"
        raise ValueError(f"{key}: a square matrix is needed (got {shape})")
    if not np.all(np.isfinite(C)):
        raise ValueError(f"{key}: every entry must be finite")
    size = float(np.max(np.abs(C))) if C.size else 0.0
    asymmetry = float(np.max(np.abs(C - C.T))) if C.size else 0.0
    if asymmetry > SYMMETRY_TOLERANCE * size:
        raise ValueError(
            f"{key}: not symmetric (largest |C - C^T| is {asymmetry:.3g}, {asymmetry / size:.3g} of max |C|)"
        )
    eigenvalues = np.linalg.eigvalsh((C + C.T) / 2)
    if eigenvalues[0] < -PSD_TOLERANCE * max(eigenvalues[-1], 0.0) or eigenvalues[-1] <= 0:
        raise ValueError(
            f"{key}: not positive semi-definite (eigenvalues from {eigenvalues[0]:.6g} to {eigenvalues[-1]:.6g})"
        )
    return (C + C.T) / 2


Covariance = Annotated[list[list[Finite]], Field(min_length=1, max_length=MAX_COEFFICIENTS)] | CovarianceFile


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
    parameters: dict[str, UncertainParameter] = Field(default_factory=dict, max_length=50)
    """What varies, by name: a distribution for each (a discrete plant's coefficients are named ``A[i]``,
    ``B[i]``)."""
    coefficients: CoefficientDeviations | None = None
    """A discrete plant's coefficients, each within ``scale`` standard deviations of its value (a box)."""
    scale: Annotated[float, Field(gt=0, le=10, allow_inf_nan=False)] = 2.0
    """The box of ``coefficients``: each coefficient within +- scale standard deviations."""
    covariance: Covariance | None = None
    """The covariance of a discrete plant's free coefficients (A[1:], then B from its first to its last
    non-zero coefficient), inline rows or ``{file, name}``: the set is the ellipsoid of ``confidence``."""
    confidence: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 0.95
    """The probability the ellipsoid of ``covariance`` holds (chi-square with one degree per coefficient)."""
    delay: Annotated[list[Annotated[int, Field(ge=0, le=100)]], Field(min_length=1, max_length=101)] | None = None
    """A discrete plant's possible delays, whole samples (``plant.discrete.delay`` takes each of them)."""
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
    def _one_set(self) -> UncertaintySpec:
        if not (self.parameters or self.coefficients or self.covariance is not None or self.delay):
            raise ValueError("give parameters, or a discrete plant's coefficients, covariance or delay")
        if self.parameters and (self.coefficients is not None or self.covariance is not None):
            raise ValueError("give parameters or coefficients/covariance, not both")
        if self.coefficients is not None and self.covariance is not None:
            raise ValueError("give coefficients (a box) or covariance (an ellipsoid), not both")
        if self.delay is not None and len(set(self.delay)) != len(self.delay):
            raise ValueError(f"delay: each delay once (got {self.delay})")
        if isinstance(self.covariance, list):
            checked_covariance(self.covariance, "covariance")
        if self.sampling == "grid" and (self.coefficients is not None or self.covariance is not None or self.delay):
            raise ValueError(
                "sampling: grid takes named parameters; draw coefficients, covariance or delay by "
                "latin_hypercube or monte_carlo"
            )
        return self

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
