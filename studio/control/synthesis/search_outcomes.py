"""How a synthesis search ends without a design: *infeasible* where a certificate covers the goal
as posed for every controller of the structure, *not found* otherwise (where the search stopped)."""

from __future__ import annotations

import math

import numpy as np

from studio.control.synthesis.bode_bound import infeasible_message, tightest
from studio.control.synthesis.certificates import blocking_goal
from studio.control.synthesis.inner import Candidate, Outcome, SynthesisData
from studio.control.synthesis.templates import zero_frequency_conflict
from studio.errors import ProblemError
from studio.problem.schema import SynthesisDesign


def refuse_certified_infeasible(spec, robust_over, design, models, hom_polynomials, scenarios, delay, where, templates):
    """Exit 2 where the Bode sensitivity integral proves the modulus margin goal out of reach on a model, or integral
    action a band template from 0 rad/s."""
    on = {spec.model: design}
    on |= {m: models[m] for m in robust_over if m in models}
    if "hom" in robust_over and hom_polynomials is not None:
        on["hom"] = hom_polynomials
    if "uncertainty" in robust_over:
        on |= {f"scenario {s.index}": (s.A, s.B) for s in scenarios}
    bound = tightest(on, delay)
    if bound is not None and spec.goals.modulus_margin > bound.modulus_margin:
        key = f"{where}.goals.modulus_margin"
        raise ProblemError(infeasible_message(where, spec.goals.modulus_margin, bound), key=key)
    conflict = zero_frequency_conflict(templates, on, where) if spec.integrator else None
    if conflict is not None:
        raise conflict


def not_found_error(data: SynthesisData, outcomes: list[Outcome], spec: SynthesisDesign, where: str) -> ProblemError:
    """The goal the elastic problem's certificate names, for the candidate that violates the least."""
    timed = [o for o in outcomes if o.q is not None and not o.meets_time_goals]
    if timed:
        return _time_goal_not_found(timed, spec, where)
    blockings = [blocking_goal(data, c) for c in spread([o.candidate for o in outcomes])]
    b = min(blockings, key=lambda x: x.violation if math.isfinite(x.violation) else math.inf)
    if b.goal.startswith("templates["):
        goal_value, key = spec.goals.templates[int(b.goal[10:-1])].max_db, f"{b.goal}.max_db"
    else:
        goal_value, key = getattr(spec.goals, b.goal), b.goal
    if b.goal == "delay_margin" and goal_value is None:
        goal_value = data.sampling_time
    c = b.candidate
    if not math.isfinite(b.frequency):
        return ProblemError(
            f"{where}.robust_over: not found (got {spec.robust_over!r}): no candidate of the search has a "
            "controller stabilising every model to start from (neither its central controller nor the small-gain "
            "envelope's solution); a slower closed loop, other natural frequencies or a longer Q may have one",
            key=f"{where}.robust_over",
        )
    return ProblemError(
        f"{where}.goals.{key}: not found (got {goal_value:g}): no candidate of the search meets it; it binds "
        f"on {b.model} at {b.frequency:.4g} rad/s, missed by {b.violation:.3g} at the least violating candidate "
        f"(natural frequency {c.natural_frequency:.4g} rad/s, damping {c.damping:g}, auxiliary {c.auxiliary:g}, "
        f"FIR length {b.fir_length}; "
        + (
            "the convex problem's certificate covers that candidate, not the goal)"
            if b.certificate
            else "where the convex-concave search on each model's loop stopped, not a proof)"
        ),
        key=f"{where}.goals.{key}",
    )


def spread(candidates: list[Candidate], count: int = 6) -> list[Candidate]:
    """A few candidates across the search (the elastic problem is solved for each)."""
    idx = np.unique(np.linspace(0, len(candidates) - 1, min(count, len(candidates))).astype(int))
    return [candidates[i] for i in idx]


def _time_goal_not_found(timed: list[Outcome], spec: SynthesisDesign, where: str) -> ProblemError:
    """Candidates meet the frequency-domain goals but none the time-domain ones: the closest one."""
    closest = max(timed, key=lambda o: o.time_check[0] if o.time_check is not None else -math.inf)
    assert closest.time_check is not None
    score, goal, model, achieved = closest.time_check
    c = closest.candidate
    unit = "" if goal == "overshoot" else " s"
    got = "not settled" if not math.isfinite(achieved) else f"{achieved:.4g}{unit}"
    return ProblemError(
        f"{where}.goals.{goal}: not found (got {getattr(spec.goals, goal):g}): of the {len(timed)} candidates that "
        f"meet the frequency-domain goals none meets it on every model; the closest (natural frequency "
        f"{c.natural_frequency:.4g} rad/s, damping {c.damping:g}, auxiliary {c.auxiliary:g}, FIR length "
        f"{closest.fir_length}) reaches {got} on {model} (the search ranks its candidates, not a proof)",
        key=f"{where}.goals.{goal}",
    )
