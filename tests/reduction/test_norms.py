"""Error norms against closed forms, scipy quad and slycot."""

import control
import numpy as np
import pytest
import scipy.integrate
import scipy.optimize
import scipy.signal

from studio.plant import TransferFunction, analyse_hom
from studio.plant.blocks import BlockModal
from studio.reduction.norms import ErrorSignal, automatic_horizon, ise_gramian, l1_norm, zero_crossings
from studio.reduction.target import error_norms
from tests.conftest import EQ5_DEN, EQ5_NUM

PAPER_ROM = ([-1.848, 21.17], [1, 1.293, 0.3648])  # paper eq. (9)


def tf(num, den):
    return TransferFunction.from_coefficients(num, den)


def test_l1_closed_form_without_crossing():
    # e = exp(-t) - exp(-2t) >= 0: L1 = 1 - 1/2
    n = error_norms(tf([1], [1, 1]), tf([1], [1, 2]))
    assert n.l1 == pytest.approx(0.5, rel=1e-12)
    assert n.zero_crossings == 0


def test_l1_closed_form_with_one_crossing():
    # e = exp(-t) - 2 exp(-2t), zero at ln 2: L1 = 1/4 + 1/4
    n = error_norms(tf([1], [1, 1]), tf([2], [1, 2]))
    assert n.zero_crossings == 1
    assert n.l1 == pytest.approx(0.5, rel=1e-12)


def test_ise_and_h2_closed_form():
    # e = exp(-t) - exp(-2t): integral of e^2 = 1/2 - 2/3 + 1/4 = 1/12
    n = error_norms(tf([1], [1, 1]), tf([1], [1, 2]))
    assert n.ise == pytest.approx(1 / 12, rel=1e-12)
    assert n.h2 == pytest.approx(np.sqrt(1 / 12), rel=1e-12)


def _independent_l1(num, den, rom_num, rom_den, horizon):
    """scipy.signal.residue partial fractions, brentq crossings, quad on each piece."""
    r, p, _ = scipy.signal.residue(num, den)
    rr, pr, _ = scipy.signal.residue(rom_num, rom_den)
    R, P = np.concatenate([r, -rr]), np.concatenate([p, pr])

    def e(t):
        return float(np.real(np.sum(R * np.exp(P * t))))

    grid = np.linspace(0, horizon, 300_001)
    values = np.real(np.exp(np.outer(grid, P)) @ R)
    idx = np.nonzero(np.sign(values[:-1]) != np.sign(values[1:]))[0]
    roots = [scipy.optimize.brentq(e, grid[i], grid[i + 1], xtol=1e-15) for i in idx]
    edges = [0.0, *roots, horizon]
    return sum(
        scipy.integrate.quad(lambda t: abs(e(t)), a, b, epsabs=1e-14, epsrel=1e-13, limit=200)[0]
        for a, b in zip(edges[:-1], edges[1:])
    )


def test_l1_of_paper_rom_against_quad(eq5):
    value, tail, horizon, _ = l1_norm(ErrorSignal.between(eq5, tf(*PAPER_ROM)), horizon=100.0)
    reference = _independent_l1(EQ5_NUM, EQ5_DEN, *PAPER_ROM, horizon=100.0)
    np.testing.assert_allclose(value, reference, rtol=1e-8)  # the brief asks for 1e-6


def test_l1_of_paper_rom_differs_from_printed(eq5):
    """Paper section 3.3 prints 4.7147225; an accurate integral of its own eq. (9) gives 4.8333."""
    n = error_norms(eq5, tf(*PAPER_ROM))
    assert n.l1 == pytest.approx(4.83326, abs=1e-4)
    assert n.l1_tail_bound < 1e-10
    assert abs(n.l1 - 4.7147225) / 4.7147225 > 0.02


def test_hinf_against_slycot(eq5):
    rom = tf(*PAPER_ROM)
    err = control.tf(EQ5_NUM, EQ5_DEN) - control.tf(*PAPER_ROM)
    reference = control.norm(control.ss(err), p="inf")  # slycot AB13DD
    assert error_norms(eq5, rom).hinf == pytest.approx(reference, rel=1e-6)


def test_norm_ordering_and_hankel_bound(eq5):
    sigma3 = analyse_hom(eq5).hankel_singular_values[2]
    n = error_norms(eq5, tf(*PAPER_ROM))
    assert sigma3 <= n.hinf <= n.l1


def test_automatic_horizon_tail_is_negligible(eq5):
    e = ErrorSignal.between(eq5, tf(*PAPER_ROM))
    horizon = automatic_horizon(e)
    assert e.tail_bound(horizon) <= 1e-12 * e.scale()


def test_ise_quadrature_matches_gramian(eq5):
    n = error_norms(eq5, tf(*PAPER_ROM))
    assert n.ise == pytest.approx(n.h2**2, rel=1e-12)
    # the Gramian value is computed in the user's units here, independently of the normalisation
    assert ise_gramian(ErrorSignal.between(eq5, tf(*PAPER_ROM))) == pytest.approx(n.ise, rel=1e-8)


def test_steady_state_error(eq5):
    n = error_norms(eq5, tf(*PAPER_ROM))
    assert n.steady_state_error == pytest.approx(1.897e12 / 3.271e10 - 21.17 / 0.3648, rel=1e-12)


def test_unstable_rom_gets_no_time_domain_norms(eq5):
    n = error_norms(eq5, tf([1.0], [1.0, -1.0]))
    assert n.l1 is None and n.h2 is None and n.ise is None
    # its L-infinity norm is still defined: |G(jw) - 1/(jw - 1)| peaks where slycot says
    err = control.tf(EQ5_NUM, EQ5_DEN) - control.tf([1.0], [1.0, -1.0])
    w = np.logspace(-3, 4, 20001)
    assert n.hinf >= np.max(np.abs(err(1j * w))) * (1 - 1e-9)


@pytest.mark.parametrize("decay", [0.01, 0.3])
def test_every_crossing_of_a_damped_oscillation_is_found_to_rounding_in_a_few_newton_steps(decay):
    """e(t) = e^{-a t} sin(t), poles -a ± j, residues ∓j/2: its zeros are kπ exactly. Newton kept
    inside each bracket converges quadratically, so 8 steps reach rounding at every crossing
    (a root that became a bracket's end once left the rest to bisection: 1e-3 after 8 steps)."""
    p = -decay + 1j
    e = ErrorSignal.of(BlockModal(np.array([p, np.conj(p)]), np.array([-0.5j, 0.5j])))
    t = np.linspace(0.1, 60.0, 4001)
    roots = zero_crossings(e, t, iterations=8)
    expected = np.pi * np.arange(1, 20)
    assert roots.size == expected.size
    np.testing.assert_allclose(roots, expected, rtol=1e-12)
