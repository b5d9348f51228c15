"""Why goals cannot be met, and how far a scenario design can be trusted on a new plant.

When no candidate is feasible, the elastic problem (every goal constraint relaxed by s, s
minimised) of the least-violating candidates is solved; s > 0 proves the goals infeasible for
that P at the cap FIR length (every shorter Q is one of it), and its largest dual multiplier
(the certificate) names the constraint, the model and the frequency that carry the proof. The
Campi-Garatti bound is the a-priori violation level of a convex scenario program.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from studio.control.synthesis.inner import (
    Candidate,
    InnerProblem,
    SynthesisData,
    closed_loop_for,
    first_phase,
    stabilising_start,
)


@dataclass(frozen=True)
class Blocking:
    """The goal the certificate names: which goal, on which model, at which frequency."""

    goal: str
    model: str
    frequency: float
    violation: float  # s* of the elastic problem: > 0 proves infeasibility
    fir_length: int
    candidate: Candidate
    certificate: bool = True  # s > 0 proves the candidate infeasible (the envelope's convex problem)


def blocking_goal(data: SynthesisData, candidate: Candidate) -> Blocking:
    """Solve the elastic problem at the cap FIR length; its largest dual multiplier names the culprit.

    With exact conditions the elastic problem is the first phase's last restriction (around the
    point where the first phase stopped): its multipliers name where the search stopped, and
    ``certificate`` is False.
    """
    n = data.fir_lengths[-1]
    P = closed_loop_for(data, candidate)
    around = None
    if data.exact_rows().size:
        start = stabilising_start(data, P, n)
        if start is None:
            return Blocking("modulus_margin", "every model at once", math.nan, math.inf, n, candidate, False)
        around = first_phase(data, P, n, start)[1]
    inner = InnerProblem(data, n, P, elastic=True, around=around)
    inner.solve()
    best = (-1.0, "modulus_margin", "design", 0)
    for (goal, where), con in inner.constraints.items():
        if goal in ("stability", "epigraph"):
            continue
        dual = np.ravel(np.asarray(con.dual_value if con.dual_value is not None else 0.0, float))
        if dual.size and dual.max() > best[0]:
            best = (float(dual.max()), goal, where, int(dual.argmax()))
    _, goal, where, k = best
    k = int(inner.bands[goal][k]) if goal in inner.bands else k  # a template's constraint is on its band only
    if where == "design":
        model = "the design model"
    elif where == "models":
        model = data.labels[int(inner.envelope_labels[goal][k])]
    else:
        model = data.labels[int(where)]
    s = float(inner.s.value) if inner.s is not None and inner.s.value is not None else math.nan
    return Blocking(goal, model, float(data.w[k]), s, n, candidate, around is None)


# ------------------------------------------------------------------------------ the scenario bound


def scenario_bound(scenarios: int, decision_variables: int, beta: float, candidates: int = 1) -> float | None:
    """Campi-Garatti: the violation level eps with sum_{i<d} C(N,i) eps^i (1-eps)^(N-i) = beta/K.

    For a convex scenario program with d decision variables and N scenarios, the probability
    (over the scenarios drawn) that its solution violates the constraint of a new plant with
    probability above eps is at most beta; the K candidates of the outer search each solve one
    such program, so beta is shared among them (a union bound). None when N <= d.

    Examples
    --------
    >>> round(scenario_bound(100, 1, 0.01), 6) == round(1 - 0.01 ** (1 / 100), 6)
    True
    """
    import scipy.optimize
    import scipy.stats

    N, d = int(scenarios), int(decision_variables)
    if N <= d:
        return None
    target = beta / max(1, candidates)
    tail = lambda eps: scipy.stats.binom.cdf(d - 1, N, eps) - target  # noqa: E731
    if tail(1.0) >= 0:
        return 1.0
    return float(scipy.optimize.brentq(tail, 0.0, 1.0, xtol=1e-14, rtol=1e-12))
