"""The worst case of a design over the uncertainty box (results.json ``control.designs.<name>.worst_case``).

Every ``lower``/``upper`` pair brackets the exact worst case over the box. The certified side
(a margin's ``lower``, a peak's ``upper``) comes from enclosures in ball arithmetic; the other
side is attained by the ``critical`` plant, which anyone can rebuild from its parameters.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from studio.model.codec import OPTIONAL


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
