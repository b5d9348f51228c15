"""Decisions taken against computed rounding-error bounds, not against zero.

Each bound is checked against the same computation in 50 digits (mpmath), and each decision
(a crossing of the real axis, a mode of the frequency grid, a GA rank, the hybrid's start)
against a perturbation of its input by a few units in the last place: what another CPU's BLAS
kernels would do to it.
"""

from __future__ import annotations

import sys
from pathlib import Path

import mpmath
import numpy as np
import pytest

from studio.control import polynomials as poly
from studio.plant.blocks import Block
from studio.plant.sampled import sampled_state_space
from studio.reduction.ga import rank_order

sys.path.insert(0, str(Path(__file__).parent))
from test_margins_zmore import LOOPS, analyse, sampled  # noqa: E402

mpmath.mp.dps = 50


def _exact_block_response(A, b, c, s) -> complex:
    n = A.shape[0]
    M = mpmath.matrix(
        [[mpmath.mpc(complex(s)) * (i == j) - mpmath.mpf(float(A[i, j])) for j in range(n)] for i in range(n)]
    )
    x = mpmath.lu_solve(M, mpmath.matrix([mpmath.mpf(float(v)) for v in b]))
    return complex(sum(mpmath.mpf(float(c[i])) * x[i] for i in range(n)))


@pytest.mark.parametrize("seed", range(6))
def test_the_block_bound_holds_near_an_eigenvalue(seed):
    rng = np.random.default_rng(seed)
    m = int(rng.integers(1, 5))
    A = rng.standard_normal((m, m)) + np.triu(rng.standard_normal((m, m)), 1) * 10  # non-normal
    b, c = rng.standard_normal(m), rng.standard_normal(m)
    block = Block(A, b, c)
    lam = np.linalg.eigvals(A)[0]
    s = np.array([lam + d * np.exp(1j * rng.uniform(0, 6.3)) for d in (1e-2, 1e-6, 1e-10)])
    got, bound = block.response(s), block.response_error(s)
    for si, gi, bi in zip(s, got, bound):
        assert abs(gi - _exact_block_response(A, b, c, si)) <= bi


def test_the_polynomial_bound_holds_at_a_root_cluster():
    p = np.poly([0.999, 0.999, 0.999, 0.5])[::-1]  # ascending q^-1: the roots 1/0.999 and 2 in z
    w = np.linspace(1e-6, 1e-2, 50)
    got, bound = poly.frequency_response(p, w, 1.0), poly.frequency_response_error(p, w)
    for wi, gi, bi in zip(w, got, bound):
        q = mpmath.exp(-1j * mpmath.mpf(float(wi)))
        exact = complex(sum(mpmath.mpf(float(pk)) * q**k for k, pk in enumerate(p)))
        assert abs(gi - exact) <= bi


def test_a_double_root_is_real_and_a_rounding_root_at_zero_is_zero():
    double = np.poly([0.9, 0.9, 0.3])[::-1]
    roots = poly.decided_roots(double)
    assert np.all(roots.imag == 0)
    # a coefficient set by cancellation (|A||S| + |B||R| large) leaves a rounding root near z = 0
    p = np.array([1.0, -1.5, 0.5625, 2e-17])
    assert np.any(poly.decided_roots(p, magnitudes=[1.0, 1.5, 0.5625, 1.0]) == 0)
    assert not np.any(poly.decided_roots(p) == 0)  # with its own coefficients it is a real root


@pytest.mark.parametrize("name", ["type2", "type3", "example21 K=1000"])
@pytest.mark.parametrize("ts", [1e-3, 1e-2])
def test_crossings_do_not_depend_on_the_last_bits_of_the_model(name, ts):
    """The sampled model perturbed by a few ulps, as other BLAS kernels would compute its
    exponential: the same crossings, to the same values."""
    loop, K, _, _ = LOOPS[name]
    Phi, Gam, C, D = sampled(loop, K, ts)
    reference = analyse(Phi, Gam, C, D, ts)
    rng = np.random.default_rng(1)
    for _ in range(4):
        ulps = rng.integers(-4, 5, Phi.shape) * np.spacing(np.abs(Phi))
        m = analyse(Phi + ulps, Gam, C, D, ts)
        assert len(m.gain_margins) == len(reference.gain_margins)
        np.testing.assert_allclose(m.gain_margins, reference.gain_margins, rtol=1e-4)
        assert len(m.phase_margins) == len(reference.phase_margins)


def test_the_sampled_bound_is_infinite_on_a_pole():
    """At z = 1 with a double integrator the solve is undetermined: no finite bound."""
    Phi, Gam, C, D = sampled(LOOPS["type2"][0], 1.0, 1e-3)
    ss = sampled_state_space(Phi, Gam, C, D, 1e-3)
    assert np.isinf(ss.response_error(np.array([1.0 + 0j]))[0])
    assert np.isfinite(ss.response_error(np.array([np.exp(0.1j)]))[0])


def test_ga_ranks_ignore_the_last_bits_and_keep_position_on_ties():
    scores = np.array([3.0, 1.0, 1.0 * (1 + 4e-16), 2.0, np.inf, 1.0 * (1 - 3e-16)])
    assert rank_order(scores).tolist() == [1, 2, 5, 3, 0, 4]
    # a real difference (1e-6) still orders
    assert rank_order(np.array([1.0 + 1e-6, 1.0])).tolist() == [1, 0]


def test_the_hybrid_start_is_decided_beyond_the_refinements_accuracy():
    from types import SimpleNamespace

    from studio.reduction.hybrid import TIE, better_start

    def runs(**errors):
        return {name: SimpleNamespace(error=e) for name, e in errors.items()}

    tie = 1.0 * (1 - TIE / 10)  # closer than the refinements' accuracy: balanced truncation stays
    assert better_start(runs(ga=tie, balanced_truncation=1.0)) == "balanced_truncation"
    assert better_start(runs(balanced_truncation=1.0, ga=tie)) == "balanced_truncation"
    assert better_start(runs(ga=0.9, balanced_truncation=1.0)) == "ga"
    assert better_start(runs(ga=1.0, balanced_truncation=1.0, routh=tie)) == "balanced_truncation"
    assert better_start(runs(ga=1.0, routh=0.5)) == "routh"
