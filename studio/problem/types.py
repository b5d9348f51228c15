"""Base types of the problem schema: strict frozen models and the constrained numbers."""

from __future__ import annotations

import sys
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field

COEFFICIENT_LIMIT = 1e150  # |coefficient| bound: products of two stay finite in double precision


def _normal(x: float) -> float:
    """A coefficient is 0 or a normal double: a subnormal one (5e-324) has lost its digits."""
    if x != 0 and abs(x) < sys.float_info.min:
        raise ValueError("a subnormal number (non-zero, below the smallest normal double 2.2e-308): write 0 or rescale")
    return x


Finite = Annotated[float, Field(allow_inf_nan=False)]
Coefficient = Annotated[
    float, Field(allow_inf_nan=False, ge=-COEFFICIENT_LIMIT, le=COEFFICIENT_LIMIT), AfterValidator(_normal)
]
Seed = Annotated[int, Field(ge=0, le=2**63 - 1)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Fraction = Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)]


class Strict(BaseModel):
    """Base: unknown keys are errors, numbers are not parsed from strings, models are frozen."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, defer_build=True, use_attribute_docstrings=True)


def _unique_models(models: list[str]) -> list[str]:
    if len(set(models)) != len(models):
        raise ValueError(f"robust_over names a model twice: {models}")
    return models


# a robust_over list: each model once; or ``all``: the HOM, the ROM and every model of ``models``
ModelNames = Annotated[list[str], Field(min_length=1, max_length=20), AfterValidator(_unique_models)] | Literal["all"]
