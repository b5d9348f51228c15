"""The H-infinity norm reported is never below a value attained (issue 27): the sweep's peak is
refined between its grid neighbours, and where it exceeds AB13DD's value it is the one reported,
with hinf_two_methods failing visibly and saying so. Reference: the resonance peak of
w0²/(s² + 2ζ w0 s + w0²), 1/(2ζ sqrt(1 - ζ²)) at w0 sqrt(1 - 2ζ²)."""

import math

import pytest

from studio.plant.realisation import block_realisation
from studio.plant.transfer import TransferFunction
from studio.reduction import hinf, norms
from studio.reduction.checks import reduction_checks

W0, ZETA = 278.0, 0.01


def resonance():
    return block_realisation(TransferFunction.from_coefficients([W0**2], [1.0, 2 * ZETA * W0, W0**2]))


def zero():
    return block_realisation(TransferFunction.from_coefficients([0.0], [1.0, 1.0]))


PEAK = 1 / (2 * ZETA * math.sqrt(1 - ZETA**2))
WHERE = W0 * math.sqrt(1 - 2 * ZETA**2)


def test_the_refined_sweep_peak_is_the_closed_form_resonance():
    value, w = hinf.hinf_sweep(resonance(), points=200)  # a coarse grid: the refinement finds the peak
    assert value == pytest.approx(PEAK, rel=1e-9) and w == pytest.approx(WHERE, rel=1e-6)


@pytest.mark.parametrize("zeta", [0.3, 1e-3, 1e-6])
def test_the_nested_grids_find_a_peak_of_any_sharpness(zeta):
    """A resonance 1e6 times narrower than the grid's spacing is still found to 1e-9."""
    g = block_realisation(TransferFunction.from_coefficients([W0**2], [1.0, 2 * zeta * W0, W0**2]))
    value, w = hinf.hinf_sweep(g, points=50)
    assert value == pytest.approx(1 / (2 * zeta * math.sqrt(1 - zeta**2)), rel=1e-9)
    assert w == pytest.approx(W0 * math.sqrt(1 - 2 * zeta**2), rel=1e-6)


def test_ab13dd_agrees_and_is_kept():
    n = norms.error_norms_between(resonance(), zero())
    assert n.hinf == pytest.approx(PEAK, rel=1e-9) and n.hinf_ab13dd is None
    two = [c for c in reduction_checks({"m": n}, None, {}) if c.name == "hinf_two_methods"]
    assert two[0].passed and "reported" not in two[0].detail
    from studio.model.codec import to_json

    assert "hinf_ab13dd" not in to_json(n)  # written only where the sweep's value replaced AB13DD's


def test_a_value_below_the_attained_peak_is_replaced_and_said(monkeypatch):
    short = PEAK * (1 - 9e-4)  # an AB13DD 0.09 % below the peak, as issue 27 met on a benchmark
    monkeypatch.setattr(norms, "hinf_norm", lambda system, tolerance=hinf.HINF_TOLERANCE: (short, 200.0))
    n = norms.error_norms_between(resonance(), zero())
    assert n.hinf == pytest.approx(PEAK, rel=1e-9) and n.hinf_frequency == pytest.approx(WHERE, rel=1e-6)
    assert n.hinf_ab13dd == short
    two = next(c for c in reduction_checks({"m": n}, None, {}) if c.name == "hinf_two_methods")
    assert two.passed is False and two.limit == pytest.approx(short) and "refined sweep peak" in two.detail


def test_the_larger_norm_survives_the_results_round_trip(monkeypatch):
    from studio.model.codec import from_json, to_json
    from studio.model.reduction import Norms

    monkeypatch.setattr(norms, "hinf_norm", lambda system, tolerance=hinf.HINF_TOLERANCE: (PEAK * 0.99, 200.0))
    n = norms.error_norms_between(resonance(), zero())
    back = from_json(Norms, to_json(n))
    assert back.hinf == n.hinf and back.hinf_ab13dd == n.hinf_ab13dd
