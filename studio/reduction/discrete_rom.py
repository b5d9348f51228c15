"""Discrete ROMs whose every individual is stable, and the GA's fitness on them.

A ROM is a sum of factors with poles inside the unit disk,

    G_r(z) = sum_i (b1_i z + b0_i)/(z^2 + a1_i z + a0_i)  [+ b/(z - p) for odd r],

each quadratic written by its reflection (Schur-Cohn) coefficients k1 = tanh(u1), k2 = tanh(u2):
a0 = k2, a1 = k1 (1 + k2). |k1|, |k2| < 1 is exactly the Jury condition, so every gene vector
is a stable ROM (real or complex poles alike), and a real pole is p = tanh(u). Genes::

    [u1_1, u2_1, ..., (u), b1_1, b0_1, ..., (b)]

The numerator genes are impulse-response values (h_1 = b1, h_2 = b0 - a1 b1 of a factor), so
they scale with the plant's own sequence. With ``dc_gain`` the last numerator gene is set so
that G_r(1) equals it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from studio.plant.blocks import BlockModal, block_modal
from studio.plant.discrete import impulse_sequence
from studio.reduction.recurrences import COMPILE_BREAK_EVEN, weighted_l1_of_recurrences_numpy
from studio.reduction.rom import FactorLayout

UNIT_MARGIN = 1e-9  # a start's pole closer than this to the unit circle is pulled inside
HINF_POINTS = 600
GENE_BOUND = 12.0  # |u| of a reflection coefficient: tanh(12) = 1 - 7.5e-11


@dataclass(frozen=True)
class DiscreteParametrisation(FactorLayout):
    """Discrete ROMs (see the module docstring); ``dc_gain`` is G_r(1)."""

    def factors(self, genes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(a1, a0) of every factor (N, factors) (a linear factor z - p: a1 = -p, a0 = 0) and the
        numerators (N, factors, 2) as (b1, b0) (a linear factor: (0, b))."""
        genes = np.atleast_2d(np.asarray(genes, float))
        n, q = genes.shape[0], self.quadratics
        k = np.tanh(genes[:, : self.order])
        a1, a0 = np.zeros((n, q + self.linear)), np.zeros((n, q + self.linear))
        a0[:, :q] = k[:, 1 : 2 * q : 2]
        a1[:, :q] = k[:, 0 : 2 * q : 2] * (1 + a0[:, :q])
        if self.linear:
            a1[:, -1] = -k[:, -1]
        beta = genes[:, self.order :]
        if self.dc_gain is not None:
            beta = np.column_stack([beta, np.zeros(n)])
        num = np.zeros((n, q + self.linear, 2))
        num[:, :q, 0], num[:, :q, 1] = beta[:, 0 : 2 * q : 2], beta[:, 1 : 2 * q : 2]
        if self.linear:
            num[:, -1, 1] = beta[:, -1]
        if self.dc_gain is not None:
            at_one = 1 + a1 + a0  # each factor's denominator at z = 1
            gains = (num[:, :, 0] + num[:, :, 1]) / at_one
            rest = gains[:, :-1].sum(axis=1)
            num[:, -1, 1] = (self.dc_gain - rest) * at_one[:, -1] - num[:, -1, 0]
        return a1, a0, num

    def poles_residues(self, genes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Poles and residues of r/(z - p), each (N, r), for the whole population."""
        a1, a0, num = self.factors(genes)
        q = self.quadratics
        poles, residues = [], []
        with np.errstate(divide="ignore", invalid="ignore"):
            for i in range(q):
                disc = np.sqrt(a1[:, i] ** 2 / 4 - a0[:, i] + 0j)
                p1, p2 = -a1[:, i] / 2 + disc, -a1[:, i] / 2 - disc
                b1, b0 = num[:, i, 0], num[:, i, 1]
                poles += [p1, p2]
                residues += [(b1 * p1 + b0) / (p1 - p2), (b1 * p2 + b0) / (p2 - p1)]
            if self.linear:
                poles.append(-a1[:, -1] + 0j)
                residues.append(num[:, -1, 1] + 0j)
        return np.column_stack(poles), np.column_stack(residues)

    def recurrences(self, genes: np.ndarray):
        """(c1, c2, h_1, h_2), each (factors, N): h_{k+1} = c1 h_k + c2 h_{k-1} for each factor."""
        a1, a0, num = self.factors(genes)
        b1, b0 = num[:, :, 0], num[:, :, 1]
        h1, h2 = b1.copy(), b0 - a1 * b1
        linear = np.zeros(a1.shape, bool)
        if self.linear:
            linear[:, -1] = True
            h1[:, -1], h2[:, -1] = b0[:, -1], -a1[:, -1] * b0[:, -1]
        c1, c2 = -a1, np.where(linear, 0.0, -a0)
        return tuple(np.ascontiguousarray(x.T) for x in (c1, c2, h1, h2))

    def system(self, genes: np.ndarray) -> BlockModal:
        """One individual as a block-diagonal realisation (companion blocks, decoupled)."""
        a1, a0, num = self.factors(genes)
        blocks, bs, cs = [], [], []
        for i in range(self.quadratics):
            blocks.append(np.array([[-a1[0, i], -a0[0, i]], [1.0, 0.0]]))
            bs += [1.0, 0.0]
            cs += [num[0, i, 0], num[0, i, 1]]
        if self.linear:
            blocks.append(np.array([[-a1[0, -1]]]))
            bs.append(1.0)
            cs.append(num[0, -1, 1])
        A = scipy.linalg.block_diag(*blocks)
        return block_modal(A, np.array(bs).reshape(-1, 1), np.array(cs).reshape(1, -1))

    def from_system(self, system: BlockModal) -> np.ndarray:
        """Genes of a stable strictly proper ROM with distinct poles (the inverse of :meth:`system`)."""
        if system.blocks:
            raise ValueError("the ROM has clustered poles: not representable by distinct factors")
        poles, residues = system.poles, system.residues
        if poles.size != self.order or np.any(np.abs(poles) >= 1):
            raise ValueError("the ROM is not of this order inside the unit circle, so it has no genes")
        upper = [i for i in range(poles.size) if poles[i].imag > 0]
        real = sorted((i for i in range(poles.size) if poles[i].imag == 0), key=lambda i: -abs(poles[i]))
        quads = [(i, int(np.argmin(np.abs(poles - poles[i].conj())))) for i in upper]
        while len(quads) < self.quadratics:
            quads.append((real.pop(0), real.pop(0)))
        ks, beta = [], []
        for i, j in quads:
            p1, p2, r1, r2 = poles[i], poles[j], residues[i], residues[j]
            a1, a0 = float(-(p1 + p2).real), float((p1 * p2).real)
            k2 = np.clip(a0, -1 + UNIT_MARGIN, 1 - UNIT_MARGIN)
            k1 = np.clip(a1 / (1 + k2), -1 + UNIT_MARGIN, 1 - UNIT_MARGIN)
            ks += [np.arctanh(k1), np.arctanh(k2)]
            beta += [float((r1 + r2).real), float(-(r1 * p2 + r2 * p1).real)]
        for i in real:
            ks.append(np.arctanh(np.clip(poles[i].real, -1 + UNIT_MARGIN, 1 - UNIT_MARGIN)))
            beta.append(float(residues[i].real))
        genes = np.array(ks + beta)
        return genes[:-1] if self.dc_gain is not None else genes


@dataclass(frozen=True)
class DiscreteFitness:
    """Population (N, genes) -> the criterion on the ROM's stable part against ``hom`` (N,)."""

    criterion: str
    rom: DiscreteParametrisation
    hom: BlockModal  # the HOM's stable part, without feedthrough
    sequence: np.ndarray  # h_1 ... h_N of hom
    angles: np.ndarray  # unit-circle grid (H-infinity)
    response: np.ndarray  # hom at e^{j angles}
    energy: float  # sum h_k^2
    compiled: bool = True

    @classmethod
    def build(
        cls,
        hom: BlockModal,
        rom: DiscreteParametrisation,
        criterion: str,
        samples: int,
        evaluations: int | None = None,
        sequence: np.ndarray | None = None,
    ) -> DiscreteFitness:
        """``sequence``: h_1 ... h_samples of ``hom`` where known more accurately than from its modes."""
        if sequence is None:
            sequence = impulse_sequence(hom, samples + 1)[1:]
        angles = unit_circle_grid(hom.eigenvalues, HINF_POINTS)
        return cls(
            criterion,
            rom,
            hom,
            sequence,
            angles,
            hom(np.exp(1j * angles)),
            float(np.sum(sequence**2)),
            evaluations is None or evaluations > COMPILE_BREAK_EVEN,
        )

    def __call__(self, genes: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            if self.criterion == "l1":
                value = self._l1(genes)
            else:
                poles, residues = self.rom.poles_residues(genes)
                if self.criterion == "hinf":
                    z = np.exp(1j * self.angles)
                    resp = np.sum(residues[:, :, None] / (z[None, None, :] - poles[:, :, None]), axis=1)
                    value = np.max(np.abs(self.response[None, :] - resp), axis=1)
                else:
                    ise = self._ise(poles, residues)
                    value = np.sqrt(np.maximum(ise, 0.0)) if self.criterion == "h2" else ise
            bounded = np.all(np.abs(np.atleast_2d(genes)[:, : self.rom.order]) <= GENE_BOUND, axis=1)
        # a reflection gene beyond the bound puts a pole within rounding of the unit circle: never a winner
        return np.where(bounded & np.isfinite(value) & (value >= 0), value, np.inf)

    def _l1(self, genes):
        if self.compiled:
            from studio.reduction.kernels import weighted_l1_of_recurrences as kernel
        else:
            kernel = weighted_l1_of_recurrences_numpy
        c1, c2, h1, h2 = self.rom.recurrences(genes)
        body = kernel(self.sequence, np.ones(self.sequence.size), c1, c2, h1, h2)
        poles, residues = self.rom.poles_residues(genes)
        mags = np.abs(poles)
        tail = np.sum(np.abs(residues) * mags**self.sequence.size / (1 - mags), axis=1)
        return body + tail

    def _ise(self, poles, residues):
        rr = np.sum(
            residues[:, :, None] * residues.conj()[:, None, :] / (1 - poles[:, :, None] * poles.conj()[:, None, :]),
            axis=(1, 2),
        ).real
        flat = poles.ravel()
        small = np.abs(flat) < 1e-6
        safe = np.where(small, 0.5, flat)
        cross = self.hom(1 / safe) / safe  # sum_k h_k p^(k-1) = G_s(1/p)/p
        near = self.sequence[0] + (self.sequence[1] * flat if self.sequence.size > 1 else 0.0)
        cross = np.where(small, near, cross).reshape(poles.shape)
        hr = np.sum(residues * cross, axis=1).real
        return self.energy + rr - 2 * hr


def unit_circle_grid(eigenvalues: np.ndarray, points: int) -> np.ndarray:
    """Angles in [0, pi]: uniform, plus a packed neighbourhood of every pole's angle."""
    parts = [np.linspace(0.0, np.pi, points)]
    lam = np.asarray(eigenvalues, complex)
    lam = lam[np.abs(lam) > 0]
    if lam.size:
        phi = np.abs(np.angle(lam))
        width = np.maximum(1 - np.abs(lam), 1e-6)
        offsets = np.linspace(-4, 4, 17)
        parts.append((phi[:, None] + width[:, None] * offsets[None, :]).ravel())
    return np.unique(np.clip(np.concatenate(parts), 0.0, np.pi))
