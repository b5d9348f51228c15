"""Analysis of a discrete-time plant on the unit circle: stability, poles and zeros, DC gain G(1),
discrete Gramians and Hankel singular values (square-root method, checked by a second method),
minimality, and the record results.json ``hom`` holds."""

from __future__ import annotations

import math

import numpy as np

from studio.model.check import Check
from studio.model.hom import Hom
from studio.plant.analysis import NEAR_CANCELLATION, NEGLIGIBLE_HSV, HomAnalysis, krylov_matrix
from studio.plant.analysis import Minimality as MinimalityAnalysis
from studio.plant.analysis import Mode as ModeAnalysis
from studio.plant.discrete import DiscretePlant
from studio.plant.gramians import gramian_factors, hankel_singular_values, hsv_check, hsv_second_method
from studio.plant.realisation import StateSpace, transmission_zeros
from studio.plant.record import analysis_record


def analyse_discrete(plant: DiscretePlant) -> HomAnalysis:
    """Analyse a discrete plant; its Hankel singular values are those of the part inside the unit
    circle, as MATLAB's ``hsvd`` reports them (the delay's states not counted).

    Examples
    --------
    >>> from studio.plant.discrete import discrete_from_polynomials
    >>> a = analyse_discrete(discrete_from_polynomials([0.0, 1.0], [1.0, -0.5], 0, 0.1))
    >>> a.stable, round(a.dc_gain, 12), round(float(a.hankel_singular_values[0]), 12)  # 1/(1 - 0.25)
    (True, 2.0, 1.333333333333)
    """
    A, B, C, D = plant.given
    poles = _sorted(plant.poles)
    zeros = _sorted(_at_origin(transmission_zeros(A, B, C, D))) if plant.order else np.empty(0, complex)
    split = plant.split
    stable = split.unstable_order == 0
    dc_gain = _dc_gain(plant) if stable else float("inf")
    hsv, checks = None, []
    form = "block-diagonal (real Schur, Sylvester decoupling)"
    realisation = StateSpace(*_matrices(plant.rational), form)
    if split.stable.order:
        part = StateSpace(*_matrices(split.stable), form)
        hsv = hankel_singular_values(part, "D")
        second = hsv_second_method(part, "D")
        checks.append(hsv_check(hsv, second, part.__dict__.get("_second_method_bound", 0.0)))
    return HomAnalysis(
        poles=poles,
        zeros=zeros,
        dc_gain=dc_gain,
        stable=stable,
        modes=tuple(_mode(p, plant.sampling_time) for p in poles),
        hankel_singular_values=hsv,
        realisation=realisation,
        minimality=_minimality(plant, poles, zeros, realisation if stable else None, hsv, checks),
        unstable_order=split.unstable_order,
        realisation_condition=plant.rational.condition,
        checks=tuple(checks),
    )


def discrete_hom_record(plant: DiscretePlant, hom: HomAnalysis, form: str) -> Hom:
    """The results.json ``hom`` record of a discrete plant: num/den in descending powers of z (the
    same lists as ascending powers of q^-1), poles and zeros in the z-plane, ``sampling_time``."""
    delay = plant.delay * plant.sampling_time
    gain = _gain(plant, hom.zeros)
    discrete = {"sampling_time": plant.sampling_time, "delay_samples": plant.delay}
    return analysis_record(hom, plant.coefficients, plant.order, delay, gain, form, **discrete)


def _dc_gain(plant: DiscretePlant) -> float:
    """G(1): the sums of the coefficients where the plant was given by them, else D + C (I - A)^-1 B on
    the matrices as given (a backward-stable solve; partial fractions of clustered poles lose digits)."""
    if plant.polynomials is not None:  # the coefficients' sums, each rounded once
        num, den = plant.polynomials
        return math.fsum(num) / math.fsum(den)
    A, B, C, D = plant.given
    if A.shape[0] == 0:
        return float(D)
    return float(D + (C @ np.linalg.solve(np.eye(A.shape[0]) - A, B))[0, 0])


def _matrices(system) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    A, B, C, D = system.state_space()
    return A, B, C, float(D)


def _gain(plant: DiscretePlant, zeros: np.ndarray) -> float:
    """k in G(z) = k prod(z - z_i)/prod(z - p_i) (delay poles at z = 0 included), from one value."""
    poles = np.concatenate([plant.poles, np.zeros(plant.delay)])
    z0 = 2.0 * np.exp(0.7j)  # outside the unit circle
    value = complex(plant(np.array([z0]))[0])
    if value == 0:
        return 0.0
    log_k = np.log(value) + np.sum(np.log(z0 - poles)) - np.sum(np.log(z0 - zeros))
    with np.errstate(over="ignore"):
        return float(np.exp(log_k).real)


def _mode(z: complex, ts: float) -> ModeAnalysis:
    """A z-plane pole with the natural frequency and damping of s = ln(z)/Ts (NaN at z = 0)."""
    if z == 0:
        return ModeAnalysis(pole=complex(z), natural_frequency=float("nan"), damping=float("nan"))
    s = np.log(complex(z)) / ts
    return ModeAnalysis(pole=complex(z), natural_frequency=float(abs(s)), damping=float(-s.real / abs(s)) if s else 1.0)


def _minimality(plant, poles, zeros, realisation, hsv, checks: list[Check]) -> MinimalityAnalysis:
    if zeros.size and poles.size:
        distance = np.min(np.abs(poles[:, None] - zeros[None, :]), axis=1) / np.maximum(np.abs(poles), 1.0)
    else:
        distance = np.full(poles.size, np.inf)
    A, B, _, _ = plant.given
    n = plant.order
    ctrb = krylov_matrix(A, B, n)
    sv = np.linalg.svd(ctrb, compute_uv=False) if n else np.ones(1)
    rank = int(np.sum(sv > sv[0] * max(ctrb.shape) * np.finfo(float).eps)) if n else 0
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
    hsv_ratio = float(hsv[-1] / hsv[0]) if hsv is not None and hsv[0] > 0 else None
    gram_cond = None
    if realisation is not None and n:
        P, Q = _discrete_gramians(realisation)
        gram_cond = float(max(np.linalg.cond(P), np.linalg.cond(Q)))
    error = max([float(np.finfo(float).eps), *[c.value for c in checks if c.value is not None]])
    cancels = bool(distance.size and np.min(distance) < NEAR_CANCELLATION)
    negligible = hsv_ratio is not None and hsv_ratio + error < NEGLIGIBLE_HSV
    minimal = not cancels and not negligible
    parts = [
        f"closest pole-zero pair at relative distance {np.min(distance):.3g}"
        if distance.size and np.isfinite(np.min(distance))
        else "no finite zeros, so no pole-zero cancellation",
        f"Hankel singular values span {1 / hsv_ratio:.3g}"
        if hsv_ratio
        else "Hankel singular values of the stable part",
        f"the given realisation's controllability matrix has numerical rank {rank} of {n}",
    ]
    head = "minimal" if minimal else "not minimal (to working precision)"
    return MinimalityAnalysis(
        minimal=minimal,
        verdict=f"{head}: " + "; ".join(parts) + ".",
        pole_zero_distance=distance,
        hsv_ratio=hsv_ratio,
        gramian_condition=gram_cond,
        naive_ctrb_rank=rank,
        naive_ctrb_condition=cond,
    )


def _discrete_gramians(ss: StateSpace) -> tuple[np.ndarray, np.ndarray]:
    up, uq = gramian_factors(ss, "D")
    return up @ up.T, uq.T @ uq


ORIGIN = 1e-10  # a zero within this of z = 0 (relative to the largest) is there: B's degree in q^-1 below A's


def _at_origin(zeros: np.ndarray) -> np.ndarray:
    """The zeros with those at rounding distance from z = 0 put there (AB08ND returns them as +-1e-17).

    >>> _at_origin(np.array([-8.7, 2e-17, -4e-17j])).tolist()
    [(-8.7+0j), 0j, 0j]
    """
    zeros = np.asarray(zeros, complex).copy()
    if zeros.size:
        zeros[np.abs(zeros) <= ORIGIN * max(1.0, float(np.max(np.abs(zeros))))] = 0.0
    return zeros


def _sorted(values: np.ndarray) -> np.ndarray:
    """Slowest (largest |z|) first; within a conjugate pair, positive imaginary part first."""
    values = np.asarray(values, dtype=complex)
    return values[np.lexsort((-values.imag, -np.abs(values)))] if values.size else values
