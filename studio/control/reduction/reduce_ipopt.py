"""IPOPT (CasADi) on the controller-reduction criterion, the modulus margins as constraints."""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from studio.control.reduction.reduce_rst import GRID_SAFETY, Structure, Task

_OPTIONS: dict[str, Any] = {
    "ipopt.print_level": 0,
    "print_time": False,
    "ipopt.sb": "yes",
    "ipopt.max_iter": 200,
    "ipopt.tol": 1e-10,
    "ipopt.mu_strategy": "adaptive",
}
ACTIVE_FACTOR = 3.0  # a modulus constraint is kept where |1 + L| at the start is below this many targets


def refine_controller(
    task: Task, structure: Structure, start: np.ndarray, scale: np.ndarray
) -> tuple[np.ndarray, int, str]:
    """IPOPT from the GA's best genes ``start``: (free coefficients, iterations, IPOPT's status).

    The objective is the criterion squared (H2) or an epigraph variable (H-infinity) over the
    grid; |S + q^-d G R|^2 >= (GRID_SAFETY m)^2 |S|^2 on every model's grid (m the modulus target).
    """
    M_R, M_S, S0 = structure.matrices(task.w, task.sampling_time)
    x = ca.MX.sym("x", structure.size)
    c = x * ca.DM(scale)
    Rre, Rim = _linear(M_R, c[: structure.r_free])
    Sre, Sim = _linear(M_S, c[structure.r_free :])
    Sre, Sim = Sre + ca.DM(S0.real), Sim + ca.DM(S0.imag)
    full = task.full
    reference = float(task._norm(full[None, :])[0])
    G = ca.DM(task.target_response.real), ca.DM(task.target_response.imag)
    gap = _gap_squared(task.criterion, G, Rre, Rim, Sre, Sim, full) / reference**2
    constraints = []
    c0 = start * scale
    R0w, S0w = M_R @ c0[: structure.r_free], S0 + M_S @ c0[structure.r_free :]
    for model in task.models:
        g = model.response(task.w, task.sampling_time, task.delay)
        rows = _active(np.abs(1 + g * R0w / S0w), task.modulus)
        den_re, den_im = _den(
            (ca.DM(g.real[rows]), ca.DM(g.imag[rows])),
            Rre[rows.tolist()],
            Rim[rows.tolist()],
            Sre[rows.tolist()],
            Sim[rows.tolist()],
        )
        constraints.append(
            den_re**2
            + den_im**2
            - (GRID_SAFETY * task.modulus) ** 2 * (Sre[rows.tolist()] ** 2 + Sim[rows.tolist()] ** 2)
        )
    if task.integral_gain is not None:
        constraints.append(_integral_band(task, structure, c, c0))
    g_all = ca.vertcat(*constraints)
    if task.norm == "hinf":
        t = ca.MX.sym("t")
        variables, objective = ca.vertcat(x, t), t
        g_all = ca.vertcat(g_all, t - gap)
        x0 = np.concatenate([start, [float(np.max(_value(gap, x, start)))]])
    else:
        variables, objective = x, ca.dot(ca.DM(task.weights), gap)
        x0 = start
    nlp: dict[str, Any] = {"x": variables, "f": objective, "g": g_all}
    solver = ca.nlpsol("reduce", "ipopt", nlp, _OPTIONS)
    try:
        sol = solver(x0=x0, lbg=0.0, ubg=np.inf)
    except RuntimeError as exc:  # an evaluation error at the start: keep the GA's point
        return start * scale, 0, f"failed: {exc}".splitlines()[0]
    stats = solver.stats()
    genes = np.asarray(sol["x"]).ravel()[: structure.size]
    return genes * scale, int(stats["iter_count"]), str(stats["return_status"])


def _integral_band(task: Task, structure: Structure, c, c0: np.ndarray):
    """|N - K D| <= tol |K| |D| as two linear constraints (>= 0), N = R(1), D = (S/(1 - q^-1))(1),
    K the full design's integral gain, |D| = sign D D with the sign taken at the start."""
    R, S = structure.controllers(np.eye(structure.size))  # each free coefficient's R and S rows
    R1, S1 = structure.controllers(np.zeros((1, structure.size)))
    slope = np.arange(S.shape[1])
    N_of, D_of = R.sum(axis=1) - R1.sum(), -(S @ slope) + S1 @ slope  # the linear parts in c
    N = ca.dot(ca.DM(N_of), c) + float(R1.sum())
    D = ca.dot(ca.DM(D_of), c) - float((S1 @ slope)[0])
    sign = float(np.sign(-(structure.controllers(c0[None, :])[1] @ slope)[0]) or 1.0)
    assert task.integral_gain is not None
    K, tol = float(task.integral_gain), task.integral_tolerance
    gap = N - K * D
    return ca.vertcat(tol * abs(K) * sign * D - gap, tol * abs(K) * sign * D + gap)


def _active(distance: np.ndarray, modulus: float) -> np.ndarray:
    """The grid rows whose modulus constraint can bind: |1 + L| within ACTIVE_FACTOR targets at
    the start, and every local minimum of |1 + L| (where a peak of |Syp| may grow)."""
    d = np.nan_to_num(distance, nan=0.0)
    minima = np.r_[True, d[1:] <= d[:-1]] & np.r_[d[:-1] <= d[1:], True]
    return np.nonzero((d < ACTIVE_FACTOR * modulus) | minima)[0]


def _linear(M: np.ndarray, c) -> tuple:
    """Re and Im of M @ c (M complex, c symbolic)."""
    if M.shape[1] == 0:
        return ca.DM.zeros(M.shape[0]), ca.DM.zeros(M.shape[0])
    return ca.mtimes(ca.DM(M.real), c), ca.mtimes(ca.DM(M.imag), c)


def _den(G, Rre, Rim, Sre, Sim) -> tuple:
    """S + G R, real and imaginary parts."""
    gre, gim = G
    return Sre + gre * Rre - gim * Rim, Sim + gre * Rim + gim * Rre


def _gap_squared(criterion: str, G, Rre, Rim, Sre, Sim, full: np.ndarray):
    """|F_reduced - F_full|^2 on the grid, F = -R/den (input matching) or S/den (output)."""
    den_re, den_im = _den(G, Rre, Rim, Sre, Sim)
    fre, fim = ca.DM(full.real), ca.DM(full.imag)
    # F_r - F = (N - F den)/den with N = -R or S
    Nre, Nim = (-Rre, -Rim) if criterion == "input_matching" else (Sre, Sim)
    num_re = Nre - (fre * den_re - fim * den_im)
    num_im = Nim - (fre * den_im + fim * den_re)
    return (num_re**2 + num_im**2) / (den_re**2 + den_im**2)


def _value(expression, x, at: np.ndarray) -> np.ndarray:
    return np.asarray(ca.Function("f", [x], [expression])(at)).ravel()
