"""Outward-rounded interval arithmetic on arrays (studio.robustness.intervals).

References: exact rational arithmetic (fractions.Fraction) on points drawn inside the intervals,
and closed-form derivatives; every enclosure must hold the exact value.
"""

from fractions import Fraction

import numpy as np
import pytest

from studio.robustness.intervals import Interval, Jet, down, up

RNG_SEED = 11


def random_intervals(rng, n, complex_=True):
    def side():
        a, b = (
            rng.normal(0, 3, n) * 10.0 ** rng.integers(-3, 4, n),
            rng.exponential(1.0, n) * rng.choice([0, 1e-9, 1], n),
        )
        return a - b * rng.uniform(0, 1, n), a + b * rng.uniform(0, 1, n)

    rl, rh = side()
    il, ih = side() if complex_ else (0.0, 0.0)
    return Interval(rl, rh, il, ih)


def points_in(x: Interval, rng):
    t, u = rng.uniform(0, 1, np.shape(x.rl)), rng.uniform(0, 1, np.shape(x.rl))
    re = x.rl + t * (x.rh - x.rl)
    im = x.il + u * (np.asarray(x.ih) - np.asarray(x.il)) if np.ndim(x.il) else np.zeros_like(re)
    return np.clip(re, x.rl, x.rh), (np.clip(im, x.il, x.ih) if np.ndim(x.il) else im)


def contains(x: Interval, i: int, re: Fraction, im: Fraction) -> bool:
    pick = lambda a: float(a[i]) if np.ndim(a) else float(a)  # noqa: E731
    return Fraction(pick(x.rl)) <= re <= Fraction(pick(x.rh)) and Fraction(pick(x.il)) <= im <= Fraction(pick(x.ih))


@pytest.mark.parametrize("operation", ["add", "sub", "mul", "div"])
def test_each_operation_encloses_the_exact_result_of_points_inside(operation):
    rng = np.random.default_rng(RNG_SEED)
    n = 400
    a, b = random_intervals(rng, n), random_intervals(rng, n)
    out = {"add": a + b, "sub": a - b, "mul": a * b, "div": a / b}[operation]
    (ar, ai), (br, bi) = points_in(a, rng), points_in(b, rng)
    checked = 0
    for i in range(n):
        x, y = (Fraction(float(ar[i])), Fraction(float(ai[i]))), (Fraction(float(br[i])), Fraction(float(bi[i])))
        if operation == "div" and y == (0, 0):
            continue
        if operation == "add":
            re, im = x[0] + y[0], x[1] + y[1]
        elif operation == "sub":
            re, im = x[0] - y[0], x[1] - y[1]
        elif operation == "mul":
            re, im = x[0] * y[0] - x[1] * y[1], x[0] * y[1] + x[1] * y[0]
        else:
            d = y[0] ** 2 + y[1] ** 2
            re, im = (x[0] * y[0] + x[1] * y[1]) / d, (x[1] * y[0] - x[0] * y[1]) / d
        lo = [float(out.rl[i]), float(out.il[i])]
        if any(np.isnan(lo)):  # unbounded: the divisor's rectangle reaches 0
            assert operation == "div"
            continue
        assert contains(out, i, re, im), (operation, i)
        checked += 1
    assert checked > n * 0.9


def test_moduli_bound_the_exact_modulus_and_a_rectangle_holding_zero_has_lower_bound_zero():
    rng = np.random.default_rng(RNG_SEED + 1)
    x = random_intervals(rng, 400)
    low, high = x.abs_lower(), x.abs_upper()
    re, im = points_in(x, rng)
    for i in range(400):
        square = Fraction(float(re[i])) ** 2 + Fraction(float(im[i])) ** 2
        assert Fraction(float(low[i])) ** 2 <= square <= Fraction(float(high[i])) ** 2
    around_zero = Interval(np.array([-1.0, 0.0]), np.array([1.0, 0.0]), np.array([-1.0, 0.0]), np.array([2.0, 0.0]))
    assert np.all(around_zero.abs_lower() == 0.0)


def test_outward_rounding_moves_past_the_neighbouring_float():
    x = np.array([0.0, 5e-324, -5e-324, 1.0, -1.0, 2.0**-1022, 3.0, 1e300, -1e300, 0.1])
    assert np.all(down(x) <= np.nextafter(x, -np.inf)) and np.all(up(x) >= np.nextafter(x, np.inf))
    normal = np.abs(x) > 1e-290
    three_below = np.nextafter(np.nextafter(np.nextafter(x, -np.inf), -np.inf), -np.inf)
    assert np.all(down(x)[normal] >= three_below[normal])  # by at most 2 ulp
    assert np.all(x[~normal] - down(x[~normal]) <= 2.0**-1021)  # near 0: by the least normal number


def test_a_reciprocal_of_a_rectangle_holding_zero_is_unbounded():
    z = Interval(np.array([-1.0, 1.0]), np.array([1.0, 2.0]), np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    inverse = z.reciprocal()
    assert np.isnan(inverse.rl[0]) and np.all(np.isfinite([inverse.rl[1], inverse.rh[1]]))


def test_a_jet_encloses_the_closed_form_derivative_over_the_interval():
    """f(x, y) = (x^2 y + 3)/(x - 5 j): ∂f/∂x = (2xy (x - 5j) - (x^2 y + 3))/(x - 5j)^2, ∂f/∂y = x^2/(x - 5j)."""
    lo, hi = np.array([0.5, -2.0]), np.array([0.75, -1.5])
    x, y = Jet.variable(lo[:1], hi[:1], 0, 2), Jet.variable(lo[1:], hi[1:], 1, 2)
    f = (x * x * y + 3.0) / (x - Interval(0.0, 0.0, 5.0, 5.0))
    g = f.gradient
    for a in np.linspace(lo[0], hi[0], 7):
        for b in np.linspace(lo[1], hi[1], 7):
            z = complex(a, -5.0)
            value = (a * a * b + 3) / z
            dx = (2 * a * b * z - (a * a * b + 3)) / z**2
            dy = a * a / z
            for v, enc in ((value, f.value), (dx, _row(g, 0)), (dy, _row(g, 1))):
                assert enc.rl[0] - 1e-12 <= v.real <= enc.rh[0] + 1e-12
                assert enc.il[0] - 1e-12 <= v.imag <= enc.ih[0] + 1e-12


def _row(g: Interval, i: int) -> Interval:
    return Interval(g.rl[i], g.rh[i], g.il[i] if np.ndim(g.il) else g.il, g.ih[i] if np.ndim(g.ih) else g.ih)
