"""Time responses of the isolated modes (studio.plant.block_time): a real response sums each
complex pair once, doubled, and a real pole in real arithmetic. Reference: every mode summed
one by one in complex arithmetic, and closed forms of g(t), g'(t) and ∫g."""

import numpy as np
import pytest

from studio.plant.block_time import modes_impulse_and_derivative, modes_response, real_modes
from studio.plant.blocks import BlockModal

T = np.linspace(0.0, 7.0, 301)


def every_mode(poles, w, t):
    return np.real(np.sum(w[:, None] * np.exp(poles[:, None] * t[None, :]), axis=0))


def test_a_conjugate_pair_counts_once_doubled_and_other_modes_once():
    poles = np.array([-1.0 + 2j, -0.5 + 0j, -1.0 - 2j, -3.0 + 1j])  # -3 + j has no partner: kept as it is
    residues = np.array([0.3 - 0.7j, 2.0 + 0j, 0.3 + 0.7j, 0.1 + 0.2j])
    index, weight = real_modes(poles, residues)
    assert list(index) == [0, 1, 3] and list(weight) == [2.0, 1.0, 1.0]
    np.testing.assert_allclose(modes_response(poles, residues, index, weight, T), every_mode(poles, residues, T),
                               rtol=1e-13, atol=1e-15)  # fmt: skip
    g, dg = modes_impulse_and_derivative(poles, residues, index, weight, T)
    np.testing.assert_allclose(g, every_mode(poles, residues, T), rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(dg, every_mode(poles, residues * poles, T), rtol=1e-13, atol=1e-15)


def test_a_pair_whose_residues_are_not_conjugate_is_summed_mode_by_mode():
    poles = np.array([-1.0 + 2j, -1.0 - 2j])
    residues = np.array([1.0 + 1j, 1.0 + 0.5j])
    index, weight = real_modes(poles, residues)
    assert list(index) == [0, 1] and list(weight) == [1.0, 1.0]


@pytest.mark.parametrize("zeta, wn", [(0.1, 3.0), (0.7, 0.5)])
def test_a_damped_pair_against_its_closed_form(zeta, wn):
    """wn^2 / (s^2 + 2 zeta wn s + wn^2): g = wn/sqrt(1-z^2) e^{-z wn t} sin(wd t), g' and the
    step response 1 - e^{-z wn t} (cos(wd t) + z/sqrt(1-z^2) sin(wd t)) by differentiating and
    integrating that closed form."""
    wd = wn * np.sqrt(1 - zeta**2)
    p = -zeta * wn + 1j * wd
    r = wn**2 / (2j * wd)
    system = BlockModal(np.array([p, np.conj(p)]), np.array([r, np.conj(r)]))
    g = wn / np.sqrt(1 - zeta**2) * np.exp(-zeta * wn * T) * np.sin(wd * T)
    step = 1 - np.exp(-zeta * wn * T) * (np.cos(wd * T) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * T))
    np.testing.assert_allclose(system.impulse(T), g, atol=1e-13)
    np.testing.assert_allclose(system.integral(T), step, atol=1e-13)
    value, slope = system.impulse_and_derivative(T)
    np.testing.assert_allclose(value, g, atol=1e-13)
    decay = wn / np.sqrt(1 - zeta**2) * np.exp(-zeta * wn * T)
    np.testing.assert_allclose(slope, decay * (wd * np.cos(wd * T) - zeta * wn * np.sin(wd * T)), atol=1e-12)
