"""Robust pole placement: Youla-Kucera refinement of a central RST design, by convex optimisation.

Around a central (R0, S0) placing P on the design model (A, B),

    R = R0 + A H_S H_R Q,   S = S0 - q^-d B H_S H_R Q,   Q = q_0 + q_1 q^-1 + ... (FIR)

keeps A S + q^-d B R = P for every Q, and keeps the fixed parts (the integrator). This is the
synthesis's inner problem for one P and one FIR length (:mod:`studio.control.synthesis.inner`): the
modulus and delay margins and the |Sup| bound on the design model are second-order cones on a
frequency grid; on every model of ``robust_over`` (the HOM by default) they hold on that model's
own closed loop, by the convex-concave procedure of :mod:`studio.control.synthesis.model_conditions`
from a controller that stabilises every model. The objective is the peak of |Sup| on the design
model (actuator effort and noise amplification). The result is checked afterwards on a grid ten
times denser and through each model's closed-loop poles.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.margins import frequency_grid
from studio.control.design.rst import RST, reference_model
from studio.control.synthesis.grid_rounds import GRID_ALLOWANCE, ROUNDS, Goals, missed_frequencies
from studio.control.synthesis.inner import FEASIBLE, POLISH_ITERATIONS, InnerProblem, controller_of, solve_length
from studio.control.synthesis.objectives import measure_objective
from studio.control.synthesis.synthesis_data import SynthesisData, plant_response
from studio.control.synthesis.templates import Template
from studio.errors import NumericalError, ProblemError
from studio.model.rules import delay_target
from studio.plant.sampled import SampledStateSpace
from studio.problem.schema import RobustDesign

CONSTRAINT_NAMES = {
    "modulus_margin": "modulus margin",
    "delay_margin": "delay margin",
    "sup_max_db": "Sup bound",
}


@dataclass(frozen=True)
class RobustResult:
    controller: RST
    Q: np.ndarray
    status: str
    solver: str
    seconds: float
    sup_peak_db: float
    grid_points: int
    robust_over: tuple[str, ...] = ()


def robust_over_of(spec: RobustDesign) -> list[str]:
    """The models the margins hold on besides the design model."""
    if spec.robust_over is not None:
        return list(spec.robust_over)
    return ["hom"] if spec.hom_robustness else []


def robust_design(
    central: RST,
    spec: RobustDesign,
    A,
    B,
    hom: SampledStateSpace,
    delay: int,
    sampling_time: float,
    where: str,
    models: dict | None = None,
) -> RobustResult:
    """Solve the Youla-Kucera problem around ``central``.

    ``hom`` is the sampled HOM (its loop from the state space where ``models`` has no
    coefficients for it); ``models`` maps the other names ``robust_over`` may give to (A, B) or
    a sampled state space.
    """
    t0 = time.perf_counter()
    names = robust_over_of(spec)
    plants = _plants(names, {"hom": hom} | dict(models or {}), where)
    data = _data(central, spec, A, B, delay, sampling_time, names, plants)
    n = spec.fir_length
    _refuse_design_model_infeasible(data, central.P, n, spec, where)
    with np.errstate(all="ignore"):
        status, q, _ = _solved(data, central.P, n, where)
        if q is not None:
            data, q = _between_points(data, central, spec, (A, B, delay, sampling_time, names, plants), q, where)
    if q is None:
        raise ProblemError(
            f"{where}.robust_over: not found (got {names!r}): with Q of length {n} the convex-concave procedure on "
            f"each model's own loop stopped without meeting the margins ({status}; modulus_margin="
            f"{spec.modulus_margin}, delay_margin={delay_target(sampling_time, spec.delay_margin):g} s); a longer Q (fir_length) or another "
            "central design may have one, this is not a proof",
            key=f"{where}.robust_over",
        )
    R, S = controller_of(data, central.P, q)
    Am, Bm = reference_model(spec.tracking, sampling_time) if spec.tracking is not None else (central.Am, central.Bm)
    return RobustResult(
        controller=replace(central, R=R, S=S, Am=Am, Bm=Bm),
        Q=q,
        status=status,
        solver="CLARABEL",
        seconds=time.perf_counter() - t0,
        sup_peak_db=measure_objective(data, R, S, central.P),  # the objective: the design model's |Sup| peak, dB
        grid_points=data.w.size,
        robust_over=tuple(names),
    )


def _plants(names: list[str], available: dict, where: str) -> list:
    out = []
    for name in names:
        if name not in available:
            raise ProblemError(
                f"{where}.robust_over: a robust design holds its margins on named models only: one of "
                f"{sorted(available)} (got {name!r}; scenario plants: a synthesis design)",
                key=f"{where}.robust_over",
            )
        out.append(available[name])
    return out


def _between_points(data: SynthesisData, central: RST, spec: RobustDesign, problem: tuple, q, where: str):
    """The solution re-solved, a few rounds at most, with the frequencies where a margin dips between the
    grid's points added to the grid (as a synthesis's chosen controller is)."""
    goals = Goals(spec.modulus_margin, delay_target(problem[3], spec.delay_margin), _templates(spec))
    for _ in range(ROUNDS):
        added = missed_frequencies(data, *controller_of(data, central.P, q), goals)
        if not added.size:
            break
        finer = _data(central, spec, *problem, w=np.unique(np.concatenate([data.w, added])))
        _, again, _ = _solved(finer, central.P, spec.fir_length, where, start=q)
        if again is None:
            break
        data, q = finer, again
    return data, q


def _templates(spec: RobustDesign) -> tuple[Template, ...]:
    return (Template("sup_max_db", "Sup", float(spec.sup_max_db)),) if spec.sup_max_db is not None else ()


def _data(central: RST, spec: RobustDesign, A, B, delay, ts, names, plants, *, w=None) -> SynthesisData:
    """The problem as the synthesis's inner problem takes it, the margins tightened by the grid's allowance."""
    A, B = np.asarray(A, float), np.asarray(B, float)
    if w is None:
        poles = [poly.roots_z(A), poly.roots_z(central.P)]
        poles += [p.poles if isinstance(p, SampledStateSpace) else poly.roots_z(p[0]) for p in plants]
        w = frequency_grid(ts, np.concatenate(poles), points=spec.grid_points)
        w = w[w > 0]
    G = plant_response((A, B), w, ts, delay)
    deltas = [plant_response(p, w, ts, delay) / G - 1 for p in plants]
    return SynthesisData(
        A=A,
        B=B,
        delay=delay,
        sampling_time=ts,
        H_S=np.asarray(central.H_S, float),
        H_R=np.asarray(central.H_R, float),
        w=w,
        modulus_margin=spec.modulus_margin * (1 + GRID_ALLOWANCE),
        delay_margin=delay_target(ts, spec.delay_margin) * (1 + GRID_ALLOWANCE),
        templates=tuple(t.tightened(1 + GRID_ALLOWANCE) for t in _templates(spec)),
        objective="sup_peak",
        labels=tuple(names),
        delta=np.array(deltas) if deltas else np.zeros((0, w.size), complex),
        hom_polynomials=(A, B),
        hom_response=None,
        fir_lengths=(spec.fir_length,),
        conditions="exact",
        plants=tuple(plants),
        scenario_rows=tuple(False for _ in names),
    )


def _solved(data: SynthesisData, P, n: int, where: str, start=None):
    import cvxpy as cp

    try:
        return solve_length(data, P, n, start, POLISH_ITERATIONS)
    except cp.error.SolverError as exc:
        raise NumericalError(f"{where}: the conic solver failed: {exc}", status="solver_error") from None


def _refuse_design_model_infeasible(data: SynthesisData, P, n: int, spec: RobustDesign, where: str) -> None:
    """The design model's own constraints alone are one convex problem: infeasible there is a proof (for
    this FIR length), and the elastic problem's largest multiplier names the constraint."""
    import cvxpy as cp

    inner = InnerProblem(data.restricted([]), n, P, elastic=True)
    try:
        status = inner.solve()
        if status == "solver_error":
            inner.problem.solve(solver=cp.CLARABEL)  # raises the solver's own message
    except cp.error.SolverError as exc:
        raise NumericalError(f"{where}: the conic solver failed: {exc}", status="solver_error") from None
    if status not in FEASIBLE or inner.s is None or inner.s.value is None:
        raise NumericalError(f"{where}: cvxpy status {status}", status=status)
    if float(inner.s.value) <= 1e-7:
        return
    goal, best = "modulus_margin", -1.0
    for (name, place), con in inner.constraints.items():
        if place != "design" or con.dual_value is None:
            continue
        dual = float(np.max(np.asarray(con.dual_value, float)))
        if dual > best:
            goal, best = name, dual
    raise ProblemError(
        f"{where}: robust problem infeasible with Q of length {n}: the constraint that cannot be met is "
        f"'{CONSTRAINT_NAMES[goal]} on the design model' (got modulus_margin={spec.modulus_margin}, "
        f"delay_margin={delay_target(data.sampling_time, spec.delay_margin):g} s)"
    )
