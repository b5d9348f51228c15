"""Zero exclusion of N, and lower bounds of |1 + L| = |N/S|, on many cells at once, in
outward-rounded interval arithmetic on arrays.

The same enclosure as :meth:`studio.robustness.branch.LoopFamily.enclose` restricted to N and S
(and N/S's own forms), for loops without a continuous input delay and whose aliases'
tail is bounded without the integrator's closed form. Since e^{-jν_k T} = e^{-jωT} = q for
every alias, the ZOH's weight H(jν_k) = (1 - q)/(jν_k T) is rational in ν_k once q is known:
the only transcendental values are q at each cell's centre frequency and the base band's
weight H(jω) = e^{-jωT/2} sinc(ωT/2) (whose rational form loses its cancellation near ω = 0),
enclosed by python-flint; q over the cell is q_c·e^{-jδT} with e^{-jδT} in
[1 - (rT)^2/2, 1] + j[-rT, rT] for |δ| <= r. Everything else is +, -, ×, ÷ on
:class:`~studio.robustness.intervals.Interval`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from flint import arb

from studio.robustness import jet as flint_jet
from studio.robustness.branch import FREQUENCY_CELLS, Cell
from studio.robustness.enclosure import JET_TERMS, above, ball, below, relative_degree
from studio.robustness.intervals import Interval, Jet, down, up, value_of

J = Interval(0.0, 0.0, 1.0, 1.0)


@dataclass(frozen=True)
class Exclusion:
    """Per cell: a lower bound of |N| and an upper bound of |S| over the cell, whether N is
    proved away from 0 (|N| > ``crossing``·|S|), |∂N|·r per dimension, a lower bound of |N/S|
    and |∂(N/S)|·r (NaN where S's enclosure holds 0); N/S's and N - S's rectangles and a lower
    bound of |S|, from which the delay margin's bounds follow."""

    n_low: np.ndarray
    s_high: np.ndarray
    proved: np.ndarray
    shares: np.ndarray  # (cells, dimensions): the parameters, then the frequency
    modulus_low: np.ndarray  # a lower bound of |N/S| = |1 + L|: also from N/S's own forms
    modulus_shares: np.ndarray  # (cells, dimensions): |∂(N/S)|·r
    ratio_forms: tuple[Interval, ...]  # N/S = 1 + L over each cell: its naive and mean-value forms
    difference: Interval  # N - S = S·L over each cell (naive), for where S's enclosure holds 0
    s_low: np.ndarray  # a lower bound of |S|


def batchable(loop) -> bool:
    """Whether :func:`exclude_zero` covers this loop (no input delay, no integrator tail)."""
    return not loop.sampled.delay and not loop.sampled.integrator_tail


def batchable_family(family) -> bool:
    """Whether the loops over ``family`` are :func:`batchable`: no input delay, and a relative
    degree of 2 or more (no integrator tail)."""
    if family.sampling_time is not None:
        return True
    return not family.delay and relative_degree(family.plant_factors(family.box.nominal)) >= 2


def exclude_zero(loop, lower: np.ndarray, upper: np.ndarray, w_lower: np.ndarray, w_upper: np.ndarray,
                 crossing: float) -> Exclusion:  # fmt: skip
    """Zero exclusion of N on the cells (``lower``/``upper``: (cells, parameters); the frequencies
    (cells,), within [0, π/T]) by the mean-value form about each centre and the naive form."""
    count = lower.shape[1] + 1
    with np.errstate(all="ignore"):
        theta, w = (lower + upper) / 2, (w_lower + w_upper) / 2
        radii = np.vstack([up(np.maximum(upper - theta, theta - lower)).T, up(np.maximum(w_upper - w, w - w_lower))])
        T = loop.sampled.sampling_time
        q_centre = _centre_q(w, T)
        jets = [Jet.variable(lower[:, i], upper[:, i], i, count) for i in range(count - 1)]
        circle = [_on_circle(c, q_centre, radii[-1], T, count) for c in (loop.S, loop.R)]
        points = [Interval(theta[:, i], theta[:, i]) for i in range(count - 1)]
        centre_circle = [_on_circle(c, q_centre) for c in (loop.S, loop.R)]
        if loop.family.sampling_time is not None:
            n_near, s_cell = _discrete_loop(loop, jets, circle, q_centre, radii[-1], count)
            n_centre, s_centre = _discrete_loop(loop, points, centre_circle, q_centre)
            far = Interval(0.0, 0.0)
        else:
            omega = Jet.variable(w_lower, w_upper, count - 1, count)
            cell_q = _cell_q(q_centre, radii[-1], T, count)
            base_cell, base_centre = _base_weight(w_lower, w_upper, w, T, count)
            n_near, s_cell, far = _loop(loop, jets, omega, cell_q, base_cell, circle)
            n_centre, s_centre, _ = _loop(loop, points, Interval(w, w), q_centre, base_centre, centre_circle, far=False)
        naive, centred = n_near.value + far, _centred(n_centre, n_near.gradient, radii) + far
        n_low = np.maximum(naive.abs_lower(), centred.abs_lower())
        s_form = s_centre + _row(s_cell.gradient, count - 1).times_radius(radii[-1])
        s_high = np.minimum(s_cell.value.abs_upper(), s_form.abs_upper())
        proved = n_low > up(crossing * s_high)
        modulus_low, ratio, forms = _ratio_low(n_near, s_cell, n_centre, s_centre, far, radii, down(n_low / s_high))
        shares, ratio_shares = _shares(n_near.gradient, radii), _shares(ratio.gradient, radii)
        s_low = np.maximum(s_cell.value.abs_lower(), s_form.abs_lower())
    return Exclusion(n_low, s_high, np.asarray(proved, bool), shares, modulus_low, ratio_shares, forms,
                     naive - s_cell.value, s_low)  # fmt: skip


def exclude_cells(loop, cells: list[Cell], crossing: float) -> Exclusion:
    """:func:`exclude_zero` on a list of cells."""
    lower, upper = np.array([c.lower for c in cells]), np.array([c.upper for c in cells])
    return exclude_zero(loop, lower, upper, np.array([c.w_lower for c in cells]),
                        np.array([c.w_upper for c in cells]), crossing)  # fmt: skip


def _centred(centre: Interval, gradient: Interval, radii: np.ndarray) -> Interval:
    """The mean-value form centre + Σ_i ∂_i·[-r_i, r_i]."""
    out = centre
    for i in range(radii.shape[0]):
        out = out + _row(gradient, i).times_radius(radii[i])
    return out


def _shares(gradient: Interval, radii: np.ndarray) -> np.ndarray:
    """|∂_i|·r_i per cell and dimension, (cells, dimensions)."""
    return np.stack([up(_row(gradient, i).abs_upper() * radii[i]) for i in range(radii.shape[0])], axis=1)


def _ratio_low(n_near: Jet, s_cell: Jet, n_centre: Interval, s_centre: Interval, far: Interval, radii, apart):
    """(A lower bound of |N/S| over each cell, the jet of N_near/S, N/S's two forms): the best of
    |N|'s over |S|'s (``apart``) and of N/S's own naive and mean-value forms, N/S = N_near/S +
    N_far/S, which keep the correlation of N and S (an unbounded form gives way to the others;
    none at all gives 0)."""
    ratio = n_near / s_cell
    far_share = far / s_cell.value
    centred = _centred(n_centre / s_centre, ratio.gradient, radii)
    forms = (ratio.value + far_share, centred + far_share)
    low = np.fmax(np.fmax(apart, forms[0].abs_lower()), forms[1].abs_lower())
    return np.nan_to_num(low, nan=0.0), ratio, forms


def _row(gradient: Interval, i: int) -> Interval:
    pick = lambda a: a[i] if np.ndim(a) else a  # noqa: E731 - a scalar bound is every row's
    return Interval(pick(gradient.rl), pick(gradient.rh), pick(gradient.il), pick(gradient.ih))


def _centre_q(w: np.ndarray, sampling_time: float) -> Interval:
    """e^{-jωT} at each centre, enclosed by python-flint."""
    T = arb(sampling_time)
    out = np.empty((4, w.size))
    for n, x in enumerate(w):
        out[:, n] = _bounds(flint_jet.expi(arb(float(x)) * T))
    return Interval(*out)


def _bounds(z) -> tuple[float, float, float, float]:
    """An acb ball's rectangle, outward: (re_lo, re_hi, im_lo, im_hi)."""
    return below(z.real), above(z.real), below(z.imag), above(z.imag)


def _frequency_gradient(row: Interval, count: int, size: int) -> Interval:
    """A gradient over ``count`` variables that is ``row`` in the frequency (the last) and 0 elsewhere."""
    rows = [np.zeros((count, size)) for _ in range(4)]
    for out, bound in zip(rows, (row.rl, row.rh, row.il, row.ih)):
        out[-1] = bound
    return Interval(*rows)


def _wobble(x) -> Interval:
    """e^{-jδ} for every |δ| <= x (x >= 0): [1 - x^2/2, 1] + j[-x, x]."""
    return Interval(down(1.0 - up(x * x / 2)), 1.0, -x, x)


def _base_weight(w_lower, w_upper, w, sampling_time: float, count: int) -> tuple[Jet, Interval]:
    """H(jω) = e^{-jωT/2} sinc(ωT/2) over each cell (a jet in ω) and at its centre, by python-flint."""
    half_T = arb(sampling_time) / 2
    value, slope, centre = (np.empty((4, w.size)) for _ in range(3))
    for n in range(w.size):
        x = flint_jet.Jet.variable(ball(float(w_lower[n]), float(w_upper[n])), 0, 1) * half_T
        h = flint_jet.expi(x) * flint_jet.sinc(x)
        c = arb(float(w[n])) * half_T
        point = flint_jet.expi(c) * flint_jet.sinc(c)
        for out, z in ((value, h.value), (slope, h.gradient[0]), (centre, point)):
            out[:, n] = _bounds(z)
    return Jet(Interval(*value), _frequency_gradient(Interval(*slope), count, w.size)), Interval(*centre)


def _cell_q(q_centre: Interval, radius: np.ndarray, sampling_time: float, count: int) -> Jet:
    """q = e^{-jωT} over each cell as a jet in ω: q_c·e^{-jδT}, |δ| <= radius, dq/dω = -jT q."""
    value = q_centre * _wobble(up(radius * sampling_time))
    slope = value * Interval(0.0, 0.0, -sampling_time, -sampling_time)
    return Jet(value, _frequency_gradient(slope, count, radius.size))


def _loop(loop, parameters: list, omega, q, base, circle: list, far: bool = True):
    """(N_near, S, far share) over the cells: N_near = S(q) + q^d (near aliases) R(q), and the
    far aliases plus the tail times q^d R(q), a plain interval; jets where the inputs are."""
    family, sampled = loop.family, loop.sampled
    values = family.values(dict(zip(family.box.names, parameters)), Interval.of)
    factors = family.factors(values)
    T = sampled.sampling_time
    ws = 2 * arb.pi() / arb(T)
    step = Interval(below(ws), above(ws))
    weight = (1 - q) / T  # H(jν_k)·jν_k, for every alias but the base band's
    near, rest = Interval(0.0, 0.0), Interval(-sampled.tail, sampled.tail, -sampled.tail, sampled.tail)
    plain = [([value_of(c) for c in num], [value_of(c) for c in den]) for num, den in factors] if far else None
    plain_omega, plain_weight = value_of(omega), value_of(weight)
    for k in range(-sampled.terms, sampled.terms + 1):
        if k == 0:
            near = near + _plant(factors, omega * J) * base
        elif abs(k) <= JET_TERMS:
            near = near + _alias(factors, omega + step * float(k)) * weight
        elif far:
            rest = rest + _alias(plain, plain_omega + step * float(k)) * plain_weight
    s_value, r_value = circle
    shift = q ** int(loop.delay) if loop.delay else Interval(1.0, 1.0)
    n_near = s_value + shift * near * r_value
    share = rest * value_of(shift) * value_of(r_value) if far else None
    return n_near, s_value, share


def _discrete_loop(loop, parameters: list, circle: list, q_centre: Interval, radius=None, count: int = 0):
    """(N̂, Ŝ) = (A S + q^-d B R, A S) of a discrete family over the cells (jets where ``radius``
    is given) or at their centres (:mod:`studio.robustness.discrete`)."""
    family = loop.family
    ((B, A),) = family.factors(family.values(dict(zip(family.box.names, parameters)), Interval.of))
    T = loop.sampled.sampling_time
    a = _uncertain_on_circle(A, q_centre, radius, T, count)
    b = _uncertain_on_circle([0.0] * int(loop.delay) + list(B), q_centre, radius, T, count)
    s_value, r_value = circle
    a_s = a * s_value
    return a_s + b * r_value, a_s


def _uncertain_on_circle(coefficients, q_centre: Interval, radius, sampling_time: float, count: int):
    """Σ c_i q^i (ascending powers of q^-1) with uncertain coefficients (jets or intervals in the
    parameters): each power enclosed apart as in :func:`_on_circle`, a jet in ω over the cells."""
    out, power = None, Interval(1.0, 1.0)
    for i, c in enumerate(coefficients):
        if i:
            power = power * q_centre
        if isinstance(c, (int, float)) and c == 0:
            continue
        if radius is None:
            term = c * power if isinstance(c, Jet) else Interval.of(c) * power
        else:
            at = power * _wobble(up(radius * (i * sampling_time)))
            slope = at * Interval(0.0, 0.0, -i * sampling_time, -i * sampling_time)
            term = Jet(at, _frequency_gradient(slope, count, np.size(radius))) * c
        out = term if out is None else out + term
    return out if out is not None else Interval(0.0, 0.0)


def _alias(factors, nu):
    """G(jν)/(jν): the alias's share before the ZOH weight (1 - q)/T."""
    s = nu * J
    return _plant(factors, s) / s


def _plant(factors, s):
    out = 1.0
    for num, den in factors:
        out = out * _horner(num, s) / _horner(den, s)
    return out


def _horner(coefficients, x):
    """Σ c_i x^(n-i), descending coefficients, at ``x``; for a jet x and plain coefficients,
    p(x) and p'(x) x' by two plain evaluations (tighter than jet arithmetic)."""
    n = len(coefficients) - 1
    if n and isinstance(x, Jet) and not any(isinstance(c, Jet) for c in coefficients):
        slope = _horner([c * (n - i) for i, c in enumerate(coefficients[:-1])], x.value)
        return Jet(Interval.of(_horner(coefficients, x.value)), x.gradient * slope)
    out = coefficients[0]
    for c in coefficients[1:]:
        out = out * x + c
    return out


def _on_circle(coefficients, q_centre: Interval, radius=None, sampling_time: float = 0.0, count: int = 0):
    """Σ c_i q^i (ascending powers of q^-1 = e^{-jωT}) at the centres, or over the cells (a jet
    in ω) where ``radius`` is given: each power enclosed apart as q_c^i e^{-jiδT}, |δ| <= radius,
    not by powers of q's rectangle (which widen with i); its derivative is Σ -jiT c_i q^i."""
    value, slope, power = Interval(0.0, 0.0), Interval(0.0, 0.0), Interval(1.0, 1.0)
    for i, c in enumerate(float(x) for x in coefficients):
        if i:
            power = power * q_centre
        if not c:
            continue
        if radius is None:
            value = value + power * c
            continue
        term = power * _wobble(up(radius * (i * sampling_time))) * c
        value = value + term
        slope = slope + term * Interval(0.0, 0.0, -i * sampling_time, -i * sampling_time)
    if radius is None:
        return value
    return Jet(value, _frequency_gradient(slope, count, np.size(radius)))


def split_dimension(loop, cell: Cell, shares: np.ndarray) -> int:
    """The dimension whose interval widens N's mean-value form most (|∂N|·r, the parameters
    then the frequency), or where the jets do not say, the widest relative to the box's range
    and to a first frequency cell."""
    if shares.size and np.all(np.isfinite(shares)) and shares.max() > 0:
        return int(np.argmax(shares))
    box = loop.family.box
    first = math.pi / loop.sampled.sampling_time / FREQUENCY_CELLS
    with np.errstate(divide="ignore", invalid="ignore"):
        spans = np.where(box.upper > box.lower, (cell.upper - cell.lower) / (box.upper - box.lower), 0.0)
    return int(np.argmax(np.append(spans, (cell.w_upper - cell.w_lower) / first)))
