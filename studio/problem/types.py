"""Base types of the problem schema: strict frozen models and the constrained numbers."""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

COEFFICIENT_LIMIT = 1e150  # |coefficient| bound: products of two stay finite in double precision
Finite = Annotated[float, Field(allow_inf_nan=False)]
Coefficient = Annotated[float, Field(allow_inf_nan=False, ge=-COEFFICIENT_LIMIT, le=COEFFICIENT_LIMIT)]
Seed = Annotated[int, Field(ge=0, le=2**63 - 1)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Fraction = Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)]


class Strict(BaseModel):
    """Base: unknown keys are errors, numbers are not parsed from strings, models are frozen."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)
