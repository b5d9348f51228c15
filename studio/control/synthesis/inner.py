"""RST synthesis from goals: an outer search over P, an inner convex Youla-Kucera problem per candidate.

For a candidate closed-loop polynomial P (a dominant pair from a natural frequency and a
damping, every auxiliary pole at one value) the central controller (R0, S0) places P on the
design model (A, B); every controller keeping P on that model is

    R = R0 + A H_S H_R Q,   S = S0 - q^-d B H_S H_R Q,   Q = q_0 + ... + q_{n-1} q^-(n-1),

and its sensitivities on the design model are affine in q. A model M of ``robust_over`` (the
HOM, another ROM, each scenario plant) enters through its multiplicative mismatch
Delta = G_M / G - 1; with 1 + L_M = (1 + L)(1 + T Delta) and T_M = T (1 + Delta)/(1 + T Delta),
the goals hold on M when, at every grid frequency,

    modulus margin dM:     dM |Syp| + |Delta| |Typ| <= 1         (|1 + L_M| >= dM, |T Delta| < 1)
    delay margin tau:      |Typ| (|1 + Delta| g(w) + |Delta|) <= 1,  g(w) = 2 sin(min(w tau, pi)/2)
    |Sup| <= Smax:         |Sup| + Smax |Delta| |Typ| <= Smax    (Sup_M = Sup / (1 + T Delta))

(sufficient conditions; |T Delta| < 1 also keeps M's loop stable when M and the design model
have as many unstable poles). Each is increasing in |Delta| and |1 + Delta|, so at each frequency
the model with the largest of them binds for all the others: any number of scenarios costs one
envelope, and the label of the model that sets it names where a goal binds.

The inner problem is a second-order cone program (cvxpy, Clarabel). Its objective: the time-weighted
squared output-disturbance step response on the design model (``disturbance_rejection``), the
peak of |Sup| (``sup_peak``, ``bandwidth``) or of |Syp| (``modulus_margin``). The outer search
then measures each feasible candidate's objective on the HOM (the 2 % settling of y + d after a
unit output-disturbance step, about its final value, or the -3 dB frequency of |Syp|) or on the
grid (the worst |1 + L|).

The measured objectives live in :mod:`studio.control.synthesis.objectives`; the certificate of goals
that cannot be met and the scenario bound in :mod:`studio.control.synthesis.certificates`.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from studio.control import polynomials as poly
from studio.control.design.bezout import solve_bezout
from studio.control.design.poles import continuous_pair_to_discrete
from studio.control.synthesis.model_conditions import (
    Cones,
    controller_parts,
    exact_constraints,
    stable_on_models,
    worst_violation,
)
from studio.control.synthesis.objectives import itse_objective, measure_objective, worst_modulus_margin
from studio.control.synthesis.synthesis_data import SynthesisData
from studio.control.synthesis.time_goals import time_check
from studio.errors import ProblemError
from studio.model.rules import goal_met

OBJECTIVE_UNITS = {"disturbance_rejection": "s", "sup_peak": "dB", "modulus_margin": "", "bandwidth": "rad/s"}
MAXIMISED = {"modulus_margin", "bandwidth"}


@dataclass(frozen=True)
class Candidate:
    """One point of the outer search."""

    natural_frequency: float  # rad/s
    damping: float
    auxiliary: float  # z-plane, every auxiliary pole


@dataclass(frozen=True)
class Outcome:
    """A candidate's inner problem and its measured objective (``fir_length`` None: infeasible up to the cap)."""

    candidate: Candidate
    fir_length: int | None
    objective: float | None
    worst_modulus_margin: float | None  # min over the design and every robust_over model of min |1 + L| on the grid
    q: np.ndarray | None
    solver_status: str
    seconds: float
    time_check: tuple | None = None  # (score, goal, model, achieved) of the worst time-domain goal, if any

    @property
    def meets_time_goals(self) -> bool:
        return self.time_check is None or goal_met(self.time_check[0])


def closed_loop_for(data: SynthesisData, c: Candidate) -> np.ndarray:
    """P: the dominant pair (or one real pole where the degree allows no more) and the auxiliary poles."""
    degree = data.degree_of_P
    if degree < 1:
        raise ProblemError("the design model leaves no closed-loop pole to place")
    if degree == 1:
        roots = [np.exp(-c.natural_frequency * data.sampling_time)]
    else:
        roots = list(continuous_pair_to_discrete(c.natural_frequency, c.damping, data.sampling_time))
        roots += [c.auxiliary] * (degree - 2)
    return poly.from_roots(roots)


def central_controller(data: SynthesisData, P: np.ndarray):
    return solve_bezout(data.A, data.B, data.delay, data.H_S, data.H_R, P, where="synthesis")


def controller_of(data: SynthesisData, P: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(R, S) of the central controller for P refined by Q = q."""
    sol = central_controller(data, P)
    HSR = poly.mul(data.H_S, data.H_R)
    R = poly.add(sol.R, poly.mul(data.A, HSR, q))
    S = poly.add(sol.S, -poly.shift(poly.mul(data.B, HSR, q), data.delay))
    return R, S


# ------------------------------------------------------------------------------ the inner problem


class InnerProblem:
    """The cone program of one candidate P and one FIR length.

    Built with its data as constants: cvxpy canonicalises a problem of this size in a few
    milliseconds, while a parametrised (DPP) one took seconds per FIR length to compile here.
    """

    def __init__(self, data: SynthesisData, n: int, P: np.ndarray, elastic: bool = False, around=None):
        import cvxpy as cp

        self.data, self.n, self.elastic = data, n, elastic
        self.around = np.zeros(n) if around is None else np.asarray(around, float)
        d = data
        sol = central_controller(d, P)
        fr = lambda p: poly.frequency_response(p, d.w, d.sampling_time)  # noqa: E731
        S_part, R_part, basis = controller_parts(d, sol, n, P)
        self.q = cp.Variable(n)
        self.s = cp.Variable() if elastic else None
        q = self.q
        cones = Cones(q, S_part, R_part, basis, self.around)
        # on the design model |Syp| = |A S/P|, |Typ| = |B R/P|, |Sup| = |A R/P|
        A_w, B_w = np.abs(fr(d.A)), np.abs(fr(d.B))
        syp, typ, sup = cones.S(A_w), cones.R(B_w), cones.R(A_w)
        a1, a2, label_modulus, label_delay = d.envelopes()
        gap = d.delay_gap()
        slack: Any = self.s if elastic else 0
        dM = d.modulus_margin
        self.constraints = {  # (goal, where) -> constraint over the grid (or a template's band)
            ("epigraph", "S"): cones.constraints[0],
            ("epigraph", "R"): cones.constraints[1],
            ("modulus_margin", "design"): dM * syp <= 1 + slack,
            ("delay_margin", "design"): cp.multiply(gap, typ) <= 1 + slack,
        }
        self.bands: dict[str, np.ndarray] = {}  # a template's goal -> the grid indices of its band
        self.envelope_labels = {"modulus_margin": label_modulus, "delay_margin": label_delay}
        for tpl in d.templates:
            band = self.bands[tpl.goal] = np.flatnonzero(tpl.mask(d.w))
            if band.size:
                own = {"Syp": syp, "Sup": sup, "Typ": typ}[tpl.function]
                self.constraints[(tpl.goal, "design")] = own[band] / tpl.bound <= 1 + slack
        if d.exact_rows().size:
            self.constraints |= exact_constraints(d, q, cones, S_part, R_part, basis, self.around, slack)
        if d.envelope_rows().size:
            self.constraints[("modulus_margin", "models")] = dM * syp + cp.multiply(a1, typ) <= 1 + slack
            self.constraints[("delay_margin", "models")] = cp.multiply(a2, typ) <= 1 + slack
            for tpl in d.templates:
                band = self.bands[tpl.goal]
                if not band.size:
                    continue
                if tpl.function == "Typ":  # |Typ_M| <= |Typ| |1 + Delta| / (1 - |Typ Delta|)
                    weight, self.envelope_labels[tpl.goal] = d.typ_envelope(tpl.bound)
                    self.constraints[(tpl.goal, "models")] = cp.multiply(weight[band], typ[band]) <= 1 + slack
                else:  # |Syp_M|, |Sup_M| <= |Syp|, |Sup| / (1 - |Typ Delta|)
                    own, self.envelope_labels[tpl.goal] = (syp if tpl.function == "Syp" else sup), label_modulus
                    self.constraints[(tpl.goal, "models")] = (
                        own[band] / tpl.bound + cp.multiply(a1[band], typ[band]) <= 1 + slack
                    )
        extra = []
        if elastic:
            objective = cp.Minimize(self.s)
        elif d.objective == "disturbance_rejection":
            objective = cp.Minimize(itse_objective(d, sol, P, q))
        else:
            t = cp.Variable()
            extra = [(syp if d.objective == "modulus_margin" else sup) <= t]
            objective = cp.Minimize(t)
        self.problem = cp.Problem(objective, list(self.constraints.values()) + extra)

    def solve(self) -> str:
        import cvxpy as cp

        with warnings.catch_warnings():  # "optimal_inaccurate" is a status the caller weighs, not a warning
            warnings.simplefilter("ignore", UserWarning)
            try:
                self.problem.solve(solver=cp.CLARABEL)
            except cp.error.SolverError:
                return "solver_error"
        return self.problem.status


FEASIBLE = ("optimal", "optimal_inaccurate")


def _shortest_then_cap(data: SynthesisData, P: np.ndarray) -> tuple[str, np.ndarray | None, int | None]:
    lengths = data.fir_lengths
    status, q, n_ok = "infeasible", None, None
    order = [lengths[0]] + ([lengths[-1]] if len(lengths) > 1 else []) + list(lengths[1:-1])
    for i, n in enumerate(order):
        found_status, found, _ = solve_length(data, P, n)
        if found is not None:
            status, q, n_ok = found_status, found, n
            if i == 1 and len(lengths) > 2:  # the cap holds: a length between may hold too
                continue
            break
        if q is None:
            status = found_status
        if i == 1:
            break  # the cap fails: every length fails
    return status, q, n_ok


def _growing(data: SynthesisData, P: np.ndarray) -> tuple[str, np.ndarray | None, int | None]:
    status, start = "infeasible", None
    for n in data.fir_lengths:
        status, found, closest = solve_length(data, P, n, start, SEARCH_ITERATIONS)
        if found is not None:
            return status, found, n
        start = closest if closest is not None else start
    return status, None, None


def evaluate(data: SynthesisData, candidates: list[Candidate]) -> list[Outcome]:
    """Each candidate's inner problem at the shortest feasible FIR length, and its objective.

    With the envelope the shortest length is tried first, then the cap: Q of length n is one of
    length n' > n padded with zeros, so an infeasible cap proves every length infeasible, and
    only a feasible cap sends the search through the lengths between. With exact conditions (a
    local method) the lengths grow in turn, each from the last one's closest point, padded.
    """
    out = []
    for c in candidates:
        t0 = time.perf_counter()
        P = closed_loop_for(data, c)
        try:
            status, q, n_ok = (_growing if data.exact_rows().size else _shortest_then_cap)(data, P)
        except ProblemError as exc:
            out.append(Outcome(c, None, None, None, None, f"bezout: {exc}", time.perf_counter() - t0))
            continue
        objective = worst = None
        if q is not None:
            R, S = controller_of(data, P, q)
            objective = measure_objective(data, R, S, P)
            worst = (
                objective if data.objective == "modulus_margin" else worst_modulus_margin(data, R, S)
            )  # the same number
        check = time_check(data, P, R, S) if q is not None else None
        out.append(Outcome(c, n_ok, objective, worst, q, status, time.perf_counter() - t0, check))
    return out


PHASE_ONE_ITERATIONS = 8
SEARCH_ITERATIONS = 1  # of the second phase, for each candidate of the search
POLISH_ITERATIONS = 8  # of the second phase, for the chosen candidate
PROGRESS = 0.7  # the first phase gives up once an iterate keeps more than this share of the violation
CONVERGED = 1e-2  # relative change of the inner objective between iterates


def solve_length(
    data: SynthesisData,
    P: np.ndarray,
    n: int,
    start=None,
    iterations: int = POLISH_ITERATIONS,
) -> tuple[str, np.ndarray | None, np.ndarray | None]:
    """(status, q, closest) for Q with ``n`` taps: q meets the goals (None where none was found);
    closest is the least violating stabilising point reached (a start for a longer Q).

    With exact conditions: from a start that stabilises every model, a first phase minimises the
    worst relative violation until the goals hold, a second optimises the objective; each
    iterates the convex restriction around the last iterate (the second ``iterations`` times at
    most). Where scenario plants stay on the envelope, a candidate their envelope alone rules out
    is left there: every restriction of the procedure keeps those constraints.
    """
    if not data.exact_rows().size:
        return _envelope_only(data, n, P)
    if data.envelope_rows().size and _envelope_only(data.restricted(data.envelope_rows()), n, P)[1] is None:
        return "infeasible (the scenarios' envelope)", None, None
    q = _padded_start(data, P, n, start)
    if q is None:
        return "no start stabilises every model", None, None
    if _violation(data, P, n, q) > 0:
        status, q, met = first_phase(data, P, n, q)
        if not met:
            return status, None, q
    status, previous = "optimal", math.inf
    for _ in range(iterations):
        inner = InnerProblem(data, n, P, around=q)
        if inner.solve() not in FEASIBLE or inner.q.value is None:
            break  # q, the last iterate, meets the goals
        q, value = np.asarray(inner.q.value, float), float(inner.problem.value)
        if abs(previous - value) <= CONVERGED * abs(value) + 1e-12:
            break
        previous = value
    return status, q, q


def _envelope_only(data: SynthesisData, n: int, P: np.ndarray) -> tuple[str, np.ndarray | None, None]:
    inner = InnerProblem(replace(data, conditions="envelope"), n, P)
    status = inner.solve()
    ok = status in FEASIBLE and inner.q.value is not None
    return status, np.asarray(inner.q.value, float) if ok else None, None


def _padded_start(data: SynthesisData, P: np.ndarray, n: int, start) -> np.ndarray | None:
    if start is not None and start.size <= n:
        padded = np.pad(start, (0, n - start.size))
        if stable_on_models(data, *controller_of(data, P, padded)):
            return padded
    return stabilising_start(data, P, n)


def _violation(data: SynthesisData, P: np.ndarray, n: int, q: np.ndarray) -> float:
    """The worst relative violation of the goals' constraints at Q = q (<= 0: the goals hold on the grid)."""
    S_part, R_part, basis = controller_parts(data, central_controller(data, P), n, P)
    Qw = basis @ q
    S_P, R_P = np.abs(S_part[0] + S_part[1] * Qw), np.abs(R_part[0] + R_part[1] * Qw)
    fr = lambda p: np.abs(poly.frequency_response(p, data.w, data.sampling_time))  # noqa: E731
    syp, typ, sup = fr(data.A) * S_P, fr(data.B) * R_P, fr(data.A) * R_P  # on the design model
    a1, a2, _, _ = data.envelopes()
    need = [data.modulus_margin * syp + a1 * typ, np.maximum(data.delay_gap(), a2) * typ]
    for t in data.templates:
        if t.function == "Typ":
            value = np.maximum(typ / t.bound, data.typ_envelope(t.bound)[0] * typ)
        else:
            value = (syp if t.function == "Syp" else sup) / t.bound + a1 * typ
        need.append(np.where(t.mask(data.w), value, 0.0))
    return max(float(np.max(need)) - 1.0, worst_violation(data, S_part, R_part, basis, q))


def stabilising_start(data: SynthesisData, P: np.ndarray, n: int) -> np.ndarray | None:
    """Q = 0 (the central controller) where it stabilises every model, else the envelope's solution
    where that does, else None."""
    q = np.zeros(n)
    if stable_on_models(data, *controller_of(data, P, q)):
        return q
    envelope = _envelope_solution(data, P, n)
    if envelope is not None and stable_on_models(data, *controller_of(data, P, envelope)):
        return envelope
    return None


def _envelope_solution(data: SynthesisData, P: np.ndarray, n: int) -> np.ndarray | None:
    inner = InnerProblem(replace(data, conditions="envelope"), n, P, elastic=True)
    if inner.solve() not in FEASIBLE or inner.q.value is None:
        return None
    return np.asarray(inner.q.value, float)


def first_phase(data: SynthesisData, P: np.ndarray, n: int, q: np.ndarray) -> tuple[str, np.ndarray, bool]:
    """Minimise the worst relative violation, iterate by iterate: (status, last iterate, goals met)."""
    worst = math.inf
    for _ in range(PHASE_ONE_ITERATIONS):
        inner = InnerProblem(data, n, P, elastic=True, around=q)
        status = inner.solve()
        if status not in FEASIBLE or inner.s is None or inner.s.value is None or inner.q.value is None:
            return status, q, False
        s = float(inner.s.value)
        q = np.asarray(inner.q.value, float)
        if s <= 0:
            return status, q, True
        if s > PROGRESS * worst:
            return "not found (the worst violation settled above 0)", q, False
        worst = s
    return "not found (iterations exhausted)", q, False


def polished(data: SynthesisData, outcome: Outcome) -> Outcome:
    """``outcome`` with its second phase iterated to convergence from its Q (exact conditions), where
    that improves the measured objective."""
    if outcome.q is None or outcome.fir_length is None or outcome.objective is None or not data.exact_rows().size:
        return outcome
    t0 = time.perf_counter()
    P = closed_loop_for(data, outcome.candidate)
    _, q, _ = solve_length(data, P, outcome.fir_length, outcome.q, POLISH_ITERATIONS)
    if q is None:
        return outcome
    R, S = controller_of(data, P, q)
    objective = measure_objective(data, R, S, P)
    better = objective > outcome.objective if data.objective in MAXIMISED else objective < outcome.objective
    check = time_check(data, P, R, S)
    if not better or (outcome.meets_time_goals and not (check is None or goal_met(check[0]))):
        return outcome
    worst = objective if data.objective == "modulus_margin" else worst_modulus_margin(data, R, S)
    seconds = outcome.seconds + time.perf_counter() - t0
    return Outcome(outcome.candidate, outcome.fir_length, objective, worst, q, outcome.solver_status, seconds, check)
