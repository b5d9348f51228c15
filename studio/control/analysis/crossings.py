"""The margins of a sampled loop from its frequency response: every crossing, every peak.

A crossing of the real axis (a phase crossover) or of the unit circle (a gain crossover) is
claimed only between grid points where the sign of Im L, or of |L| - 1, exceeds the rounding
error bound of L there (``SampledLoop.L_error``): a double integrator keeps L real to rounding
over decades, and the sign of its rounding differs between BLAS kernels. Each crossing is then
found by root finding (Brent), each peak refined between its grid neighbours.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.optimize


@dataclass(frozen=True)
class SampledLoop:
    """A loop on its frequency grid: what the margins are computed from.

    ``loop``, ``controller`` and ``loop_error`` map frequencies (rad/s) to L, K = R/S and a
    bound of L's rounding error, for root finding and decisions between grid points.
    """

    poles: np.ndarray
    poles_from: str
    w: np.ndarray
    L: np.ndarray
    L_error: np.ndarray
    syp: np.ndarray
    sup: np.ndarray
    typ: np.ndarray
    loop: Callable[[np.ndarray], np.ndarray]
    controller: Callable[[np.ndarray], np.ndarray]
    loop_error: Callable[[np.ndarray], np.ndarray]


def value_at(f, x: float) -> complex:
    with np.errstate(divide="ignore", invalid="ignore"):
        return complex(f(np.array([x]))[0])


def refined_peak(values: np.ndarray, w: np.ndarray, of, refine: bool = True) -> tuple[float, float]:
    """The grid's maximum of ``values`` and its frequency, refined between its neighbours."""
    k = int(np.argmax(values))
    best, where = float(values[k]), float(w[k])
    lo, hi = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
    if refine and hi > lo and np.isfinite(best):
        res = scipy.optimize.minimize_scalar(
            lambda x: -of(x), bounds=(lo, hi), method="bounded", options={"xatol": 1e-12 * hi}
        )
        if np.isfinite(res.fun) and -res.fun > best:
            best, where = float(-res.fun), float(res.x)
    return best, where


def sensitivity(loop: SampledLoop, kind: str):
    """w -> |Syp|, |Sup| or |Typ| (``kind`` "syp", "sup", "typ") of the loop at those frequencies."""

    def of(w):
        w = np.atleast_1d(np.asarray(w, float))
        with np.errstate(divide="ignore", invalid="ignore"):
            L = loop.loop(w)
            top = {"syp": np.ones_like(L), "sup": loop.controller(w) if kind == "sup" else L, "typ": L}[kind]
            return np.abs(top / (1 + L))

    return of


def peaks(loop: SampledLoop, refine: bool) -> dict[str, float]:
    """The peaks of |Syp|, |Sup|, |Typ| in dB, each refined between its grid neighbours, and the
    frequency of the |Sup| peak (``sup_max_frequency``, rad/s)."""
    found = {}
    for kind in ("syp", "sup", "typ"):
        gain = sensitivity(loop, kind)
        found[kind] = refined_peak(getattr(loop, kind), loop.w, lambda x, f=gain: float(f(x)[0]), refine)
    return {
        **{f"{kind}_max_db": float(20 * np.log10(value)) for kind, (value, _) in found.items()},
        "sup_max_frequency": found["sup"][1],
    }


def modulus_margin(loop: SampledLoop) -> tuple[float, float]:
    """min |1 + L| and its frequency: the grid's minimum refined, and DC itself."""
    peak, w_dm = refined_peak(loop.syp, loop.w, lambda x: 1 / abs(1 + value_at(loop.loop, x)))
    dm = 1 / peak
    at_dc = abs(1 + value_at(loop.loop, 0.0))
    if np.isfinite(at_dc) and at_dc < dm:  # the supremum of |Syp| at w = 0 itself (no integrator in the loop)
        dm, w_dm = float(at_dc), 0.0
    return float(dm), float(w_dm)


def disk_margin(loop: SampledLoop, refine: bool) -> tuple[float, float]:
    """alpha of the balanced disk, 1/max |S - T|/2, and the grid frequency of that peak."""
    with np.errstate(divide="ignore", invalid="ignore"):
        balanced = np.abs(1 - loop.L) / (2 * np.abs(1 + loop.L))

    def at(x):
        L = value_at(loop.loop, x)
        return abs(1 - L) / (2 * abs(1 + L))

    peak = refined_peak(balanced, loop.w, at, refine)[0]
    return float(1 / peak), float(loop.w[int(np.argmax(balanced))])


def nearest_one(values, freqs, distance):
    """The value (and its frequency) that ``distance`` puts nearest 1; (None, None) for none."""
    if not values:
        return None, None
    i = int(np.argmin([distance(v) for v in values]))
    return values[i], freqs[i]


def sign_changes(f: np.ndarray, error: np.ndarray) -> list[tuple[int, int]]:
    """Brackets (i, j) of the sign changes of ``f`` between points where its sign is decided:
    |f| above its rounding ``error``. Where rounding could give either sign, no crossing is
    claimed (a double integrator keeps L real to rounding over decades)."""
    decided = np.nonzero(np.isfinite(f) & (np.abs(f) > error))[0]
    signs = np.signbit(f[decided])
    change = np.nonzero(signs[:-1] != signs[1:])[0]
    return list(zip(decided[change].tolist(), decided[change + 1].tolist(), strict=True))


def gain_margins(loop: SampledLoop) -> tuple[list[float], list[float]]:
    """1/|L| at every phase crossover, with its frequency, from DC to Nyquist."""
    gms, freqs = [], []
    dc, dc_error = value_at(loop.loop, 0.0), float(loop.loop_error(np.zeros(1))[0])
    # at DC L is real; a zero of L at z = 1 leaves only rounding there, not a crossing
    if np.isfinite(dc) and dc.real < -dc_error and abs(dc.imag) <= max(dc_error, 1e-9 * abs(dc)):
        gms.append(float(1 / abs(dc)))
        freqs.append(0.0)
    w, L = loop.w, loop.L
    for i, j in sign_changes(L.imag, loop.L_error):
        try:
            x = scipy.optimize.brentq(lambda x: value_at(loop.loop, x).imag, w[i], w[j], xtol=1e-14 * w[j])
        except ValueError:
            continue
        value = value_at(loop.loop, x)
        if not np.isfinite(value) or value.real >= 0:
            continue
        gms.append(float(1 / abs(value)))
        freqs.append(float(x))
    if (
        not any(f == w[-1] for f in freqs)
        and L.real[-1] < 0
        and abs(L.imag[-1]) <= max(loop.L_error[-1], 1e-9 * abs(L[-1]))
    ):
        gms.append(float(1 / abs(L[-1])))  # the crossing is at Nyquist itself
        freqs.append(float(w[-1]))
    return gms, freqs


def phase_margins(loop: SampledLoop) -> tuple[list[float], list[float], float]:
    """Phase margins at every gain crossover and the delay margin: at crossover w_i a delay tau
    rotates L by -w_i tau, reaching -1 once w_i tau = (PM_i mod 360 deg); the margin is the
    smallest such tau (inf when |L| never crosses 1)."""
    w = loop.w
    with np.errstate(invalid="ignore"):
        brackets = sign_changes(np.abs(loop.L) - 1, loop.L_error)
    if not brackets:
        return [], [], float("inf")
    crossings = np.array(
        [
            scipy.optimize.brentq(lambda x: abs(value_at(loop.loop, x)) - 1, w[i], w[j], xtol=1e-14 * w[j])
            for i, j in brackets
        ]
    )
    pms = np.degrees(np.angle(loop.loop(crossings))) % 360 - 180  # in [-180, 180)
    delays = np.radians(pms % 360) / crossings
    return [float(p) for p in pms], [float(c) for c in crossings], float(np.min(delays))
