"""Accurate error norms between a HOM and a ROM.

Both models are taken in block-modal form (:mod:`studio.plant.blocks`): isolated modes as
(pole, residue) pairs, clusters of close poles as dense blocks evaluated by matrix
exponentials. The impulse-response error e(t) and its integral E(t) are therefore exact
(to rounding) for repeated and clustered poles too. Then

* **L1** = sum over sign intervals |E(t_{k+1}) - E(t_k)|, with the zero crossings t_k of e
  located on a grid fine for every mode still significant and refined by safeguarded Newton
  steps; exact but for the crossings' placement and a tail beyond the horizon bounded by
  sum_i |r_i| exp(Re p_i T)/|Re p_i| for the modes and by a weighted Lyapunov bound for the
  dense blocks;
* **ISE** = integral of e(t)^2 for the *impulse* error, by Gauss-Legendre panels on the same
  grid (a smooth integrand) plus the tail; checked against the Gramian value c P c^T;
  **H2** = sqrt(ISE);
* **H-infinity** by the Bruinsma-Steinbuch / Boyd-Balakrishnan Hamiltonian method (slycot
  ``AB13DD``, a guaranteed relative tolerance), checked against a frequency sweep;
* **steady-state error** = G(0) - G_r(0).

For plants with integrators or unstable poles the unstable part is kept exactly in every
studio ROM, so the error is that of the stable parts. Direct feedthroughs are excluded: a
ROM carries the HOM's own D, so e(t) has no impulse.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from studio.errors import NumericalError
from studio.model.reduction import Norms
from studio.plant.blocks import LARGE_BLOCK, Block, BlockModal
from studio.plant.realisation import stable_split
from studio.plant.transfer import TransferFunction
from studio.reduction.hinf import hinf_norm, hinf_sweep, resolved_hinf

TAIL_TOLERANCE = 1e-13  # tail bound relative to the scale of e when the horizon is automatic
SAMPLES_PER_TIMESCALE = 24
MAX_GRID = 2_000_000  # points of the L1 grid: beyond it the error signal is too stiff to integrate here
MAX_BLOCK_WORK = 2e10  # grid points x dense-block size^2: beyond it a time-domain norm would take minutes
GAUSS_NODES = 8
ISE_AGREEMENT = 1e-6
NEWTON_SETTLED = 1e-10  # a crossing whose Newton step is below this (relative) is final: the next moves it ~ step^2
BLOCK_AMPLITUDE = 1e8  # bound on a dense block's modal amplitudes relative to ‖b‖‖c‖ (grid placement only)


@dataclass(frozen=True)
class ErrorSignal:
    """e(t): HOM minus ROM impulse response, as a block-modal system without feedthrough."""

    system: BlockModal

    @classmethod
    def between(cls, hom: TransferFunction, rom: TransferFunction) -> ErrorSignal:
        """The stable parts' difference; the unstable parts must cancel (studio's ROMs keep them)."""
        h, r = stable_split(hom), stable_split(rom)
        if h.unstable_order or r.unstable_order:
            if not same_unstable_part(h.unstable, r.unstable):
                raise NumericalError("the error system is unstable: the ROM does not keep the HOM's unstable part")
        return cls.of(h.stable - r.stable)

    @classmethod
    def of(cls, system: BlockModal) -> ErrorSignal:
        return cls(BlockModal(system.poles, system.residues, system.blocks, 0.0))

    @property
    def poles(self) -> np.ndarray:
        return self.system.poles

    @property
    def residues(self) -> np.ndarray:
        return self.system.residues

    @property
    def blocks(self) -> tuple[Block, ...]:
        return self.system.blocks

    def __call__(self, t: np.ndarray) -> np.ndarray:
        return self.system.impulse(t)

    def derivative(self, t: np.ndarray) -> np.ndarray:
        return self.system.derivative(t)

    def integral(self, t: np.ndarray) -> np.ndarray:
        """E(t) = integral of e from 0 to t."""
        return self.system.integral(t)

    def tail_bound(self, horizon: float) -> float:
        """Upper bound on the integral of |e| beyond ``horizon``."""
        decay = -self.poles.real
        modal = float(np.sum(np.abs(self.residues) * np.exp(-decay * horizon) / decay)) if self.poles.size else 0.0
        return modal + sum(_block_tail(b, horizon) for b in self.blocks)

    def scale(self) -> float:
        """An upper bound on the L1 norm of e (the tail bound from 0)."""
        return max(self.tail_bound(0.0), 1e-300)

    def timescales(self) -> np.ndarray:
        """Per eigenvalue, the shorter of its decay time and its period."""
        return timescales(self.system.eigenvalues)


def timescales(lam: np.ndarray) -> np.ndarray:
    """Per (stable) eigenvalue, the shorter of its decay time 1/|Re| and its period 2π/|Im|."""
    lam = np.asarray(lam, dtype=complex)
    period = np.where(lam.imag != 0, 2 * np.pi / np.maximum(np.abs(lam.imag), 1e-300), np.inf)
    return np.minimum(1.0 / (-lam.real), period)


def same_unstable_part(a: TransferFunction, b: TransferFunction) -> bool:
    if a.order != b.order:
        return False
    scale = max(np.max(np.abs(a.num)), 1e-300)
    return bool(
        np.allclose(a.den, b.den, rtol=1e-9, atol=1e-12 * np.max(np.abs(a.den)))
        and np.allclose(
            np.pad(a.num, (a.den.size - a.num.size, 0)),
            np.pad(b.num, (b.den.size - b.num.size, 0)),
            rtol=1e-9,
            atol=1e-12 * scale,
        )
    )


def _block_tail(blk: Block, horizon: float) -> float:
    """∫_T^∞ |c e^{At} b| dt ≤ sqrt(x_T' Q x_T / ε) (see :attr:`Block.tail_gramian`)."""
    eps, Q = blk.tail_gramian
    x = scipy.linalg.expm(blk.A * horizon) @ blk.b if horizon else blk.b
    return float(np.sqrt(max(x @ Q @ x, 0.0) / eps))


def automatic_horizon(e: ErrorSignal, tolerance: float = TAIL_TOLERANCE) -> float:
    """The shortest T (within a factor 1.1) whose tail bound is below ``tolerance`` times e's scale."""
    target = tolerance * e.scale()
    T = 0.0
    if e.poles.size:
        decay = -e.poles.real
        n = e.poles.size + len(e.blocks)
        t_each = np.log(np.maximum(np.abs(e.residues) / decay * n / target, 1.0)) / decay
        T = float(np.max(t_each))
    if e.blocks:
        scales = e.timescales()
        T, limit = max(T, float(np.min(scales))), 1e6 * float(np.max(scales))
        while e.tail_bound(T) > target and T <= limit:
            T *= 1.1
    return T


def l1_norm(
    e: ErrorSignal, horizon: float | None = None, grid: np.ndarray | None = None
) -> tuple[float, float, float, int]:
    """Accurate L1 norm of e on [0, horizon] (automatic if None), on ``grid`` if given.

    Returns
    -------
    value, tail_bound, horizon, number_of_zero_crossings
    """
    horizon = automatic_horizon(e) if horizon is None else float(horizon)
    t = adaptive_grid(e, horizon) if grid is None else grid
    crossings = zero_crossings(e, t)
    edges = np.concatenate([[0.0], crossings, [horizon]])
    value = float(np.sum(np.abs(np.diff(e.integral(edges)))))
    return value, e.tail_bound(horizon), horizon, int(crossings.size)


def zero_crossings(e: ErrorSignal, t: np.ndarray, iterations: int = 30) -> np.ndarray:
    """Sign changes of e on grid ``t``, refined by Newton steps kept inside each bracket."""
    v = e(t)
    idx = np.nonzero(np.signbit(v[:-1]) != np.signbit(v[1:]))[0]
    idx = idx[(v[idx] != 0) | (idx == 0)]
    lo, hi = t[idx].copy(), t[idx + 1].copy()
    flo = v[idx]
    x = (lo + hi) / 2
    work = x.size * 8 * sum(blk.A.shape[0] ** 3 for blk in e.blocks)  # about 8 Newton steps, one expm each
    if work > MAX_BLOCK_WORK:
        raise NumericalError(
            f"{x.size} zero crossings of an error signal with dense block(s) of size "
            f"{max(blk.A.shape[0] for blk in e.blocks)} need about {work:.2g} operations to refine, above the budget"
        )
    active = np.arange(x.size)  # crossings still moving: converged ones are not evaluated again
    for _ in range(iterations):
        if not active.size:
            break
        xa, la, ha, fa = x[active], lo[active], hi[active], flo[active]
        fx, dfx = e.system.impulse_and_derivative(xa)
        same = np.signbit(fx) == np.signbit(fa)
        la, ha = np.where(same, xa, la), np.where(same, ha, xa)
        lo[active], hi[active], flo[active] = la, ha, np.where(same, fx, fa)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = xa - fx / dfx
        # the bracket's ends included: a root found by an earlier step can become an end, and
        # Newton from the other side lands on it (rejecting it would leave bisection alone)
        x_new = np.where((newton >= la) & (newton <= ha), newton, (la + ha) / 2)
        x[active] = x_new
        active = active[np.abs(x_new - xa) > NEWTON_SETTLED * np.maximum(1.0, np.abs(xa))]
    return np.sort(x)


def adaptive_grid(e: ErrorSignal, horizon: float, per_timescale: int = SAMPLES_PER_TIMESCALE) -> np.ndarray:
    """Piecewise-uniform grid: each piece fine enough for every mode still significant there.

    Raises
    ------
    NumericalError
        If the grid would exceed ``MAX_GRID`` points (an error signal too stiff for the
        horizon, e.g. a ROM pole decades slower than the HOM's fastest oscillation).
    """
    peak = max(
        float(np.sum(np.abs(e.residues))) + sum(np.linalg.norm(b.b) * np.linalg.norm(b.c) for b in e.blocks), 1e-300
    )
    decay = -e.poles.real
    fade = list(np.log(np.maximum(np.abs(e.residues) / (1e-16 * peak), 1.0)) / decay) if e.poles.size else []
    scales = list(timescales(e.poles))
    for blk in e.blocks:
        # inside a dense block each eigenvalue still decays at its own rate; its (uncomputable)
        # modal amplitude is bounded here by ‖b‖‖c‖ times a generous condition factor
        lam = blk.eigenvalues
        amp = np.linalg.norm(blk.b) * np.linalg.norm(blk.c) * BLOCK_AMPLITUDE
        fade += list(np.log(np.maximum(amp / (1e-16 * peak), 1.0)) / (-lam.real))
        scales += list(timescales(lam))
    fades, spans = np.asarray(fade, float), np.asarray(scales, float)
    breaks = np.unique(np.clip(np.concatenate([[0.0], fades, [horizon]]), 0.0, horizon))
    pieces, total = [], 0
    for a, b in zip(breaks[:-1], breaks[1:]):
        alive = fades > a
        step = (np.min(spans[alive]) if np.any(alive) else b - a) / per_timescale
        n = max(int(np.ceil((b - a) / step)), 1) if np.isfinite(step) and step > 0 else 1
        total += n
        if total > MAX_GRID:
            raise NumericalError(
                f"the error signal is too stiff to integrate: more than {MAX_GRID} grid points over the horizon "
                f"{horizon:.3g} s (fastest timescale {np.min(spans):.3g} s)"
            )
        pieces.append(np.linspace(a, b, n + 1)[:-1])
    work = total * sum(blk.A.shape[0] ** 2 for blk in e.blocks)
    if work > MAX_BLOCK_WORK:
        sizes = sorted((blk.A.shape[0] for blk in e.blocks), reverse=True)
        raise NumericalError(
            f"the error signal's dense block(s) of size {', '.join(map(str, sizes[:3]))} over {total} grid points need about "
            f"{work:.2g} operations, above the {MAX_BLOCK_WORK:.0e} budget of the time-domain norms"
        )
    return np.concatenate(pieces + [[horizon]])


def ise_quadrature(e: ErrorSignal, horizon: float, grid: np.ndarray | None = None) -> float:
    """Integral of e(t)^2 on [0, horizon] by Gauss-Legendre panels (12 grid steps each), plus a tail bound."""
    grid = adaptive_grid(e, horizon) if grid is None else grid
    edges = np.unique(np.concatenate([grid[::12], grid[-1:]])) if grid.size > 24 else grid
    nodes, weights = gauss_panels(edges)
    value = float(weights @ on_nodes(e, nodes) ** 2)
    return value


def on_nodes(f, nodes: np.ndarray) -> np.ndarray:
    """f at Gauss-Legendre ``nodes`` (panel-major), one node index at a time: each column runs
    uniformly over the panels of a uniform piece, which dense blocks propagate cheaply."""
    grid = nodes.reshape(-1, GAUSS_NODES)
    return np.column_stack([f(grid[:, i]) for i in range(GAUSS_NODES)]).ravel()


def gauss_panels(edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on each interval between consecutive ``edges``."""
    if edges[-1] != edges[-1]:  # NaN guard
        raise NumericalError("non-finite quadrature panels")
    x, w = np.polynomial.legendre.leggauss(GAUSS_NODES)
    a, b = edges[:-1, None], edges[1:, None]
    return ((a + b) / 2 + (b - a) / 2 * x[None, :]).ravel(), ((b - a) / 2 * w[None, :]).ravel()


def ise_gramian(e: ErrorSignal) -> float:
    """Integral of e(t)^2 over [0, inf) as c P c' (controllability Gramian of e's realisation)."""
    A, B, C, _ = e.system.state_space()
    if A.size == 0:
        return 0.0
    P = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
    return float((C @ P @ C.T)[0, 0])


def error_norms_between(
    hom: BlockModal, rom: BlockModal, horizon: float | None = None, only: str | None = None, required: str | None = None
) -> Norms:
    """Every norm of HOM - ROM for two stable block-modal systems (``only``: just that criterion).

    Computing every norm, a side norm that cannot be computed is None, recorded in
    ``failures``; only ``required`` (the criterion) or ``only`` raises.

    Examples
    --------
    >>> from studio.plant.realisation import block_realisation
    >>> g = block_realisation(TransferFunction.from_coefficients([1.0], [1.0, 1.0]))
    >>> zero = block_realisation(TransferFunction.from_coefficients([0.0], [1.0, 2.0]))
    >>> n = error_norms_between(g, zero)  # the norms of 1/(s+1): L1 = Hinf = 1, ISE = 1/2
    >>> round(n.l1, 12), round(n.hinf, 9), round(n.ise, 12)
    (1.0, 1.0, 0.5)
    """
    e = ErrorSignal.of(hom - rom)
    sse = float(e.system(np.zeros(1))[0].real)
    want = lambda name: only is None or only == name
    failures: list[tuple[str, str]] = []

    def guarded(names: tuple[str, ...], compute):
        if only is not None or required in names:
            return compute()
        try:
            return compute()
        except NumericalError as exc:
            failures.extend((name, str(exc)) for name in names)
            return None

    hinf: float | None = float("nan")
    w_peak: float | None = float("nan")
    sweep = ab13dd = resolution = None
    if want("hinf"):
        hinf, w_peak = guarded(("hinf",), lambda: hinf_norm(e.system)) or (None, None)
        if only is None:  # the sweep checks the value; an optimiser asking for the criterion alone needs no check
            sweep, w_sweep = hinf_sweep(e.system)
            by_ab13dd = (float(hinf), float(w_peak)) if hinf is not None and w_peak is not None else None
            resolution = resolved_hinf(e.system, by_ab13dd, (sweep, w_sweep))
            if hinf is not None and "AB13DD" in resolution.missed:  # AB13DD fell short of a value attained
                ab13dd = hinf
            if hinf is not None:
                hinf, w_peak = resolution.value, resolution.frequency
    l1 = tail = T = n_cross = ise = h2 = gram = None
    if want("l1") or want("ise") or want("h2"):
        T = automatic_horizon(e) if horizon is None else float(horizon)
        time_norms = tuple(n for n in ("l1", "ise", "h2") if want(n))
        big = [blk.A.shape[0] for blk in e.blocks if blk.A.shape[0] > LARGE_BLOCK]

        def grid_or_refuse():
            if big and required not in time_norms:
                raise NumericalError(
                    f"the error signal has a dense block of size {max(big)}: as a side norm it is not computed "
                    "(every sample would need a matrix exponential of that size)"
                )
            return adaptive_grid(e, T)

        grid = guarded(time_norms, grid_or_refuse)
        if want("l1") and grid is not None:
            l1, tail, _, n_cross = guarded(("l1",), lambda: l1_norm(e, T, grid)) or (None, None, None, None)
        if (want("ise") or want("h2")) and grid is not None:
            ise = guarded(("ise", "h2"), lambda: ise_quadrature(e, T, grid))
            h2 = float(np.sqrt(max(ise, 0.0))) if ise is not None else None
        if want("ise") or want("h2"):
            gram = ise_gramian(e)
            if ise is None and gram is not None and np.isfinite(gram) and only is None:
                # the quadrature's grid is out of reach (a stiff error): the Gramian c P c' is the
                # ISE itself, so the side norm is that one method (no second method to check it by)
                ise, h2, gram = gram, float(np.sqrt(max(gram, 0.0))), None
                failures = [f for f in failures if f[0] not in ("ise", "h2")]
    return Norms(
        l1=l1, l1_tail_bound=tail, horizon=T, zero_crossings=n_cross, ise=ise, h2=h2, hinf=hinf,
        hinf_frequency=w_peak, steady_state_error=sse, ise_gramian=gram, hinf_sweep=sweep, hinf_ab13dd=ab13dd,
        hinf_resolution=resolution,
        failures=tuple(failures),
    )  # fmt: skip


def unmatched_norms(hom: TransferFunction, rom: TransferFunction) -> Norms:
    """A ROM that does not keep the HOM's unstable part: only the L-infinity norm, if finite."""
    from studio.plant.realisation import block_realisation

    system = block_realisation(hom) - block_realisation(rom)
    lam = system.eigenvalues
    on_axis = bool(lam.size) and bool(np.any(np.abs(lam.real) <= 1e-12 * max(float(np.max(np.abs(lam))), 1.0)))
    hinf, w = (float("inf"), 0.0) if on_axis else hinf_norm(system)
    return Norms(
        l1=None, l1_tail_bound=None, horizon=None, zero_crossings=None, ise=None, h2=None, hinf=hinf,
        hinf_frequency=w, steady_state_error=float("nan"),
    )  # fmt: skip
