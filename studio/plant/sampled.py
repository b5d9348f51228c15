"""The ZOH model as a block-diagonal discrete state space.

Responses, poles and zeros of a sampled plant come from here, never from polynomial
coefficients in z: a high-order plant sampled fast crowds its poles near z = 1, where a
coefficient list cannot hold them (the roots of its denominator leave the unit circle).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from studio.plant.blocks import Block
from studio.plant.rounding import ROUNDING


@dataclass(frozen=True)
class SampledStateSpace:
    """x_{k+1} = Phi x_k + Gamma0 u_k + Gamma1 u_{k-1}, y_k = C x_k + D u_{k or k-1}, then z^-samples.

    ``Phi`` is block diagonal (``sizes`` gives the blocks); ``Gamma1`` is None without a
    fractional delay (then the feedthrough D acts at once, else one sample late).
    ``poles`` are exp(p Ts) of the continuous poles, plus one pole at z = 0 per delay state.

    Examples
    --------
    >>> from studio.plant.transfer import TransferFunction
    >>> from studio.plant.discretise import zoh
    >>> ss = zoh(TransferFunction.from_coefficients([1.0], [1.0, 1.0]), 0.1).ss
    >>> round(float(ss.response(np.array([1.0]))[0].real), 12)  # the DC gain survives the ZOH
    1.0
    """

    Phi: np.ndarray
    Gamma0: np.ndarray
    Gamma1: np.ndarray | None
    C_x: np.ndarray
    D_x: float
    sizes: tuple[int, ...]
    samples: int
    sampling_time: float
    poles: np.ndarray
    given: tuple | None = field(default=None, compare=False, repr=False)  # a user's (A, B, C, D), kept for eigenvalues

    @property
    def order(self) -> int:
        """States of the full realisation (plant, fractional-delay and shift states)."""
        return self.Phi.shape[0] + (1 if self.Gamma1 is not None else 0) + self.samples

    @cached_property
    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """(A, B, C, D) of the whole sampled plant: B a column, C a row, D a scalar."""
        if self.given is not None:
            A, B, C, D = self.given
            return with_input_delay(A, B, C, D, self.samples)
        n = self.Phi.shape[0]
        if self.Gamma1 is not None:  # the held input of the previous sample becomes a state
            A = np.zeros((n + 1, n + 1))
            A[:n, :n], A[:n, n] = self.Phi, self.Gamma1
            B = np.concatenate([self.Gamma0, [1.0]])
            C = np.concatenate([self.C_x, [self.D_x]])
            D = 0.0
        else:
            A, B, C, D = self.Phi, self.Gamma0.copy(), self.C_x.copy(), float(self.D_x)
        return with_input_delay(A, B, C, D, self.samples)

    @property
    def A(self) -> np.ndarray:
        return self.matrices[0]

    @property
    def B(self) -> np.ndarray:
        return self.matrices[1]

    @property
    def C(self) -> np.ndarray:
        return self.matrices[2]

    @property
    def D(self) -> float:
        return self.matrices[3]

    @cached_property
    def _blocks(self) -> list[tuple[slice, Block, Block | None]]:
        out, start = [], 0
        for size in self.sizes:
            sl = slice(start, start + size)
            Phi_k, c_k = self.Phi[sl, sl], self.C_x[sl]
            late = Block(Phi_k, self.Gamma1[sl], c_k) if self.Gamma1 is not None else None
            out.append((sl, Block(Phi_k, self.Gamma0[sl], c_k), late))
            start += size
        return out

    def response(self, z) -> np.ndarray:
        """G(z) at the complex points ``z`` (any shape), block by block."""
        z = np.asarray(z, dtype=complex)
        flat = z.ravel()
        now = np.zeros(flat.shape, complex)
        late = np.zeros(flat.shape, complex)
        singles = [i for i, s in enumerate(self.sizes) if s == 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            if singles:  # scalar blocks at once: c g / (z - phi)
                idx = np.array([self._blocks[i][0].start for i in singles])
                phi, c = self.Phi[idx, idx], self.C_x[idx]
                inv = 1.0 / (flat[:, None] - phi[None, :])
                now += inv @ (c * self.Gamma0[idx])
                if self.Gamma1 is not None:
                    late += inv @ (c * self.Gamma1[idx])
            for sl, blk, blk_late in self._blocks:
                if sl.stop - sl.start == 1:
                    continue
                now += blk.response(flat)
                if blk_late is not None:
                    late += blk_late.response(flat)
            if self.Gamma1 is not None:
                g = now + (late + self.D_x) / flat
            else:
                g = now + self.D_x
            if self.samples:
                g = g * flat ** (-float(self.samples))
        return g.reshape(z.shape)

    def response_error(self, z) -> np.ndarray:
        """A first-order bound of the rounding error of :meth:`response` at the points ``z``
        (the solves' componentwise bounds, block by block; see :meth:`Block.response_error`)."""
        flat = np.asarray(z, dtype=complex).ravel()
        err = np.zeros(flat.shape)
        singles = np.array([sl.start for sl, _, _ in self._blocks if sl.stop - sl.start == 1], dtype=int)
        if singles.size:  # the dense blocks' bound for m = 1: |c g| (|z| + |phi| + |z - phi|) / |z - phi|^2
            phi = self.Phi[singles, singles]
            with np.errstate(divide="ignore"):
                gap = np.abs(flat[:, None] - phi[None, :])
                formed = np.abs(flat)[:, None] + np.abs(phi)[None, :]
                factor = np.where(ROUNDING * formed < 0.5 * gap, (formed + gap) / gap**2, np.inf)
            gains = np.abs(self.Gamma0[singles]) + (np.abs(self.Gamma1[singles]) if self.Gamma1 is not None else 0.0)
            err += ROUNDING * factor @ (np.abs(self.C_x[singles]) * gains)
        for sl, blk, blk_late in self._blocks:
            if sl.stop - sl.start == 1:
                continue
            err += blk.response_error(flat)
            if blk_late is not None:
                err += blk_late.response_error(flat) / np.abs(flat)
        err += ROUNDING * abs(self.D_x)
        if self.samples:
            err = err * np.abs(flat) ** (-float(self.samples))
        return err.reshape(np.shape(z))

    def frequency_response_error(self, w) -> np.ndarray:
        """:meth:`response_error` at e^{j w Ts}."""
        return self.response_error(np.exp(1j * np.asarray(w, float) * self.sampling_time))

    def frequency_response(self, w) -> np.ndarray:
        """G(e^{j w Ts}) at the angular frequencies ``w`` (rad/s)."""
        return self.response(np.exp(1j * np.asarray(w, float) * self.sampling_time))

    def zeros(self) -> np.ndarray:
        """Transmission zeros of the whole sampled plant (SLICOT AB08ND)."""
        from studio.plant.realisation import transmission_zeros

        return transmission_zeros(*self.matrices) if self.order else np.empty(0, complex)

    def gain(self, zeros: np.ndarray | None = None) -> float:
        """k in G(z) = k prod(z - z_i)/prod(z - p_i), from one response value (in logarithms)."""
        zeros = self.zeros() if zeros is None else np.asarray(zeros, complex)
        poles = self.poles
        z0 = 2.0 * np.exp(0.7j)  # outside the unit circle: away from every pole of a sampled plant
        value = complex(self.response(np.array([z0]))[0])
        if value == 0:
            return 0.0
        log_k = np.log(value) + np.sum(np.log(z0 - poles)) - np.sum(np.log(z0 - zeros))
        with np.errstate(over="ignore"):
            return float(np.exp(log_k).real)


def with_input_delay(A, B, C, D: float, samples: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(A, B, C, D) of z^-samples G: a chain of shift states holds u_{k-1} ... u_{k-samples}.

    Examples
    --------
    >>> A, B, C, D = with_input_delay(np.array([[0.5]]), np.array([1.0]), np.array([1.0]), 0.0, 2)
    >>> A.shape, B.ravel().tolist(), D
    ((3, 3), [0.0, 1.0, 0.0], 0.0)
    """
    A, B, C = np.atleast_2d(np.asarray(A, float)), np.asarray(B, float).ravel(), np.asarray(C, float).ravel()
    d = int(samples)
    if d:
        m = A.shape[0]
        full = np.zeros((m + d, m + d))
        full[:m, :m] = A
        full[:m, m + d - 1] = B  # the plant sees u_{k-d}, the last shift state
        full[m + 1 : m + d, m : m + d - 1] = np.eye(d - 1)
        B = np.zeros(m + d)
        B[m] = 1.0
        C = np.concatenate([C, np.zeros(d)])
        C[m + d - 1] = D
        A, D = full, 0.0
    return A, B.reshape(-1, 1), C.reshape(1, -1), float(D)


def sampled_state_space(A, B, C, D: float, sampling_time: float, samples: int = 0) -> SampledStateSpace:
    """A discrete plant given by its own matrices: responses from its block-diagonal form,
    closed-loop eigenvalues from the matrices as given (no transformation in between).

    Examples
    --------
    >>> ss = sampled_state_space(np.array([[0.5]]), np.array([[1.0]]), np.array([[1.0]]), 0.0, 0.1)
    >>> round(float(ss.response(np.array([1.0]))[0].real), 12), ss.poles.tolist()
    (2.0, [(0.5+0j)])
    """
    from studio.plant.blocks import block_modal

    A, B, C = np.atleast_2d(np.asarray(A, float)), np.asarray(B, float).reshape(-1), np.asarray(C, float).reshape(-1)
    bm = block_modal(A, B, C, float(D))
    Ab, Bb, Cb, Db = bm.state_space()
    sizes = block_sizes(bm)
    poles = np.concatenate([bm.eigenvalues, np.zeros(int(samples))]).astype(complex)
    return SampledStateSpace(
        Phi=Ab,
        Gamma0=Bb[:, 0],
        Gamma1=None,
        C_x=Cb[0],
        D_x=float(Db),
        sizes=sizes,
        samples=int(samples),
        sampling_time=float(sampling_time),
        poles=poles,
        given=(A, B, C, float(D)),
    )


def block_sizes(bm) -> tuple[int, ...]:
    """The diagonal blocks of ``bm.state_space()``: real modes, complex pairs, dense blocks."""
    real = int(np.sum(bm.poles.imag == 0))
    pairs = int(np.sum(bm.poles.imag > 0))
    return (1,) * real + (2,) * pairs + tuple(b.A.shape[0] for b in bm.blocks)
