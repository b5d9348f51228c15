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
* Syp = A S/P, Sup = -A R/P, Typ = q^-d B R/P, with P = A S + q^-d B R the achieved polynomial
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.optimize

from studio.control import polynomials as poly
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


def frequency_grid(sampling_time: float, poles_z: np.ndarray, points: int = GRID_POINTS, lowest: float | None = None) -> np.ndarray:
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
) -> LoopAnalysis:
    """Closed-loop poles, margins and sensitivity functions of (R, S) on the model q^-d B/A.

    The closed-loop poles are the roots of P = A S + q^-d B R (a low-order design model;
    :func:`analyse_sampled_loop` takes a high-order plant as its sampled state space).

    Examples
    --------
    >>> a = analyse_loop([0.5], [1.0, -1.0], [1.0, -0.5], [0.0, 0.5], 0, 1.0)
    >>> a.stable
    True
    """
    delay_target = sampling_time if delay_target is None else delay_target
    BR = poly.shift(poly.mul(B, R), delay)
    AS = poly.mul(A, S)
    P = poly.add(AS, BR)
    poles = poly.roots_z(P)

    # the roots of A and S apart: their product doubles the integrator root at z = 1, which
    # rounding then splits into a pair that looks like a very slow mode
    open_poles = np.concatenate([poly.roots_z(A), poly.roots_z(S), poles])
    lowest = lowest_frequency(np.concatenate([open_poles, poly.roots_z(B), poly.roots_z(R)]), sampling_time)
    w = frequency_grid(sampling_time, open_poles, points, lowest)
    num = lambda x: poly.frequency_response(BR, x, sampling_time)  # noqa: E731
    den = lambda x: poly.frequency_response(AS, x, sampling_time)  # noqa: E731
    Pw = poly.frequency_response(P, w, sampling_time)
    syp = np.abs(poly.frequency_response(AS, w, sampling_time) / Pw)
    sup = np.abs(poly.frequency_response(poly.mul(A, R), w, sampling_time) / Pw)
    typ = np.abs(poly.frequency_response(BR, w, sampling_time) / Pw)
    return _analysis(poles, "roots of P", w, num(w) / den(w), syp, sup, typ, lambda x: num(x) / den(x),
                     _controller(R, S, sampling_time), sampling_time, modulus_target, delay_target, refine_peaks)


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
) -> LoopAnalysis:
    """:func:`analyse_loop` on a plant given as its sampled state space (any order).

    The closed-loop poles are the eigenvalues of the closed-loop state matrix
    (:func:`studio.control.closed_loop.closed_loop_matrix`); the sensitivities come from the
    plant's block-diagonal frequency response, L = G q^-d R/S.
    """
    from studio.control.closed_loop import closed_loop_poles

    ts = plant.sampling_time
    delay_target = ts if delay_target is None else delay_target
    R, S = np.asarray(R, float), np.asarray(S, float)
    poles = closed_loop_poles(R, S, plant, delay)
    open_poles = np.concatenate([plant.poles, poly.roots_z(S), poles])
    lowest = lowest_frequency(np.concatenate([open_poles, poly.roots_z(R)]), ts)
    w = frequency_grid(ts, open_poles, points, lowest)

    def plant_response(x):
        return plant.frequency_response(x) * np.exp(-1j * x * ts * delay)

    def loop(x):
        x = np.asarray(x, float)
        with np.errstate(divide="ignore", invalid="ignore"):
            return plant_response(x) * poly.frequency_response(R, x, ts) / poly.frequency_response(S, x, ts)

    Sw = poly.frequency_response(S, w, ts)
    Rw = poly.frequency_response(R, w, ts)
    with np.errstate(divide="ignore", invalid="ignore"):
        g = plant_response(w)  # once on the grid: a high-order plant's response is the costly part
        den = Sw + g * Rw  # (1 + L) S: finite where S has its integrator root
        syp = np.abs(Sw / den)
        sup = np.abs(Rw / den)
        typ = np.abs(g * Rw / den)
        L = g * Rw / Sw
    return _analysis(poles, "eigenvalues of the closed-loop state matrix", w, L, syp, sup, typ, loop, _controller(R, S, ts),
                     ts, modulus_target, delay_target)


def _analysis(poles, poles_from, w, L, syp, sup, typ, loop, controller, sampling_time, modulus_target, delay_target,
              refine_peaks: bool = True) -> LoopAnalysis:
    """The margins from L on the grid ``w`` (and ``loop`` for root finding between its points)."""
    rho = float(np.max(np.abs(poles))) if poles.size else 0.0
    stable = rho < 1.0
    delay_template = 1 / np.maximum(np.abs(np.exp(-1j * w * delay_target) - 1), 1e-300)

    def peak_db(values, of):
        """The peak in dB: the grid's maximum, refined between its neighbours (a resonance's top)."""
        k = int(np.argmax(values))
        best = float(values[k])
        lo, hi = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
        if refine_peaks and hi > lo and np.isfinite(best):
            res = scipy.optimize.minimize_scalar(lambda x: -of(x), bounds=(lo, hi), method="bounded",
                                                 options={"xatol": 1e-12 * hi})
            if np.isfinite(res.fun) and -res.fun > best:
                best = float(-res.fun)
        return float(20 * np.log10(best))

    def sensitivity(kind):
        def of(x):
            with np.errstate(divide="ignore", invalid="ignore"):
                L = complex(loop(np.array([x]))[0])
                k = complex(controller(np.array([x]))[0])
            return abs({"syp": 1, "sup": k, "typ": L}[kind] / (1 + L))
        return of

    common = dict(
        stable=stable, poles=poles, max_pole_modulus=rho, syp_max_db=peak_db(syp, sensitivity("syp")),
        sup_max_db=peak_db(sup, sensitivity("sup")), typ_max_db=peak_db(typ, sensitivity("typ")),
        frequencies=w, syp=syp, sup=sup, typ=typ, poles_from=poles_from, loop_response=L,
    )
    if not stable:
        return LoopAnalysis(
            modulus_margin=None, modulus_margin_frequency=None, delay_margin=None, delay_margin_samples=None,
            gain_margin=None, gain_margin_frequency=None, phase_margin=None, phase_margin_frequency=None,
            modulus_template_ok=None, delay_template_ok=None, **common,
        )

    def one_plus_l(x):
        return abs(1 + loop(x))

    k = int(np.argmax(syp))
    dm, w_dm = 1 / syp[k], w[k]
    lo, hi = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
    if hi > lo:
        res = scipy.optimize.minimize_scalar(one_plus_l, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12 * hi})
        if res.fun < dm:
            dm, w_dm = float(res.fun), float(res.x)
    with np.errstate(divide="ignore", invalid="ignore"):
        dc = complex(loop(np.zeros(1))[0])
    at_dc = abs(1 + dc)
    if np.isfinite(at_dc) and at_dc < dm:  # the supremum of |Syp| at w = 0 itself (no integrator in the loop)
        dm, w_dm = float(at_dc), 0.0

    gms, w_gms = _gain_margins(L, w, loop, dc)
    gm, w_gm = None, None
    if gms:
        i = int(np.argmin(np.abs(np.log(gms))))
        gm, w_gm = gms[i], w_gms[i]
    with np.errstate(divide="ignore", invalid="ignore"):
        balanced = np.abs(1 - L) / (2 * np.abs(1 + L))  # |S - T|/2
        balanced_at = lambda x: float(np.abs(1 - loop(np.array([x]))[0]) / (2 * np.abs(1 + loop(np.array([x]))[0])))  # noqa: E731
    disk_peak = 10 ** (peak_db(balanced, balanced_at) / 20)
    k_disk = int(np.argmax(balanced))
    pms, w_pms, dtau = _phase_margins(L, w, loop)
    pm, w_pm = None, None
    if pms:
        i = int(np.argmin(np.abs(pms)))
        pm, w_pm = pms[i], w_pms[i]
    return LoopAnalysis(
        modulus_margin=float(dm),
        modulus_margin_frequency=float(w_dm),
        delay_margin=dtau,
        delay_margin_samples=dtau / sampling_time if dtau is not None else None,
        gain_margin=gm,
        gain_margin_frequency=w_gm,
        phase_margin=pm,
        phase_margin_frequency=w_pm,
        modulus_template_ok=bool(np.all(syp <= 1 / modulus_target * (1 + 1e-9))),
        delay_template_ok=bool(np.all(typ <= delay_template * (1 + 1e-9))),
        gain_margins=tuple(gms),
        phase_crossover_frequencies=tuple(w_gms),
        phase_margins=tuple(pms),
        gain_crossover_frequencies=tuple(w_pms),
        disk_margin=float(1 / disk_peak),
        disk_margin_frequency=float(w[k_disk]),
        **common,
    )


def _gain_margins(L, w, loop, dc: complex) -> tuple[list[float], list[float]]:
    """1/|L| at every phase crossover, with its frequency, from DC (``dc`` = L there) to Nyquist."""
    gms, freqs = [], []
    finite = np.abs(L[np.isfinite(L)])
    peak = float(np.max(finite)) if finite.size else 0.0
    # at DC L is real; a zero of L at z = 1 leaves only rounding there, not a crossing
    if np.isfinite(dc) and dc.real < 0 and abs(dc.imag) <= 1e-9 * abs(dc) and abs(dc) > 1e-9 * peak:
        gms.append(float(1 / abs(dc)))
        freqs.append(0.0)
    im = L.imag
    idx = np.nonzero((np.signbit(im[:-1]) != np.signbit(im[1:])))[0]
    # where L is real to rounding on both sides (a double integrator's -180 deg asymptote), the
    # sign of Im L is noise, not a crossing
    real = np.maximum(np.abs(im[idx]), np.abs(im[idx + 1])) <= 1e-9 * np.abs(L[idx])
    idx = idx[~real]
    for i in idx:
        f = lambda x: loop(np.array([x]))[0].imag  # noqa: E731
        try:
            x = scipy.optimize.brentq(f, w[i], w[i + 1], xtol=1e-14 * w[i + 1])
        except ValueError:
            continue
        value = loop(np.array([x]))[0]
        if not np.isfinite(value) or value.real >= 0:
            continue
        gms.append(float(1 / abs(value)))
        freqs.append(float(x))
    if not any(f == w[-1] for f in freqs) and L.real[-1] < 0 and abs(L.imag[-1]) < 1e-9 * abs(L[-1]):
        gms.append(float(1 / abs(L[-1])))  # the crossing is at Nyquist itself
        freqs.append(float(w[-1]))
    return gms, freqs


def _phase_margins(L, w, loop):
    """Phase margins at every gain crossover and the delay margin: at crossover w_i a delay tau
    rotates L by -w_i tau, reaching -1 once w_i tau = (PM_i mod 360 deg); the margin is the
    smallest such tau (inf when |L| never crosses 1)."""
    with np.errstate(invalid="ignore"):
        mag = np.abs(L) - 1
    idx = np.nonzero(np.signbit(mag[:-1]) != np.signbit(mag[1:]))[0]
    idx = [i for i in idx if np.isfinite(mag[i]) and np.isfinite(mag[i + 1])]
    if not idx:
        return [], [], float("inf")
    crossings = np.array(
        [scipy.optimize.brentq(lambda x: abs(loop(np.array([x]))[0]) - 1, w[i], w[i + 1], xtol=1e-14 * w[i + 1]) for i in idx]
    )
    pms = np.degrees(np.angle(loop(crossings))) % 360 - 180  # in [-180, 180)
    delays = np.radians(pms % 360) / crossings
    return [float(p) for p in pms], [float(c) for c in crossings], float(np.min(delays))
