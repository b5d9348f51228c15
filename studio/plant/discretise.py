"""Zero-order-hold discretisation."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from studio.plant.realisation import StateSpace, block_realisation
from studio.plant.transfer import TransferFunction


@dataclass(frozen=True)
class DiscreteTransferFunction:
    """G(z) = N(z)/D(z), coefficients in descending powers of z, D monic, N padded to D's length.

    With the padding, the same lists read as ascending powers of q^-1:
    G(q^-1) = (num[0] + num[1] q^-1 + ...)/(1 + den[1] q^-1 + ...).
    """

    num: np.ndarray
    den: np.ndarray
    sampling_time: float
    ss: StateSpace | None = field(default=None, compare=False, repr=False)  # the block-diagonal ZOH realisation

    def poles(self) -> np.ndarray:
        return np.roots(self.den).astype(complex)

    def zeros(self) -> np.ndarray:
        return np.roots(np.trim_zeros(self.num, "f")).astype(complex) if np.count_nonzero(self.num) > 1 else np.empty(0, complex)

    def __call__(self, z) -> np.ndarray:
        z = np.asarray(z, dtype=complex)
        return np.polyval(self.num, z) / np.polyval(self.den, z)


def zoh(tf: TransferFunction, sampling_time: float, delay: float = 0.0) -> DiscreteTransferFunction:
    """ZOH-discretise ``e^{-s delay} tf`` at ``sampling_time`` seconds.

    A delay tau = d Ts + theta (0 <= theta < Ts) is exact: the integer part is q^-d (d poles at
    z = 0), the fractional part the modified z-transform, x_{k+1} = Phi x_k + Gamma_0 u_k +
    Gamma_1 u_{k-1} with Gamma_0 = int_0^{Ts-theta} e^{A s} B ds and
    Gamma_1 = e^{A (Ts-theta)} int_0^theta e^{A s} B ds (one more pole at z = 0).

    Each diagonal block of the block-modal realisation (modes and dense clusters) is
    discretised exactly by the matrix exponential of its augmented matrix [[A, B], [0, 0]] Ts,
    never from residues of nearly equal poles. The denominator is built from the exact discrete
    poles exp(p·Ts); the numerator from N(z) = D(z)·G(z) sampled at n+1 points of the unit
    circle and inverted by FFT, a unitary (perfectly conditioned) map, rather than by the
    ill-conditioned ss-to-tf formulas.

    Examples
    --------
    >>> g = TransferFunction.from_coefficients([1.0], [1.0, 1.0])
    >>> gd = zoh(g, 0.1)
    >>> [round(float(c), 6) for c in gd.den]
    [1.0, -0.904837]
    """
    bm = block_realisation(tf)
    A, B, C, D = bm.state_space()
    n = A.shape[0]
    d = int(np.floor(delay / sampling_time + 1e-12))
    theta = max(delay - d * sampling_time, 0.0)
    if theta <= 1e-12 * sampling_time:
        theta = 0.0
    Ad, B0 = _zoh_blocks(A, B, bm, sampling_time - theta)
    if theta:
        _, Btheta = _zoh_blocks(A, B, bm, theta)
        Phi_rest, _ = _zoh_blocks(A, B, bm, sampling_time - theta)
        Ad, _ = _zoh_blocks(A, B, bm, sampling_time)
        B1 = Phi_rest @ Btheta
    else:
        B1 = np.zeros_like(B0)
    poles_d = np.exp(bm.eigenvalues * sampling_time)
    extra = d + (1 if theta else 0)
    den = np.real(np.poly(np.concatenate([poles_d, np.zeros(extra)]))) if n + extra else np.ones(1)
    ss = StateSpace(Ad, B0, C, float(D), "block-diagonal ZOH")
    num = _numerator_by_fft(ss, den, _block_sizes(bm), B1=B1, shift=extra, d_now=(extra == 0))
    if extra:
        num[: 1 + d] = 0.0  # exactly zero behind the integer delay (the FFT leaves rounding there)
    return DiscreteTransferFunction(num=num, den=den, sampling_time=sampling_time, ss=ss if extra == 0 else None)


def _zoh_blocks(A, B, bm, tau: float):
    """exp(A tau) and int_0^tau exp(A s) B ds, block by block."""
    Ad, Bd = np.zeros_like(A), np.zeros_like(B)
    start = 0
    for size in _block_sizes(bm):
        sl = slice(start, start + size)
        M = np.zeros((size + 1, size + 1))
        M[:size, :size], M[:size, size] = A[sl, sl], B[sl, 0]
        E = scipy.linalg.expm(M * tau)
        Ad[sl, sl], Bd[sl, 0] = E[:size, :size], E[:size, size]
        start += size
    return Ad, Bd


def zoh_dc_check(tf: TransferFunction, gd: DiscreteTransferFunction) -> dict:
    """The ZOH preserves the DC gain: G_d(1) = G(0) (for a plant without poles at s = 0)."""
    g0 = tf.dc_gain
    if not np.isfinite(g0):
        return {"name": "zoh_dc_gain", "passed": None, "detail": "the plant has a pole at s = 0: no DC gain to compare"}
    gd1 = float(np.real(np.polyval(gd.num, 1.0) / np.polyval(gd.den, 1.0)))
    gap = abs(gd1 - g0) / max(abs(g0), 1e-300)
    return {
        "name": "zoh_dc_gain",
        "passed": bool(gap <= 1e-6),
        "value": gap,
        "limit": 1e-6,
        "detail": f"G_d(1) = {gd1:.10g} from the discrete coefficients against G(0) = {g0:.10g}",
    }


def _block_sizes(bm) -> list[int]:
    real = int(np.sum(bm.poles.imag == 0))
    pairs = int(np.sum(bm.poles.imag > 0))
    return [1] * real + [2] * pairs + [b.A.shape[0] for b in bm.blocks]


def _numerator_by_fft(ss: StateSpace, den: np.ndarray, sizes: list[int], B1=None, shift: int = 0, d_now: bool = True) -> np.ndarray:
    """N(z) = D(z) G(z) from n+1 points of the unit circle; with a delay,
    G(z) = z^-d' [C (zI - Phi)^-1 (Gamma_0 + Gamma_1 z^-1) + D z^-1] (d' = integer samples)."""
    m = den.size
    theta = 2 * np.pi * (np.arange(m) + 0.5) / m  # half-step offset keeps z = 1 (integrators) off the grid
    z = np.exp(1j * theta)
    fractional = B1 is not None and np.any(B1)
    g = np.zeros(m, dtype=complex)
    start = 0
    for size in sizes:  # block-diagonal: one small solve per block and point
        sl = slice(start, start + size)
        Ak, ck = ss.A[sl, sl], ss.C[0, sl]
        rhs = ss.B[sl, 0][None, :] + (B1[sl, 0][None, :] / z[:, None] if fractional else 0)
        M = z[:, None, None] * np.eye(size)[None] - Ak[None]
        x = np.linalg.solve(M, rhs.astype(complex)[..., None])[..., 0]
        g += x @ ck
        start += size
    g += ss.D / z if fractional else ss.D
    if shift:
        integer = shift - (1 if fractional else 0)
        g = g * z ** (-float(integer))
    values = np.polyval(den, z) * g
    ascending = np.fft.fft(values) / m * np.exp(-1j * np.pi * np.arange(m) / m)
    num = np.real(ascending[::-1])
    num[0] = ss.D if d_now else 0.0  # the leading coefficient of D(z)·G(z): the feedthrough, or 0 behind a delay
    return num
