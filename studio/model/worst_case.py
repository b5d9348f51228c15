"""The worst case of a design over the uncertainty box (results.json ``control.designs.<name>.worst_case``).

Every ``lower``/``upper`` pair brackets the exact worst case over the box. The certified side
(a margin's ``lower``, a peak's ``upper``) comes from enclosures in ball arithmetic; the other
side is attained by the ``critical`` plant, which anyone can rebuild from its parameters.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from studio.model.codec import OPTIONAL, Complex, Real


@dataclass(frozen=True)
class Critical:
    """A plant of the box (``parameters``: name -> value) and the frequency (rad/s) where it
    attains a bound (its unit-circle crossing for the stability margin)."""

    parameters: dict[str, float]
    frequency: float | None


@dataclass(frozen=True)
class WorstBound:
    """``lower`` <= the worst case over the box <= ``upper``; ``gap`` = (upper - lower)/|attained|."""

    lower: float | None
    upper: float | None
    gap: float | None
    critical: Critical | None
    certified: str  # which side is certified: "lower", "upper" or "none"
    note: str | None = field(default=None, metadata=OPTIONAL)


@dataclass(frozen=True)
class CriticalNyquist:
    """The loop L(e^{jωT}) on the nominal plant and on the modulus margin's critical plant, at
    ``frequency`` (rad/s, up to the Nyquist frequency)."""

    frequency: Real
    nominal: Complex
    critical: Complex


@dataclass(frozen=True)
class MarginMap:
    """ΔM = min over a frequency grid of |1 + L| (0 for an unstable loop) on a grid of plants: the
    two most influential parameters (``parameters``, one for a one-parameter box) over their
    ranges ``x`` and ``y``, every other at its ``fixed`` value (the ``critical`` plant's, beside
    the ``nominal`` plant's parameters). Sampled: it shows where the worst case lies; the
    certified bound is the ``modulus_margin``'s.

    ``modulus_margin`` is indexed [y, x] (1-D over ``x`` for one parameter); ``influence``: per
    parameter, the spread (max − min) of ΔM along its range through the critical plant."""

    parameters: tuple[str, ...]
    x: Real
    y: Real
    modulus_margin: Real
    fixed: dict[str, float]
    influence: dict[str, float]
    critical: dict[str, float]
    nominal: dict[str, float]


@dataclass(frozen=True)
class WorstCase:
    """Worst-case margins of one design over the box, and how they were obtained."""

    stability_margin: WorstBound
    modulus_margin: WorstBound
    delay_margin: WorstBound
    sup_peak_db: WorstBound
    stable_over_box: bool  # certified: every plant of the box is stable in this loop
    seconds: float
    boxes: int
    tolerance: float
    reached: bool
    normal_reach: float | None  # a normal range was taken as mean ± this many standard deviations
    notes: tuple[str, ...] = ()
    nyquist: CriticalNyquist | None = field(default=None, metadata=OPTIONAL)
    margin_map: MarginMap | None = field(default=None, metadata=OPTIONAL)
    covers: str | None = field(default=None, metadata=OPTIONAL)  # the set the bounds hold over, in words
