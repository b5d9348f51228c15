"""Records of the high-order model (results.json ``hom`` and ``physical``)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from studio.model.codec import OPTIONAL, Complex, Real


def transfer_function(num, den, dt=None):
    """A python-control TransferFunction (continuous unless ``dt`` is given)."""
    import control

    num, den = np.asarray(num, float), np.asarray(den, float)
    return control.tf(num, den) if dt is None else control.tf(num, den, dt)


@dataclass(frozen=True)
class Polynomials:
    """A continuous transfer function by its coefficients (descending powers of s)."""

    num: Real
    den: Real

    @property
    def tf(self):
        """As a continuous control.TransferFunction."""
        return transfer_function(self.num, self.den)


@dataclass(frozen=True)
class Mode:
    """One pole with its natural frequency (rad/s) and damping."""

    pole: complex
    natural_frequency: float
    damping: float


@dataclass(frozen=True)
class Minimality:
    """The minimality verdict and the numbers behind it."""

    minimal: bool
    """The verdict."""
    verdict: str
    """One sentence with the numbers behind it."""
    pole_zero_distance: Real
    """Per pole, min |p − z| / max(|p|, 1)."""
    hsv_ratio: float | None
    """Σ_min/σ_max."""
    gramian_condition: float | None
    """Max of the condition numbers of the two Gramians."""
    naive_ctrb_rank: int | None
    """Rank and condition of ctrb(A, B) in the companion realisation, or in the state space as given (what a
    naive computation reports)."""
    naive_ctrb_condition: float | None
    """Condition number of ctrb(A, B) in that realisation."""


@dataclass(frozen=True)
class Hom:
    """The high-order model and its analysis (results.json ``hom``).

    ``num``/``den`` are null where they are not accurate (a state-space plant of high order:
    its polynomial coefficients would overflow or lose the roots); ``poles``, ``zeros`` and
    ``gain`` (G = gain prod(s - z) / prod(s - p)) are always given.
    """

    num: Real | None
    """The HOM, monic denominator; `null` where not accurate (a `state_space` plant above order 100)."""
    den: Real | None
    """Denominator of the HOM, monic; null where not accurate."""
    order: int
    """HOM order."""
    poles: Complex
    """Slowest first."""
    zeros: Complex
    """The HOM's zeros, slowest first."""
    dc_gain: float | None
    """G(0) (`null` for a pole at the origin)."""
    stable: bool
    """All poles in the open left half plane."""
    modes: tuple[Mode, ...]
    """`{pole, natural_frequency (rad/s), damping}` per pole."""
    hankel_singular_values: Real | None
    """Descending; of the stable part for an unstable HOM (`null` if it has none)."""
    realisation: str
    """`modal (Schur + Sylvester)` or `block-diagonal (Schur + Sylvester)`: where the Gramians were computed."""
    realisation_condition: float | None
    """Bound on the condition number of the block-diagonalising transformation."""
    delay: float
    """The plant's continuous input delay τ, s (0 for none); the discrete models include it."""
    unstable_order: int
    """Number of unstable or marginal poles (integrators), kept exactly by every ROM."""
    minimality: Minimality
    gain: float | None = field(default=None, metadata=OPTIONAL)
    """K in G(s) = k Π(s − z)/Π(s − p): with `hom.poles` and `hom.zeros`, always the whole HOM."""
    form: str | None = field(default=None, metadata=OPTIONAL)
    """How the plant was given: `transfer_function`, `zpk`, `state_space`, `physical` or `discrete`."""
    sampling_time: float | None = field(default=None, metadata=OPTIONAL)
    """A discrete plant's only: its sampling time (s); `hom.num`/`hom.den` are then in descending powers of z padded to the same length (= ascending q⁻¹,
    the delay included), `hom.poles`/`hom.zeros` z-plane values of the rational part (largest |z| first),
    `hom.dc_gain` G(1), `hom.stable` every pole strictly inside the unit circle (beyond its error bound),
    `hom.modes[].natural_frequency`/`damping` those of s = ln(z)/Ts (null at z = 0), `hom.delay` =
    `delay_samples` × Ts."""
    delay_samples: int | None = field(default=None, metadata=OPTIONAL)
    """A discrete plant's only: the whole samples of delay in front of its rational part."""

    @property
    def tf(self):
        """The HOM as a control.TransferFunction (from its roots where the coefficients are null),
        discrete with its ``sampling_time`` for a discrete plant."""
        if self.num is None or self.den is None:
            import control

            if self.sampling_time is None:
                return control.zpk(self.zeros, self.poles, self.gain)
            poles = np.concatenate([np.asarray(self.poles, complex), np.zeros(self.delay_samples or 0)])
            return control.zpk(self.zeros, poles, self.gain, self.sampling_time)
        return transfer_function(self.num, self.den, self.sampling_time)
