"""Zero-order-hold discretisation."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from studio.model.check import Check
from studio.plant.realisation import block_realisation
from studio.plant.sampled import SampledStateSpace, block_sizes
from studio.plant.transfer import TransferFunction


@dataclass(frozen=True)
class DiscreteTransferFunction:
    """G(z) = N(z)/D(z), coefficients in descending powers of z, D monic, N padded to D's length.

    With the padding, the same lists read as ascending powers of q^-1:
    G(q^-1) = (num[0] + num[1] q^-1 + ...)/(1 + den[1] q^-1 + ...).

    ``ss`` is the exact block-diagonal ZOH realisation (delays included), from which poles,
    zeros and responses are taken; ``num``/``den`` are None where a coefficient list cannot
    hold the model (``coefficient_error``, the largest gap between the two on the unit circle
    relative to the peak, above ``COEFFICIENT_TOLERANCE``).
    """

    num: np.ndarray | None
    den: np.ndarray | None
    sampling_time: float
    ss: SampledStateSpace | None = field(default=None, compare=False, repr=False)
    coefficient_error: float = 0.0

    @property
    def coefficients_accurate(self) -> bool:
        return self.num is not None

    def poles(self) -> np.ndarray:
        if self.num is None or self.den is None:
            return self._state_space.poles
        return np.roots(self.den).astype(complex)

    @property
    def _state_space(self) -> SampledStateSpace:
        """The sampled state space, which a model without coefficients always has."""
        assert self.ss is not None
        return self.ss

    def zeros(self) -> np.ndarray:
        if self.num is None:
            return self._state_space.zeros()
        return (
            np.roots(np.trim_zeros(self.num, "f")).astype(complex)
            if np.count_nonzero(self.num) > 1
            else np.empty(0, complex)
        )

    def __call__(self, z) -> np.ndarray:
        z = np.asarray(z, dtype=complex)
        if self.num is None or self.den is None:
            return self._state_space.response(z)
        return np.polyval(self.num, z) / np.polyval(self.den, z)


ZOH_DC_TOLERANCE = 1e-6  # |G_d(1) - G(0)| relative to |G(0)|
COEFFICIENT_TOLERANCE = 1e-6  # relative to the peak of |G(e^{jw})|: beyond it the coefficients are dropped
MAX_COEFFICIENT_ORDER = 100  # the expansion is not even tried above this order (it cannot be accurate)


def zoh(
    tf: TransferFunction,
    sampling_time: float,
    delay: float = 0.0,
    keep_coefficients: bool = False,
    measure: bool = True,
) -> DiscreteTransferFunction:
    """ZOH-discretise ``e^{-s delay} tf`` at ``sampling_time`` seconds.

    ``keep_coefficients`` keeps num/den even where they disagree with the state space (a design
    model needs its polynomials; ``coefficient_error`` and the ``zoh_coefficients`` check say how far);
    ``measure=False`` (with it) skips that measurement (``coefficient_error`` is then NaN): a
    sweep's thousands of perturbed low-order plants.

    A delay tau = d Ts + theta (0 <= theta < Ts) is exact: the integer part is q^-d (d poles at
    z = 0), the fractional part the modified z-transform, x_{k+1} = Phi x_k + Gamma_0 u_k +
    Gamma_1 u_{k-1} with Gamma_0 = int_0^{Ts-theta} e^{A s} B ds and
    Gamma_1 = e^{A (Ts-theta)} int_0^theta e^{A s} B ds (one more pole at z = 0).

    Each diagonal block of the block-modal realisation (modes and dense clusters) is
    discretised exactly by the matrix exponential of its augmented matrix [[A, B], [0, 0]] Ts,
    never from residues of nearly equal poles: that realisation is ``.ss``. The denominator is
    built from the exact discrete poles exp(p·Ts); the numerator from N(z) = D(z)·G(z) sampled
    at n+1 points of the unit circle and inverted by FFT, a unitary (perfectly conditioned)
    map, rather than by the ill-conditioned ss-to-tf formulas. The coefficients are then
    checked against the state space at other points of the circle and kept only if they agree.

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
    sizes = list(block_sizes(bm))
    Ad, B0 = _zoh_blocks(A, B, sizes, sampling_time - theta)
    B1 = None
    if theta:
        _, Btheta = _zoh_blocks(A, B, sizes, theta)
        Phi_rest = Ad
        Ad, _ = _zoh_blocks(A, B, sizes, sampling_time)
        B1 = (Phi_rest @ Btheta)[:, 0]
    extra = d + (1 if theta else 0)
    poles_d = np.concatenate([np.exp(bm.eigenvalues * sampling_time), np.zeros(extra)]).astype(complex)
    ss = SampledStateSpace(
        Phi=Ad,
        Gamma0=B0[:, 0],
        Gamma1=B1,
        C_x=C[0],
        D_x=float(D),
        sizes=tuple(sizes),
        samples=d,
        sampling_time=sampling_time,
        poles=poles_d,
    )
    if n + extra > MAX_COEFFICIENT_ORDER and not keep_coefficients:
        return DiscreteTransferFunction(
            num=None, den=None, sampling_time=sampling_time, ss=ss, coefficient_error=float("inf")
        )
    with np.errstate(over="ignore", invalid="ignore"):
        den = np.real(np.poly(poles_d)) if n + extra else np.ones(1)
    num = _numerator_by_fft(ss, den)
    if extra:
        num[: 1 + d] = 0.0  # exactly zero behind the integer delay (the FFT leaves rounding there)
    error = _coefficient_error(ss, num, den) if measure or not keep_coefficients else float("nan")
    if not error <= COEFFICIENT_TOLERANCE and not keep_coefficients:
        return DiscreteTransferFunction(num=None, den=None, sampling_time=sampling_time, ss=ss, coefficient_error=error)
    return DiscreteTransferFunction(num=num, den=den, sampling_time=sampling_time, ss=ss, coefficient_error=error)


def _coefficient_error(ss: SampledStateSpace, num, den) -> float:
    """max |N/D - G| / max |G| on the unit circle, at points other than the FFT's and beside
    every pole's angle (where a wrong coefficient list shows first)."""
    angles = [np.linspace(1e-3, np.pi, 257)]
    p = ss.poles[np.abs(ss.poles) > 0]
    if p.size:
        a = np.abs(np.angle(p))
        a = a[a > 1e-5]
        angles.append(np.concatenate([a, a * 1.01, a * 0.99, np.maximum(1 - np.abs(p), 1e-5)]))
    # not closer than 1e-5 rad to z = 1: at a pole itself every form loses the finite part
    z = np.exp(1j * np.clip(np.concatenate(angles), 1e-5, np.pi))
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        exact = ss.response(z)
        coeff = np.polyval(num, z) / np.polyval(den, z)
    finite = np.isfinite(exact)
    if not np.any(finite):
        return 0.0
    scale = float(np.max(np.abs(exact[finite])))
    if scale == 0:
        return float(np.max(np.abs(coeff[finite]))) if np.all(np.isfinite(coeff[finite])) else float("inf")
    gap = np.abs(coeff[finite] - exact[finite])
    return float(np.max(gap) / scale) if np.all(np.isfinite(gap)) else float("inf")


def _zoh_blocks(A, B, sizes, tau: float):
    """exp(A tau) and int_0^tau exp(A s) B ds, block by block."""
    Ad, Bd = np.zeros_like(A), np.zeros_like(B)
    start = 0
    for size in sizes:
        sl = slice(start, start + size)
        M = np.zeros((size + 1, size + 1))
        M[:size, :size], M[:size, size] = A[sl, sl], B[sl, 0]
        E = scipy.linalg.expm(M * tau)
        Ad[sl, sl], Bd[sl, 0] = E[:size, :size], E[:size, size]
        start += size
    return Ad, Bd


def zoh_dc_check(tf: TransferFunction, gd: DiscreteTransferFunction) -> Check:
    """The ZOH preserves the DC gain: G_d(1) = G(0) (for a plant without poles at s = 0).

    The gap is relative to |G(0)|, or to the peak of |G_d| on the unit circle where G(0) is
    (nearly) zero: rounding of an exact zero is not a failure.
    """
    g0 = tf.dc_gain
    if not np.isfinite(g0):
        return Check("zoh_dc_gain", None, "the plant has a pole at s = 0: no DC gain to compare")
    source = "the discrete coefficients" if gd.num is not None else "the sampled state space"
    gd1 = float(np.real(gd(np.array(1.0 + 0j))))
    scale, against = abs(g0), "|G(0)|"
    if gd.ss is not None:
        peak = float(np.max(np.abs(gd.ss.response(np.exp(1j * np.linspace(1e-3, np.pi, 129))))))
        if abs(g0) < 1e-9 * peak:
            scale, against = peak, "the peak of |G_d| on the unit circle"
    gap = abs(gd1 - g0) / max(scale, 1e-300)
    return Check(
        "zoh_dc_gain",
        bool(gap <= ZOH_DC_TOLERANCE),
        f"G_d(1) = {gd1:.10g} from {source} against G(0) = {g0:.10g}"
        + (f" (gap relative to {against})" if against != "|G(0)|" or gd.num is None else ""),
        value=gap,
        limit=ZOH_DC_TOLERANCE,
    )


def zoh_coefficients_check(gd: DiscreteTransferFunction) -> Check:
    """Whether the coefficient list in z holds the sampled model (against its state space)."""
    kept = gd.num is not None
    error = gd.coefficient_error
    if kept and not error <= COEFFICIENT_TOLERANCE:
        return Check(
            "zoh_coefficients",
            False,
            f"num/den (kept: the design needs its polynomials) are off by {error:.2g} of the peak on the unit "
            "circle against the sampled state space",
            value=error,
            limit=COEFFICIENT_TOLERANCE,
        )
    return Check(
        "zoh_coefficients",
        bool(kept),
        (
            f"num/den agree with the sampled state space to {error:.2g} of the peak on the unit circle"
            if kept
            else (
                f"num/den not formed (order above {MAX_COEFFICIENT_ORDER}): poles, zeros, margins and closed loops come from the sampled state "
                "space"
                if not np.isfinite(error)
                else f"num/den would be off by {error:.2g} of the peak on the unit circle (poles crowded near z = 1): "
                "dropped; poles, zeros, margins and closed loops come from the sampled state space"
            )
        ),
        value=error if np.isfinite(error) else None,
        limit=COEFFICIENT_TOLERANCE,
    )


def _numerator_by_fft(ss: SampledStateSpace, den: np.ndarray) -> np.ndarray:
    """N(z) = D(z) G(z) from n+1 points of the unit circle (G from the state space)."""
    m = den.size
    theta = 2 * np.pi * (np.arange(m) + 0.5) / m  # half-step offset keeps z = 1 (integrators) off the grid
    z = np.exp(1j * theta)
    values = np.polyval(den, z) * ss.response(z)
    ascending = np.fft.fft(values) / m * np.exp(-1j * np.pi * np.arange(m) / m)
    num = np.real(ascending[::-1])
    num[0] = ss.D_x if ss.Gamma1 is None and ss.samples == 0 else 0.0  # the feedthrough, or 0 behind a delay
    return num
