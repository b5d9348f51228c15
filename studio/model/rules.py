"""Rules that more than one layer applies, each written once.

A goal score is achieved/required (>= 1 where the goal is met); it is met within
:data:`GOAL_TOLERANCE`, the accuracy of the margins it is computed from. The delay-margin
target defaults to one sampling period (a loop that survives one sample of extra delay).
"""

from __future__ import annotations

GOAL_TOLERANCE = 1e-9  # relative: a score computed as 1 - 1e-12 meets its goal


def goal_met(score: float) -> bool:
    """Whether a goal score (achieved/required) meets its goal.

    Examples
    --------
    >>> goal_met(1.0 - 1e-12), goal_met(0.999)
    (True, False)
    """
    return score >= 1 - GOAL_TOLERANCE


def meets(value: float | None, target: float) -> bool:
    """Whether a margin ``value`` reaches ``target`` (within :data:`GOAL_TOLERANCE`)."""
    return value is not None and value >= target * (1 - GOAL_TOLERANCE)


def delay_target(sampling_time: float, delay_margin: float | None = None) -> float:
    """The delay margin a loop must have (s): ``delay_margin``, by default one sampling period.

    Examples
    --------
    >>> delay_target(0.1), delay_target(0.1, 0.25)
    (0.1, 0.25)
    """
    return sampling_time if delay_margin is None else delay_margin


WORST_CASE_REACH = 3.0  # a normal range is taken as mean ± this many standard deviations in a worst case
