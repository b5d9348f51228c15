"""The GA's internal fitness: cheap, vectorised over the population.

It may be coarser than :mod:`studio.reduction.norms` (the GA only ranks individuals); the
reported ``error`` is always re-evaluated accurately. The HOM enters through its block-modal
realisation (exact for clustered poles); the ROMs through the GA's partial fractions.

* ``l1``: trapezoid on a uniform grid over the HOM's automatic horizon, plus a bound on each
  ROM's tail beyond it (so a ROM slower than the horizon is not rewarded for leaving it);
* ``ise``/``h2``: closed form, the HOM-ROM cross term as sum_j r_j G(-p_j) (the Laplace
  transform of the HOM's impulse response at the ROM's mirrored poles: no HOM residues);
* ``hinf``: the maximum over a logarithmic frequency grid packed around every resonance.

Individuals with a pole more than four decades outside the HOM's pole magnitudes score inf:
such ROMs are never good, and their sums of exponentials lose every digit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from studio.plant.blocks import BlockModal
from studio.plant.frequency import resonance_grid
from studio.reduction.norms import ErrorSignal, automatic_horizon, ise_gramian
from studio.reduction.recurrences import COMPILE_BREAK_EVEN, weighted_l1_of_recurrences_numpy
from studio.reduction.rom import RomParametrisation

GA_TAIL_TOLERANCE = 1e-8
GA_SAMPLES_PER_TIMESCALE = 10
GA_MAX_SAMPLES = 1200
SIGNIFICANT = 1e-6  # a HOM mode whose L1 share is below this does not set the GA's step
POLE_RANGE = 1e4  # ROM poles beyond this factor outside the HOM's pole magnitudes are refused


@dataclass(frozen=True)
class BatchFitness:
    """Callable population (N, genes) -> fitness (N,)."""

    criterion: str
    rom: RomParametrisation
    hom: BlockModal
    t: np.ndarray | None = None
    weights: np.ndarray | None = None
    g_hom: np.ndarray | None = None
    w: np.ndarray | None = None
    G_hom_jw: np.ndarray | None = None
    hom_ise: float = 0.0
    pole_range: tuple[float, float] = (0.0, np.inf)
    compiled: bool = True  # the L1 sums by numba's kernel, or by its numpy twin

    @classmethod
    def build(
        cls, hom: BlockModal, rom: RomParametrisation, criterion: str, evaluations: int | None = None
    ) -> BatchFitness:
        """``hom``: the (normalised, stable) block-modal system the ROM is fitted to;
        ``evaluations``: how many the run will make (the L1 kernel is compiled only for runs
        long enough to pay for it, :data:`~studio.reduction.recurrences.COMPILE_BREAK_EVEN`)."""
        mags = np.abs(hom.eigenvalues)
        common: dict[str, Any] = {
            "pole_range": (mags.min() / POLE_RANGE, mags.max() * POLE_RANGE),
            "compiled": evaluations is None or evaluations > COMPILE_BREAK_EVEN,
        }
        if criterion == "l1":
            t = ga_time_grid(hom)
            weights = np.full(t.size, t[1] - t[0])
            weights[[0, -1]] /= 2
            return cls(criterion, rom, hom, t=t, weights=weights, g_hom=hom.impulse(t), **common)
        if criterion == "hinf":
            w = hinf_grid(hom.eigenvalues, 400)
            return cls(criterion, rom, hom, w=w, G_hom_jw=hom(1j * w), **common)
        return cls(criterion, rom, hom, hom_ise=ise_gramian(ErrorSignal.of(hom)), **common)

    def __call__(self, genes: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            poles, residues = self.rom.poles_residues(genes)
            if self.criterion == "l1":
                value = self._l1(poles, residues)
            elif self.criterion == "hinf":
                assert self.w is not None and self.G_hom_jw is not None
                resp = np.sum(residues[:, :, None] / (1j * self.w[None, None, :] - poles[:, :, None]), axis=1)
                value = np.max(np.abs(self.G_hom_jw[None, :] - resp), axis=1)
            else:
                ise = self._ise(poles, residues)
                value = np.sqrt(np.maximum(ise, 0.0)) if self.criterion == "h2" else ise
            mags = np.abs(poles)
            inside = np.all((mags >= self.pole_range[0]) & (mags <= self.pole_range[1]), axis=1)
        # extreme genes (poles far outside the HOM's range, repeated poles) are never winners
        return np.where(inside & np.isfinite(value) & (value >= 0), value, np.inf)

    def _l1(self, poles, residues):
        if self.compiled:
            from studio.reduction.kernels import weighted_l1_of_recurrences as kernel
        else:
            kernel = weighted_l1_of_recurrences_numpy
        a1, a2, h0, h1 = self._recurrences(poles, residues)
        body = kernel(self.g_hom, self.weights, a1, a2, h0, h1)
        horizon = self.t[-1]
        decay = -poles.real
        tail = np.sum(np.abs(residues) * np.exp(-decay * horizon) / decay, axis=1)
        return body + tail

    def _recurrences(self, poles, residues):
        """Real recurrence data (a1, a2, h[0], h[1]), each (factors, N), of every ROM factor."""
        z = np.exp(poles * (self.t[1] - self.t[0]))
        n, q = poles.shape[0], self.rom.quadratics
        pair_z, pair_r = z[:, : 2 * q].reshape(n, q, 2), residues[:, : 2 * q].reshape(n, q, 2)
        a1 = [pair_z.sum(axis=2).real]
        a2 = [-(pair_z[:, :, 0] * pair_z[:, :, 1]).real]
        h0 = [pair_r.sum(axis=2).real]
        h1 = [(pair_r * pair_z).sum(axis=2).real]
        if self.rom.linear:
            a1.append(z[:, -1:].real)
            a2.append(np.zeros_like(a1[-1]))
            h0.append(residues[:, -1:].real)
            h1.append((residues[:, -1:] * z[:, -1:]).real)
        return tuple(np.ascontiguousarray(np.concatenate(x, axis=1).T) for x in (a1, a2, h0, h1))

    def _ise(self, poles, residues):
        rr = -np.sum(
            residues[:, :, None] * residues.conj()[:, None, :] / (poles[:, :, None] + poles.conj()[:, None, :]),
            axis=(1, 2),
        ).real
        laplace = self.hom(-poles.ravel()).reshape(poles.shape)
        hr = np.sum(residues * laplace, axis=1).real
        return self.hom_ise + rr - 2 * hr


def ga_time_grid(hom: BlockModal) -> np.ndarray:
    """Uniform grid over the HOM's horizon, the step set by its significant modes."""
    e = ErrorSignal.of(hom)
    decay = -e.poles.real
    share = np.abs(e.residues) / decay
    keep = share >= SIGNIFICANT * e.scale() if e.poles.size else np.zeros(0, bool)
    significant = ErrorSignal(BlockModal(e.poles[keep], e.residues[keep], e.blocks))
    basis = significant if significant.system.order else e
    horizon = automatic_horizon(basis, GA_TAIL_TOLERANCE)
    step = max(np.min(basis.timescales()) / GA_SAMPLES_PER_TIMESCALE, horizon / GA_MAX_SAMPLES)
    return np.linspace(0.0, horizon, int(np.ceil(horizon / step)) + 1)


def hinf_grid(eigenvalues: np.ndarray, points: int) -> np.ndarray:
    """Log grid from two decades below to one above the poles, packed around each resonance."""
    return resonance_grid(eigenvalues, points)
