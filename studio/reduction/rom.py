"""A parametrisation of order-r ROMs in which every individual is stable.

A ROM is a sum of partial fractions over stable factors,

    G_r(s) = sum_i (beta1_i s + beta0_i)/(s^2 + c1_i s + c0_i)  [+ beta/(s + c) for odd r],

with every c = exp(log c) > 0, so each factor (and hence the ROM) is Hurwitz whatever the
genes. Every strictly proper ROM with distinct poles has this form. Genes::

    [log c1_1, log c0_1, ..., (log c), beta1_1, beta0_1, ..., (beta)]

With ``match_dc_gain`` the last beta0 (or beta) is not free: it is set so that G_r(0) equals
the HOM's DC gain.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from studio.plant.transfer import TransferFunction


@dataclass(frozen=True)
class FactorLayout:
    """An order-r ROM as r // 2 quadratic factors and, for odd r, one linear factor, each with its
    numerator: 2 r genes, one fewer where the DC gain is matched (continuous and discrete alike)."""

    order: int
    dc_gain: float | None = None  # the DC gain to match, or None

    @property
    def quadratics(self) -> int:
        return self.order // 2

    @property
    def linear(self) -> bool:
        return bool(self.order % 2)

    @property
    def genes(self) -> int:
        return 2 * self.order - (self.dc_gain is not None)


@dataclass(frozen=True)
class RomParametrisation(FactorLayout):
    """Continuous ROMs (see the module docstring)."""

    def split(self, genes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Factor coefficients c (N, r) and numerator betas (N, r), DC constraint applied."""
        genes = np.atleast_2d(genes)
        c = np.exp(genes[:, : self.order])
        beta = genes[:, self.order :]
        if self.dc_gain is not None:
            # the dependent gene is the last beta0 (even order) or the linear factor's beta (odd)
            free_gain = np.zeros(genes.shape[0])
            for k in range(self.quadratics):
                if 2 * k + 1 < beta.shape[1]:
                    free_gain += beta[:, 2 * k + 1] / c[:, 2 * k + 1]
            beta = np.column_stack([beta, c[:, -1] * (self.dc_gain - free_gain)])
        return c, beta

    def poles_residues(self, genes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Poles and residues, each (N, r), for the whole population at once."""
        c, beta = self.split(genes)
        poles, residues = [], []
        for k in range(self.quadratics):
            c1, c0 = c[:, 2 * k], c[:, 2 * k + 1]
            b1, b0 = beta[:, 2 * k], beta[:, 2 * k + 1]
            # the larger-magnitude root first, the other from the product c0: no cancellation
            p2 = -c1 / 2 - np.sqrt(c1**2 / 4 - c0 + 0j)
            p1 = c0 / p2
            with np.errstate(divide="ignore", invalid="ignore"):
                poles += [p1, p2]
                residues += [(b1 * p1 + b0) / (p1 - p2), (b1 * p2 + b0) / (p2 - p1)]
        if self.linear:
            poles.append(-c[:, -1] + 0j)
            residues.append(beta[:, -1] + 0j)
        return np.column_stack(poles), np.column_stack(residues)

    def transfer_function(self, genes: np.ndarray) -> TransferFunction:
        """The ROM of one gene vector, expanded to num/den (descending powers of s)."""
        c, beta = self.split(np.asarray(genes, dtype=float))
        c, beta = c[0], beta[0]
        factors, numerators = [], []
        for k in range(self.quadratics):
            factors.append(np.array([1.0, c[2 * k], c[2 * k + 1]]))
            numerators.append(np.array([beta[2 * k], beta[2 * k + 1]]))
        if self.linear:
            factors.append(np.array([1.0, c[-1]]))
            numerators.append(np.array([beta[-1]]))
        den = np.ones(1)
        for f in factors:
            den = np.polymul(den, f)
        num: np.ndarray = np.zeros(1)
        for i, n in enumerate(numerators):
            rest = np.ones(1)
            for j, f in enumerate(factors):
                if j != i:
                    rest = np.polymul(rest, f)
            num = np.polyadd(num, np.polymul(n, rest))
        return TransferFunction.from_coefficients(num, den)

    def from_transfer_function(self, tf: TransferFunction) -> np.ndarray:
        """Genes of a stable, strictly proper ROM with distinct poles (inverse of the above)."""
        from studio.plant.realisation import block_realisation

        bm = block_realisation(tf)
        if bm.blocks:
            # close (clustered) but distinct poles: residues N(p)/D'(p) from the ROM's own coefficients
            poles = np.roots(tf.den).astype(complex)
            slope = np.polyval(np.polyder(tf.den), poles)
            if np.any(
                np.abs(slope) <= 1e-12 * np.max(np.abs(tf.den)) * np.maximum(np.abs(poles), 1.0) ** (tf.order - 1)
            ):
                raise ValueError("the ROM has repeated poles: not representable by distinct partial fractions")
            residues = np.polyval(tf.num, poles) / slope
            poles = np.where(np.abs(poles.imag) <= 1e-12 * np.abs(poles), poles.real, poles)
        else:
            poles, residues = bm.poles, bm.residues
        if np.any(poles.real >= 0):
            raise ValueError("the ROM is not stable, so it has no genes")
        upper = [i for i in range(poles.size) if poles[i].imag > 0]
        real = sorted((i for i in range(poles.size) if poles[i].imag == 0), key=lambda i: abs(poles[i]))
        quad = [(i, int(np.argmin(np.abs(poles - poles[i].conj())))) for i in upper]
        while len(quad) < self.quadratics:
            quad.append((real.pop(0), real.pop(0)))
        lin = [(i,) for i in real]
        logc, beta = [], []
        for i, j in quad:
            p1, p2, r1, r2 = poles[i], poles[j], residues[i], residues[j]
            logc += [np.log(-(p1 + p2).real), np.log((p1 * p2).real)]
            beta += [(r1 + r2).real, -(r1 * p2 + r2 * p1).real]
        for (i,) in lin:
            logc.append(np.log(-poles[i].real))
            beta.append(residues[i].real)
        genes = np.array(logc + beta)
        return genes[:-1] if self.dc_gain is not None else genes
