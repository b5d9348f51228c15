"""Independent loop checks the control tests share: python-control's ZOH, the closed-loop roots
of P = A S + q^-d B R, and the margins of L on a dense linear grid (no studio code)."""

from __future__ import annotations

import math

import control
import numpy as np


def sampled(num, den, ts: float, delay_s: float = 0.0, control_delay: int = 0):
    """(A, B) ascending q^-1 from python-control's ZOH, the delay's whole samples shifted in."""
    g = control.c2d(control.tf(num, den), ts, "zoh")
    nz, dz = np.ravel(g.num[0][0]), np.ravel(g.den[0][0])
    nz = np.concatenate([np.zeros(dz.size - nz.size), nz])
    k = int(round(delay_s / ts)) + control_delay
    assert abs(delay_s / ts - round(delay_s / ts)) < 1e-12, "the corpus keeps delays whole samples"
    return dz / dz[0], np.concatenate([np.zeros(k), nz / dz[0]])


def at(p, w, ts: float):
    """p(q^-1) at q = e^{j w ts}."""
    return np.polyval(np.asarray(p)[::-1], np.exp(-1j * w * ts))


def check(A, B, R, S, ts: float, points: int = 40_001):
    """(max |root of P|, ΔM, Δτ, peak |Sup| in dB) on a dense linear grid up to Nyquist."""
    n = max(np.convolve(A, S).size, np.convolve(B, R).size)
    pad = lambda x: np.pad(x, (0, n - x.size))  # noqa: E731
    P = pad(np.convolve(A, S)) + pad(np.convolve(B, R))
    rho = float(np.max(np.abs(np.roots(np.trim_zeros(P, "b"))))) if np.count_nonzero(P) > 1 else 0.0
    w = np.linspace(1e-4, np.pi / ts, points)
    G, K = at(B, w, ts) / at(A, w, ts), at(R, w, ts) / at(S, w, ts)
    L = G * K
    dm = float(np.min(np.abs(1 + L)))
    mag = np.abs(L) - 1
    cross = np.nonzero(np.signbit(mag[:-1]) != np.signbit(mag[1:]))[0]
    delays = [((np.angle(L[i]) + np.pi) % (2 * np.pi)) / w[i] for i in cross]
    tau = min(delays) if delays else math.inf
    sup = float(20 * np.log10(np.max(np.abs(K / (1 + L)))))
    return rho, dm, tau, sup
