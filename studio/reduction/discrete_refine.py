"""IPOPT refinement of a discrete ROM (CasADi): the hybrid's second half for discrete plants.

The variables are the genes of :class:`~studio.reduction.discrete_rom.DiscreteParametrisation`, so every
iterate is stable. The ROM's sequence comes from each factor's two-term recurrence, stepped by a
CasADi ``mapaccum`` (one small function evaluated N times, not an N-deep expression graph).

* ``l1``: the epigraph min sum t_k subject to -t_k <= h_k - ĥ_k(x) <= t_k: the exact l1 of the
  sequence over the horizon (nothing smoothed);
* ``h2``/``ise``: min sum (h_k - ĥ_k(x))^2;
* ``hinf``: min γ subject to |E(e^{jθ_i})|^2 <= γ on a grid packed at the poles' angles, the
  accurate peak's angle added between rounds.

A result is kept only where the accurate criterion improves on the start.
"""

from __future__ import annotations

import functools
import time
from typing import Any

import casadi as ca
import numpy as np

from studio.reduction.discrete_rom import GENE_BOUND, DiscreteFitness, DiscreteParametrisation, unit_circle_grid
from studio.reduction.refine import RefineResult

MAX_REFINE_SAMPLES = 6000  # the NLP's horizon (the accurate criterion judges the whole sequence)
HINF_ROUNDS = 4
ACTIVE_LEVEL = 0.5
_IPOPT: dict[str, Any] = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "expand": True}


def refine_discrete(
    fitness: DiscreteFitness, start: np.ndarray, accurate_error, max_iterations: int = 300
) -> RefineResult:
    """Refine ``start`` on ``fitness``'s HOM; ``accurate_error(genes)`` judges every outcome."""
    t0 = time.perf_counter()
    rom = fitness.rom
    start = np.clip(np.asarray(start, float), -GENE_BOUND, GENE_BOUND)
    best, best_error = start, float(accurate_error(start))
    history = [best_error]
    status, iterations, rounds, misses = "Not_Run", 0, 0, 0
    rows = np.empty(0)  # H-infinity: the epigraph's rows, grown each round by the last candidate's active rows
    for _ in range(HINF_ROUNDS if fitness.criterion == "hinf" else 1):
        rounds += 1
        if fitness.criterion == "hinf":
            rows = np.union1d(rows, _active(fitness, rom, best, fitness.angles))
            solver = _hinf_solver(rom, rows.size, max_iterations)
            lbx, ubx = _gene_bounds(rom)
            peak = fitness(np.atleast_2d(best))[0]
            sol = solver(
                x0=np.r_[best, peak**2], p=_row_data(fitness, rows), lbx=np.r_[lbx, 0.0], ubx=np.r_[ubx, np.inf],
                lbg=-np.inf, ubg=0.0,
            )  # fmt: skip
        else:
            h = fitness.sequence[:MAX_REFINE_SAMPLES]
            solver, sequence = _sequence_solver(rom, fitness.criterion, h.size, max_iterations)
            w0, lbw, ubw, lbg, ubg = _sequence_bounds(rom, fitness.criterion, sequence, best, h)
            sol = solver(x0=w0, p=h, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg)
        stats = solver.stats()
        status, iterations = str(stats.get("return_status", "")), iterations + int(stats.get("iter_count", 0))
        genes = np.asarray(sol["x"]).ravel()[: rom.genes]
        value = float(accurate_error(genes))
        if np.isfinite(value) and value < best_error:
            best, best_error = genes, value
            history.append(value)
            misses = 0
        else:
            misses += 1
        if fitness.criterion != "hinf" or misses == 2:  # two rounds in a row without a better ROM: done
            break
        # where the candidate (kept or not) peaks: its active rows and its own peak join the next round's
        peak = _peak_angle(fitness, rom, genes)
        rows = np.union1d(rows, _active(fitness, rom, genes, fitness.angles))
        rows = np.union1d(rows, (peak + np.linspace(-1e-3, 1e-3, 5)).clip(0, np.pi))
    return RefineResult(
        genes=best,
        success=status in ("Solve_Succeeded", "Solved_To_Acceptable_Level"),
        status=status,
        iterations=iterations,
        rounds=rounds,
        seconds=time.perf_counter() - t0,
        error=best_error,
        gradient_norm=None,
        history=tuple(history),
    )


def _gene_bounds(rom: DiscreteParametrisation) -> tuple[np.ndarray, np.ndarray]:
    lbx, ubx = np.full(rom.genes, -np.inf), np.full(rom.genes, np.inf)
    lbx[: rom.order], ubx[: rom.order] = -GENE_BOUND, GENE_BOUND
    return lbx, ubx


@functools.lru_cache(maxsize=64)
def _hinf_solver(rom: DiscreteParametrisation, rows: int, max_iterations: int):
    """min γ subject to |E(e^{jθ_i})|² <= γ on ``rows`` angles, one row's expression mapped over
    them (the rows' data, cos θ, sin θ, cos 2θ, sin 2θ and G(e^{jθ}), is the parameter p)."""
    x, gamma, w = ca.MX.sym("x", rom.genes), ca.MX.sym("gamma"), ca.MX.sym("w", 6)
    row = ca.Function("row", [x, w], [_row_error2(rom, x, w)])
    data = ca.MX.sym("p", 6, rows)
    e2 = row.map(rows)(ca.repmat(x, 1, rows), data)
    problem = {"x": ca.vertcat(x, gamma), "p": ca.vec(data), "f": gamma, "g": e2.T - gamma}
    # quasi-Newton: the exact Hessian of hundreds of rows' constraints costs more to build than it saves
    options = {**_IPOPT, "ipopt.max_iter": max_iterations, "ipopt.hessian_approximation": "limited-memory"}
    return ca.nlpsol("refine", "ipopt", problem, options)


def _row_data(fitness: DiscreteFitness, angles: np.ndarray) -> np.ndarray:
    """The H-infinity rows' parameter: per angle cos θ, sin θ, cos 2θ, sin 2θ, Re G, Im G (column-major)."""
    g = fitness.hom(np.exp(1j * angles))
    data = np.vstack([np.cos(angles), np.sin(angles), np.cos(2 * angles), np.sin(2 * angles), g.real, g.imag])
    return data.ravel(order="F")


@functools.lru_cache(maxsize=32)
def _sequence_solver(rom: DiscreteParametrisation, criterion: str, samples: int, max_iterations: int):
    """IPOPT on the sequence criterion with the HOM's sequence as the parameter p: built once per
    ROM structure and horizon (every start, and every run on the same plant, reuses it)."""
    x = ca.MX.sym("x", rom.genes)
    h = ca.MX.sym("h", samples)
    y = _sequence(rom, x, samples)
    if criterion == "l1":  # the epigraph: -t <= y - h <= t
        t = ca.MX.sym("t", samples)
        gap = y - h
        problem = {"x": ca.vertcat(x, t), "p": h, "f": ca.sum1(t), "g": ca.vertcat(gap + t, t - gap)}
    else:
        problem = {"x": x, "p": h, "f": ca.sumsqr(y - h), "g": ca.MX(0, 1)}
    solver = ca.nlpsol("refine", "ipopt", problem, {**_IPOPT, "ipopt.max_iter": max_iterations})
    return solver, ca.Function("y", [x], [y])


def _sequence_bounds(rom: DiscreteParametrisation, criterion: str, sequence, start, h):
    lbx, ubx = _gene_bounds(rom)
    if criterion == "l1":
        gap = np.asarray(sequence(start)).ravel() - h
        w0 = np.r_[start, np.abs(gap) + 1e-12]
        return w0, np.r_[lbx, np.zeros(h.size)], np.r_[ubx, np.full(h.size, np.inf)], 0.0, np.inf
    return start, lbx, ubx, np.zeros(0), np.zeros(0)


def _factors(rom: DiscreteParametrisation, x):
    """(a1, a0, b1, b0) per factor as CasADi expressions (a linear factor: a0 = 0, b1 = 0)."""
    q = rom.quadratics
    k = [ca.tanh(x[i]) for i in range(rom.order)]
    beta = [x[rom.order + i] for i in range(rom.genes - rom.order)]
    a1: list[Any] = []
    a0: list[Any] = []
    b1: list[Any] = []
    b0: list[Any] = []
    for i in range(q):
        a0.append(k[2 * i + 1])
        a1.append(k[2 * i] * (1 + k[2 * i + 1]))
        b1.append(beta[2 * i] if 2 * i < len(beta) else None)
        b0.append(beta[2 * i + 1] if 2 * i + 1 < len(beta) else None)
    if rom.linear:
        a1.append(-k[-1])
        a0.append(0)
        b1.append(0)
        b0.append(beta[-1] if rom.dc_gain is None else None)
    if rom.dc_gain is not None:  # the last numerator gene is set by G_r(1) = dc_gain
        last = len(a1) - 1
        if b1[last] is None:
            b1[last] = 0
        rest = sum((b1[i] + b0[i]) / (1 + a1[i] + a0[i]) for i in range(last))
        b0[last] = (rom.dc_gain - rest) * (1 + a1[last] + a0[last]) - b1[last]
    return a1, a0, b1, b0


def _sequence(rom: DiscreteParametrisation, x, samples: int):
    """ĥ_1 ... ĥ_samples of the ROM's genes ``x``, by mapaccum over one recurrence step."""
    a1, a0, b1, b0 = _factors(rom, x)
    f = len(a1)
    state = ca.MX.sym("s", 2 * f)
    coef = ca.MX.sym("c", 2 * f)
    nxt = [coef[i] * state[i] + coef[f + i] * state[f + i] for i in range(f)]
    step = ca.Function("step", [state, coef], [ca.vertcat(*nxt, state[:f]), ca.sum1(state[f:])])
    run = step.mapaccum("run", samples)
    # h_1 = b1, h_2 = b0 - a1 b1 of a quadratic; h_1 = b, h_2 = p b of the linear factor (last)
    h1 = [b0[i] if rom.linear and i == f - 1 else b1[i] for i in range(f)]
    h2 = [b0[i] - a1[i] * b1[i] for i in range(f)]
    c = ca.vertcat(*[-a for a in a1], *[-a for a in a0])
    s0 = ca.vertcat(*h2, *h1)
    _, out = run(s0, ca.repmat(c, 1, samples))
    return out.T


def _row_error2(rom: DiscreteParametrisation, x, w):
    """|G(e^{jθ}) - G_r(e^{jθ})|² at one angle, in real arithmetic (``w``: that row's data)."""
    a1, a0, b1, b0 = _factors(rom, x)
    c, s, c2, s2 = w[0], w[1], w[2], w[3]
    re, im = w[4], w[5]
    for i in range(len(a1)):
        nr, ni = b1[i] * c + b0[i], b1[i] * s
        dr, di = c2 + a1[i] * c + a0[i], s2 + a1[i] * s
        den = dr**2 + di**2
        re = re - (nr * dr + ni * di) / den
        im = im - (ni * dr - nr * di) / den
    return re**2 + im**2


def _active(fitness: DiscreteFitness, rom: DiscreteParametrisation, start, angles) -> np.ndarray:
    """The grid rows that can bind: the start's error within ACTIVE_LEVEL of its peak, its local
    maxima, and a coarse uniform grid that keeps the rest in view."""
    system = rom.system(start)
    z = np.exp(1j * angles)
    err = np.abs(fitness.hom(z) - system(z))
    peaks = np.flatnonzero((err[1:-1] >= err[:-2]) & (err[1:-1] >= err[2:])) + 1
    keep = (err >= ACTIVE_LEVEL * err.max()) | np.isin(np.arange(err.size), peaks)
    keep[:: max(angles.size // 60, 1)] = True
    return angles[keep]


def _peak_angle(fitness: DiscreteFitness, rom: DiscreteParametrisation, genes) -> float:
    system = rom.system(genes)
    theta = unit_circle_grid(np.concatenate([fitness.hom.eigenvalues, system.eigenvalues]), 4000)
    z = np.exp(1j * theta)
    return float(theta[np.argmax(np.abs(fitness.hom(z) - system(z)))])
