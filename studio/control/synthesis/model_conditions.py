"""Each model's own closed loop in the convex designs, by a convex-concave procedure.

Every controller of the search is R = R0 + A H_S H_R Q, S = S0 - q^-d B H_S H_R Q, affine in
Q's coefficients q. On a model M of ``robust_over`` (frequency response G_M) the loop's return
difference is N_M / S with N_M = S + G_M R, affine in q too, and the goals read

    |N_M| >= dM |S|                    (|1 + L_M| >= dM)
    |N_M| >= g(w) |G_M R|              (delay margin tau: g = 2 sin(min(w tau, pi)/2))
    |N_M| >= |S| / b, |R| / b, |G_M R| / b   (|Syp_M|, |Sup_M|, |Typ_M| <= b on a template's band)

Each is the complement of a convex set. Around an iterate q^k, with N^k = N_M(q^k),
Re(conj(N^k) N_M) / |N^k| <= |N_M| is linear in q and equal to |N_M| at q^k, so each condition
with it in place of |N_M| is convex, implies the true one and holds at q^k when the true one
does: the iterates stay feasible and the objective never worsens (a convex-concave
procedure). Re(conj(N^k) N_M) > 0 on the whole circle also keeps N_M's winding number, so a
model whose loop the start stabilises stays stabilised from one iterate to the next (checked
exactly on the model's closed-loop poles at the end, as every design is).

Here the conditions are divided by |N^k|, so that the linear side is 1 at q^k and a slack is
a relative violation.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.closed_loop import closed_loop_radii, polynomial_radii
from studio.control.analysis.loop_system import padded
from studio.control.synthesis.synthesis_data import SynthesisData

ROTATION_FLOOR = 0.1  # Re(conj(N^k) N)/|N^k|^2 >= this: N may turn less than 84 degrees per iterate
TINY = 1e-12


def controller_parts(data: SynthesisData, sol, n: int, P) -> tuple[tuple, tuple, np.ndarray]:
    """(S/P, R/P) on the grid as (constant, coefficient of Q) pairs, and Q's basis e^{-jw Ts k}."""
    fr = lambda p: poly.frequency_response(p, data.w, data.sampling_time)  # noqa: E731
    HSR = poly.mul(data.H_S, data.H_R)
    Pw = fr(P)
    S_part = (fr(sol.S) / Pw, -fr(poly.shift(poly.mul(data.B, HSR), data.delay)) / Pw)
    R_part = (fr(sol.R) / Pw, fr(poly.mul(data.A, HSR)) / Pw)
    basis = np.exp(-1j * np.outer(data.w * data.sampling_time, np.arange(n)))
    return S_part, R_part, basis


def return_differences(data: SynthesisData, S_part, R_part, basis, q) -> np.ndarray:
    """N_M / P = (S + G_M R) / P on the grid for every model (rows), at Q = q."""
    Qw = basis @ np.asarray(q, float)
    G_M = data.model_responses()
    return (S_part[0] + S_part[1] * Qw)[None, :] + G_M * (R_part[0] + R_part[1] * Qw)[None, :]


class Cones:
    """The inner problem's only cones, two per frequency: sigma >= |S/P| / c_S, rho >= |R/P| / c_R.

    c_S and c_R are |S/P| and |R/P| at the linearisation point, so that sigma and rho are near 1
    about it (the solver's scaling); every goal is then linear in them.
    """

    def __init__(self, q, S_part, R_part, basis, around):
        import cvxpy as cp

        Qk = basis @ np.asarray(around, float)
        self.c_S = np.maximum(np.abs(S_part[0] + S_part[1] * Qk), TINY)
        self.c_R = np.maximum(np.abs(R_part[0] + R_part[1] * Qk), TINY)
        self.sigma, self.rho = cp.Variable(Qk.size), cp.Variable(Qk.size)

        def modulus(part, scale):
            c0, c1 = part[0] / scale, (part[1] / scale)[:, None] * basis
            return cp.norm(cp.vstack([c0.real + c1.real @ q, c0.imag + c1.imag @ q]), 2, axis=0)

        self.constraints = (modulus(S_part, self.c_S) <= self.sigma, modulus(R_part, self.c_R) <= self.rho)

    def S(self, weight):
        """An upper bound on weight |S/P|, affine in sigma."""
        import cvxpy as cp

        return cp.multiply(weight * self.c_S, self.sigma)

    def R(self, weight):
        """An upper bound on weight |R/P|, affine in rho."""
        import cvxpy as cp

        return cp.multiply(weight * self.c_R, self.rho)


def exact_constraints(data: SynthesisData, q, cones: Cones, S_part, R_part, basis, around, slack: Any) -> dict:
    """The linearised conditions of every exact model around ``around``: (goal, model index) -> constraint.

    ``q`` is the cvxpy variable; ``slack`` 0 or the elastic problem's variable.
    """
    G_M = data.model_responses()
    N0 = S_part[0][None, :] + G_M * R_part[0][None, :]
    N1 = S_part[1][None, :] + G_M * R_part[1][None, :]
    Nk = N0 + N1 * (basis @ np.asarray(around, float))[None, :]
    size = np.maximum(np.abs(Nk), TINY)
    u = np.conj(Nk) / size**2
    gap = data.delay_gap()
    out: dict = {}
    for m in data.exact_rows():
        lin = (u[m] * N0[m]).real + ((u[m] * N1[m])[:, None] * basis).real @ q
        out[("stability", m)] = lin >= ROTATION_FLOOR
        out[("modulus_margin", m)] = cones.S(data.modulus_margin / size[m]) <= lin + slack
        out[("delay_margin", m)] = cones.R(gap * np.abs(G_M[m]) / size[m]) <= lin + slack
        for t in data.templates:
            k = np.flatnonzero(t.mask(data.w))
            if k.size:
                bounded = _template_side(
                    t.function, cones, np.abs(G_M[m]) / (t.bound * size[m]), 1 / (t.bound * size[m])
                )
                out[(t.goal, m)] = bounded[k] <= lin[k] + slack
    return out


def _template_side(function: str, cones: Cones, plant_weight, weight):
    """The bound on |S/P| or |R/P| a template's function puts on each model's linearised |N/P|."""
    if function == "Syp":
        return cones.S(weight)
    return cones.R(plant_weight if function == "Typ" else weight)


def worst_violation(data: SynthesisData, S_part, R_part, basis, q) -> float:
    """The largest relative violation of the exact conditions at Q = q over their models and the grid (<= 0: all hold)."""
    rows = data.exact_rows()
    if not rows.size:
        return -np.inf
    N = np.abs(return_differences(data, S_part, R_part, basis, q))[rows]
    Qw = basis @ np.asarray(q, float)
    Sa = np.abs(S_part[0] + S_part[1] * Qw)
    Ra = np.abs(R_part[0] + R_part[1] * Qw)
    G = np.abs(data.model_responses()[rows])
    need = [data.modulus_margin * Sa[None, :], data.delay_gap() * G * Ra[None, :]]
    for t in data.templates:
        top = {"Syp": Sa[None, :], "Sup": Ra[None, :], "Typ": G * Ra[None, :]}[t.function]
        need.append(np.where(t.mask(data.w)[None, :], np.broadcast_to(top, N.shape) / t.bound, 0.0))
    size = np.maximum(N, TINY)
    return float(max(np.max(r / size) for r in need) - 1.0)


def stable_on_models(data: SynthesisData, R, S) -> bool:
    """Whether (R, S) stabilises every model of ``data.plants`` (closed-loop poles, exactly)."""
    for plant in data.plants:
        if isinstance(plant, tuple):
            Am, Bm = plant
            closed = poly.add(poly.mul(Am, S), poly.shift(poly.mul(Bm, R), data.delay))
            radius = float(polynomial_radii(np.atleast_2d(closed))[0])
        else:
            Rp, Sp = padded(R, S)
            radius = float(closed_loop_radii(Rp[None, :], Sp[None, :], plant, data.delay)[0])
        if not radius < 1:
            return False
    return True
