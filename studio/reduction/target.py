"""What the reduction fits: the HOM's stable part, in normalised units.

* **Stable/antistable decomposition** (as MATLAB ``balred`` does): G = D + G_u + G_s. The
  unstable or marginal part G_u (integrators included) is kept exactly in every ROM; only G_s
  is reduced, and the reported error is that of the stable part. A ROM's order counts both.
* **Normalisation**: the optimisers see G_n(ŝ) = G_s(ω0 ŝ)/k0 with ω0 the geometric mean of
  the stable part's pole magnitudes and k0 its peak gain on a grid relative to ω0, so the
  optimisers see the same problem (to rounding) whatever the user's units of time or gain.
  Every reported number is converted back to the user's units.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from studio.plant.blocks import Block, BlockModal
from studio.plant.realisation import block_realisation, stable_split
from studio.plant.transfer import TransferFunction
from studio.reduction.norms import Norms, error_norms_between, same_unstable_part, unmatched_norms


@dataclass(frozen=True)
class Target:
    hom: TransferFunction
    stable: BlockModal  # normalised, without feedthrough
    unstable: TransferFunction  # user units, strictly proper (0 if none)
    unstable_poles: np.ndarray
    feedthrough: float
    time_scale: float  # ω0, rad/s per normalised unit
    gain_scale: float  # k0

    @property
    def unstable_order(self) -> int:
        return int(self.unstable_poles.size)

    def to_user(self, rom_stable: TransferFunction) -> TransferFunction:
        """The user-unit ROM: D + G_u + k0 · G_r,n(s/ω0)."""
        stable = rescale_tf(rom_stable, self.time_scale, self.gain_scale)
        total = stable
        if self.unstable_order:
            total = add_tf(total, self.unstable)
        if self.feedthrough:
            total = TransferFunction.from_coefficients(np.polyadd(total.num, self.feedthrough * total.den), total.den)
        return total

    def normalised_stable_part(self, rom: TransferFunction) -> BlockModal | None:
        """The stable part of a user-unit ROM, normalised; None if it does not keep G_u exactly."""
        split = stable_split(rom)
        if self.unstable_order or split.unstable_order:
            if not same_unstable_part(self.unstable, split.unstable):
                return None
        return scale_system(split.stable, 1 / self.time_scale, 1 / self.gain_scale, drop_feedthrough=True)

    def norms_to_user(self, n: Norms) -> Norms:
        w0, k0 = self.time_scale, self.gain_scale
        mul = lambda v, f: None if v is None else v * f
        return replace(
            n,
            l1=mul(n.l1, k0),
            l1_tail_bound=mul(n.l1_tail_bound, k0),
            horizon=mul(n.horizon, 1 / w0),
            ise=mul(n.ise, w0 * k0**2),
            h2=mul(n.h2, np.sqrt(w0) * k0),
            hinf=mul(n.hinf, k0),
            hinf_frequency=mul(n.hinf_frequency, w0),
            steady_state_error=mul(n.steady_state_error, k0),
            ise_gramian=mul(n.ise_gramian, w0 * k0**2),
            hinf_sweep=mul(n.hinf_sweep, k0),
            hinf_ab13dd=mul(n.hinf_ab13dd, k0),
            hinf_resolution=None if n.hinf_resolution is None else n.hinf_resolution.scaled(k0, w0),
        )

    def error_to_user(self, criterion: str, value: float) -> float:
        w0, k0 = self.time_scale, self.gain_scale
        factor = {"l1": k0, "hinf": k0, "ise": w0 * k0**2, "h2": np.sqrt(w0) * k0}[criterion]
        return float(value * factor)


def build_target(hom: TransferFunction) -> Target:
    """Split and normalise ``hom``.

    Examples
    --------
    >>> g = TransferFunction.from_coefficients([3e6], [1.0, 3e3, 2e6])  # poles -1000, -2000
    >>> t = build_target(g)
    >>> round(t.time_scale, 6), t.unstable_order  # sqrt(1000 * 2000)
    (1414.213562, 0)
    """
    split = stable_split(hom)
    bm = block_realisation(hom)
    stable = split.stable
    lam = stable.eigenvalues
    mags = np.abs(lam[lam != 0])
    w0 = float(np.exp(np.mean(np.log(mags)))) if mags.size else 1.0
    grid = w0 * np.logspace(-3, 3, 61)
    peak = float(np.max(np.abs(stable(1j * grid) - stable.D))) if stable.order else 0.0
    peak = max(peak, float(np.max(np.abs(bm(1j * grid)))), 1e-300)
    k0 = float(peak)
    normalised = scale_system(stable, 1 / w0, 1 / k0, drop_feedthrough=True)
    return Target(hom, normalised, split.unstable, split.unstable_poles, bm.D, w0, k0)


def scale_system(bm: BlockModal, time_factor: float, gain_factor: float, drop_feedthrough: bool = False) -> BlockModal:
    """G(s) -> gain_factor · G(s / time_factor): poles times time_factor."""
    a, k = time_factor, gain_factor
    blocks = tuple(Block(b.A * a, b.b * a, b.c * k) for b in bm.blocks)
    return BlockModal(bm.poles * a, bm.residues * a * k, blocks, 0.0 if drop_feedthrough else bm.D * k, bm.condition)


def rescale_tf(tf: TransferFunction, time_scale: float, gain: float) -> TransferFunction:
    """gain · G(s/time_scale), coefficient by coefficient (den kept monic)."""
    n = tf.den.size - 1
    num = np.pad(tf.num, (tf.den.size - tf.num.size, 0))
    powers = time_scale ** np.arange(n + 1)
    return TransferFunction.from_coefficients(gain * num * powers, tf.den * powers)


def add_tf(a: TransferFunction, b: TransferFunction) -> TransferFunction:
    num = np.polyadd(np.polymul(a.num, b.den), np.polymul(b.num, a.den))
    return TransferFunction.from_coefficients(num, np.polymul(a.den, b.den))


def error_norms(
    hom: TransferFunction, rom: TransferFunction, horizon: float | None = None, only: str | None = None
) -> Norms:
    """Every norm of HOM - ROM, for transfer functions in the user's units.

    Time-domain norms need a stable error: both stable, or the ROM keeping the HOM's
    unstable part exactly; otherwise only the L-infinity norm is given.

    Examples
    --------
    >>> g = TransferFunction.from_coefficients([2.0], [1.0, 3.0, 2.0])
    >>> r = TransferFunction.from_coefficients([1.0], [1.0, 1.0])
    >>> round(error_norms(g, r).steady_state_error, 12)
    0.0
    """
    target = build_target(hom)
    system = target.normalised_stable_part(rom)
    if system is None:
        return unmatched_norms(hom, rom)
    h = None if horizon is None else horizon * target.time_scale
    return target.norms_to_user(error_norms_between(target.stable, system, h, only))
