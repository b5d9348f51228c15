"""Which poles are stable: proved on the denominator's own roots (ball arithmetic) where the
realisation's eigenvalue bounds are too pessimistic (issue 27: a plant with a pole per decade,
given by its coefficients, was refused as having 11 unstable or marginal poles)."""

import numpy as np
import pytest

from studio.plant.realisation import stable_split
from studio.plant.transfer import TransferFunction


def decades(extra=()):
    poles = [-(10.0**k) for k in range(-4, 7)] + list(extra)
    return TransferFunction.from_coefficients([float(np.prod(np.abs(poles)))], np.poly(poles))


def test_a_pole_per_decade_given_by_coefficients_is_stable():
    split = stable_split(decades())
    assert split.unstable_order == 0 and split.stable.order == 11


@pytest.mark.parametrize("pole", [1e-4, 1.0, 0.0])
def test_an_unstable_or_marginal_pole_among_the_decades_is_kept(pole):
    # an unstable pole at +1e-4 or +1, or an integrator: exactly one pole on or right of the axis
    split = stable_split(decades([pole]))
    assert split.unstable_order >= 1
    assert np.any(np.isclose(split.unstable_poles.real, pole, atol=1e-6 + 1e-6 * abs(pole)))


def test_a_repeated_pole_proves_nothing_and_the_eigenvalue_bounds_decide():
    # (s + 1)^2 (s + 2): the roots cannot be isolated; the realisation's own bounds say stable
    g = TransferFunction.from_coefficients([2.0], np.poly([-1.0, -1.0, -2.0]))
    assert stable_split(g).unstable_order == 0
    integrator = TransferFunction.from_coefficients([1.0], np.poly([0.0, 0.0, -2.0]))
    assert stable_split(integrator).unstable_order == 2


def test_the_decades_plant_solves_to_order_three(tmp_path, capsys):
    from studio import cli
    from tests.conftest import write_problem

    poles = [-(10.0**k) for k in range(-4, 7)]
    den = ", ".join(repr(float(c)) for c in np.poly(poles))
    text = (f"name: decades\nplant:\n  transfer_function: {{num: [{float(np.prod(np.abs(poles)))!r}], den: [{den}]}}\n"
            "reduction: {order: 3, ga: {population: 20, generations: 5}}\nreport: {formats: []}\n")  # fmt: skip
    assert cli.main(["solve", str(write_problem(tmp_path, text)), "--out", str(tmp_path / "out")]) == 0
