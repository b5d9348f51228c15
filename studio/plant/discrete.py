"""Plants given in discrete time: B(q^-1), A(q^-1) and a delay, or a discrete state space.

Identification tools (ARX/ARMAX/OE, subspace methods) give a plant at the controller's sampling
period; it is used as it is, never converted to continuous time. The plant is held as its
rational part in a block-diagonal realisation (:mod:`studio.plant.blocks`: real Schur form and
Sylvester decoupling, exact for clustered poles) and a whole number of delay samples, which every
ROM keeps exactly:

    G(z) = z^-delay (C (zI - A)^-1 B + D).

A whole pure delay of B (its leading zeros) becomes delay samples; one of them stays in the
rational part, so that a ZOH-like plant (b0 = 0) is strictly proper there.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from studio.plant.blocks import Block, BlockModal, block_modal
from studio.plant.realisation import controllable_canonical, eigenvalue_error_bound
from studio.plant.sampled import SampledStateSpace, sampled_state_space

MAX_COEFFICIENT_ORDER = 100  # num/den in z are formed (and written) up to this order
RECURSION_ORDER = 300  # impulse responses by the state recursion up to this many states


@dataclass(frozen=True)
class DiscretePlant:
    """z^-delay · (C (zI - A)^-1 B + D) at ``sampling_time`` seconds; ``rational`` is the block-diagonal
    form of (A, B, C, D), ``given`` the matrices as the user gave them (or the companion form)."""

    rational: BlockModal
    delay: int
    sampling_time: float
    given: tuple[np.ndarray, np.ndarray, np.ndarray, float]
    polynomials: tuple[np.ndarray, np.ndarray] | None = None  # the rational part's num/den in z, as given

    @property
    def order(self) -> int:
        """States of the rational part (delay samples not counted)."""
        return self.rational.order

    def __call__(self, z) -> np.ndarray:
        """G(z) at the complex points ``z`` (any shape)."""
        z = np.asarray(z, dtype=complex)
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.rational(z) * z ** (-float(self.delay))

    def frequency_response(self, w) -> np.ndarray:
        """G(e^{j w Ts}) at the angular frequencies ``w`` (rad/s)."""
        return self(np.exp(1j * np.asarray(w, float) * self.sampling_time))

    @cached_property
    def sampled(self) -> SampledStateSpace:
        """The plant as the control stage's sampled state space (delay states included)."""
        return sampled_state_space(*self.given, self.sampling_time, self.delay)

    @cached_property
    def coefficients(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(num, den) in descending powers of z, num padded to den's length (the same lists read as
        ascending powers of q^-1), or None above :data:`MAX_COEFFICIENT_ORDER`."""
        n = self.order + self.delay
        if n > MAX_COEFFICIENT_ORDER:
            return None
        return polynomials_of(self.rational, self.delay)

    @property
    def num(self) -> np.ndarray | None:
        return None if self.coefficients is None else self.coefficients[0]

    @property
    def den(self) -> np.ndarray | None:
        return None if self.coefficients is None else self.coefficients[1]

    @cached_property
    def split(self) -> DiscreteSplit:
        """The rational part split about |z| = 1 (:func:`discrete_split`), once per plant: its error
        bounds take an O(n^3) eigen-decomposition, and the analysis, the checks and every order's
        reduction ask for it."""
        return discrete_split(self.rational)

    @property
    def poles(self) -> np.ndarray:
        """Poles of the rational part (the delay's poles at z = 0 not included)."""
        return self.rational.eigenvalues

    def impulse(self, samples: int) -> np.ndarray:
        """h_0 ... h_{samples-1} of the whole plant (delay included)."""
        h = np.zeros(samples)
        core = self.rational_impulse(max(samples - self.delay, 0))
        h[self.delay :] = core[: max(samples - self.delay, 0)]
        return h

    def rational_impulse(self, samples: int) -> np.ndarray:
        """h_0 ... h_{samples-1} of the rational part: the recursion x_{k+1} = A x_k on the matrices as
        given up to :data:`RECURSION_ORDER` states (as a filter runs it: partial fractions of
        clustered poles would lose digits), the block-diagonal form's modes above it."""
        if self.polynomials is not None and samples:  # the filter recursion on the coefficients as given
            x = np.zeros(samples)
            x[0] = 1.0
            import scipy.signal  # here: importing scipy.signal costs 0.6 s of every solve's start-up

            return scipy.signal.lfilter(*self.polynomials, x)
        if self.order > RECURSION_ORDER:
            return impulse_sequence(self.rational, samples)
        A, B, C, D = self.given
        return recursion_sequence(A, B, C, D, samples)


def discrete_from_polynomials(B, A, delay: int, sampling_time: float) -> DiscretePlant:
    """q^-delay B(q^-1)/A(q^-1), coefficients in ascending powers of q^-1 (A[0] non-zero).

    Examples
    --------
    >>> g = discrete_from_polynomials([0.0, 0.5], [1.0, -0.5], 0, 0.1)  # 0.5 q^-1 / (1 - 0.5 q^-1)
    >>> g.delay, g.order, round(float(g(np.array([1.0]))[0].real), 12)
    (0, 1, 1.0)
    """
    first = float(A[0])
    A = np.asarray(A, float) / first
    B = np.asarray(B, float) / first
    lead = int(np.argmax(B != 0))  # leading zeros of B: whole samples of pure delay
    B = B[lead:]
    total = int(delay) + lead
    strictly = total >= 1
    kept = total - 1 if strictly else 0
    numerator = np.concatenate([[0.0], B]) if strictly else B
    n = max(A.size, numerator.size) - 1
    num = np.pad(numerator, (0, n + 1 - numerator.size))
    den = np.pad(A, (0, n + 1 - A.size))
    while n > 0 and num[-1] == 0 and den[-1] == 0:  # a common root z = 0 from padding: not a state
        num, den, n = num[:-1], den[:-1], n - 1
    if n == 0:
        D = float(num[0] / den[0])
        given = (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), D)
    else:
        given = controllable_canonical(num, den)
    plant = discrete_from_state_space(*given, sampling_time=sampling_time, delay=kept)
    return replace(plant, polynomials=(num, den))


def discrete_from_state_space(A, B, C, D, sampling_time: float, delay: int = 0) -> DiscretePlant:
    """x_{k+1} = A x_k + B u_{k-delay}, y_k = C x_k + D u_{k-delay}.

    Examples
    --------
    >>> g = discrete_from_state_space(np.array([[0.5]]), np.array([[1.0]]), np.array([[1.0]]), 0.0, 0.1)
    >>> g.poles.tolist(), round(float(g.impulse(3)[2]), 12)
    ([(0.5+0j)], 0.5)
    """
    A = np.atleast_2d(np.asarray(A, float)).reshape(np.shape(A) if np.size(A) else (0, 0))
    B = np.asarray(B, float).reshape(-1, 1)
    C = np.asarray(C, float).reshape(1, -1)
    D = float(np.asarray(D, float).ravel()[0]) if np.size(D) else 0.0
    rational = block_modal(A, B, C, D)
    return DiscretePlant(rational, int(delay), float(sampling_time), (A, B, C, D))


def impulse_sequence(system: BlockModal, samples: int) -> np.ndarray:
    """h_0 = D, h_k = C A^(k-1) B of a block-diagonal discrete realisation, k < ``samples``."""
    h = np.zeros(samples)
    if samples == 0:
        return h
    h[0] = system.D
    k = np.arange(1, samples)
    if system.poles.size and k.size:
        # modes one at a time: a (modes x samples) array at most of one mode's row
        for p, r in zip(system.poles, system.residues):
            h[1:] += np.real(r * p ** (k - 1))
    for blk in system.blocks:
        h[1:] += block_sequence(blk, k.size)
    return h


def recursion_sequence(A, B, C, D: float, samples: int) -> np.ndarray:
    """h_0 = D, h_k = C A^(k-1) B by the recursion x_{k+1} = A x_k, x_1 = B."""
    h = np.zeros(samples)
    if samples == 0:
        return h
    h[0] = D
    x, c = np.asarray(B, float).ravel(), np.asarray(C, float).ravel()
    A = np.asarray(A, float)
    for k in range(1, samples):
        h[k] = c @ x
        x = A @ x
    return h


def block_sequence(blk: Block, samples: int) -> np.ndarray:
    """c A^k b for k = 0 ... samples - 1."""
    out = np.zeros(samples)
    x = np.asarray(blk.b, float).copy()
    for k in range(samples):
        out[k] = float(blk.c @ x)
        x = blk.A @ x
    return out


@dataclass(frozen=True)
class DiscreteSplit:
    """G = G_s + G_u: the part inside the unit circle (``stable``, with D) and the rest."""

    stable: BlockModal
    unstable: BlockModal

    @property
    def unstable_order(self) -> int:
        return self.unstable.order


def discrete_split(system: BlockModal) -> DiscreteSplit:
    """Split modes and blocks about |z| = 1: a pole counts as inside only when 1 - |z| exceeds its
    computed error bound (:func:`~studio.plant.realisation.eigenvalue_error_bound`), so an integrator
    given as 1 - q^-1 is kept exactly whatever its rounding.

    Examples
    --------
    >>> g = discrete_from_polynomials([0.0, 1.0], [1.0, -1.5, 0.5], 0, 1.0)  # poles 1 and 0.5
    >>> s = discrete_split(g.rational)
    >>> s.stable.eigenvalues.real.round(12).tolist(), s.unstable_order
    ([0.5], 1)
    """
    bound = eigenvalue_error_bound(system)
    clustered = system.schur is not None and system.schur[0].size  # the fallback bound knows no clusters

    def inside(lam, k=1) -> bool:
        tol = bound(lam, k) if clustered and k > 1 else bound(lam)
        return bool(np.all(np.abs(lam) < 1.0 - tol))

    keep = np.array([inside(np.array([p])) for p in system.poles], dtype=bool)
    stable_blocks = tuple(b for b in system.blocks if inside(b.eigenvalues, b.A.shape[0]))
    unstable_blocks = tuple(b for b in system.blocks if not inside(b.eigenvalues, b.A.shape[0]))
    empty = np.empty(0, complex)
    stable = BlockModal(
        system.poles[keep] if keep.size else empty,
        system.residues[keep] if keep.size else empty,
        stable_blocks,
        system.D,
        system.condition,
    )
    unstable = BlockModal(
        system.poles[~keep] if keep.size else empty,
        system.residues[~keep] if keep.size else empty,
        unstable_blocks,
        0.0,
        system.condition,
    )
    return DiscreteSplit(stable, unstable)


def polynomials_of(system: BlockModal, delay: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """num/den in descending powers of z of z^-delay · system, num padded to den's length: the
    denominator from the poles, the numerator from n + 1 points of the unit circle by FFT (a
    unitary map), as the ZOH does."""
    poles = np.concatenate([system.eigenvalues, np.zeros(delay)]).astype(complex)
    den = np.real(np.poly(poles)) if poles.size else np.ones(1)
    m = den.size
    theta = 2 * np.pi * (np.arange(m) + 0.5) / m
    z = np.exp(1j * theta)
    values = np.polyval(den, z) * system(z) * z ** (-float(delay))
    ascending = np.fft.fft(values) / m * np.exp(-1j * np.pi * np.arange(m) / m)
    num = np.real(ascending[::-1])
    num[: delay + (system.D == 0)] = 0.0  # exact zeros behind the delay and a strictly proper part
    return num, den
