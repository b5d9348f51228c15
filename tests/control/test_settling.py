"""Time-domain figures against the true steady state (the shared rule of studio.control.analysis.settling).

References, each computed in the test by another method: closed-loop responses by
scipy.signal.lfilter of the loop's own polynomials (A S / P, q^-d B T / P times Bm / Am) run to 20
time constants of the slowest root of P (numpy.roots), final values from the polynomials at z = 1,
and the slowest pole's time constant -Ts / ln|p| from those roots.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from studio.control import polynomials as poly
from studio.control.analysis.loop_system import plant_from_polynomials, rst_loop
from studio.control.analysis.margins import analyse_loop
from studio.control.analysis.settling import SETTLING_BAND, StepSystem, last_exit, settle

TS = 0.1


def closed_loop(A, B, d, R, S):
    return np.polynomial.polynomial.polyadd(np.convolve(A, S), poly.shift(np.convolve(B, R), d))


def long_run(num, den, samples):
    return scipy.signal.lfilter(num, den, np.ones(samples))


def random_loop(rng, d):
    """A stable second-order plant, an integrating RST controller placing P's roots at random in
    (0.3, 0.9), T = P/B(1), and a first-order reference model."""
    from types import SimpleNamespace

    from studio.control.design.rst import place

    A = np.array([1.0, -rng.uniform(0.8, 1.6), rng.uniform(0.2, 0.6)])
    if np.max(np.abs(np.roots(A))) >= 1:
        A = np.array([1.0, -1.2, 0.4])
    B = np.array([0.0, rng.uniform(0.1, 1.0), rng.uniform(-0.3, 0.3)])
    P = np.poly(rng.uniform(0.3, 0.9, 3 + d))
    sol, T = place(A, B, P, H_S=[1.0, -1.0], delay=d)
    a = rng.uniform(0.2, 0.8)
    return A, B, SimpleNamespace(R=sol.R, S=sol.S, T=T, Am=np.array([1.0, -a]), Bm=np.array([1 - a]))


def test_the_loop_responses_are_the_polynomials_own():
    """Tracking r -> y and rejection d -> y + d of rst_loop against lfilter, random loops, delays 0-2."""
    rng = np.random.default_rng(40)
    for trial in range(8):
        d = trial % 3
        A, B, ctl = random_loop(rng, d)
        loop = rst_loop(ctl.R, ctl.S, ctl.T, ctl.Am, ctl.Bm, plant_from_polynomials(A, B, d))
        P = closed_loop(A, B, d, ctl.R, ctl.S)
        y_star = long_run(ctl.Bm, ctl.Am, 200)
        tracking = scipy.signal.lfilter(poly.shift(np.convolve(B, ctl.T), d), P, y_star)
        np.testing.assert_allclose(loop.tracking().response(200)[0], tracking, atol=1e-10)
        np.testing.assert_allclose(
            loop.rejection().response(200)[0], long_run(np.convolve(A, ctl.S), P, 200), atol=1e-10
        )
        assert loop.rejection().final == pytest.approx(0.0, abs=1e-12)  # the integrator
        ref = (
            poly.at_one(poly.shift(np.convolve(B, ctl.T), d))
            / poly.at_one(P)
            * poly.at_one(ctl.Bm)
            / poly.at_one(ctl.Am)
        )
        assert loop.tracking().final == pytest.approx(ref, rel=1e-10)


def near_cancelled(eps):
    """0.5 q^-1 / (1 - 0.8 q^-1) under S = 1 - q^-1 and R = 0.6 - (0.6 - eps) q^-1: R(1) = eps."""
    A, B = np.array([1.0, -0.8]), np.array([0.0, 0.5])
    R, S = np.array([0.6, -(0.6 - eps)]), np.array([1.0, -1.0])
    return A, B, R, S


@pytest.mark.parametrize("eps", [3e-2, 1e-2, 3e-3, 1e-3, 1e-4])
def test_a_near_cancelled_integrator_is_measured_to_its_true_steady_state(eps):
    A, B, R, S = near_cancelled(eps)
    P = closed_loop(A, B, 0, R, S)
    roots = np.roots(P)  # P's q^-1 coefficients, read as descending powers of z
    slow = roots[np.argmax(np.abs(roots))]
    tau = -TS / np.log(abs(slow))
    samples = int(20 * tau / TS) + 100
    y = long_run(np.convolve(A, S), P, samples)
    reference = last_exit(np.arange(samples) * TS, y, SETTLING_BAND)  # 20 time constants: the tail is gone
    settled = settle(rst_loop(R, S, [0.0], [1.0], [1.0], plant_from_polynomials(A, B, 0)).rejection(), 1.0, TS)
    assert settled.time == pytest.approx(reference, abs=1e-9)
    a = analyse_loop(R, S, A, B, 0, TS)
    assert a.time_constant == pytest.approx(tau, rel=1e-9)


def test_the_integral_action_check_fails_only_for_a_near_cancelled_integrator():
    from types import SimpleNamespace

    from studio.workflows.control_checks import _integral_action_checks

    verdicts = {}
    for eps in (0.3, 3e-2, 1e-3, 1e-4):
        A, B, R, S = near_cancelled(eps)
        m = analyse_loop(R, S, A, B, 0, TS)
        margins = SimpleNamespace(
            stable=m.stable, closed_loop_poles=m.poles, slowest_mode_amplitude=m.slowest_mode_amplitude
        )
        (check,) = _integral_action_checks("d", SimpleNamespace(R=R, S=S, margins={"m": margins}), TS)
        verdicts[eps] = check.passed
        P = closed_loop(A, B, 0, R, S)
        roots = np.roots(P)
        if np.all(np.isreal(roots)):  # the amplitude against the long response: y_k ~ a p^k once the fast root has gone
            p = np.max(np.abs(roots))
            y = long_run(np.convolve(A, S), P, 400)
            assert m.slowest_mode_amplitude == pytest.approx(abs(y[399]) / p**399, rel=1e-6)
        else:  # one complex pair and nothing else: its mode is the whole deviation, y_0 - y_inf = 1
            assert m.slowest_mode_amplitude == pytest.approx(1.0, rel=1e-9)
    assert verdicts[0.3] and not verdicts[1e-3] and not verdicts[1e-4]


def test_the_tail_bound_holds_on_every_later_sample_for_defective_and_random_systems():
    rng = np.random.default_rng(7)
    jordan = StepSystem(np.array([[0.9, 1.0], [0.0, 0.9]]), np.array([0.0, 1.0]), np.array([1.0, 0.0]), 0.0)
    systems = [jordan]
    for _ in range(20):
        n = rng.integers(2, 7)
        M = rng.standard_normal((n, n))
        M *= rng.uniform(0.5, 0.98) / np.max(np.abs(np.linalg.eigvals(M)))
        systems.append(StepSystem(M, rng.standard_normal(n), rng.standard_normal(n), float(rng.standard_normal())))
    for s in systems:
        y, _ = s.response(3000)
        for k in (0, 5, 20, 100):
            _, x = s.response(k) if k else (None, np.zeros(s.M.shape[0]))
            assert np.max(np.abs(y[k:] - s.final)) <= s.tail_bound(x) * (1 + 1e-9) + 1e-14


def test_a_response_not_settled_within_the_horizon_says_so():
    A, B, R, S = near_cancelled(1e-5)  # tau about 10^4 s
    loop = rst_loop(R, S, [0.0], [1.0], [1.0], plant_from_polynomials(A, B, 0))
    settled = settle(loop.rejection(), 1.0, TS, max_samples=5000)
    assert settled.time is None and "not within ±2 %" in settled.reason and "τ =" in settled.reason
    unstable = settle(StepSystem(np.array([[1.2]]), np.ones(1), np.ones(1), 0.0), 1.0, TS)
    assert unstable.time is None and unstable.reason == "the closed loop is unstable"


def test_the_band_is_relative_to_the_step_that_causes_the_response():
    """The same loop rejecting a disturbance of size 0.1: the band is 2 % of 0.1, so the time is
    that of the unit step (linear), not that of a band of 2 % of the reference."""
    A, B, R, S = near_cancelled(1e-2)
    loop = rst_loop(R, S, [0.0], [1.0], [1.0], plant_from_polynomials(A, B, 0))
    unit, tenth = settle(loop.rejection(), 1.0, TS), settle(loop.rejection(), 0.1, TS)
    assert tenth.time == unit.time and tenth.band == pytest.approx(0.002)
