"""End to end on plants beyond the paper: an integrator servo, and scale invariance."""

import json

import numpy as np
import pytest

from studio import cli
from studio.plant import TransferFunction
from studio.problem.schema import ReductionSpec
from studio.reduction import reduce_model
from tests.conftest import write_problem

SERVO = """
name: servo
plant:
  zpk: {poles: [0.0, -1.0, -10.0, -10.0], gain: 100.0}
reduction:
  order: 2
  ga: {population: 30, generations: 30, elite: 3}
control:
  sampling_time: 0.1
  designs:
    pp:
      type: pole_placement
      closed_loop: {continuous: [{natural_frequency: 2.0, damping: 0.8}]}
report: {formats: [html]}
"""


def test_integrator_servo_solves_end_to_end(tmp_path, capsys):
    """1/(s(s+1)(0.1s+1)^2): the integrator is kept exactly, the stable part reduced."""
    out = tmp_path / "out"
    assert cli.main(["solve", str(write_problem(tmp_path, SERVO)), "--out", str(out)]) == 0
    results = json.loads((out / "results.json").read_text())
    red = results["reduction"]
    assert red["unstable_order"] == 1
    den = np.asarray(red["hybrid"]["den"])
    assert abs(den[-1]) < 1e-12 * np.max(np.abs(den))  # the ROM keeps the pole at s = 0
    # the residue of the integrator is G(s)·s at 0 = 100/(1·100) = 1, in closed form
    num = np.asarray(red["hybrid"]["num"])
    assert num[-1] / den[-2] == pytest.approx(1.0, rel=1e-9)
    assert red["hybrid"]["error"] <= red["baselines"]["balanced_truncation"]["error"] * (1 + 1e-9)
    assert (out / "report.html").stat().st_size > 10_000


SPEC = ReductionSpec(order=2, ga={"population": 30, "generations": 30, "elite": 3, "seed": 3})
BASE = TransferFunction.from_coefficients([2.0, 1.0], np.real(np.poly([-1.0, -2.0, -0.5 + 3j, -0.5 - 3j, -6.0])))


@pytest.mark.parametrize("gain", [1e-15, 1e15, 3.7])
def test_errors_scale_with_the_gain_only(gain):
    ref = reduce_model(BASE, None, SPEC)
    scaled = reduce_model(TransferFunction.from_coefficients(BASE.num * gain, BASE.den), None, SPEC)
    assert scaled.hybrid.error / gain == pytest.approx(ref.hybrid.error, rel=1e-6)
    assert scaled.ga.error / gain == pytest.approx(ref.ga.error, rel=1e-6)
    assert scaled.rom_name == ref.rom_name and scaled.hybrid_start == ref.hybrid_start
    assert scaled.baselines["balanced_truncation"].error / gain == pytest.approx(
        ref.baselines["balanced_truncation"].error, rel=1e-6
    )


@pytest.mark.parametrize("k", [1e-4, 1e4])
def test_errors_do_not_depend_on_the_unit_of_time(k):
    """G(s/k): the impulse response is k g(k t), so L1 is unchanged."""
    ref = reduce_model(BASE, None, SPEC)
    n = BASE.order
    powers = k ** np.arange(n + 1)
    num = np.pad(BASE.num, (BASE.den.size - BASE.num.size, 0)) * powers
    fast = reduce_model(TransferFunction.from_coefficients(num, BASE.den * powers), None, SPEC)
    assert fast.hybrid.error == pytest.approx(ref.hybrid.error, rel=1e-6)


@pytest.mark.parametrize("gain", [1e-9, 1.0, 1e9])
def test_pole_placement_does_not_depend_on_the_plant_gain(gain):
    """The same design at any gain: R scales by 1/gain, S and the Sylvester condition do not change."""
    from studio.control.design.bezout import solve_bezout

    A, B = [1.0, -1.5, 0.7], [0.0, 0.1 * gain, 0.05 * gain]
    P = [1.0, -1.2, 0.4, -0.05]
    ref = solve_bezout(A, [0.0, 0.1, 0.05], 0, [1.0, -1.0], [1.0], P)
    sol = solve_bezout(A, B, 0, [1.0, -1.0], [1.0], P)
    np.testing.assert_allclose(sol.S, ref.S, rtol=1e-12)
    np.testing.assert_allclose(sol.R * gain, ref.R, rtol=1e-12)
    assert sol.condition_number == pytest.approx(ref.condition_number, rel=1e-9)
    # the Bezout identity itself, by polynomial multiplication
    achieved = np.polyadd(np.polymul(A[::-1], sol.S[::-1]), np.polymul(B[::-1], sol.R[::-1]))[::-1]
    np.testing.assert_allclose(achieved[: len(P)], P, atol=1e-12)


def test_hinf_rom_poles_stay_in_a_physical_range():
    """100/((s+1)(s^2+0.02s+100)) to first order by H-infinity: the optimum runs off towards a
    pole at infinity; studio keeps it within 100x the HOM's fastest pole and says so."""
    g = TransferFunction.from_coefficients([100.0], np.polymul([1, 1], [1, 0.02, 100]))
    r = reduce_model(
        g, None, ReductionSpec(order=1, criterion="hinf", ga={"population": 30, "generations": 30, "elite": 3})
    )
    assert np.all(np.abs(r.rom.poles()) <= 100 * np.max(np.abs(g.poles())) * (1 + 1e-6))
    assert any("edge of the allowed range" in n for n in r.notes)
    # the peak of |G| itself (ROM = 0) is 27.44 near 9.99 rad/s; no ROM may do worse than BT here
    assert r.hybrid.error <= r.baselines["balanced_truncation"].error


@pytest.mark.parametrize("criterion", ["l1", "ise", "h2", "hinf"])
def test_unstable_pole_is_kept_exactly_by_every_criterion(criterion):
    """(s+2)/((s-1)(s+1)(s+2)(s+3)) = (1/8)/(s-1) + stable part: the ROM keeps the pole at +1 and
    its residue 1/8 (closed form), whatever the criterion."""
    g = TransferFunction.from_coefficients([1.0, 2.0], np.real(np.poly([1.0, -1.0, -2.0, -3.0])))
    r = reduce_model(
        g, None, ReductionSpec(order=2, criterion=criterion, ga={"population": 20, "generations": 20, "elite": 2})
    )
    assert r.unstable_order == 1
    poles = r.rom.poles()
    unstable = poles[poles.real > 0]
    assert unstable.size == 1 and unstable[0] == pytest.approx(1.0, rel=1e-9)
    residue = np.polyval(r.rom.num, 1.0) / np.polyval(np.polyder(r.rom.den), 1.0)
    assert residue == pytest.approx(1 / 8, rel=1e-9)
    assert r.hybrid.error is not None and np.isfinite(r.hybrid.error)
    assert any("kept exactly" in n for n in r.notes)
