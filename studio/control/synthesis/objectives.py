"""What a synthesis candidate is judged by: its objective measured on the HOM or the grid.

``disturbance_rejection``: the 2 % settling time of y + d after a unit output-disturbance
step on the HOM, about its exact final value Syp_HOM(1), for ever after (the shared rule,
:func:`studio.control.analysis.settling.settle`); ``sup_peak``: the peak of |Sup| on the
design model (dB); ``modulus_margin``: the worst |1 + L| over the design model and every
mismatch model (grid); ``bandwidth``: the frequency where |Syp| on the HOM first reaches -3 dB.
"""

from __future__ import annotations

import math

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.loop_system import plant_matrices, rst_loop
from studio.control.analysis.settling import StepSystem, settle
from studio.control.synthesis.synthesis_data import SynthesisData


def measure_objective(data: SynthesisData, R, S, P) -> float:
    """The objective of one controller: lower is better for s and dB, higher for the others."""
    if data.objective == "disturbance_rejection":
        settled = settle(rejection_system(data, R, S), 1.0, data.sampling_time, max_samples=4 * data.horizon)
        return math.inf if settled.time is None else settled.time  # not settled within the horizon, or unstable
    K = _controller_response(data, R, S)
    G = data.design_response()
    if data.objective == "sup_peak":
        return float(20 * np.log10(np.max(np.abs(K / (1 + G * K)))))
    if data.objective == "modulus_margin":
        return worst_modulus_margin(data, R, S)
    G_hom = _hom_response(data)
    syp = np.abs(1 / (1 + G_hom * K))
    above = np.nonzero(syp >= 10 ** (-3 / 20))[0]
    return float(data.w[above[0]]) if above.size else float(data.w[-1])


def rejection_system(data: SynthesisData, R, S) -> StepSystem:
    """The HOM's loop from a unit output-disturbance step to y + d (its polynomials or state space)."""
    hom = data.hom_polynomials if data.hom_polynomials is not None else data.hom_system
    return rst_loop(R, S, [0.0], [1.0], [1.0], plant_matrices(hom, data.delay)).rejection()


def _controller_response(data: SynthesisData, R, S) -> np.ndarray:
    fr = lambda p: poly.frequency_response(p, data.w, data.sampling_time)  # noqa: E731
    return fr(R) / fr(S)


def _hom_response(data: SynthesisData) -> np.ndarray:
    if data.hom_response is not None:
        return data.hom_response
    assert data.hom_polynomials is not None  # one of the two is always given
    A, B = data.hom_polynomials
    fr = lambda p: poly.frequency_response(p, data.w, data.sampling_time)  # noqa: E731
    return fr(poly.shift(B, data.delay)) / fr(A)


def worst_modulus_margin(data: SynthesisData, R, S) -> float:
    """min over the design model and every mismatch model of min |1 + L| on the design grid."""
    K = _controller_response(data, R, S)
    G = data.design_response()
    loops = [G * K] + ([G * (1 + data.delta) * K] if data.labels else [])
    return float(min(np.min(np.abs(1 + np.atleast_2d(L))) for L in loops))


def itse_objective(data: SynthesisData, sol, P, q):
    """The time-weighted squared output-disturbance step response on the design model over
    ``data.horizon`` samples, a convex quadratic of Q's coefficients ``q`` (a cvxpy variable)."""
    import cvxpy as cp
    import scipy.signal

    N, n = data.horizon, q.shape[0]
    HSR = poly.mul(data.H_S, data.H_R)
    step = np.ones(N)
    y0 = scipy.signal.lfilter(poly.mul(data.A, sol.S), P, step)
    base = scipy.signal.lfilter(poly.shift(poly.mul(data.A, data.B, HSR), data.delay), P, step)
    M = np.zeros((N, n))
    for k in range(n):
        M[k:, k] = -base[: N - k]
    W = np.arange(1, N + 1) / N  # the time weight of the squared response (ITSE)
    H = M.T @ (W[:, None] * M)
    H = (H + H.T) / 2 + 1e-12 * np.trace(H) * np.eye(n)  # symmetric, and PSD to rounding
    return cp.quad_form(q, cp.psd_wrap(H)) + 2 * (M.T @ (W * y0)) @ q
