"""Robustness of an RST loop on a discrete model: roots first, then the frequency sweep.

The closed-loop poles decide stability. Margins are only reported for a loop whose roots
say it is stable: for an unstable loop every margin is ``None`` (a sweep of |1 + L| can look
healthy for a loop that is not).

* modulus margin  dM = min_w |1 + L(e^{jw Ts})| = 1 / max |Syp|
* delay margin    min over every gain crossover w_c of PM(w_c)/w_c (s, and in samples)
* gain margin     1/|L| at every phase crossover (Im L = 0, Re L < 0; DC and Nyquist included),
                  reported as MATLAB's ``margin`` does: the one nearest 1 in dB; all of them kept
* phase margin    at every gain crossover (|L| = 1); reported: the one with the smallest |PM|
                  (degrees, in [-180, 180)); all of them kept
* every crossing is bracketed on the grid and found by root finding (Brent)
* the peaks of |Syp| (so dM) and |Sup| are also taken by AB13DD on the loop's polynomials and
  resolved against the grid's by direct evaluation (``peak_resolutions``)
* the slowest closed-loop pole's time constant -Ts/ln|z|, its damping and its amplitude in the
  output-disturbance step response
* Syp = A S/P, Sup = -A R/P, Typ = q^-d B R/P, with P = A S + q^-d B R the achieved polynomial
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.closed_loop import closed_loop_poles
from studio.control.analysis.crossings import (
    SampledLoop,
    disk_margin,
    gain_margins,
    modulus_margin,
    nearest_one,
    peaks,
    phase_margins,
)
from studio.control.analysis.loop_peaks import (
    SECOND_METHOD_ORDER,
    polynomial_second_method,
    resolved_loop_peaks,
    state_space_second_method,
)
from studio.control.analysis.loop_system import plant_matrices, rst_loop
from studio.model import rules
from studio.plant.sampled import SampledStateSpace

GRID_POINTS = 4000
INTEGRATOR_TOLERANCE = 1e-7  # |log z| below it: a root at z = 1


@dataclass(frozen=True)
class LoopAnalysis:
    stable: bool
    poles: np.ndarray
    max_pole_modulus: float
    modulus_margin: float | None
    modulus_margin_frequency: float | None
    delay_margin: float | None  # s; inf when |L| never crosses 1
    delay_margin_samples: float | None
    gain_margin: float | None
    gain_margin_frequency: float | None
    phase_margin: float | None  # degrees
    phase_margin_frequency: float | None
    syp_max_db: float
    sup_max_db: float
    typ_max_db: float
    modulus_template_ok: bool | None
    delay_template_ok: bool | None
    frequencies: np.ndarray
    syp: np.ndarray
    sup: np.ndarray
    typ: np.ndarray
    gain_margins: tuple = ()
    phase_crossover_frequencies: tuple = ()
    phase_margins: tuple = ()
    gain_crossover_frequencies: tuple = ()
    poles_from: str = "roots of P"
    loop_response: np.ndarray | None = None  # L on the grid (complex)
    disk_margin: float | None = None  # alpha of the balanced (skew 0) disk: 1/max |S - T|/2
    disk_margin_frequency: float | None = None
    peak_resolutions: dict | None = None  # "syp", "sup": the grid's peak and AB13DD's, resolved
    sup_max_frequency: float | None = None  # rad/s, where the grid's refined |Sup| peak lies
    time_constant: float | None = None  # s: -Ts / ln|z| of the slowest closed-loop pole (z = 0 aside)
    slowest_pole_damping: float | None = None  # its damping -ln|z| / |ln z| (1 for a real pole)
    slowest_mode_amplitude: float | None = None  # |a| of a p^k in the unit output-disturbance response


def frequency_grid(
    sampling_time: float, poles_z: np.ndarray, points: int = GRID_POINTS, lowest: float | None = None
) -> np.ndarray:
    """Log grid up to Nyquist, densified around every pole's angle (lightly damped modes).

    It starts at 1e-4 x Nyquist, or at ``lowest`` where that is lower (a loop's slowest
    dynamics, see :func:`lowest_frequency`), with the same number of points per decade.
    """
    nyquist = np.pi / sampling_time
    start = np.log10(nyquist) - 4
    count = points
    if lowest is not None and 0 < lowest < 10**start:
        decades = np.log10(nyquist) - np.log10(lowest)
        count = int(np.ceil(points * decades / 4))
        start = np.log10(lowest)
    w = np.logspace(start, np.log10(nyquist), count)
    extra = []
    for z in poles_z:
        if abs(z) > 0 and np.angle(z) > INTEGRATOR_TOLERANCE:  # a real root split by rounding is not a mode
            wz = np.angle(z) / sampling_time
            width = max(abs(np.log(abs(z))) / sampling_time, 1e-4 * nyquist) * 4
            extra.append(np.linspace(max(wz - width, w[0]), min(wz + width, nyquist), max(20, points // 20)))
    return np.unique(np.concatenate([w, *extra])) if extra else w


def slowest_pole(poles, sampling_time: float) -> tuple[complex | None, float | None, float | None]:
    """The stable closed-loop pole of largest |z| (z = 0 aside), its time constant
    tau = -Ts / ln|z| (s) and its damping -ln|z| / |ln z|; (None, None, None) where there is none.

    Examples
    --------
    >>> p, tau, zeta = slowest_pole(np.array([0.5, 0.9, 0.0]), 0.1)
    >>> p, round(tau, 6), zeta   # -0.1 / ln 0.9
    ((0.9+0j), 0.949122, 1.0)
    """
    z = np.asarray(poles, complex)
    z = z[(np.abs(z) > 1e-300) & (np.abs(z) < 1)]
    if not z.size:
        return None, None, None
    p = complex(z[np.argmax(np.abs(z))])
    log = np.log(p)
    return p, float(-sampling_time / log.real), float(-log.real / abs(log))


def with_slowest_mode(analysis: LoopAnalysis, R, S, plant: tuple) -> LoopAnalysis:
    """``analysis`` with the slowest pole's amplitude in the unit output-disturbance response."""
    if not analysis.stable:
        return analysis
    _, amplitude = rst_loop(R, S, [0.0], [1.0], [1.0], plant).rejection().slowest_mode()
    return replace(analysis, slowest_mode_amplitude=amplitude)


def lowest_frequency(roots_z: np.ndarray, sampling_time: float) -> float | None:
    """A hundredth of the slowest root's frequency |log z|/Ts (roots at z = 0 aside, and those
    within 1e-7 of z = 1: integrators, exact or by rounding)."""
    r = np.asarray(roots_z, complex)
    r = r[np.abs(r) > 1e-300]
    with np.errstate(divide="ignore"):
        speed = np.abs(np.log(r)) / sampling_time
    speed = speed[speed > INTEGRATOR_TOLERANCE / sampling_time]
    return float(np.min(speed) / 100) if speed.size else None


def analyse_loop(
    R,
    S,
    A,
    B,
    delay: int,
    sampling_time: float,
    modulus_target: float = 0.5,
    delay_target: float | None = None,
    points: int = GRID_POINTS,
    refine_peaks: bool = True,
    second_methods: bool = True,
) -> LoopAnalysis:
    """Closed-loop poles, margins and sensitivity functions of (R, S) on the model q^-d B/A.

    ``second_methods`` adds AB13DD's |Syp| and |Sup| peaks and the slowest mode's amplitude
    (the reported analyses; a search that only ranks candidates leaves them out).

    The closed-loop poles are the roots of P = A S + q^-d B R (a low-order design model;
    :func:`analyse_sampled_loop` takes a high-order plant as its sampled state space).

    Examples
    --------
    >>> a = analyse_loop([0.5], [1.0, -1.0], [1.0, -0.5], [0.0, 0.5], 0, 1.0)
    >>> a.stable
    True
    """
    delay_target = rules.delay_target(sampling_time, delay_target)
    BR = poly.shift(poly.mul(B, R), delay)
    AS = poly.mul(A, S)
    P = poly.add(AS, BR)
    poles = poly.roots_z(P)

    # the roots of A and S apart: their product doubles the integrator root at z = 1, which
    # rounding then splits into a pair that looks like a very slow mode
    magnitudes = poly.add(poly.mul(np.abs(A), np.abs(S)), poly.shift(poly.mul(np.abs(B), np.abs(R)), delay))
    open_poles = np.concatenate([poly.decided_roots(A), poly.decided_roots(S), poly.decided_roots(P, magnitudes)])
    lowest = lowest_frequency(np.concatenate([open_poles, poly.decided_roots(B), poly.decided_roots(R)]), sampling_time)
    w = frequency_grid(sampling_time, open_poles, points, lowest)

    def responses(x):
        return poly.frequency_response(BR, x, sampling_time), poly.frequency_response(AS, x, sampling_time)

    def loop(x):
        num, den = responses(x)
        return num / den

    def loop_error(x):
        return _ratio_error(*responses(x), BR, AS, x)

    num, den = responses(w)  # once on the grid: L, its error bound and the sensitivities share them
    Pw = poly.frequency_response(P, w, sampling_time)
    with np.errstate(divide="ignore", invalid="ignore"):
        sampled = SampledLoop(
            poles,
            "roots of P",
            w,
            num / den,
            _ratio_error(num, den, BR, AS, w),
            np.abs(den / Pw),
            np.abs(poly.frequency_response(poly.mul(A, R), w, sampling_time) / Pw),
            np.abs(num / Pw),
            loop,
            _controller(R, S, sampling_time),
            loop_error,
        )
    analysis = _analysis(sampled, sampling_time, modulus_target, delay_target, refine_peaks)
    if not (refine_peaks and second_methods):
        return analysis
    analysis = with_slowest_mode(analysis, R, S, plant_matrices((A, B), delay))
    return resolved_loop_peaks(analysis, sampled, polynomial_second_method(A, R, S, P, sampling_time), sampling_time)


def _ratio_error(num, den, p_num, p_den, x) -> np.ndarray:
    """A bound of the rounding error of num/den, from Horner's bounds of both polynomials
    (infinite at a zero of either: no finite bound there)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        relative = poly.frequency_response_error(p_num, x) / np.abs(num) + poly.frequency_response_error(
            p_den, x
        ) / np.abs(den)
        return np.abs(num / den) * relative


def _loop_error(G, Rx, Sx, plant: SampledStateSpace, R, S, x) -> np.ndarray:
    """A bound of the rounding error of L = G R/S q^-d: the plant's solves' bound and Horner's."""
    with np.errstate(divide="ignore", invalid="ignore"):
        relative = (
            plant.frequency_response_error(x) / np.abs(G)
            + poly.frequency_response_error(R, x) / np.abs(Rx)
            + poly.frequency_response_error(S, x) / np.abs(Sx)
        )
        return np.abs(G * Rx / Sx) * relative


def _controller(R, S, sampling_time: float):
    """w -> K(e^{jw Ts}) = R/S, for the peak refinement of Sup."""
    return lambda x: poly.frequency_response(R, x, sampling_time) / poly.frequency_response(S, x, sampling_time)


def analyse_sampled_loop(
    R,
    S,
    plant: SampledStateSpace,
    delay: int,
    modulus_target: float = 0.5,
    delay_target: float | None = None,
    points: int = GRID_POINTS,
    second_methods: bool = True,
) -> LoopAnalysis:
    """:func:`analyse_loop` on a plant given as its sampled state space (any order).

    The closed-loop poles are the eigenvalues of the closed-loop state matrix
    (:func:`studio.control.analysis.closed_loop.closed_loop_poles`); the sensitivities come from the
    plant's block-diagonal frequency response, L = G q^-d R/S.
    """
    ts = plant.sampling_time
    delay_target = rules.delay_target(ts, delay_target)
    R, S = np.asarray(R, float), np.asarray(S, float)
    poles = closed_loop_poles(R, S, plant, delay)
    open_poles = np.concatenate([plant.poles, poly.roots_z(S), poles])
    lowest = lowest_frequency(np.concatenate([open_poles, poly.roots_z(R)]), ts)
    w = frequency_grid(ts, open_poles, points, lowest)

    def responses(x):
        """G (without the delay: |q^-d| = 1 leaves the error bound alone), R and S at ``x``."""
        x = np.asarray(x, float)
        return plant.frequency_response(x), poly.frequency_response(R, x, ts), poly.frequency_response(S, x, ts)

    def loop(x):
        G, Rx, Sx = responses(x)
        with np.errstate(divide="ignore", invalid="ignore"):
            return G * np.exp(-1j * np.asarray(x, float) * ts * delay) * Rx / Sx

    def loop_error(x):
        return _loop_error(*responses(x), plant, R, S, x)

    G, Rw, Sw = responses(w)  # once on the grid: a high-order plant's response is the costly part
    with np.errstate(divide="ignore", invalid="ignore"):
        g = G * np.exp(-1j * w * ts * delay)
        den = Sw + g * Rw  # (1 + L) S: finite where S has its integrator root
        sampled = SampledLoop(
            poles,
            "eigenvalues of the closed-loop state matrix",
            w,
            g * Rw / Sw,
            _loop_error(G, Rw, Sw, plant, R, S, w),
            np.abs(Sw / den),
            np.abs(Rw / den),
            np.abs(g * Rw / den),
            loop,
            _controller(R, S, ts),
            loop_error,
        )
    analysis = _analysis(sampled, ts, modulus_target, delay_target)
    if not second_methods:
        return analysis
    if plant.order + delay + max(R.size, S.size) <= SECOND_METHOD_ORDER:
        analysis = with_slowest_mode(analysis, R, S, plant_matrices(plant, delay))
    return resolved_loop_peaks(analysis, sampled, state_space_second_method(R, S, plant, delay), ts)


def _analysis(
    loop: SampledLoop, sampling_time: float, modulus_target: float, delay_target: float, refine_peaks: bool = True
) -> LoopAnalysis:
    """The margins of a sampled loop (roots first: an unstable loop gets no margins)."""
    rho = float(np.max(np.abs(loop.poles))) if loop.poles.size else 0.0
    _, tau, damping = slowest_pole(loop.poles, sampling_time) if rho < 1.0 else (None, None, None)
    common: dict[str, Any] = dict(
        stable=rho < 1.0,
        time_constant=tau,
        slowest_pole_damping=damping,
        poles=loop.poles,
        max_pole_modulus=rho,
        **peaks(loop, refine_peaks),
        frequencies=loop.w,
        syp=loop.syp,
        sup=loop.sup,
        typ=loop.typ,
        poles_from=loop.poles_from,
        loop_response=loop.L,
    )
    if rho >= 1.0:
        return LoopAnalysis(
            modulus_margin=None,
            modulus_margin_frequency=None,
            delay_margin=None,
            delay_margin_samples=None,
            gain_margin=None,
            gain_margin_frequency=None,
            phase_margin=None,
            phase_margin_frequency=None,
            modulus_template_ok=None,
            delay_template_ok=None,
            **common,
        )
    dm, w_dm = modulus_margin(loop)
    gms, w_gms = gain_margins(loop)
    gm, w_gm = nearest_one(gms, w_gms, lambda g: abs(np.log(g)))
    pms, w_pms, dtau = phase_margins(loop)
    pm, w_pm = nearest_one(pms, w_pms, abs)
    disk, w_disk = disk_margin(loop, refine_peaks)
    delay_template = 1 / np.maximum(np.abs(np.exp(-1j * loop.w * delay_target) - 1), 1e-300)
    return LoopAnalysis(
        modulus_margin=dm,
        modulus_margin_frequency=w_dm,
        delay_margin=dtau,
        delay_margin_samples=dtau / sampling_time if dtau is not None else None,
        gain_margin=gm,
        gain_margin_frequency=w_gm,
        phase_margin=pm,
        phase_margin_frequency=w_pm,
        modulus_template_ok=bool(np.all(loop.syp <= 1 / modulus_target * (1 + 1e-9))),
        delay_template_ok=bool(np.all(loop.typ <= delay_template * (1 + 1e-9))),
        gain_margins=tuple(gms),
        phase_crossover_frequencies=tuple(w_gms),
        phase_margins=tuple(pms),
        gain_crossover_frequencies=tuple(w_pms),
        disk_margin=disk,
        disk_margin_frequency=w_disk,
        **common,
    )
