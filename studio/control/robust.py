"""Robust pole placement: Youla-Kucera refinement of a central RST design, by convex optimisation.

Around a central (R0, S0) placing P on the design model (A, B),

    R = R0 + A H_S H_R Q,   S = S0 - q^-d B H_S H_R Q,   Q = q_0 + q_1 q^-1 + ... (FIR)

keeps A S + q^-d B R = P for every Q, and keeps the fixed parts (the integrator). On a
frequency grid the sensitivities are affine in q, so these are second-order-cone constraints:

* modulus margin on the design model:   |Syp| <= 1/dM
* delay margin on the design model:     |Typ| |e^{-jw tau} - 1| <= 1
* modulus margin on the HOM:            dM |Syp| + |Typ Delta| <= 1,  Delta = G_HOM/G_ROM - 1
  (then |1 + L_HOM| >= |1 + L| (1 - |Typ Delta|) >= dM, and |Typ Delta| < 1 keeps the HOM loop
  stable, both models being stable)
* delay margin on the HOM:              |Typ| (|1 + Delta| |e^{-jw tau} - 1| + |Delta|) <= 1
  (|T_HOM| <= |Typ||1 + Delta|/(1 - |Typ Delta|))
* optionally |Sup| <= Sup_max.

The objective is the peak of |Sup| (actuator effort and noise amplification). The result is
checked afterwards on a grid ten times denser and through the HOM's closed-loop poles.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from studio.control import polynomials as poly
from studio.control.margins import frequency_grid
from studio.control.rst import RST, reference_model
from studio.errors import NumericalError, ProblemError
from studio.model.rules import delay_target
from studio.plant.sampled import SampledStateSpace
from studio.problem.schema import RobustDesign


@dataclass(frozen=True)
class RobustResult:
    controller: RST
    Q: np.ndarray
    status: str
    solver: str
    seconds: float
    sup_peak_db: float
    grid_points: int


def robust_design(
    central: RST,
    spec: RobustDesign,
    A,
    B,
    hom: SampledStateSpace,
    delay: int,
    sampling_time: float,
    where: str,
) -> RobustResult:
    """Solve the convex Youla-Kucera problem around ``central`` (``hom``: the sampled HOM, for
    ``hom_robustness``; its response comes from the state space, never from coefficients)."""
    t0 = time.perf_counter()
    tau = delay_target(sampling_time, spec.delay_margin)
    dM = spec.modulus_margin
    poles_for_grid = np.concatenate([hom.poles, poly.roots_z(A), poly.roots_z(central.P)])
    w = frequency_grid(sampling_time, poles_for_grid, points=spec.grid_points)
    w = w[w > 0]
    fr = lambda p: poly.frequency_response(p, w, sampling_time)  # noqa: E731

    HSR = poly.mul(central.H_S, central.H_R)
    P = fr(central.P)
    AS0, BR0 = fr(poly.mul(A, central.S)), fr(poly.shift(poly.mul(B, central.R), delay))
    AR0 = fr(poly.mul(A, central.R))
    n = spec.fir_length
    qbasis = np.exp(-1j * np.outer(w * sampling_time, np.arange(n)))  # e^{-j w Ts k}
    ABH = fr(poly.shift(poly.mul(A, B, HSR), delay))  # q^-d A B H_S H_R
    AAH = fr(poly.mul(A, A, HSR))

    q = cp.Variable(n)
    gamma = cp.Variable()

    def affine(constant, coefficient):
        """(re, im) of (constant + coefficient * Q(e^{-jw}))/P as cvxpy expressions."""
        c0 = constant / P
        c1 = (coefficient / P)[:, None] * qbasis
        return c0.real + c1.real @ q, c0.imag + c1.imag @ q

    def modulus(parts):
        return cp.norm(cp.vstack(parts), 2, axis=0)

    syp = modulus(affine(AS0, -ABH))
    typ = modulus(affine(BR0, ABH))
    sup = modulus(affine(-AR0, -AAH))
    delay_gap = np.abs(np.exp(-1j * w * tau) - 1)
    constraints = {
        "modulus margin on the design model": syp <= 1 / dM,
        "delay margin on the design model": cp.multiply(delay_gap, typ) <= 1,
        "actuator effort (Sup peak)": sup <= gamma,
    }
    if spec.hom_robustness:
        G_rom = fr(poly.shift(B, delay)) / fr(A)
        G_hom = hom.frequency_response(w) * np.exp(-1j * w * sampling_time * delay)
        Delta = G_hom / G_rom - 1
        constraints["modulus margin on the HOM"] = dM * syp + cp.multiply(np.abs(Delta), typ) <= 1
        constraints["delay margin on the HOM"] = cp.multiply(np.abs(1 + Delta) * delay_gap + np.abs(Delta), typ) <= 1
    if spec.sup_max_db is not None:
        constraints["Sup bound"] = sup <= 10 ** (spec.sup_max_db / 20)

    problem = cp.Problem(cp.Minimize(gamma), list(constraints.values()))
    try:
        problem.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as exc:
        raise NumericalError(f"{where}: the conic solver failed: {exc}", status="solver_error") from None
    if problem.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        culprit = _infeasible_constraint(constraints, gamma)
        raise ProblemError(
            f"{where}: robust problem infeasible with Q of length {n}: the constraint that cannot be met is "
            f"'{culprit}' (got modulus_margin={dM}, delay_margin={tau:g} s)"
        )
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise NumericalError(f"{where}: cvxpy status {problem.status}", status=problem.status)
    Q = np.asarray(q.value, float)
    R = poly.add(central.R, poly.mul(A, HSR, Q))
    S = poly.add(central.S, -poly.shift(poly.mul(B, HSR, Q), delay))
    Am, Bm = reference_model(spec.tracking, sampling_time) if spec.tracking is not None else (central.Am, central.Bm)
    controller = RST(
        R=R,
        S=S,
        T=central.T,
        P=central.P,
        Am=Am,
        Bm=Bm,
        H_S=central.H_S,
        H_R=central.H_R,
        design_model=central.design_model,
        bezout_residual=central.bezout_residual,
        condition_number=central.condition_number,
    )
    return RobustResult(
        controller=controller,
        Q=Q,
        status=problem.status,
        solver=problem.solver_stats.solver_name,
        seconds=time.perf_counter() - t0,
        sup_peak_db=float(20 * np.log10(float(gamma.value))),  # type: ignore[arg-type]
        grid_points=w.size,
    )


def _infeasible_constraint(constraints: dict, gamma) -> str:
    """The first constraint, in order, whose addition makes the feasibility problem infeasible."""
    kept = []
    for name, c in constraints.items():
        kept.append(c)
        trial = cp.Problem(cp.Minimize(0), kept)
        try:
            trial.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            return name
        if trial.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            return name
    return "the combination of all constraints"
