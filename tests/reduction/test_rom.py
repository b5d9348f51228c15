"""The stable ROM parametrisation."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from studio.reduction.rom import RomParametrisation


@pytest.mark.parametrize("order", [1, 2, 3, 4])
@pytest.mark.parametrize("dc", [None, 2.5])
def test_partial_fractions_match_expanded_transfer_function(order, dc, rng):
    param = RomParametrisation(order, dc)
    genes = rng.normal(size=param.genes)
    poles, residues = param.poles_residues(genes)
    tf = param.transfer_function(genes)
    s = np.array([0.3j, 2.0 + 1j, 7j])
    by_fractions = np.sum(residues[0][None, :] / (s[:, None] - poles[0][None, :]), axis=1)
    np.testing.assert_allclose(by_fractions, tf(s), rtol=1e-10)
    if dc is not None:
        assert tf.dc_gain == pytest.approx(dc, rel=1e-12)


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_round_trip_through_a_transfer_function(order, rng):
    param = RomParametrisation(order)
    tf = param.transfer_function(rng.normal(size=param.genes))
    again = param.transfer_function(param.from_transfer_function(tf))
    np.testing.assert_allclose(again.den, tf.den, rtol=1e-10)
    np.testing.assert_allclose(again.num, tf.num, rtol=1e-9, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 4).flatmap(lambda r: st.tuples(st.just(r), arrays(float, 2 * r, elements=st.floats(-30, 30)))))
def test_every_individual_is_stable(case):
    order, genes = case
    poles, _ = RomParametrisation(order).poles_residues(genes)
    assert np.all(poles.real < 0)


def test_small_pole_is_computed_without_cancellation():
    # s^2 + 1e5 s + 1e-3: roots -1e-8 and -1e5; the naive formula returns 0 for the small one
    param = RomParametrisation(2)
    poles, _ = param.poles_residues(np.array([np.log(1e5), np.log(1e-3), 0.0, 1.0]))
    assert np.sort(np.abs(poles[0]))[0] == pytest.approx(1e-8, rel=1e-10)
