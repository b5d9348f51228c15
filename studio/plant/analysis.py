"""Analysis of the high-order model: poles, zeros, modes, Hankel singular values, minimality."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from studio.model.check import Check
from studio.plant.gramians import gramians, hankel_singular_values, hsv_check, hsv_second_method
from studio.plant.realisation import (
    StateSpace,
    block_realisation,
    companion_realisation,
    modal_realisation,
    stable_split,
)
from studio.plant.transfer import TransferFunction

NEAR_CANCELLATION = 1e-6  # relative pole-zero distance that counts as a cancellation
ACCURACY_MARGIN = 10.0  # a value within this factor of its error bound has no digit to trust
NEGLIGIBLE_HSV = 1e-12  # sigma_min / sigma_max under which a state is numerically absent


@dataclass(frozen=True)
class Mode:
    pole: complex
    natural_frequency: float  # rad/s, |p|
    damping: float  # -Re(p)/|p|


@dataclass(frozen=True)
class Minimality:
    """An honest minimality verdict, with the numbers it rests on."""

    minimal: bool
    verdict: str
    pole_zero_distance: np.ndarray  # per pole, min |p - z| / max(|p|, 1)
    hsv_ratio: float | None  # sigma_min / sigma_max; None for an unstable plant
    gramian_condition: float | None
    naive_ctrb_rank: int  # numerical rank of ctrb(A, B) in the companion realisation
    naive_ctrb_condition: float


@dataclass(frozen=True)
class HomAnalysis:
    poles: np.ndarray
    zeros: np.ndarray
    dc_gain: float
    stable: bool
    modes: tuple[Mode, ...]
    hankel_singular_values: np.ndarray | None
    realisation: StateSpace
    minimality: Minimality
    unstable_order: int = 0  # unstable or marginal poles (integrators), kept exactly by every ROM
    realisation_condition: float = 1.0  # bound on the condition number of the block-diagonalising transform
    checks: tuple[Check, ...] = ()


def analyse_hom(tf: TransferFunction) -> HomAnalysis:
    """Analyse a continuous plant in a well-conditioned (modal) realisation.

    Examples
    --------
    >>> g = TransferFunction.from_coefficients([1.0, 2.0], [1.0, 4.0, 3.0])
    >>> a = analyse_hom(g)
    >>> a.stable, a.minimality.minimal
    (True, True)
    """
    poles = _sorted(tf.poles())
    zeros = _sorted(tf.zeros())
    stable = bool(np.all(poles.real < 0))
    realisation = modal_realisation(tf)
    split = stable_split(tf)
    bm = block_realisation(tf)
    modes = tuple(
        Mode(
            pole=complex(p),
            natural_frequency=float(abs(p)),
            damping=float(-p.real / abs(p)) if p != 0 else float("nan"),
        )
        for p in poles
    )
    hsv, checks = None, []
    if split.stable.order:
        # of the stable part (all of it for a stable plant), as MATLAB's hsvd reports the stable ones
        A, B, C, D = split.stable.state_space()
        stable_part = StateSpace(A, B, C, D, realisation.form)
        if stable and all(
            np.array_equal(x, y) for x, y in zip((A, B, C), (realisation.A, realisation.B, realisation.C))
        ):
            stable_part = realisation  # the same matrices: its Gramians are solved once, for the HSV and the verdict
        hsv = hankel_singular_values(stable_part)
        if stable:
            checks.append(hsv_check(hsv, hsv_second_method(stable_part)))
    return HomAnalysis(
        poles=poles,
        zeros=zeros,
        dc_gain=tf.dc_gain,
        stable=stable,
        modes=modes,
        hankel_singular_values=hsv,
        realisation=realisation,
        minimality=_minimality(tf, poles, zeros, realisation, hsv, stable, _hsv_error(checks)),
        unstable_order=split.unstable_order,
        realisation_condition=bm.condition,
        checks=tuple(checks),
    )


def _hsv_error(checks: list) -> float:
    """The HSV's relative accuracy (of sigma_1): the two methods' disagreement, at least n eps."""
    gaps = [c.value for c in checks if c.name == "hsv_two_methods" and c.value is not None]
    return max([float(np.finfo(float).eps), *gaps])


def _minimality(tf, poles, zeros, realisation, hsv, stable: bool, hsv_error: float = 0.0) -> Minimality:
    if zeros.size:
        distance = np.min(np.abs(poles[:, None] - zeros[None, :]), axis=1) / np.maximum(np.abs(poles), 1.0)
    else:
        distance = np.full(poles.size, np.inf)
    # the realisation a naive tool would test: the companion form of the coefficients, or the
    # state space exactly as the user gave it
    naive = companion_realisation(tf) if tf.ss is None else StateSpace(*tf.ss, "as given")  # type: ignore[call-arg]
    naive_name = "companion realisation" if tf.ss is None else "given state space"
    ctrb = krylov_matrix(naive.A, naive.B, tf.order)
    ctrb_sv = np.linalg.svd(ctrb, compute_uv=False) if tf.order else np.ones(1)
    naive_rank = int(np.sum(ctrb_sv > ctrb_sv[0] * max(ctrb.shape) * np.finfo(float).eps)) if tf.order else 0
    naive_cond = float(ctrb_sv[0] / ctrb_sv[-1]) if ctrb_sv[-1] > 0 else float("inf")

    hsv_ratio = float(hsv[-1] / hsv[0]) if hsv is not None and hsv[0] > 0 else None
    gram_cond = None
    if hsv is not None and stable:  # the Gramians of the whole realisation exist
        P, Q = gramians(realisation)
        gram_cond = float(max(np.linalg.cond(P), np.linalg.cond(Q)))

    closest = int(np.argmin(distance)) if distance.size else None
    cancels = bool(distance.size and distance[closest] < NEAR_CANCELLATION)
    # negligible only beyond the HSV's own error: a small sigma_min known to 1e-8 of sigma_1
    # is not evidence of a missing state (rounding would decide the verdict)
    negligible = hsv_ratio is not None and hsv_ratio + hsv_error < NEGLIGIBLE_HSV
    minimal = not cancels and not negligible
    parts = []
    if distance.size and np.isfinite(distance[closest]):
        parts.append(
            f"closest pole-zero pair at relative distance {distance[closest]:.3g} "
            f"(pole {_c(poles[closest])}), {'a cancellation' if cancels else 'no cancellation'}"
        )
    else:
        parts.append("no finite zeros, so no pole-zero cancellation")
    if hsv_ratio is not None and hsv_ratio <= ACCURACY_MARGIN * hsv_error:
        # a ratio near or below the HSV's own accuracy is set by rounding: said so, no span printed
        parts.append(
            f"the smallest Hankel singular values are below their accuracy here (sigma_min/sigma_max {hsv_ratio:.2g}; "
            f"the two methods differ by {hsv_error:.2g} of sigma_1)"
        )
    elif hsv_ratio is not None:
        span = f"span {1 / hsv_ratio:.3g}" if hsv_ratio > 0 else "include an exact zero"
        parts.append(f"Hankel singular values {span} (sigma_min/sigma_max = {hsv_ratio:.3g})")
    else:
        parts.append("Hankel singular values undefined (no stable part)")
    parts.append(
        f"the {naive_name}'s controllability matrix has condition number {naive_cond:.3g}, "
        f"hence a numerical rank of {naive_rank} of {tf.order}: an artefact of that realisation"
        if naive_rank < tf.order
        else f"the {naive_name}'s controllability matrix has full numerical rank {naive_rank}"
    )
    head = "minimal" if minimal else "not minimal (to working precision)"
    return Minimality(
        minimal=minimal,
        verdict=f"{head}: " + "; ".join(parts) + ".",
        pole_zero_distance=distance,
        hsv_ratio=hsv_ratio,
        gramian_condition=gram_cond,
        naive_ctrb_rank=naive_rank,
        naive_ctrb_condition=naive_cond,
    )


def krylov_matrix(A, B, n) -> np.ndarray:
    """MATLAB's ctrb(A, B) = [B, AB, ..., A^(n-1) B]; where that overflows (high orders), each
    column scaled to unit norm instead (the rank is unchanged)."""
    if n == 0:
        return np.zeros((0, 0))
    with np.errstate(over="ignore", invalid="ignore"):
        cols, v = [], np.asarray(B, float)[:, 0]
        for _ in range(n):  # A^k B by one product per column: O(n^3), not n matrix powers
            cols.append(v)
            v = A @ v
        raw = np.column_stack(cols)
    if np.all(np.isfinite(raw)):
        return raw
    cols, v = [], B[:, 0] / max(np.linalg.norm(B), 1e-300)
    for _ in range(n):
        cols.append(v)
        v = A @ v
        v = v / max(np.linalg.norm(v), 1e-300)
    return np.column_stack(cols)


def _sorted(values: np.ndarray) -> np.ndarray:
    """Slowest (smallest |p|) first; within a conjugate pair, positive imaginary part first."""
    values = np.asarray(values, dtype=complex)
    return values[np.lexsort((-values.imag, np.abs(values)))] if values.size else values


def _c(z: complex) -> str:
    return f"{z.real:.4g}{z.imag:+.4g}j" if z.imag else f"{z.real:.4g}"
