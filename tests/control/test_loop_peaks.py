"""The |Syp| and |Sup| peaks by two methods (the frequency grid's refined peak and SLICOT AB13DD on
the closed loop), resolved by evaluating each at its own frequency.

References: each loop's |Syp| and |Sup| evaluated in the test from numpy's polyval of A S / P and
A R / P on the unit circle, on a dense grid refined by bounded Brent (scipy), a different
evaluation and a different search from studio's.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from studio.control.analysis import loop_peaks
from studio.control.analysis.margins import analyse_loop, analyse_sampled_loop
from studio.plant.sampled import sampled_state_space
from studio.reduction.checks import peak_check
from tests.peak_reference import brent_peak

TS = 0.1


def ratio_gain(num, den):
    n, d = np.asarray(num, float), np.asarray(den, float)
    return lambda w: np.abs(np.polyval(n[::-1], np.exp(-1j * w * TS)) / np.polyval(d[::-1], np.exp(-1j * w * TS)))


def reference_peak(gain):
    return brent_peak(gain, np.linspace(1e-6, np.pi / TS, 200_001))[0]


def lightly_damped(zeta):
    """q^-1 B/A: a discrete resonance at 0.6 rad/sample of damping ``zeta``, and an integrating PI-like R/S."""
    r = np.exp(-zeta * 0.6)
    A = np.array([1.0, -2 * r * np.cos(0.6), r**2])
    B = np.array([0.0, 0.05, 0.04])
    R, S = np.array([0.3, -0.25]), np.array([1.0, -1.0])
    return A, B, R, S


@pytest.mark.parametrize("zeta", [0.3, 0.05, 0.02])
def test_the_modulus_margin_and_sup_peak_against_an_independent_search(zeta):
    A, B, R, S = lightly_damped(zeta)
    a = analyse_loop(R, S, A, B, 0, TS)
    assert a.stable
    P = np.polynomial.polynomial.polyadd(np.convolve(A, S), np.convolve(B, R))
    syp = reference_peak(ratio_gain(np.convolve(A, S), P))
    sup = reference_peak(ratio_gain(np.convolve(A, R), P))
    assert a.modulus_margin == pytest.approx(1 / syp, rel=1e-9)
    assert 10 ** (a.sup_max_db / 20) == pytest.approx(sup, rel=1e-9)
    assert set(a.peak_resolutions) == {"syp", "sup"}
    for resolution in a.peak_resolutions.values():
        assert peak_check("x", resolution).passed, resolution.detail()


def test_the_hom_state_space_second_method_agrees_with_the_polynomial_one():
    """The same loop given by its polynomials and as a sampled state space: AB13DD on each
    realisation gives the same peaks."""
    A, B, R, S = lightly_damped(0.05)
    # q^-1 B/A as a state space: controllable canonical in z of (0.05 z + 0.04)/(z^2 + a1 z + a2)
    Ass = np.array([[-A[1], -A[2]], [1.0, 0.0]])
    plant = sampled_state_space(Ass, np.array([[1.0], [0.0]]), np.array([[B[1], B[2]]]), 0.0, TS)
    by_poly = analyse_loop(R, S, A, B, 0, TS)
    by_ss = analyse_sampled_loop(R, S, plant, 0)
    assert by_ss.modulus_margin == pytest.approx(by_poly.modulus_margin, rel=1e-9)
    assert by_ss.sup_max_db == pytest.approx(by_poly.sup_max_db, abs=1e-8)
    second = {e.method: e for e in by_ss.peak_resolutions["syp"].estimates}["AB13DD"]
    assert second.reproduction_error() < 1e-9


def test_a_second_method_that_finds_a_higher_peak_replaces_the_grids():
    """A grid that missed the top (a peak shown only by the second method) is corrected: the
    larger value attained is the one reported, the grid named as the method that missed."""
    A, B, R, S = lightly_damped(0.05)
    exact = analyse_loop(R, S, A, B, 0, TS)
    coarse = analyse_loop(R, S, A, B, 0, TS, refine_peaks=False)
    P = np.polynomial.polynomial.polyadd(np.convolve(A, S), np.convolve(B, R))
    # a grid that stopped beside the top: its value is |Syp| there (reproduced), below the peak
    beside = exact.modulus_margin_frequency * 0.97
    low = ratio_gain(np.convolve(A, S), P)(np.array([beside]))[0]
    assert 1 / low > exact.modulus_margin * 1.001
    missed = dataclasses.replace(coarse, modulus_margin=1 / low, modulus_margin_frequency=beside)
    out = loop_peaks.resolved_loop_peaks(
        missed, _sampled(R, S, A, B), loop_peaks.polynomial_second_method(A, R, S, P, TS), TS
    )
    assert out.modulus_margin == pytest.approx(exact.modulus_margin, rel=1e-9)
    resolution = out.peak_resolutions["syp"]
    assert resolution.passed and resolution.missed == ("frequency grid",)


def _sampled(R, S, A, B):
    """The SampledLoop analyse_loop builds (taken through its public result: the loop callables)."""
    from studio.control import polynomials as poly
    from studio.control.analysis.crossings import SampledLoop
    from studio.control.analysis.margins import frequency_grid

    BR, AS = poly.shift(poly.mul(B, R), 0), poly.mul(A, S)
    P = poly.add(AS, BR)
    w = frequency_grid(TS, poly.roots_z(P), 4000)
    fr = lambda p, x: poly.frequency_response(p, x, TS)  # noqa: E731
    return SampledLoop(
        poly.roots_z(P), "roots of P", w, fr(BR, w) / fr(AS, w), np.zeros(w.size),
        np.abs(fr(AS, w) / fr(P, w)), np.abs(fr(poly.mul(A, R), w) / fr(P, w)), np.abs(fr(BR, w) / fr(P, w)),
        lambda x: fr(BR, x) / fr(AS, x), lambda x: fr(R, x) / fr(S, x), lambda x: np.zeros(np.size(x)),
    )  # fmt: skip


def test_a_second_value_not_reproduced_fails_visibly_and_changes_nothing():
    A, B, R, S = lightly_damped(0.05)
    a = analyse_loop(R, S, A, B, 0, TS, refine_peaks=False)
    wrong = lambda kind: (1 / a.modulus_margin * 1.01, a.modulus_margin_frequency)  # noqa: E731
    out = loop_peaks.resolved_loop_peaks(a, _sampled(R, S, A, B), wrong, TS)
    check = peak_check("syp_peak_two_methods", out.peak_resolutions["syp"])
    assert check.passed is False and "not reproduced" in check.detail
    assert out.modulus_margin == a.modulus_margin


def test_an_unstable_loop_gets_no_second_method():
    A, B = np.array([1.0, -1.5]), np.array([0.0, 1.0])
    a = analyse_loop([0.0], [1.0], A, B, 0, TS)
    assert not a.stable and a.peak_resolutions is None
