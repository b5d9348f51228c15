"""Closed-loop pole specifications and the tracking (reference model) of an RST design."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, model_validator

from studio.problem.types import Finite, Positive, Strict


class ContinuousPair(Strict):
    """A continuous second-order specification mapped to discrete poles exp(s Ts)."""

    natural_frequency: Positive
    """Natural frequency of the pair, rad/s."""
    damping: Positive
    """Damping of the pair (1 or more: two real poles)."""


class ClosedLoopPoles(Strict):
    """The desired closed-loop polynomial P, as a product of factors.

    ``poles`` and ``auxiliary`` are discrete poles (z-plane): a number is a real pole, a pair
    ``[re, im]`` is a complex pole whose conjugate is added.
    """

    plant_poles: bool = False
    """Include the design model's A in P (the paper's choice)."""
    continuous: list[ContinuousPair] = Field([], max_length=100)
    """Continuous pairs ``{natural_frequency, damping}``, mapped to z = exp(s Ts)."""
    poles: list[Finite | Annotated[list[Finite], Field(min_length=2, max_length=2)]] = Field([], max_length=100)
    """Explicit discrete poles: a number is a real pole, ``[re, im]`` a complex pole whose conjugate is added;
    each inside the unit circle."""
    auxiliary: list[Finite] = Field([], max_length=100)
    """Auxiliary real discrete poles."""

    @model_validator(mode="after")
    def _inside_unit_circle(self) -> ClosedLoopPoles:
        for key in ("poles", "auxiliary"):
            for i, p in enumerate(getattr(self, key)):
                modulus = abs(complex(*p)) if isinstance(p, list) else abs(p)
                if modulus >= 1:
                    raise ValueError(f"{key}[{i}] = {p} is not inside the unit circle (|z| = {modulus:.4g})")
        return self


class Tracking(Strict):
    """T = P/B(1); with ``reference_model``, the reference is first filtered by Bm/Am, Bm = Am(1).

    ``notch_frequencies`` (rad/s) put zeros of Bm on the unit circle there (unit static gain
    kept), so the reference never excites a lightly damped mode the ROM does not have.
    """

    reference_model: ClosedLoopPoles | None = None
    """Poles of the reference model Am, Bm = Am(1): y* = (Bm/Am) r. Null: no reference model."""
    notch_frequencies: list[Positive] = Field([], max_length=20)
    """Zeros of Bm on the unit circle at these frequencies, rad/s (the static gain stays 1)."""
