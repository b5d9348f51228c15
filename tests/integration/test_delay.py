"""A continuous input delay: exact ZOH (modified z-transform) and a simulation that agrees with it."""

import numpy as np
import pytest
import scipy.signal

from studio.control.design.rst import RST
from studio.plant import TransferFunction, zoh
from studio.simulate.closed_loop import simulate


@pytest.mark.parametrize("tau", [0.0, 0.1, 0.05, 0.23, 0.3999])
def test_zoh_with_delay_matches_the_modified_z_transform(tau):
    """a/(s+a) e^{-s tau}, tau = d Ts + theta, m = 1 - theta/Ts (Franklin, Powell & Workman):
    G(z) = z^-d [(1 - e^{-a m Ts}) z + (e^{-a m Ts} - e^{-a Ts})] / (z (z - e^{-a Ts}))."""
    a, ts = 2.0, 0.1
    gd = zoh(TransferFunction.from_coefficients([a], [1.0, a]), ts, tau)
    d = int(np.floor(tau / ts + 1e-12))
    m = 1 - (tau - d * ts) / ts
    z = np.exp(1j * np.array([0.1, 0.7, 2.0, 3.0]))
    if m < 1:
        ref = (
            z ** (-d)
            * ((1 - np.exp(-a * m * ts)) * z + (np.exp(-a * m * ts) - np.exp(-a * ts)))
            / (z * (z - np.exp(-a * ts)))
        )
    else:
        ref = z ** (-d) * (1 - np.exp(-a * ts)) / (z - np.exp(-a * ts))
    np.testing.assert_allclose(np.polyval(gd.num, z) / np.polyval(gd.den, z), ref, atol=1e-13)
    assert np.polyval(gd.num, 1) / np.polyval(gd.den, 1) == pytest.approx(1.0, rel=1e-12)  # DC gain kept
    assert np.all(gd.num[: 1 + d] == 0) if tau else True  # exact zeros behind the delay


@pytest.mark.parametrize("tau", [0.0, 0.1, 0.17])
def test_sampled_simulation_agrees_with_the_discrete_loop(tau):
    """The continuous simulation (input switched at t_k + theta, exact expm) sampled at t_k equals
    the discrete closed loop B T / (A S + B R) computed by lfilter on the ZOH-with-delay model."""
    ts = 0.1
    g = TransferFunction.from_coefficients([2.0], [1.0, 3.0, 2.0])
    gd = zoh(g, ts, tau)
    A, B = gd.den, gd.num
    R, S, T = np.array([0.8, -0.5]), np.array([1.0, -1.0]), np.array([0.3])
    ctl = RST(
        R=R, S=S, T=T, P=np.ones(1), Am=np.ones(1), Bm=np.ones(1), H_S=np.ones(1), H_R=np.ones(1), design_model="hom"
    )
    sim = simulate(ctl, g, ts, 5.0, 1.0, None, plant_delay=tau)
    # ascending powers of q^-1: products by convolution (np.polymul would drop B's leading zeros)
    AS, BR = np.convolve(A, S), np.convolve(B, R)
    den = np.zeros(max(AS.size, BR.size))
    den[: AS.size] += AS
    den[: BR.size] += BR
    ref = scipy.signal.lfilter(np.convolve(B, T), den, np.ones(sim.t_samples.size))
    np.testing.assert_allclose(sim.y_samples, ref, atol=1e-10)
