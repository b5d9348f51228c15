"""Gradient refinement of the GA's ROM with CasADi + IPOPT (the hybrid).

The decision variables are the ROM genes of :mod:`studio.reduction.rom` (log factor
coefficients and partial-fraction numerators), so every iterate is stable by construction:
that is the stability constraint. The optional DC-gain constraint is structural too.

**L1, by an exact method.** With the zero crossings t_k of e(t) = g(t) - g_r(t; x),

    L1(x) = sum_k s_k [E(t_{k+1}; x) - E(t_k; x)],   E = integral of e (closed form),

whose gradient is exactly sum_k s_k [dE(t_{k+1}) - dE(t_k)] (the crossings' motion drops out
because e(t_k) = 0) and whose Hessian adds the term 2 sum_k g_k g_k^T / |e'(t_k)|,
g_k = de(t_k)/dx, from the crossings' motion. Each round builds this model at the current x
(crossings and signs from the accurate evaluator), which matches L1's value, gradient and
Hessian there, and lets IPOPT minimise it inside a trust region; the step is accepted on the
*accurate* L1 and the region adapted, as in any trust-region method. Nothing is smoothed, so
nothing biases the optimum: at convergence the accurate gradient is zero, and
``gradient_norm`` reports it.

**ISE / H2**: IPOPT on sum_k w_k e(t_k)^2 with Gauss-Legendre nodes on panels short against
every mode (a smooth integrand: the rule is accurate to rounding), rebuilt and re-solved at
the new solution.

**H-infinity**: min gamma^2 subject to |E(j w_k)|^2 <= gamma^2 on a frequency grid refined
around the peak between rounds.
"""

from __future__ import annotations

import functools
import threading
import time
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from studio.plant.blocks import BlockModal
from studio.plant.realisation import block_realisation
from studio.reduction.fitness import hinf_grid
from studio.reduction.norms import ErrorSignal, adaptive_grid, automatic_horizon, gauss_panels, on_nodes, zero_crossings
from studio.reduction.rom import RomParametrisation
from studio.reduction.rom_casadi import frequency_response, impulse, step

MAX_ROUNDS = 40
HINF_ROUNDS = 8
ACTIVE_LIMIT = 1500  # above this many grid points the H-infinity epigraph keeps only the rows that can bind
ACTIVE_LEVEL = 0.3  # ... those where the start's error is within this fraction of its peak (and local maxima)
POLE_SPAN = 1e2  # ROM pole magnitudes kept within this factor of the HOM's slowest and fastest poles
MIN_DAMPING = 1e-6  # c1 = 2 zeta w of a quadratic factor kept above 2 MIN_DAMPING w_min
_IPOPT = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"}
_SOLVERS = threading.local()


@dataclass(frozen=True)
class RefineResult:
    genes: np.ndarray
    success: bool
    status: str
    iterations: int
    rounds: int
    seconds: float
    error: float
    gradient_norm: float | None
    history: tuple[float, ...] = ()  # accurate error at the start and after each accepted step


def refine(
    hom: BlockModal,
    rom: RomParametrisation,
    start: np.ndarray,
    criterion: str,
    accurate_error,
    max_iterations: int = 500,
    tolerance: float = 1e-10,
    horizon: float | None = None,
) -> RefineResult:
    """Refine ``start`` genes; ``accurate_error(genes)`` gives the accurate criterion value.

    ``hom`` is the (normalised, stable) block-modal system the ROM is fitted to.

    Never worse than the start: a step is kept only if it lowers the accurate error, and an
    IPOPT failure keeps the best point so far (``success`` False, ``status`` IPOPT's word).
    """
    t0 = time.perf_counter()
    method = _refine_l1 if criterion == "l1" else _refine_by_rounds
    history: list[float] = []

    def tracked(genes):
        value = accurate_error(genes)
        if not history or value < history[-1]:
            history.append(float(value))
        return value

    genes, status, iterations, rounds, grad = method(
        hom, rom, np.asarray(start, dtype=float), criterion, tracked, max_iterations, tolerance, horizon
    )
    return RefineResult(
        genes=genes,
        success=status in ("Solve_Succeeded", "Solved_To_Acceptable_Level"),
        status=status,
        iterations=iterations,
        rounds=rounds,
        seconds=time.perf_counter() - t0,
        error=float(accurate_error(genes)),
        gradient_norm=grad,
        history=tuple(history),
    )


def _refine_l1(hom, rom, x0, criterion, accurate_error, max_iterations, tolerance, horizon):
    current = np.clip(x0, *_bounds(rom, hom))
    err = accurate_error(current)
    radius, iterations, status, rounds = 0.5, 0, "Solve_Succeeded", 0
    for rounds in range(1, MAX_ROUNDS + 1):  # noqa: B007 -- the count of rounds run is returned
        model = _l1_model(hom, rom, current, horizon)
        lower = np.maximum(current - radius * (1 + np.abs(current)), model.lbx)
        upper = np.minimum(current + radius * (1 + np.abs(current)), model.ubx)
        solver = _l1_solver(rom, model.edges, max_iterations, tolerance)
        sol = solver(x0=current, lbx=lower, ubx=upper, p=model.parameters)
        stats = solver.stats()
        iterations += int(stats["iter_count"])
        if not stats["success"] and stats["return_status"] != "Maximum_Iterations_Exceeded":
            status = stats["return_status"]
            break
        candidate = np.asarray(sol["x"]).ravel()
        predicted = model.value - float(sol["f"])
        if predicted <= tolerance * err:
            break  # the model sees no descent left: stationary to tolerance
        new_err = accurate_error(candidate)
        ratio = (err - new_err) / predicted if np.isfinite(new_err) else -np.inf
        if ratio > 0.1:
            step = np.max(np.abs(candidate - current) / (1 + np.abs(current)))
            current, err = candidate, new_err
            if ratio > 0.75 and step > 0.9 * radius:
                radius *= 2
        else:
            radius /= 4
        if radius < 1e-12:
            break
    grad = _l1_model(hom, rom, current, horizon).gradient_norm
    return current, status, iterations, rounds, grad


@dataclass
class _L1Model:
    """The local model of L1 at ``genes``: the data of its NLP (``parameters``) and its value there."""

    edges: int
    parameters: np.ndarray
    value: float
    gradient_norm: float
    lbx: np.ndarray
    ubx: np.ndarray


def _l1_model(hom, rom, genes, horizon) -> _L1Model:
    e = _error(hom, rom, genes)
    T = automatic_horizon(e) if horizon is None else horizon
    crossings = zero_crossings(e, adaptive_grid(e, T))
    edges = np.concatenate([[0.0], crossings, [T]])
    mid = (edges[:-1] + edges[1:]) / 2
    signs = np.sign(e(mid))
    # curvature from the crossings' motion: 2 sum g g^T / |e'(t_k)|
    if crossings.size:
        g = _error_sensitivity(rom, genes, crossings)
        slope = np.abs(e.derivative(crossings))
        M = 2 * (g / np.maximum(slope, 1e-300)[:, None]).T @ g
    else:
        M = np.zeros((rom.genes, rom.genes))
    edges, signs = _padded(edges, signs)
    parameters = np.concatenate([edges, hom.integral(edges), signs, M.ravel(order="F"), genes])
    value, gradient = _l1_functions(rom, edges.size)[0](genes, parameters)
    lbx, ubx = _bounds(rom, hom)
    return _L1Model(
        edges=edges.size,
        parameters=parameters,
        value=float(value),
        gradient_norm=float(np.linalg.norm(np.asarray(gradient))),
        lbx=lbx,
        ubx=ubx,
    )


@functools.lru_cache(maxsize=64)
def _l1_functions(rom: RomParametrisation, edges: int):
    """L1's local model on ``edges`` time edges, as CasADi functions of (genes, data).

    The data are the edges, the HOM's step response there, the signs of the error between
    them, the curvature M (column-major) and the genes the model is centred on. Built once per
    size (see :func:`_padded`), so that a round does not build a new NLP.
    """
    x = ca.MX.sym("x", rom.genes)
    p = ca.MX.sym("p", 3 * edges - 1 + rom.genes * (rom.genes + 1))
    t, hom_step = p[:edges], p[edges : 2 * edges]
    signs = p[2 * edges : 3 * edges - 1]
    M = ca.reshape(p[3 * edges - 1 : 3 * edges - 1 + rom.genes**2], rom.genes, rom.genes)
    centre = p[3 * edges - 1 + rom.genes**2 :]
    E = hom_step - step(rom, x, t)
    l1 = ca.dot(signs, E[1:] - E[:-1])
    dx = x - centre
    f = l1 + 0.5 * ca.mtimes([dx.T, M, dx])
    return ca.Function("l1", [x, p], [l1, ca.gradient(l1, x)]), {"x": x, "p": p, "f": f}


def _padded(edges: np.ndarray, signs: np.ndarray, bucket: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Edges padded with the horizon, signs with 0, to a multiple of ``bucket``: the padded
    intervals are empty and weigh nothing, and few sizes of NLP are ever built."""
    extra = -edges.size % bucket
    return np.pad(edges, (0, extra), mode="edge"), np.pad(signs, (0, extra))


def _l1_solver(rom: RomParametrisation, edges: int, max_iterations: int, tolerance: float):
    """IPOPT on L1's local model, one per thread (a solver's statistics are those of its last call)."""
    solvers = _SOLVERS.__dict__.setdefault("l1", {})
    key = (rom, edges, max_iterations, tolerance)
    if key not in solvers:
        if len(solvers) >= 64:  # a campaign's plants each bring their own DC gain: keep the cache small
            solvers.clear()
        options: dict[str, Any] = {**_IPOPT, "ipopt.max_iter": max_iterations, "ipopt.tol": tolerance}
        solvers[key] = ca.nlpsol("l1_model", "ipopt", _l1_functions(rom, edges)[1], options)
    return solvers[key]


@functools.lru_cache(maxsize=8)
def _impulse_sensitivity(rom: RomParametrisation):
    """dg_r(t)/dx as a CasADi function of (genes, t)."""
    x = ca.SX.sym("x", rom.genes)
    t = ca.SX.sym("t")
    return ca.Function("dg", [x, t], [ca.jacobian(impulse(rom, x, t), x)])


def _error(hom: BlockModal, rom: RomParametrisation, genes) -> ErrorSignal:
    return ErrorSignal.of(hom - block_realisation(rom.transfer_function(genes)))


def _error_sensitivity(rom: RomParametrisation, genes, times) -> np.ndarray:
    """de(t)/dx = -dg_r(t)/dx, one row per time."""
    rows = _impulse_sensitivity(rom).map(times.size)(ca.repmat(ca.DM(genes), 1, times.size), ca.DM(times).T)
    return -np.asarray(rows).reshape(times.size, genes.size)


def _refine_by_rounds(hom, rom, x0, criterion, accurate_error, max_iterations, tolerance, horizon):
    current = np.clip(x0, *_bounds(rom, hom))
    err = accurate_error(current)
    iterations, status, rounds = 0, "not run", 0
    extra = np.zeros(0)  # H-infinity: peak frequencies of earlier candidates, kept in the grid
    for rounds in range(1, HINF_ROUNDS + 1 if criterion == "hinf" else 4):  # noqa: B007 -- returned
        if criterion == "hinf":
            nlp, lbx, ubx, lbg, ubg, xinit = _hinf_problem(hom, rom, current, extra)
        else:
            nlp, lbx, ubx, lbg, ubg, xinit = _ise_problem(hom, rom, current, horizon)
        solver = ca.nlpsol("refine", "ipopt", nlp, {**_IPOPT, "ipopt.max_iter": max_iterations, "ipopt.tol": tolerance})
        sol = solver(x0=xinit, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        stats = solver.stats()
        status = stats["return_status"]
        iterations += int(stats["iter_count"])
        if not stats["success"]:
            break
        candidate = np.asarray(sol["x"]).ravel()[: rom.genes]
        new_err = accurate_error(candidate)
        if criterion == "hinf":
            extra = np.concatenate([extra, _peak_neighbourhood(hom, rom.transfer_function(candidate))])
        if not np.isfinite(new_err) or new_err >= err:
            if criterion == "hinf":
                continue  # the grid missed the candidate's peak: retry with it included
            break
        improvement = (err - new_err) / err
        current, err = candidate, new_err
        if improvement < 1e-12:
            break
    return current, status, iterations, rounds, None


def _grid(hom: BlockModal, rom_tf, points: int) -> np.ndarray:
    lam = np.concatenate([hom.eigenvalues, rom_tf.poles()])
    return hinf_grid(lam[np.isfinite(lam)], points)


def _peak_neighbourhood(hom, rom_tf) -> np.ndarray:
    w = _grid(hom, rom_tf, 2000)
    k = int(np.argmax(np.abs(hom(1j * w) - rom_tf(1j * w))))
    return np.linspace(w[max(k - 2, 0)], w[min(k + 2, w.size - 1)], 50)


def _bounds(rom: RomParametrisation, hom: BlockModal) -> tuple[np.ndarray, np.ndarray]:
    """Box bounds on the genes: ROM poles within POLE_SPAN of the HOM's own range.

    Without them an H-infinity or L1 optimum can run off to a pole at 1e8 rad/s (a ROM that
    mimics a feedthrough), which no engineer would accept as a model of the plant.
    """
    mags = np.abs(hom.eigenvalues)
    lo_w, hi_w = float(mags.min()) / POLE_SPAN, float(mags.max()) * POLE_SPAN
    lower = np.full(rom.genes, -np.inf)
    upper = np.full(rom.genes, np.inf)
    for k in range(rom.quadratics):
        lower[2 * k], upper[2 * k] = np.log(2 * MIN_DAMPING * lo_w), np.log(2 * hi_w)  # c1
        lower[2 * k + 1], upper[2 * k + 1] = 2 * np.log(lo_w), 2 * np.log(hi_w)  # c0
    if rom.linear:
        lower[rom.order - 1], upper[rom.order - 1] = np.log(lo_w), np.log(hi_w)
    return lower, upper


def _ise_problem(hom, rom, genes, horizon):
    e = _error(hom, rom, genes)
    T = automatic_horizon(e) if horizon is None else horizon
    grid = adaptive_grid(e, T)
    nodes, weights = gauss_panels(np.unique(np.concatenate([grid[::12], grid[-1:]])))
    g_hom = on_nodes(hom.impulse, nodes)
    x = ca.MX.sym("x", rom.genes)
    err = ca.DM(g_hom) - impulse(rom, x, ca.DM(nodes))
    lbx, ubx = _bounds(rom, hom)
    return {"x": x, "f": ca.dot(ca.DM(weights), err**2)}, lbx, ubx, [], [], np.clip(genes, lbx, ubx)


def _hinf_problem(hom, rom, genes, extra):
    rom_tf = rom.transfer_function(genes)
    w = np.unique(np.concatenate([_grid(hom, rom_tf, 600), _peak_neighbourhood(hom, rom_tf), extra]))
    G = hom(1j * w)
    if w.size > ACTIVE_LIMIT:
        # IPOPT's cost grows much faster than the number of dense epigraph rows (0.5 s per iteration
        # at 2800 rows): keep the rows that can bind, those near the peak, every local maximum of
        # the error (a resonance that may rise) and the earlier peaks' neighbourhoods; a candidate
        # whose true peak lies elsewhere fails the accurate check and the next round adds it
        e = np.abs(G - rom_tf(1j * w))
        keep = e >= ACTIVE_LEVEL * np.max(e)
        keep[1:-1] |= (e[1:-1] >= e[:-2]) & (e[1:-1] >= e[2:])
        keep |= np.isin(w, extra)
        w, G = w[keep], G[keep]
    x = ca.MX.sym("x", rom.genes)
    gamma2 = ca.MX.sym("gamma2")
    re, im = frequency_response(rom, x, ca.DM(w))
    mag2 = (ca.DM(G.real) - re) ** 2 + (ca.DM(G.imag) - im) ** 2
    lbx, ubx = _bounds(rom, hom)
    start = np.concatenate([np.clip(genes, lbx, ubx), [np.max(np.abs(G - rom_tf(1j * w))) ** 2]])
    return (
        {"x": ca.vertcat(x, gamma2), "f": gamma2, "g": gamma2 - mag2},
        np.concatenate([lbx, [0.0]]),
        np.concatenate([ubx, [np.inf]]),
        np.zeros(w.size),
        np.full(w.size, np.inf),
        start,
    )
