"""The ROM's responses as CasADi expressions of its genes (:mod:`studio.reduction.rom`), for IPOPT.

Real arithmetic throughout: each quadratic factor's impulse and step responses in closed form,
continued analytically from complex to real pole pairs, and its frequency response.
"""

from __future__ import annotations

import casadi as ca

from studio.reduction.rom import RomParametrisation


def split(rom: RomParametrisation, x):
    c = ca.exp(x[: rom.order])
    beta = [x[rom.order + i] for i in range(rom.genes - rom.order)]
    if rom.dc_gain is not None:
        free = 0
        for k in range(rom.quadratics):
            if 2 * k + 1 < len(beta):
                free += beta[2 * k + 1] / c[2 * k + 1]
        beta.append(c[rom.order - 1] * (rom.dc_gain - free))
    return c, beta


def factor_terms(rom: RomParametrisation, x):
    """Per quadratic factor: (c0, sigma, q, d, b1, b0) with sigma = c1/2, d = c0 - sigma^2, q = sqrt|d|."""
    c, beta = split(rom, x)
    for k in range(rom.quadratics):
        c1, c0, b1, b0 = c[2 * k], c[2 * k + 1], beta[2 * k], beta[2 * k + 1]
        sigma = c1 / 2
        d = c0 - sigma**2
        yield c0, sigma, ca.sqrt(ca.fabs(d) + 1e-300), d, b1, b0


def mode(c0, sigma, q, d, alpha, beta, t):
    """exp(-sigma t)(alpha cos(q t) + beta sin(q t)/q), continued analytically to real poles (d < 0).

    For real poles, exp(-sigma t)(alpha cosh(q t) + beta sinh(q t)/q) written as
    exp((q - sigma) t) (alpha (1 + exp(-2qt))/2 - beta expm1(-2qt)/(2q)): no overflow, and no
    cancellation as the two poles merge (q -> 0), where the residues of partial fractions blow up.
    """
    oscillating = ca.exp(-sigma * t) * (alpha * ca.cos(q * t) + beta * ca.sin(q * t) / q)
    slow = -c0 / (sigma + q)  # = q - sigma, without the cancellation when the poles are far apart
    m = ca.expm1(-2 * q * t)
    two_real = ca.exp(slow * t) * (alpha * (2 + m) / 2 - beta * m / (2 * q))
    return ca.if_else(d > 0, oscillating, two_real)


def impulse(rom: RomParametrisation, x, t):
    """The ROM's impulse response at times ``t`` (a column), in real arithmetic."""
    total = 0
    for c0, sigma, q, d, b1, b0 in factor_terms(rom, x):
        total = total + mode(c0, sigma, q, d, b1, b0 - b1 * sigma, t)
    if rom.linear:
        c, beta = split(rom, x)
        total = total + beta[-1] * ca.exp(-c[rom.order - 1] * t)
    return total


def step(rom: RomParametrisation, x, t):
    """The ROM's step response (integral of the impulse response) at times ``t``."""
    total = 0
    for c0, sigma, q, d, b1, b0 in factor_terms(rom, x):
        a = -b0 / c0
        total = total + b0 / c0 + mode(c0, sigma, q, d, a, b1 + sigma * a, t)
    if rom.linear:
        c, beta = split(rom, x)
        cl = c[rom.order - 1]
        total = total + beta[-1] / cl * (1 - ca.exp(-cl * t))
    return total


def frequency_response(rom: RomParametrisation, x, w):
    """Real and imaginary parts of the ROM's frequency response at ``w`` (a column)."""
    c, beta = split(rom, x)
    re, im = 0, 0
    for k in range(rom.quadratics):
        c1, c0, b1, b0 = c[2 * k], c[2 * k + 1], beta[2 * k], beta[2 * k + 1]
        real_d = c0 - w**2
        den = real_d**2 + (c1 * w) ** 2
        re = re + (b0 * real_d + b1 * c1 * w**2) / den
        im = im + (b1 * w * real_d - b0 * c1 * w) / den
    if rom.linear:
        cl, bl = c[rom.order - 1], beta[-1]
        den = cl**2 + w**2
        re = re + bl * cl / den
        im = im - bl * w / den
    return re, im
