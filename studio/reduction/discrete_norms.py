"""Accurate error norms of discrete models: on the impulse-response sequence and the unit circle.

For E = G - G_r (both inside the unit circle, the same feedthrough and delay):

* ``l1`` = sum_k |e_k| over the sequence, with a rigorous bound on the tail beyond it (each
  mode's geometric sum; a dense block's by Cauchy-Schwarz on a discrete Lyapunov solution);
* ``h2`` = sqrt(sum_k e_k^2) (``ise`` its square), and ``ise_gramian`` the same by Parseval,
  (1/π) ∫_0^π |E(e^{jθ})|² dθ by Gauss-Legendre panels packed at the poles' angles: the second
  method (the error system's Gramian would lose the digits of a small error to cancellation);
* ``hinf`` = the peak of |E(e^{jθ})|: a grid packed at the poles' angles, its peaks refined,
  and SLICOT AB13DD's, each evaluated at its own angle and refined there (``hinf_resolution``;
  ``hinf_ab13dd`` where AB13DD missed the peak attained, which is the one reported);
* ``steady_state_error`` |E(1)|, ``hinf_frequency`` θ/Ts (rad/s), ``horizon`` N·Ts (s).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.linalg
import scipy.optimize

from studio.errors import NumericalError
from studio.model.reduction import Norms
from studio.plant.blocks import BlockModal
from studio.plant.discrete import impulse_sequence
from studio.plant.peaks import resolve_peak
from studio.reduction.discrete_rom import unit_circle_grid
from studio.reduction.hinf import ab13dd_peak
from studio.reduction.norms import gauss_panels

TAIL_TOLERANCE = 1e-12  # relative to the sequence's l1 so far: where the horizon stops
MAX_SAMPLES = 400_000
SECOND_METHOD_ORDER = 400  # the error system's Gramian and AB13DD up to this order


def decay_samples(system: BlockModal, tolerance: float = TAIL_TOLERANCE) -> float:
    """Samples after which every mode has decayed by ``tolerance`` (inf for a pole on the circle)."""
    lam = np.abs(system.eigenvalues)
    lam = lam[lam > 0]
    if not lam.size:
        return 0.0
    rho = float(np.max(lam))
    return float(np.log(tolerance) / np.log(rho)) if rho < 1 else float("inf")


def horizon_samples(system: BlockModal, tolerance: float = TAIL_TOLERANCE) -> int:
    """:func:`decay_samples`, at least 64 and at most :data:`MAX_SAMPLES`."""
    n = decay_samples(system, tolerance)
    return int(min(max(np.ceil(n) if np.isfinite(n) else MAX_SAMPLES, 64), MAX_SAMPLES))


def sequence_tail_bound(system: BlockModal, samples: int) -> float:
    """A bound on sum_{k > samples} |h_k| (h_k = C A^(k-1) B): exact geometric sums for modes; for
    a dense block with spectral radius r < ρ < 1, (1 - ρ²)^(-1/2) sqrt(x' Q_ρ x), x = A^samples b,
    Q_ρ the observability Gramian of (A/ρ, c)."""
    total = 0.0
    if system.poles.size:
        m = np.abs(system.poles)
        total += float(np.sum(np.abs(system.residues) * m**samples / (1 - m)))
    for blk in system.blocks:
        r = float(np.max(np.abs(blk.eigenvalues)))
        rho = (1 + r) / 2
        x = np.linalg.matrix_power(blk.A, samples) @ blk.b
        Q = scipy.linalg.solve_discrete_lyapunov((blk.A / rho).T, np.outer(blk.c, blk.c))
        total += float(np.sqrt(max(x @ Q @ x, 0.0) / (1 - rho**2)))
    return total


def discrete_criterion(
    hom: BlockModal,
    rom: BlockModal,
    criterion: str,
    hom_sequence: Callable[[int], np.ndarray] | None = None,
) -> float:
    """The one norm ``criterion`` names, as :func:`discrete_error_norms` computes it (the
    optimisers' judge: no side norm, no second method)."""
    if criterion == "hinf":
        return unit_circle_peak(hom - rom)[0]
    n = max(horizon_samples(hom), horizon_samples(rom))
    e = _error_sequence(hom, rom, n, hom_sequence)
    if criterion == "l1":
        return float(np.sum(np.abs(e)))
    ise = float(np.sum(e**2))
    return float(np.sqrt(ise)) if criterion == "h2" else ise


def _error_sequence(hom, rom, n, hom_sequence) -> np.ndarray:
    if hom_sequence is None:
        return impulse_sequence(hom - rom, n + 1)[1:]
    return hom_sequence(n) - impulse_sequence(rom, n + 1)[1:]


def discrete_error_norms(
    hom: BlockModal,
    rom: BlockModal,
    sampling_time: float,
    samples: int | None = None,
    hom_sequence: Callable[[int], np.ndarray] | None = None,
) -> Norms:
    """Every norm of ``hom - rom`` (stable parts, their feedthroughs equal); ``hom_sequence(n)``
    gives h_1 ... h_n of ``hom`` where a more accurate route than its modes is known.

    Examples
    --------
    >>> from studio.plant.discrete import discrete_from_polynomials
    >>> g = discrete_from_polynomials([0.0, 1.0], [1.0, -0.5], 0, 1.0).rational   # h_k = 0.5^(k-1)
    >>> r = discrete_from_polynomials([0.0, 1.0], [1.0, -0.25], 0, 1.0).rational  # 0.25^(k-1)
    >>> n = discrete_error_norms(g, r, 1.0)
    >>> round(n.l1, 10), round(n.steady_state_error, 10)   # 2 - 4/3 (every e_k >= 0)
    (0.6666666667, 0.6666666667)
    """
    error = hom - rom
    n = samples or max(horizon_samples(hom), horizon_samples(rom))
    e = _error_sequence(hom, rom, n, hom_sequence)
    tail = sequence_tail_bound(hom, n) + sequence_tail_bound(rom, n)
    l1 = float(np.sum(np.abs(e)))
    ise = float(np.sum(e**2))
    signs = np.sign(e[np.abs(e) > 1e-15 * max(np.max(np.abs(e)), 1e-300)]) if e.size else e
    crossings = int(np.count_nonzero(np.diff(signs))) if signs.size > 1 else 0
    sweep, angle = unit_circle_peak(error)
    second_ise, by_ab13dd = _second_methods(error)
    resolution = resolve_peak(
        lambda w: np.abs(error(np.exp(1j * w * sampling_time))),
        [("refined sweep", sweep, angle / sampling_time)]
        + ([("AB13DD", by_ab13dd[0], by_ab13dd[1] / sampling_time)] if by_ab13dd is not None else []),
        upper=np.pi / sampling_time,
    )
    ab = by_ab13dd[0] if by_ab13dd is not None and "AB13DD" in resolution.missed else None
    with np.errstate(divide="ignore", invalid="ignore"):
        dc = abs(complex(error(np.array([1.0 + 0j]))[0]) - error.D)
    return Norms(
        l1=l1,
        ise=ise,
        h2=float(np.sqrt(ise)),
        hinf=resolution.value,
        hinf_frequency=resolution.frequency,
        steady_state_error=float(dc),
        l1_tail_bound=float(tail),
        horizon=float(n * sampling_time),
        zero_crossings=crossings,
        ise_gramian=second_ise,
        hinf_sweep=float(sweep),
        hinf_ab13dd=ab,
        hinf_resolution=resolution if by_ab13dd is not None else None,
    )


def unit_circle_peak(system: BlockModal) -> tuple[float, float]:
    """max |G(e^{jθ}) - D + D| over θ in [0, π] and its angle: a packed grid, the best peaks refined."""
    theta = unit_circle_grid(system.eigenvalues, 2000)
    mag = np.abs(system(np.exp(1j * theta)))
    best_value, best_angle = float(np.max(mag)), float(theta[np.argmax(mag)])
    interior = np.flatnonzero((mag[1:-1] >= mag[:-2]) & (mag[1:-1] >= mag[2:])) + 1
    # the grid's three highest local maxima (and its maximum) refined between their neighbours
    candidates = sorted(set(interior[np.argsort(mag[interior])[-3:]].tolist()) | {int(np.argmax(mag))})
    for i in candidates:
        lo, hi = theta[max(i - 1, 0)], theta[min(i + 1, theta.size - 1)]
        if hi <= lo:
            continue
        res = scipy.optimize.minimize_scalar(
            lambda t: -abs(complex(system(np.array([np.exp(1j * t)]))[0])),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-11},
        )
        if -res.fun > best_value:
            best_value, best_angle = float(-res.fun), float(res.x)
    return best_value, best_angle


def _second_methods(error: BlockModal) -> tuple[float | None, tuple[float, float] | None]:
    """ISE by Parseval on the unit circle, and AB13DD's peak and its angle (moderate orders;
    None where SLICOT fails: the sweep alone stands)."""
    if error.order == 0:
        return None, None
    nodes, weights = gauss_panels(unit_circle_grid(error.eigenvalues, 400))
    with np.errstate(all="ignore"):
        values = np.abs(error(np.exp(1j * nodes)) - error.D) ** 2
    ise = float(np.sum(weights * values) / np.pi) if np.all(np.isfinite(values)) else None
    if error.order > SECOND_METHOD_ORDER:
        return ise, None
    try:
        return ise, ab13dd_peak("D", *error.state_space())
    except NumericalError:
        return ise, None


def sequence_l1(system: BlockModal, samples: int) -> float:
    """sum_{k=1}^{samples} |h_k| of one system (its size for a relative tolerance)."""
    return float(np.sum(np.abs(impulse_sequence(system, samples + 1)[1:])))
