"""What a synthesis candidate is judged by: its objective measured on the HOM or the grid.

``disturbance_rejection``: the 2 % settling time of y + d after a unit output-disturbance
step on the HOM, about its exact final value Syp_HOM(1); ``sup_peak``: the peak of |Sup| on the
design model (dB); ``modulus_margin``: the worst |1 + L| over the design model and every
mismatch model (grid); ``bandwidth``: the frequency where |Syp| on the HOM first reaches -3 dB.
"""

from __future__ import annotations

import math

import numpy as np

from studio.control import polynomials as poly
from studio.control.settling import SETTLING_BAND, last_exit
from studio.control.synthesis_data import SynthesisData


def measure_objective(data: SynthesisData, R, S, P) -> float:
    """The objective of one controller: lower is better for s and dB, higher for the others."""
    if data.objective == "disturbance_rejection":
        y = disturbance_step(data, R, S, 4 * data.horizon)
        t = np.arange(y.size) * data.sampling_time
        final = disturbance_final_value(data, R, S)
        if not np.all(np.isfinite(y)) or np.any(np.abs(y[-max(1, y.size // 10) :] - final) > SETTLING_BAND):
            return math.inf  # not settled within the horizon (or unstable on the HOM)
        return float(last_exit(t, y - final, SETTLING_BAND))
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


def disturbance_final_value(data: SynthesisData, R, S) -> float:
    """y + d once a unit output-disturbance step has settled: Syp_HOM(z = 1) = 1/(1 + G(1) K(1))
    (0 with an integrator in S or in the plant)."""
    S1, R1 = poly.at_one(S), poly.at_one(R)
    if abs(S1) <= 1e-12 * max(1.0, float(np.sum(np.abs(S)))):
        return 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        if data.hom_polynomials is not None:
            A, B = data.hom_polynomials
            G1 = poly.at_one(B) / poly.at_one(A)
        else:
            assert data.hom_system is not None  # without coefficients the HOM comes as its state space
            G1 = complex(data.hom_system.response(np.array([1.0 + 0j]))[0]).real
        value = 1 / (1 + G1 * R1 / S1)
    return float(value) if np.isfinite(value) else 0.0


def disturbance_step(data: SynthesisData, R, S, steps: int) -> np.ndarray:
    """y + d on the HOM after a unit output-disturbance step, at the sampling instants."""
    import scipy.signal

    if data.hom_polynomials is not None:
        A, B = data.hom_polynomials
        AS = poly.mul(A, S)
        P = poly.add(AS, poly.shift(poly.mul(B, R), data.delay))
        with np.errstate(all="ignore"):
            return scipy.signal.lfilter(AS, P, np.ones(steps))
    from studio.control.closed_loop import disturbance_step_response

    assert data.hom_system is not None
    return disturbance_step_response(R, S, data.hom_system, data.delay, steps)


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
