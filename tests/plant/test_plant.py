"""Plant models, HOM analysis and discretisation against independent references."""

import control
import numpy as np
import pytest

from studio.plant import (
    TransferFunction,
    analyse_hom,
    antiroll_bar_actuator,
    hankel_singular_values,
    modal_realisation,
    zoh,
)
from studio.problem import load_problem
from studio.problem.schema import AntirollBarParameters
from tests.conftest import EQ5_DEN, EQ5_NUM, PROBLEMS


def _sorted(z):
    z = np.asarray(z, dtype=complex)
    return z[np.lexsort((z.imag, z.real))]


def test_dc_gain_is_b0_over_a0(eq5):
    # closed form: G(0) = b0/a0 = 1.897e12 / 3.271e10 (paper eq. 5)
    assert eq5.dc_gain == pytest.approx(1.897e12 / 3.271e10, rel=1e-14)
    assert eq5.dc_gain == pytest.approx(58.0, abs=0.01)


def test_zeros_closed_form(eq5):
    # b3 s^3 + b2 s^2 + b1 s + b0 = b3 (s + b2/b3)(s^2 + b1/b3) for the printed eq. (5)
    b3, b2, b1, _ = EQ5_NUM
    expected = [-b2 / b3, 1j * np.sqrt(b1 / b3), -1j * np.sqrt(b1 / b3)]
    np.testing.assert_allclose(_sorted(analyse_hom(eq5).zeros), _sorted(expected), rtol=1e-12)
    np.testing.assert_allclose(abs(np.sqrt(b1 / b3)), 408.8, atol=0.05)


def test_poles_match_python_control(eq5):
    np.testing.assert_allclose(
        _sorted(analyse_hom(eq5).poles), _sorted(control.tf(EQ5_NUM, EQ5_DEN).poles()), rtol=1e-9
    )


def test_modes_frequency_and_damping(eq5):
    for mode in analyse_hom(eq5).modes:
        assert mode.natural_frequency == pytest.approx(abs(mode.pole))
        assert mode.damping == pytest.approx(-mode.pole.real / abs(mode.pole))
    assert analyse_hom(eq5).stable


def test_modal_realisation_reproduces_frequency_response(eq5):
    ss = modal_realisation(eq5)
    sys = control.ss(*ss.as_tuple())
    w = np.logspace(-2, 2.5, 40)
    reference = control.tf(EQ5_NUM, EQ5_DEN)(1j * w)  # python-control's own evaluation
    # relative to the DC level: far above the poles |G| is 1e-9 of it, a difference of large terms
    np.testing.assert_allclose(sys(1j * w), reference, rtol=1e-9, atol=1e-12 * abs(eq5.dc_gain))


def test_modal_realisation_handles_feedthrough_and_real_poles():
    g = TransferFunction.from_coefficients([2.0, 3.0, 5.0], [1.0, 3.0, 2.0])
    ss = modal_realisation(g)
    assert ss.D == 2.0
    s = np.array([0.3j, 2.0 + 1j, 10j])
    response = [(ss.C @ np.linalg.solve(x * np.eye(2) - ss.A, ss.B))[0, 0] + ss.D for x in s]
    np.testing.assert_allclose(response, g(s), rtol=1e-12)


def test_repeated_poles_stay_one_dense_block():
    g = TransferFunction.from_coefficients([1.0], [1.0, 2.0, 1.0])  # (s + 1)^2
    ss = modal_realisation(g)
    assert ss.form.startswith("block-diagonal")
    s = np.array([0.5j, 3j])
    response = [(ss.C @ np.linalg.solve(x * np.eye(2) - ss.A, ss.B))[0, 0] for x in s]
    np.testing.assert_allclose(response, g(s), rtol=1e-12)


def test_hsv_first_order_closed_form():
    # G = b/(s + a): sigma_1 = |b|/(2a)
    g = TransferFunction.from_coefficients([3.0], [1.0, 2.0])
    np.testing.assert_allclose(hankel_singular_values(modal_realisation(g)), [0.75], rtol=1e-14)


def test_hsv_against_slycot_on_a_well_conditioned_system():
    g = TransferFunction.from_coefficients([1.0, 4.0, 2.0], [1.0, 6.0, 11.0, 6.0])
    reference = control.hsvd(control.ss(control.tf(g.num, g.den)))  # slycot, companion form
    np.testing.assert_allclose(hankel_singular_values(modal_realisation(g)), np.sort(reference.real)[::-1], rtol=1e-8)


def test_hsv_of_eq5_are_finite_and_full_rank(eq5):
    hom = analyse_hom(eq5)
    hsv = hom.hankel_singular_values
    assert hsv.size == 8 and np.all(np.isfinite(hsv)) and np.all(hsv > 0)
    assert np.all(np.diff(hsv) <= 0)
    # sum of HSVs bounds the H-infinity norm from above, and sigma_1 from below (Glover)
    peak = np.max(np.abs(eq5(1j * np.logspace(-3, 4, 20000))))
    assert hsv[0] <= peak * (1 + 1e-6) and peak <= 2 * hsv.sum() * (1 + 1e-6)


def test_minimality_verdict_of_eq5(eq5):
    m = analyse_hom(eq5).minimality
    assert m.minimal
    assert m.naive_ctrb_rank == 3  # the paper's "rank(ctrb) = 3", reproduced as an artefact
    assert m.naive_ctrb_condition > 1e25
    assert np.min(m.pole_zero_distance) > 0.1
    assert "artefact" in m.verdict


def test_exact_cancellation_is_flagged():
    # (s + 2)/((s + 2)(s + 5)), built without cancelling
    g = TransferFunction.from_coefficients([1.0, 2.0], np.polymul([1.0, 2.0], [1.0, 5.0]))
    m = analyse_hom(g).minimality
    assert not m.minimal and "a cancellation" in m.verdict


def test_unstable_plant_has_no_hsv():
    hom = analyse_hom(TransferFunction.from_coefficients([1.0], [1.0, -1.0]))
    assert not hom.stable and hom.hankel_singular_values is None


def _coefficient_errors(chain_tf):
    return np.abs(chain_tf.num / np.array(EQ5_NUM) - 1), np.abs(chain_tf.den / np.array(EQ5_DEN) - 1)


def test_physical_chain_reproduces_eq5():
    num_err, den_err = _coefficient_errors(antiroll_bar_actuator(AntirollBarParameters()).output)
    assert np.all(num_err < 2e-3)
    # Every coefficient is within 0.2% except a2, which is 0.273% off: with m*g*h fitted to a0,
    # no reading of eq. (1) we tried brings a2 inside 0.2%, so the printed a2 (1.046e11 vs our
    # 1.0431e11) is the likelier rounding/typing slip. Reported, not tuned away.
    a2 = 6
    assert np.all(np.delete(den_err, a2) < 2e-3)
    assert den_err[a2] < 3e-3


def test_transducer_ratio_scales_the_output():
    base = antiroll_bar_actuator(AntirollBarParameters()).output
    scaled = antiroll_bar_actuator(AntirollBarParameters(transducer_ratio=True)).output
    p = AntirollBarParameters()
    np.testing.assert_allclose(scaled.num, base.num * p.L / p.d_a, rtol=1e-14)
    np.testing.assert_allclose(scaled.den, base.den, rtol=1e-14)


def test_chain_exposes_intermediate_signals():
    chain = antiroll_bar_actuator(AntirollBarParameters())
    assert chain.spool_displacement.order == 3  # PF (1) x BW (2)
    assert chain.actuator_extension.order == 6
    assert chain.spool_displacement.dc_gain == pytest.approx(1.0)  # both filters have unit DC gain
    p = AntirollBarParameters()
    a14 = p.K_pe * p.K_h / p.A_p**2
    assert chain.actuator_extension.dc_gain == pytest.approx(p.K_x / p.A_p / a14, rel=1e-12)


def test_zoh_first_order_closed_form():
    # ZOH of a/(s + a): (1 - e^{-aT}) / (z - e^{-aT})
    a, ts = 2.0, 0.1
    gd = zoh(TransferFunction.from_coefficients([a], [1.0, a]), ts)
    np.testing.assert_allclose(gd.den, [1.0, -np.exp(-a * ts)], rtol=1e-14)
    np.testing.assert_allclose(gd.num, [0.0, 1 - np.exp(-a * ts)], rtol=1e-12, atol=1e-15)


def test_zoh_integrator():
    gd = zoh(TransferFunction.from_coefficients([1.0], [1.0, 0.0]), 0.1)
    np.testing.assert_allclose(gd.den, [1.0, -1.0], rtol=1e-14)
    np.testing.assert_allclose(gd.num, [0.0, 0.1], rtol=1e-12, atol=1e-15)


def test_zoh_of_eq5_against_python_control(eq5):
    gd = zoh(eq5, 0.1)
    reference = control.c2d(control.tf(EQ5_NUM, EQ5_DEN), 0.1, "zoh")  # slycot/scipy path
    np.testing.assert_allclose(gd.den, reference.den[0][0], rtol=1e-8)
    np.testing.assert_allclose(gd.num[1:], reference.num[0][0], rtol=1e-7)
    assert gd.num[0] == 0.0


def test_zoh_of_eq5_against_the_paper_section_4_1(eq5):
    """Compared, not tuned: see the comparison table in results.json (discrete.hom.paper)."""
    paper = load_problem(PROBLEMS / "antiroll_bar.yaml").paper.discrete_hom
    gd = zoh(eq5, 0.1)
    # The denominator from the printed eq. (5) agrees with the printed one to 2.1%: the fast
    # pair at 460.8 rad/s maps to an angle of 46 rad per sample, so a 0.1% rounding of the
    # continuous coefficients moves the discrete ones by about 1%.
    np.testing.assert_allclose(gd.den, paper.den, rtol=0.025)
    # The denominator from the physical chain (unrounded coefficients) agrees to 0.3%, the
    # largest gap being b1 = 0.0024, printed to two digits only.
    chain = antiroll_bar_actuator(AntirollBarParameters()).output
    np.testing.assert_allclose(zoh(chain, 0.1).den, paper.den, rtol=3e-3)
    # The printed numerator is not a ZOH numerator of either model: a7 is 0.00442 printed,
    # 0.00328 computed (-26%), and a0 is 8.4e-8 printed, 3.4e-7 computed. Recorded here so a
    # change in that finding is noticed.
    rel = gd.num[1:] / np.array(paper.num) - 1
    assert rel[0] == pytest.approx(-0.258, abs=0.01)
    assert np.max(np.abs(rel)) > 1.0
