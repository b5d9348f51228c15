"""The ZOH model as a sampled state space: against closed forms and one expm of the whole plant."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.io
import scipy.linalg

from studio.plant.discretise import zoh, zoh_coefficients_check, zoh_dc_check
from studio.plant.realisation import state_space_plant
from studio.plant.sampled import sampled_state_space, with_input_delay
from studio.plant.transfer import TransferFunction

MODELS = Path(__file__).parents[2] / "problems" / "models"


def _expm_zoh(A, B, ts):
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n:] = A, B
    E = scipy.linalg.expm(M * ts)
    return E[:n, :n], E[:n, n:]


@pytest.mark.parametrize("delay_samples, theta", [(0, 0.0), (0, 0.37), (2, 0.0), (2, 0.37)])
def test_first_order_lag_with_delay_against_the_modified_z_transform(delay_samples, theta):
    """e^{-s tau}/(s + a), tau = d Ts + theta Ts: G(z) = z^-(d+1) (b1 z + b2)/(z - e^{-a Ts}) with
    b1 = (1 - e^{-a (Ts - theta)})/a, b2 = e^{-a (Ts - theta)} (1 - e^{-a theta})/a (closed form)."""
    a, ts = 2.0, 0.1
    tau = (delay_samples + theta) * ts
    gd = zoh(TransferFunction.from_coefficients([1.0], [1.0, a]), ts, tau)
    th = theta * ts
    b1 = (1 - np.exp(-a * (ts - th))) / a
    b2 = np.exp(-a * (ts - th)) * (1 - np.exp(-a * th)) / a
    z = np.exp(1j * np.linspace(0.01, np.pi, 50))
    exact = z ** -(delay_samples + 1) * (b1 * z + b2) / (z - np.exp(-a * ts))
    np.testing.assert_allclose(gd.ss.response(z), exact, rtol=1e-12, atol=1e-15)
    assert gd.ss.order == 1 + delay_samples + (1 if theta else 0)
    np.testing.assert_allclose(np.sort(np.abs(gd.ss.poles)), np.sort(np.abs(np.linalg.eigvals(gd.ss.A))), atol=1e-12)


def test_input_delay_chain_is_a_pure_shift():
    A, B, C, D = with_input_delay(np.array([[0.5]]), np.array([1.0]), np.array([2.0]), 3.0, 3)
    # impulse response of z^-3 G: zeros for three samples, then G's (D, C B, C A B, ...)
    x, y = np.zeros(A.shape[0]), []
    for k in range(7):
        u = 1.0 if k == 0 else 0.0
        y.append(float((C @ x)[0] + D * u))
        x = A @ x + B[:, 0] * u
    np.testing.assert_allclose(y, [0, 0, 0, 3.0, 2.0, 1.0, 0.5])


def test_a_user_state_space_keeps_its_matrices_for_eigenvalues():
    rng = np.random.default_rng(3)
    A = np.diag([0.9, 0.5, -0.3]) + 0.05 * rng.standard_normal((3, 3))
    B, C = rng.standard_normal((3, 1)), rng.standard_normal((1, 3))
    ss = sampled_state_space(A, B, C, 0.2, 0.01)
    assert ss.matrices[0] is ss.given[0] or np.array_equal(ss.matrices[0], A)
    z = np.exp(1j * np.linspace(0.01, 3.0, 20))
    reference = np.array([(C @ np.linalg.solve(zk * np.eye(3) - A, B))[0, 0] + 0.2 for zk in z])
    np.testing.assert_allclose(ss.response(z), reference, rtol=1e-12)


@pytest.mark.parametrize("ts", [0.05, 0.01, 0.001])
def test_building_given_as_zpk_sampled_fast(ts):
    """The LA hospital building (SLICOT build.mat, n = 48) given by its zeros, poles and gain, sampled
    at 50, 10 and 1 ms: the discrete model against one expm of the file's own 48 states. A
    coefficient list in z cannot hold poles this crowded near z = 1 at 1 ms (it was off by 78 % of
    the peak, with denominator roots of modulus 2.33): studio drops it and says so."""
    data = scipy.io.loadmat(MODELS / "build.mat")
    A, B, C = (np.asarray(data[k].toarray() if hasattr(data[k], "toarray") else data[k], float) for k in "ABC")
    B, C = B[:, :1], C[:1]
    ss_plant = state_space_plant(A, B, C, 0.0)
    zeros, poles, gain = ss_plant.zpk
    g = TransferFunction.from_zpk(zeros, poles, gain)
    gd = zoh(g, ts)
    Phi, Gam = _expm_zoh(A, B, ts)
    z = np.exp(1j * np.geomspace(1e-4, np.pi, 400))
    reference = np.array([(C @ np.linalg.solve(zk * np.eye(48) - Phi, Gam))[0, 0] for zk in z])
    peak = np.max(np.abs(reference))
    assert np.max(np.abs(gd(z) - reference)) < 1e-6 * peak
    assert np.max(np.abs(gd.poles())) < 1  # the plant is stable: so is its sampled model
    check = zoh_coefficients_check(gd)
    assert check.passed == (gd.num is not None)
    if gd.num is None:
        assert "dropped" in check.detail
    dc = zoh_dc_check(g, gd)  # G(0) is 0 up to rounding: the gap is judged against the peak
    assert dc.passed is True


def test_a_wrong_coefficient_list_is_reported_not_kept():
    """Six poles at -0.5 s^-1 sampled at 1 ms: z = 0.9995 six-fold. The coefficients of (z - p)^6
    are exact to rounding but their roots are not: the check measures the response instead."""
    g = TransferFunction.from_zpk([], [-0.5] * 6, 1.0)
    gd = zoh(g, 1e-3)
    kept = zoh(g, 1e-3, keep_coefficients=True)
    assert gd.num is None and kept.num is not None  # a design model keeps its polynomials, flagged
    assert kept.coefficient_error > 0.1  # measured: 0.45 of the peak
    assert zoh_coefficients_check(gd).passed is False and zoh_coefficients_check(kept).passed is False
    # the sampled state space itself is exact: (1 - e^{-a Ts})^6-like DC gain G_d(1) = G(0) = 64
    assert gd(np.array(1.0 + 0j)).real == pytest.approx(64.0, rel=1e-9)


@pytest.mark.parametrize(
    "num, den, delay",
    [
        ([1.0], [1.0, 2.0], 0.0),
        ([1.0, 3.0], [1.0, 2.0, 5.0], 0.0),
        ([2.0], [1.0, 1.0, 4.0, 2.0], 0.13),
        ([1.0, -1.0], [1.0, 0.5, 1.0], 0.25),
    ],
)
def test_gain_and_zeros_of_the_sampled_model_against_its_coefficients(num, den, delay):
    """k of G(z) = k prod(z - z_i)/prod(z - p_i), from the state space (one response value and
    the AB08ND zeros), against the leading-coefficient ratio and roots of the coefficient list
    (accurate at these orders: a second method)."""
    gd = zoh(TransferFunction.from_coefficients(num, den), 0.1, delay)
    lead = np.trim_zeros(gd.num, "f")
    zeros = gd.ss.zeros()
    assert gd.ss.gain(zeros) == pytest.approx(lead[0] / gd.den[0], rel=1e-9)
    np.testing.assert_allclose(np.sort_complex(zeros), np.sort_complex(np.roots(lead)), atol=1e-8)
