"""The ball enclosures of the sampled loop hold the values of independent computations:
the ZOH of a first-order plant in closed form (with and without a fractional input delay),
studio's state-space ZOH (matrix exponentials) on the paper's 8th-order actuator, and
Kharitonov's verdict against the closed-form Hurwitz condition of interval cubics."""

import mpmath
import numpy as np
import pytest
from flint import acb, arb

from studio.plant.build import build_plant
from studio.plant.discretise import zoh
from studio.problem import load_problem
from studio.robustness.enclosure import SampledFamily, ball, sampled_family
from studio.robustness.family import plant_family
from studio.robustness.hurwitz import interval_hurwitz, routh_hurwitz
from studio.robustness.jet import Jet, polynomial_on_circle
from tests.conftest import PROBLEMS

T = 0.1


def first_order_zoh(k, a, w, tau=0.0):
    """k e^{-s tau}/(s + a) under a ZOH at T, 0 <= tau < T (the modified z-transform), at e^{jwT}."""
    z = np.exp(1j * w * T)
    if tau == 0:
        return (k / a) * (1 - np.exp(-a * T)) / (z - np.exp(-a * T))
    c1 = 1 - np.exp(-a * (T - tau))
    c2 = np.exp(-a * (T - tau)) - np.exp(-a * T)
    return (k / a) * (c1 * z + c2) / (z * (z - np.exp(-a * T)))


def contains(enclosure: acb, value: complex, slack: float = 1e-12) -> bool:
    """``value`` (a float computation, accurate to about ``slack`` relative) lies in ``enclosure``."""
    pad = slack * max(abs(value), 1e-300)
    widened = enclosure + acb(arb(0, pad), arb(0, pad))
    return bool(widened.contains(acb(value.real, value.imag)))


def first_order(k, a):
    return [([k], [1.0, a])]


@pytest.mark.parametrize("tau", [0.0, 0.03, 0.07])
def test_a_cell_encloses_every_first_order_plant_and_frequency_in_it(tau, rng):
    box = first_order(ball(0.8, 1.2), ball(0.5, 2.0))
    sampled = sampled_family(box, T, tau, 1e-9)
    for lo_w in (0.0, 1.0, 9.5, 30.0):
        cell = sampled.response(first_order(ball(0.95, 1.0), ball(1.0, 1.1)), ball(lo_w, lo_w + 0.05))
        for _ in range(50):
            k, a, w = rng.uniform(0.95, 1.0), rng.uniform(1.0, 1.1), rng.uniform(lo_w, lo_w + 0.05)
            assert contains(cell, complex(first_order_zoh(k, a, w, tau)))


def test_a_point_enclosure_is_as_tight_as_its_alias_tail_and_holds_the_closed_form():
    """At a point the only width left is the tail's (a relative degree of 1 decays slowly)."""
    sampled = sampled_family(first_order(arb(2.0), arb(0.7)), T, 0.0, 1e-12)
    for w in np.linspace(0.01, np.pi / T, 37):
        value = sampled.response(first_order(arb(2.0), arb(0.7)), arb(float(w)))
        exact = complex(first_order_zoh(2.0, 0.7, w))
        assert contains(value, exact)
        assert float(value.real.rad()) < sampled.tail * (1 + 1e-6) + 1e-9 * abs(exact)


def far_aliases(plant, w, terms, count=100_000):
    """Σ over terms < |k| <= count of H(jν_k) G(jν_k), summed in floating point."""
    ws = 2 * np.pi / T
    k = np.concatenate([np.arange(-count, -terms), np.arange(terms + 1, count + 1)])
    nu = w + k * ws
    return np.sum(np.exp(-1j * nu * T / 2) * np.sinc(nu * T / (2 * np.pi)) * plant(1j * nu))


def test_the_alias_tail_bound_covers_the_terms_left_out():
    """Relative degree 2: the aliases beyond K (10^5 of them, the rest below 1e-15) are below the bound."""
    factors = [([1.0], [1.0, 2.0, 1.0])]
    sampled = sampled_family(factors, T, 0.0, 1e-4)
    assert not sampled.integrator_tail
    for w in (0.0, 5.0, np.pi / T):
        assert abs(far_aliases(lambda s: 1 / (s + 1) ** 2, w, sampled.terms)) <= sampled.tail


def test_a_relative_degree_of_one_sums_its_integrator_aliases_in_closed_form():
    """k/(s+a) = k/s - k a/(s (s+a)): the far aliases equal the Hurwitz-zeta sum of k/s's within
    the tail bound of the remainder (10^5 aliases summed here, those of k/s beyond them by
    mpmath's zeta; the remainder's beyond them are below 2e-10)."""
    factors = first_order(arb(1.5), arb(0.8))
    sampled = sampled_family(factors, T, 0.0, 1e-9)
    assert sampled.integrator_tail
    count, ws = 100_000, 2 * np.pi / T
    for w in (0.3, 5.0, np.pi / T):
        x = w / ws
        beyond = complex(mpmath.zeta(2, count + 1 + x) + mpmath.zeta(2, count + 1 - x))
        beyond *= -1.5 * (1 - np.exp(-1j * w * T)) / (T * ws**2)
        direct = far_aliases(lambda s: 1.5 / (s + 0.8), w, sampled.terms, count) + beyond
        closed = sampled._integrator_tail(factors, arb(float(w)))
        gap = abs(direct - complex(float(closed.real.mid()), float(closed.imag.mid())))
        assert gap <= sampled.tail + 2e-10


def test_the_actuator_enclosure_holds_the_state_space_zoh():
    """The aliasing sum in balls against studio's ZOH (matrix exponentials of the block-modal
    realisation), on the paper's 8th-order actuator at its nominal parameters."""
    problem = load_problem(PROBLEMS / "antiroll_bar_uncertain.yaml")
    family = plant_family(problem)
    factors = family.plant_factors(family.box.nominal, arb)
    sampled = sampled_family(factors, T, 0.0, 1e-9)
    gd = zoh(build_plant(problem.plant).hom, T, 0.0)
    for w in (0.01, 1.0, 5.43, 11.08, 20.0, 31.4):
        value = sampled.response(factors, arb(w))
        reference = complex(gd(np.array(np.exp(1j * w * T))))
        assert contains(value, reference, slack=1e-9)  # the state-space ZOH's own accuracy


def test_a_plant_that_is_not_strictly_proper_is_refused():
    with pytest.raises(ValueError, match="strictly proper"):
        sampled_family([([1.0, 0.0], [1.0, 1.0])], T, 0.0, 1e-6)


def test_sampled_family_counts_terms_and_tail():
    sampled = sampled_family(first_order(arb(1.0), arb(1.0)), T, 0.0, 1e-6)
    assert isinstance(sampled, SampledFamily) and sampled.tail <= 1e-6 or sampled.terms == 64


def cubic(a2, a1, a0):
    return [arb(1.0), a2, a1, a0]


@pytest.mark.parametrize(
    ("a2", "a1", "a0", "stable"),
    [
        ((2.0, 3.0), (3.0, 4.0), (1.0, 5.0), True),  # min a2 * min a1 = 6 > 5
        ((2.0, 3.0), (2.0, 4.0), (1.0, 5.0), False),  # 2 * 2 = 4 < 5: one member is not Hurwitz
        ((0.5, 1.0), (1.0, 2.0), (0.1, 0.4), True),
    ],
)
def test_kharitonov_agrees_with_the_cubic_hurwitz_condition(a2, a1, a0, stable):
    """s^3 + a2 s^2 + a1 s + a0 with interval coefficients: all Hurwitz iff min(a2) min(a1) > max(a0)."""
    assert (min(a2) * min(a1) > max(a0)) is stable
    verdict = interval_hurwitz(cubic(ball(*a2), ball(*a1), ball(*a0)))
    assert verdict is stable


def test_routh_decides_against_numpy_roots(rng):
    for _ in range(200):
        coefficients = np.concatenate([[1.0], rng.uniform(-0.5, 3.0, rng.integers(1, 6))])
        roots = np.roots(coefficients)
        margin = np.max(roots.real)
        if abs(margin) < 1e-6:
            continue
        verdict = routh_hurwitz([arb(float(c)) for c in coefficients])
        assert verdict is bool(margin < 0)


@pytest.mark.parametrize("seed", range(5))
def test_a_polynomial_on_the_circle_over_an_angle_jet_encloses_its_value_and_derivative(seed):
    """Σ c_i e^{-j i x} and its derivative Σ -j i c_i e^{-j i x} (closed form, in complex floats)
    at points of the interval lie in the jet's value and in its gradient (x the only variable,
    scaled by 0.7: the gradient is 0.7 times the derivative), to the floats' own rounding."""
    rng = np.random.default_rng(seed)
    c = rng.normal(size=12)
    lo, hi = sorted(rng.uniform(0, np.pi, 2))
    jet = polynomial_on_circle(c, Jet.variable(ball(lo, hi), 0, 1) * arb(0.7))
    i = np.arange(c.size)
    for x in np.linspace(lo, hi, 7):
        value = np.sum(c * np.exp(-1j * i * 0.7 * x))
        slope = np.sum(-1j * i * c * np.exp(-1j * i * 0.7 * x)) * 0.7
        assert jet.value.overlaps(_near(value)) and jet.gradient[0].overlaps(_near(slope))


def _near(z: complex) -> acb:
    """The float z as a ball of radius 1e-13 (its own rounding)."""
    return acb(arb(z.real, 1e-13), arb(z.imag, 1e-13))
