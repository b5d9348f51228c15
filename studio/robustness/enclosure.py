"""Rigorous enclosures (python-flint balls) of the sampled loop's frequency response.

The ZOH-sampled plant at z = e^{jωT} is the aliasing sum (the step response of a strictly
proper G is continuous at t = 0, so no half-jump term appears)

    G_d(e^{jωT}) = Σ_k H(j ν_k) G(j ν_k) e^{-j ν_k τ},   ν_k = ω + k ω_s,
    H(jν) = (1 - e^{-jνT}) / (jνT) = e^{-jνT/2} sinc(νT/2),

whose terms decay as |ν|^-(r+1) for a plant of relative degree r ≥ 1. The terms |k| ≤ K are
summed in ball arithmetic; the rest is a ball of radius :func:`alias_tail` (a bound over the
whole parameter box, computed once), so an enclosure holds for every plant in the box and
every frequency in the interval. Nothing here samples: every bound is an enclosure.

A relative degree of 1 would leave a slow tail: there G = c/s + G_2, and since
e^{-jν_k T} = e^{-jωT} for every k, the aliases of c/s beyond K sum in closed form,

    -c (1 - e^{-jωT}) / (T ω_s^2) [ζ(2, K + 1 + ω/ω_s) + ζ(2, K + 1 - ω/ω_s)]   (Hurwitz ζ),

leaving only G_2's tail, of relative degree 2 (without an input delay, which breaks that
periodicity).

On the unit circle the return difference's numerator is

    N(e^{jω}) = S(e^{-jω}) + e^{-jωd} G_d(e^{jωT}) R(e^{-jω})   (R, S ascending in q^-1),

so that 1 + L = N/S, the modulus margin is min |N|/|S| and |Sup| = |R|/|N|.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from flint import acb, arb

from studio.robustness.discrete import DiscreteSampling, discrete_loop_at_point, discrete_loop_parts
from studio.robustness.family import Factors
from studio.robustness.jet import Jet, expi, hurwitz_zeta2, polynomial_on_circle, sinc

TAIL_BAND = 1.1  # ratio of the frequency bands whose aliases are bounded together
MAX_TERMS = 64  # aliases summed explicitly on each side, at most
JET_TERMS = 2  # aliases on each side differentiated for the mean-value form


def ball(lower: float, upper: float) -> arb:
    """A ball containing [lower, upper] (both floats, exact)."""
    return arb(lower) if lower == upper else arb(lower).union(arb(upper))


def below(x: arb) -> float:
    """A float at or below every point of ``x`` (``math.nextafter``: a twentieth of numpy's
    scalar call, and the batched searches take millions)."""
    return math.nextafter(float(x.lower()), -math.inf)


def above(x: arb) -> float:
    """A float at or above every point of ``x``."""
    return math.nextafter(float(x.upper()), math.inf)


def horner(coefficients, x):
    """Σ c_i x^(n-i), descending coefficients (balls, jets or floats), at ``x`` (a ball or a jet)."""
    if isinstance(x, Jet) and not any(isinstance(c, Jet) for c in coefficients):
        # p(x) and p'(x) x' by two plain evaluations: cheaper than jet arithmetic
        n = len(coefficients) - 1
        slope = horner([c * (n - i) for i, c in enumerate(coefficients[:-1])], x.value) if n else acb(0)
        return Jet(horner(coefficients, x.value), tuple(slope * g for g in x.gradient))
    out = acb(0)
    for c in coefficients:
        out = out * x + c
    return out


def plant_response(factors: Factors, s: acb):
    """G(s), the product of the factors' num/den, at ``s``."""
    out = acb(1)
    for num, den in factors:
        out = out * horner(num, s) / horner(den, s)
    return out


def relative_degree(factors: Factors) -> int:
    return sum(len(den) - len(num) for num, den in factors)


@dataclass(frozen=True)
class SampledFamily:
    """A plant family's factors over a box, sampled at ``sampling_time`` with ``terms`` aliases on
    each side and ``tail`` (an upper bound) for the rest, valid on the whole box."""

    sampling_time: float
    delay: float
    terms: int
    tail: float
    integrator_tail: bool = False  # the aliases of c/s beyond ``terms`` summed in closed form

    def response(self, factors: Factors, omega) -> acb:
        """An enclosure of G_d(e^{jωT}) for every plant whose factors lie in ``factors`` (balls),
        ω in ``omega`` (a ball, 0 ≤ ω ≤ π/T)."""
        near, far = self.parts(factors, omega)
        return (near.value if isinstance(near, Jet) else near) + far

    def parts(self, factors: Factors, omega):
        """G_d as (near, far): the :data:`JET_TERMS` nearest aliases and the integrator tail,
        jets where the inputs are (their derivatives enclosed over the cell), and the farther
        aliases and the tail's radius, a plain ball over the cell (small and slowly varying,
        they are not worth differentiating)."""
        T = arb(self.sampling_time)
        ws = 2 * arb.pi() / T
        near, far = acb(0), acb(arb(0, self.tail), arb(0, self.tail))
        plain_factors, plain_omega = _plain(factors), _plain_value(omega)
        for k in range(-self.terms, self.terms + 1):
            if abs(k) <= JET_TERMS:
                near = near + self._alias(factors, omega + k * ws, T)
            else:
                far = far + self._alias(plain_factors, plain_omega + k * ws, T)
        if self.integrator_tail:
            near = near + self._integrator_tail(factors, omega)
        return near, far

    def _alias(self, factors: Factors, nu, T: arb):
        """H(jν) G(jν) e^{-jντ} at one alias ν."""
        half = nu * (T / 2)
        term = expi(half) * sinc(half) * plant_response(factors, _times_j(nu))
        if self.delay:
            term = term * expi(nu * arb(self.delay))
        return term

    def _integrator_tail(self, factors: Factors, omega):
        """Σ_{|k|>K} H(jν_k) c/(jν_k), c = lim s G(s) (the leading coefficients' ratio)."""
        c = acb(1)
        for num, den in factors:
            c = c * num[0] / den[0]
        T = arb(self.sampling_time)
        ws = 2 * arb.pi() / T
        x = omega / ws
        zeta = hurwitz_zeta2(self.terms + 1 + x) + hurwitz_zeta2(self.terms + 1 - x)
        return -c * (1 - expi(omega * T)) * zeta / (T * ws * ws)


def sampled_family(
    box_factors: Factors, sampling_time: float, delay: float, tolerance: float, cover: list[Factors] | None = None
) -> SampledFamily:
    """The fewest aliases (up to :data:`MAX_TERMS`) whose tail over the box is below
    ``tolerance``, and that tail; ``box_factors`` are the factors' enclosures over the whole box,
    ``cover`` (optional) their enclosures over sub-boxes covering it, whose largest tail is taken
    (tighter where the whole box's enclosure is too wide to bound the tail at all)."""
    degree = relative_degree(box_factors)
    if degree < 1:
        raise ValueError("a worst case needs a strictly proper plant (relative degree >= 1)")
    integrator = degree == 1 and not delay
    remainders = [_tail_part(p, integrator) for p in cover or [box_factors]]
    terms = 2
    tail = max(alias_tail(r, sampling_time, terms) for r in remainders)
    while tail > tolerance and terms < MAX_TERMS:
        terms *= 2
        tail = max(alias_tail(r, sampling_time, terms) for r in remainders)
    return SampledFamily(sampling_time, delay, terms, tail, integrator)


def tail_is_bounded(box_factors: Factors, sampling_time: float, delay: float) -> bool:
    """Whether the enclosures over a box bound its aliasing tail (at the most aliases summed)."""
    integrator = relative_degree(box_factors) == 1 and not delay
    return math.isfinite(alias_tail(_tail_part(box_factors, integrator), sampling_time, MAX_TERMS))


def _tail_part(factors: Factors, integrator: bool) -> Factors:
    """The part whose aliases the tail bounds: G, or G - c/s where c/s's are summed exactly."""
    return without_integrator(factors) if integrator else factors


def without_integrator(factors: Factors) -> Factors:
    """G - c/s as one factor (s N - c D)/(s D), c = lim s G(s), for a relative degree of 1: the
    numerator's leading coefficient b_m - c a_n is zero for every plant, and is dropped."""
    num, den = [acb(1)], [acb(1)]
    c = acb(1)
    for n, d in factors:
        num, den = _product(num, [acb(x) for x in n]), _product(den, [acb(x) for x in d])
        c = c * n[0] / d[0]
    shifted = [*num, acb(0)]  # s N
    scaled = [c * x for x in den]  # c D, of the same degree
    remainder = [a - b for a, b in zip(shifted, scaled)][1:]
    return [(remainder, [*den, acb(0)])]


def _product(p: list, q: list) -> list:
    out = [acb(0)] * (len(p) + len(q) - 1)
    for i, a in enumerate(p):
        for j, b in enumerate(q):
            out[i + j] += a * b
    return out


def alias_tail(factors: Factors, sampling_time: float, terms: int) -> float:
    """An upper bound of Σ_{|k|>terms} |H(jν_k) G(jν_k)| for every ω in [0, π/T] and every plant
    of the box (``factors``: enclosures over it).

    |ν_k| ≥ (terms + 1/2) ω_s. Up to the frequency V beyond which every factor obeys
    |G_i(jν)| ≤ C_i ν^(m_i - n_i), the aliases are bounded band by band (a band [a, 1.1 a]
    holds at most 2 (0.1 a / ω_s + 1) of them, each below (2/(aT)) max|G| on the band, the
    maximum enclosed by evaluating G on the band); beyond V, in closed form:
    Σ_{j>J} 2·2C/(T ((j - 1/2) ω_s)^(r+1)) ≤ 4C (J - 1/2)^-r / (r T ω_s^(r+1)).
    """
    T = sampling_time
    ws = 2 * math.pi / T
    r = relative_degree(factors)
    C, V = arb(1), 1.0
    for num, den in factors:
        lead = acb(den[0]).abs_lower()
        if not lead > 0:
            return math.inf
        rest = sum((acb(c).abs_upper() for c in den[1:]), arb(0))
        V = max(V, above(2 * rest / lead))
        C = C * 2 * sum((acb(c).abs_upper() for c in num), arb(0)) / lead
    a = (terms + 0.5) * ws
    bound = arb(0)
    while a < V:
        b = a * TAIL_BAND
        peak = plant_response(factors, acb(0, ball(a, b))).abs_upper()
        count = 2 * (math.floor((b - a) / ws) + 1)
        bound += count * 2 * peak / (arb(a) * T)
        a = b
    J = a / ws + 0.5  # the closed form counts the aliases from |ν| >= (J - 1/2) ω_s = a
    bound += 4 * C * arb(J - 0.5) ** (-r) / (r * arb(T) * arb(ws) ** (r + 1))
    return above(bound) if bound.is_finite() else math.inf  # a ball reaching a pole bounds nothing


def point_response(sampled: SampledFamily, factors: Factors, omega: float) -> complex:
    """G_d(e^{jωT}) of one plant (float factors), in floating point: an attained value, not an
    enclosure (the aliases beyond ``sampled.terms`` are left out)."""
    T = sampled.sampling_time
    nu = omega + 2 * np.pi / T * np.arange(-sampled.terms, sampled.terms + 1)
    s = 1j * nu
    g = np.exp(-s * T / 2) * np.sinc(nu * T / (2 * np.pi))
    for num, den in factors:
        g = g * np.polyval(np.asarray(num, float), s) / np.polyval(np.asarray(den, float), s)
    if sampled.delay:
        g = g * np.exp(-s * sampled.delay)
    return complex(np.sum(g))


def loop_at_point(sampled: SampledFamily, factors: Factors, R, S, delay: int, omega: float) -> tuple[complex, ...]:
    """(N, S, R) of one plant at one frequency, in floating point (a discrete family's times A)."""
    if isinstance(sampled, DiscreteSampling):
        return discrete_loop_at_point(sampled, factors, R, S, delay, omega)
    x = np.exp(-1j * omega * sampled.sampling_time * np.arange(max(len(R), len(S))))
    s_value, r_value = complex(np.dot(S, x[: len(S)])), complex(np.dot(R, x[: len(R)]))
    shift = np.exp(-1j * omega * sampled.sampling_time * delay)
    return s_value + shift * point_response(sampled, factors, omega) * r_value, s_value, r_value


def _plain_value(x):
    """A jet's value (its enclosure over the cell) as a ball: real quantities as arb."""
    if not isinstance(x, Jet):
        return x
    return x.value.real if x.value.imag.is_zero() else x.value


def _plain(factors: Factors) -> Factors:
    return [([_plain_value(c) for c in num], [_plain_value(c) for c in den]) for num, den in factors]


def _times_j(nu):
    return nu * acb(0, 1) if isinstance(nu, (Jet, acb)) else acb(0, nu)


@dataclass(frozen=True)
class LoopEnclosure:
    """Enclosures of N, S and R on a cell of (parameters, frequency): each a tuple of valid
    enclosures (the naive ball and the mean-value form), the tightest used for each bound."""

    N: tuple
    S: tuple
    R: tuple
    return_difference: tuple = ()  # enclosures of 1 + L = N/S itself (its own mean-value form)
    input_sensitivity: tuple = ()  # enclosures of Sup = R/N itself
    frequency: tuple[float, float] = (0.0, math.inf)  # the cell's interval of ω (rad/s)
    shares: tuple[float, ...] = ()  # per dimension |∂N|·r: its share of the width of N's mean-value form

    def modulus_margin(self) -> tuple[float, float]:
        """(lower, upper) floats bounding |N|/|S| = |1 + L| over the cell."""
        return _ratio_bounds(self.N, self.S, self.return_difference)

    def sup(self) -> tuple[float, float]:
        """(lower, upper) floats bounding |R|/|N| = |Sup| over the cell."""
        return _ratio_bounds(self.R, self.N, self.input_sensitivity)


def _ratio_bounds(numerator: tuple, denominator: tuple, direct: tuple) -> tuple[float, float]:
    """Floats bounding |numerator/denominator|, from the parts' enclosures and the ratio's own."""
    low = _abs_lower(numerator) / _abs_upper(denominator)
    d_low = _abs_lower(denominator)
    high = _abs_upper(numerator) / d_low if d_low > 0 else arb("inf")
    if direct:
        low, high = _tighter(low, high, direct)
    return max(below(low), 0.0), above(high) if high.is_finite() else math.inf


def _tighter(low: arb, high: arb, enclosures) -> tuple[arb, arb]:
    """The bounds of a modulus tightened by direct enclosures of the quantity."""
    direct_low, direct_high = _abs_lower(enclosures), _abs_upper(enclosures)
    if direct_low.is_finite() and direct_low > low:
        low = direct_low
    if direct_high.is_finite() and (not high.is_finite() or direct_high < high):
        high = direct_high
    return low, high


def _abs_lower(enclosures) -> arb:
    best = arb(0)
    for e in enclosures:
        low = e.abs_lower()
        if low > best:
            best = low
    return best


def _abs_upper(enclosures) -> arb:
    best = None
    for e in enclosures:
        high = e.abs_upper()
        if best is None or high < best:
            best = high
    return best if best is not None else arb("inf")


def loop_values(sampled: SampledFamily, factors: Factors, R, S, delay: int, omega):
    """N, S and R of the loop (R, S) with ``delay`` samples (ω in rad/s; balls)."""
    N_near, s_value, r_value, N_far = loop_parts(sampled, factors, R, S, delay, omega)
    return N_near + N_far, s_value, r_value


def loop_parts(sampled: SampledFamily | DiscreteSampling, factors: Factors, R, S, delay: int, omega):
    """(N_near, S, R, N_far): N = N_near + N_far, N_far the far aliases' share, a plain ball over
    the cell (jets elsewhere, where the inputs are jets); a discrete family's times A
    (:mod:`studio.robustness.discrete`)."""
    if isinstance(sampled, DiscreteSampling):
        return discrete_loop_parts(sampled, factors, R, S, delay, omega)
    near, far = sampled.parts(factors, omega)
    angle = omega * arb(sampled.sampling_time)
    s_value = polynomial_on_circle(S, angle)
    r_value = polynomial_on_circle(R, angle)
    shift = expi(angle * delay) if delay else acb(1)
    plain_angle = _plain_value(angle)
    far_share = (
        far * (expi(plain_angle * delay) if delay else acb(1)) * _plain_value(polynomial_on_circle(R, plain_angle))
    )
    return s_value + shift * near * r_value, s_value, r_value, far_share


def loop_enclosure(sampled: SampledFamily, factors: Factors, R, S, delay: int, omega: arb) -> LoopEnclosure:
    """N, S and R of the loop over a cell, by plain ball evaluation."""
    N, s_value, r_value = loop_values(sampled, factors, R, S, delay, omega)
    return LoopEnclosure((N,), (s_value,), (r_value,))


def centred_enclosure(centre: tuple, jets: tuple, radii: list[float]) -> LoopEnclosure:
    """Enclosures of N, S, R, 1 + L = N/S and Sup = R/N over a cell: the naive balls (the jets'
    values) and the mean-value forms centre + Σ ∂_i·[-r_i, r_i] of their near parts, the far
    aliases' share N_far added as a ball. The ratios' own forms keep the correlation between
    numerator and denominator that bounding them apart loses:

        N/S ∈ form(N_near/S) + N_far/S,    R/N ∈ form(R/N_near) / (1 + N_far/N_near).
    """
    N, S, R, far = jets
    Nc, Sc, Rc, _ = centre
    n_forms = tuple(e + far for e in _forms(Nc, N, radii))
    out_s, out_r = _forms(Sc, S, radii), _forms(Rc, R, radii)
    ratio: tuple = ()
    if _nonzero(S) and _nonzero(Sc):
        s_cell = S.value if isinstance(S, Jet) else S
        ratio = tuple(e + far / s_cell for e in _forms(Nc / Sc, N / S, radii))
    sup: tuple = ()
    if _nonzero(N) and _nonzero(Nc):
        n_cell = N.value if isinstance(N, Jet) else N
        correction = 1 / (1 + far / n_cell)
        if correction.is_finite():
            sup = tuple(e * correction for e in _forms(Rc / Nc, R / N, radii))
    shares = tuple(float(abs(g).upper()) * r for g, r in zip(N.gradient, radii)) if isinstance(N, Jet) else ()
    return LoopEnclosure(n_forms, out_s, out_r, ratio, sup, shares=shares)


def _nonzero(x) -> bool:
    value = x.value if isinstance(x, Jet) else x
    return not value.contains(0)


def _forms(value, jet, radii) -> tuple:
    if not isinstance(jet, Jet):  # constant over the cell
        return (jet,)
    form = acb(value)
    for g, r in zip(jet.gradient, radii):
        form = form + g * arb(0, r)
    return (jet.value, form)
