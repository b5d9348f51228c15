"""The worst case over a set of whole-sample delays: each delay's family searched exactly, the
worst bound of each kind kept, its critical plant naming its delay.

With ``uncertainty.delay: [d1, d2, ...]`` the plants are the box's at each delay: no delay is
interpolated, so each one is its own family (:func:`studio.robustness.family.plant_families`) and
the set's bound of each kind is the least certified bound over the delays (the greatest, for the
peak of |Sup|), attained by the worst of the delays' critical plants.
"""

from __future__ import annotations

import math
from dataclasses import replace

from studio.model.worst_case import Critical, WorstBound, WorstCase
from studio.robustness.objectives import relative_gap


def with_fixed(case: WorstCase, fixed: dict[str, float]) -> WorstCase:
    """``case`` with the family's fixed parameters (its delay) in every critical plant."""
    if not fixed:
        return case
    return replace(
        case,
        stability_margin=_bound_with_fixed(case.stability_margin, fixed),
        modulus_margin=_bound_with_fixed(case.modulus_margin, fixed),
        delay_margin=_bound_with_fixed(case.delay_margin, fixed),
        sup_peak_db=_bound_with_fixed(case.sup_peak_db, fixed),
    )


def _bound_with_fixed(bound: WorstBound, fixed: dict[str, float]) -> WorstBound:
    if bound.critical is None:
        return bound
    return replace(bound, critical=Critical({**bound.critical.parameters, **fixed}, bound.critical.frequency))


def worst_over(cases: list[WorstCase]) -> WorstCase:
    """The worst case over the union of the families whose worst cases are ``cases``."""
    if len(cases) == 1:
        return cases[0]
    notes = tuple(dict.fromkeys(n for c in cases for n in c.notes))
    return WorstCase(
        stability_margin=_least(cases, "stability_margin"),
        modulus_margin=_least(cases, "modulus_margin"),
        delay_margin=_least(cases, "delay_margin"),
        sup_peak_db=_greatest(cases),
        stable_over_box=all(c.stable_over_box for c in cases),
        seconds=sum(c.seconds for c in cases),
        boxes=sum(c.boxes for c in cases),
        tolerance=cases[0].tolerance,
        reached=all(c.reached for c in cases),
        normal_reach=cases[0].normal_reach,
        notes=notes,
    )  # the views are drawn afterwards, on the family of the modulus margin's critical plant (views_over)


def _key(value: float | None, missing: float = math.inf) -> float:
    return missing if value is None else value


def _least(cases: list[WorstCase], kind: str) -> WorstBound:
    """A lower-certified bound over the union: the least certified and the least attained (a
    delay margin without a gain crossover is infinite; any other missing bound leaves none)."""
    bounds = [getattr(c, kind) for c in cases]
    lowers = [_certified_lower(b) for b in bounds]
    lower = None if any(v is None for v in lowers) else min(lowers)  # type: ignore[type-var]
    worst = min(bounds, key=lambda b: _key(b.upper))
    binding = bounds[lowers.index(lower)] if lower is not None else next((b for b in bounds if b.note), worst)
    if lower is not None and not math.isfinite(lower):
        lower = None
    gap = relative_gap(lower, worst.upper) if lower is not None and worst.upper is not None else None
    certified = "lower" if any(b.certified == "lower" for b in bounds) else bounds[0].certified
    return WorstBound(lower, worst.upper, gap, worst.critical, certified, binding.note)


def _certified_lower(bound: WorstBound) -> float | None:
    if bound.lower is not None:
        return bound.lower
    return math.inf if (bound.note or "").startswith("no gain crossover") else None


def _greatest(cases: list[WorstCase]) -> WorstBound:
    """The peak of |Sup| in dB over the union: the greatest certified and attained."""
    bounds = [c.sup_peak_db for c in cases]
    worst = max(bounds, key=lambda b: _key(b.lower, -math.inf))
    uppers = [b.upper for b in bounds]
    upper = None if any(v is None for v in uppers) else max(v for v in uppers if v is not None)
    lower = worst.lower
    gap = None
    if lower is not None and upper is not None and math.isfinite(upper):
        low, high = 10 ** (lower / 20), 10 ** (upper / 20)
        gap = (high - low) / low
    note = next((b.note for b in bounds if b.note), None)
    return WorstBound(lower, upper, gap, worst.critical, "upper", note)


def worst_case_over(families, R, S, delay: int, sampling_time: float, budget, analyses, engine) -> WorstCase:
    """:func:`~studio.robustness.stage.worst_case` over every family (``analyses(family)``: its
    analyse function), with the views of the family that holds the modulus margin's critical plant."""
    from studio.robustness.stage import worst_case

    cases = [
        with_fixed(worst_case(f, R, S, delay, sampling_time, budget, analyses(f), engine), f.fixed) for f in families
    ]
    return views_over(families, R, S, delay, sampling_time, worst_over(cases))


def views_over(families, R, S, delay: int, sampling_time: float, case: WorstCase) -> WorstCase:
    """``case`` with the views of the family its modulus margin's critical plant belongs to."""
    from studio.robustness.views import with_views

    critical = case.modulus_margin.critical
    family = family_of(families, critical.parameters if critical is not None else {})
    return with_views(family, R, S, delay, sampling_time, case)


def family_of(families, parameters: dict):
    """The family whose fixed parameters ``parameters`` holds (the first where none says)."""
    for f in families:
        if all(parameters.get(k) == v for k, v in f.fixed.items()):
            return f
    return families[0]


def violations_over(families, R, S, delay: int, sampling_time: float, goals: dict, budget) -> list:
    """:func:`~studio.robustness.stage.goal_violations` over every family, each plant naming its delay."""
    from studio.robustness.stage import goal_violations

    out = []
    for f in families:
        for goal, value, critical in goal_violations(f, R, S, delay, sampling_time, goals, budget):
            out.append((goal, value, Critical({**critical.parameters, **f.fixed}, critical.frequency)))
    return out
