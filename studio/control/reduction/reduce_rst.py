"""RST controller order reduction by closed-loop matching: the GA, then IPOPT.

The reduced controller is R = H_R R', S = H_S S' with the full design's fixed parts H_R, H_S
kept exactly, deg R = deg S = ``order`` and S'(0) = 1. Its free coefficients are searched to
bring the reduced closed loop close to the full one on one model (the criterion model):

* input matching (Landau's CLIM): Sup = -R/(S + q^-d G R), the input sensitivity;
* output matching (CLOM): Syp = S/(S + q^-d G R), the output sensitivity;

measured on the full loop's frequency grid (from a hundredth of its slowest mode to Nyquist) as
an H2 norm over log omega (the trapezoid rule in log omega, normalised so that a constant
difference e has norm |e|: each decade of a Bode plot counts alike) or as the largest
|difference| (H-infinity), relative to the same norm of the full loop's function. ``keep`` holds on every model: the closed loop stable and its
modulus and delay margins at least the targets, decided by studio's own exact loop analysis
(roots or closed-loop eigenvalues, margins by root finding), never by the grid alone; the unit
output-disturbance step settled (to its final value) within a bound on each model; and, where S
holds an integrator, the integral gain R(1)/(S/(1 - q^-1))(1) within a tolerance of the full
design's (so that the integral action is kept, not just the integrator).

The GA (:func:`studio.reduction.ga.run_ga`) scores a population at once: the criterion and the
modulus margins on the grid, closed-loop stability from the exact poles (an unstable loop's
penalty grows with its largest pole) and the delay margin from the grid's gain crossovers; IPOPT
then minimises the criterion with |1 + L| >= the modulus target on the grid of every model as
constraints (a closed-loop pole cannot cross the unit circle while |1 + L| stays away from 0,
so stability is kept along the way; the end point is checked exactly all the same).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.closed_loop import closed_loop_radii, polynomial_radii
from studio.control.analysis.loop_system import plant_matrices, rst_loop
from studio.control.analysis.margins import LoopAnalysis, analyse_loop, analyse_sampled_loop
from studio.control.analysis.settling import settle
from studio.model.rules import meets
from studio.plant.sampled import SampledStateSpace
from studio.problem.schema import GASettings

PENALTY = 1e3  # an infeasible individual scores PENALTY (1 + its violation): below every feasible one
GRID_SAFETY = 1.001  # the GA and IPOPT aim this much above the targets: the grid is not the exact check
ANALYSIS_POINTS = 2000


@dataclass(frozen=True)
class LoopModel:
    """A model the reduced loop is checked on: (A, B) ascending q^-1, or the HOM's sampled state space."""

    name: str
    polynomials: tuple[np.ndarray, np.ndarray] | None = None
    sampled: SampledStateSpace | None = None

    def response(self, w: np.ndarray, sampling_time: float, delay: int) -> np.ndarray:
        """q^-d G(e^{j w Ts}) on ``w``."""
        shift = np.exp(-1j * w * sampling_time * delay)
        if self.polynomials is not None:
            A, B = self.polynomials
            return shift * poly.frequency_response(B, w, sampling_time) / poly.frequency_response(A, w, sampling_time)
        assert self.sampled is not None
        return shift * self.sampled.frequency_response(w)

    def radii(self, R: np.ndarray, S: np.ndarray, delay: int) -> np.ndarray:
        """The largest |closed-loop pole| for each row of R and S (equal lengths)."""
        if self.polynomials is not None:
            A, B = self.polynomials
            m = R.shape[1]
            B_d = poly.shift(B, delay)
            n = max(A.size, B_d.size) + m - 1
            P = S @ convolution_matrix(A, m, n) + R @ convolution_matrix(B_d, m, n)
            return polynomial_radii(P)
        assert self.sampled is not None
        return closed_loop_radii(R, S, self.sampled, delay)

    def _plant(self, delay: int) -> tuple:
        return plant_matrices(self.polynomials if self.polynomials is not None else self.sampled, delay)

    def rejection_time(self, R, S, delay: int, sampling_time: float) -> float | None:
        """The unit output-disturbance step's settling to its final value (s), as every
        time-domain figure is measured (:func:`studio.control.analysis.settling.settle`); None unsettled."""
        return settle(rst_loop(R, S, [0.0], [1.0], [1.0], self._plant(delay)).rejection(), 1.0, sampling_time).time

    def tracking_time(self, R, S, T, reference_model, delay: int, sampling_time: float) -> float | None:
        """The unit reference step's settling to its final value (s), through Bm/Am and T."""
        Am, Bm = reference_model
        return settle(rst_loop(R, S, T, Am, Bm, self._plant(delay)).tracking(), 1.0, sampling_time).time

    def analyse(self, R, S, delay: int, sampling_time: float, modulus: float, delay_margin: float) -> LoopAnalysis:
        """studio's exact loop analysis (as results.json's margins)."""
        if self.polynomials is not None:
            A, B = self.polynomials
            return analyse_loop(
                R, S, A, B, delay, sampling_time, modulus, delay_margin, ANALYSIS_POINTS, second_methods=False
            )
        assert self.sampled is not None
        return analyse_sampled_loop(
            R, S, self.sampled, delay, modulus, delay_margin, ANALYSIS_POINTS, second_methods=False
        )


@dataclass(frozen=True)
class Structure:
    """The reduced controller's shape: deg R = deg S = ``order``, H_R and H_S kept, S'(0) = 1."""

    order: int
    H_R: np.ndarray
    H_S: np.ndarray

    @property
    def r_free(self) -> int:
        return self.order - (self.H_R.size - 1) + 1

    @property
    def s_free(self) -> int:
        return self.order - (self.H_S.size - 1)

    @property
    def size(self) -> int:
        return self.r_free + self.s_free

    @property
    def feasible(self) -> bool:
        return self.r_free >= 1 and self.s_free >= 0

    def controller(self, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(R, S) of the free coefficients ``c`` (R' then S' without its leading 1)."""
        c = np.asarray(c, float)
        return poly.mul(self.H_R, c[: self.r_free]), poly.mul(self.H_S, np.concatenate([[1.0], c[self.r_free :]]))

    def controllers(self, C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """R and S (rows, each of length order + 1) of the rows of free coefficients ``C``."""
        ones = np.ones((C.shape[0], 1))
        R = np.atleast_2d(C[:, : self.r_free]) @ convolution_matrix(self.H_R, self.r_free)
        S = np.hstack([ones, C[:, self.r_free :]]) @ convolution_matrix(self.H_S, self.s_free + 1)
        return R, S

    def coefficients(self, R_free, S_free) -> np.ndarray:
        """The free coefficients of R', S' (S' normalised to S'(0) = 1), cut or padded to this shape."""
        R_free, S_free = np.asarray(R_free, float), np.asarray(S_free, float)
        S_free, R_free = S_free / S_free[0], R_free / S_free[0]
        r = np.pad(R_free[: self.r_free], (0, max(0, self.r_free - R_free.size)))
        s = np.pad(S_free[1 : self.s_free + 1], (0, max(0, self.s_free - S_free.size + 1)))
        return np.concatenate([r, s])

    def matrices(self, w: np.ndarray, ts: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """R(w) = c_R @ M_R.T and S(w) = S0 + c_S @ M_S.T on the grid (complex)."""
        q = np.exp(-1j * w * ts)
        hr, hs = poly.frequency_response(self.H_R, w, ts), poly.frequency_response(self.H_S, w, ts)
        M_R = hr[:, None] * q[:, None] ** np.arange(self.r_free)
        M_S = hs[:, None] * q[:, None] ** np.arange(1, self.s_free + 1)
        return M_R, M_S, hs


@dataclass(frozen=True)
class Task:
    """What one reduction needs: the full controller, the criterion, the models and targets."""

    R: np.ndarray  # the full controller
    S: np.ndarray
    H_R: np.ndarray
    H_S: np.ndarray
    criterion: str  # input_matching | output_matching
    norm: str  # h2 | hinf
    target: LoopModel  # the criterion's model
    models: tuple[LoopModel, ...]  # keep holds on each
    modulus: float
    delay_margin: float  # s
    delay: int
    sampling_time: float
    w: np.ndarray
    ga: GASettings
    refine: bool = True
    budget: float | None = None  # order auto: the criterion (relative) an order must also be within
    rejection_limits: tuple[float | None, ...] = ()  # s, per model of ``models`` (None: not bounded)
    tracking_limits: tuple[float | None, ...] = ()  # s, the same for the reference step
    reference_model: tuple[np.ndarray, np.ndarray] = (np.ones(1), np.ones(1))  # (Am, Bm), the full design's

    def tracking_T(self, R, S) -> np.ndarray:
        """T = P/B(1) on the criterion model, P = A S + q^-d B R (as the reduced design's own T)."""
        assert self.target.polynomials is not None
        A, B = self.target.polynomials
        return poly.add(poly.mul(A, S), poly.shift(poly.mul(B, R), self.delay)) / poly.at_one(B)

    integral_gain: float | None = None  # the full design's R(1) / (S/(1 - q^-1))(1), where S holds an integrator
    integral_tolerance: float = 0.1  # relative, of integral_gain

    def integral_gains(self, R: np.ndarray, S: np.ndarray) -> np.ndarray:
        """R(1) / (S/(1 - q^-1))(1) of rows R, S (S(1) = 0): (S/(1 - x))(1) = -dS/dx at x = 1."""
        R, S = np.atleast_2d(R), np.atleast_2d(S)
        return R.sum(axis=1) / -(S @ np.arange(S.shape[1]))

    def integral_violation(self, R, S) -> np.ndarray:
        """How far (in tolerances) each row's integral gain is outside the band about the full design's."""
        if self.integral_gain is None:
            return np.zeros(np.atleast_2d(R).shape[0])
        with np.errstate(all="ignore"):
            off = np.abs(self.integral_gains(R, S) / self.integral_gain - 1)
        return np.maximum(0.0, np.nan_to_num(off, nan=np.inf) - self.integral_tolerance) / self.integral_tolerance

    @property
    def weights(self) -> np.ndarray:
        """Trapezoid weights in log omega, normalised to sum to 1 (the H2 norm of a constant is |it|)."""
        w = np.log(self.w)
        t = np.zeros(w.size)
        t[1:] += np.diff(w) / 2
        t[:-1] += np.diff(w) / 2
        return t / t.sum()

    @cached_property
    def target_response(self) -> np.ndarray:
        """q^-d G of the criterion model on the grid."""
        return self.target.response(self.w, self.sampling_time, self.delay)

    @cached_property
    def full(self) -> np.ndarray:
        """The full loop's Sup or Syp on the criterion model, on the grid."""
        return self.function_of(*self._values(self.R, self.S))

    def function_of(self, Rw: np.ndarray, Sw: np.ndarray) -> np.ndarray:
        """Sup = -R/(S + q^-d G R) or Syp = S/(S + q^-d G R) of R(w), S(w) (rows or one)."""
        den = Sw + self.target_response * Rw
        return -Rw / den if self.criterion == "input_matching" else Sw / den

    def _values(self, R, S) -> tuple[np.ndarray, np.ndarray]:
        ts = self.sampling_time
        return poly.frequency_response(R, self.w, ts), poly.frequency_response(S, self.w, ts)

    def distance(self, F: np.ndarray) -> np.ndarray:
        """The criterion of functions F (rows) against the full loop's, relative to its own norm."""
        return self._norm(F - self.full) / self._norm(self.full[None, :])

    def _norm(self, X: np.ndarray) -> np.ndarray:
        X = np.atleast_2d(X)
        if self.norm == "hinf":
            return np.max(np.abs(X), axis=1)
        return np.sqrt(np.sum(self.weights * np.abs(X) ** 2, axis=1))

    def criterion_value(self, R, S) -> float:
        """The criterion of one controller (relative)."""
        return float(self.distance(self.function_of(*self._values(R, S))[None, :])[0])


@dataclass(frozen=True)
class Verdict:
    """One controller on every model by the exact analysis: whether ``keep`` holds, the margins,
    the disturbance rejection times (s) and the integral gain."""

    meets: bool
    analyses: dict[str, LoopAnalysis]
    rejection_times: dict[str, float | None] = field(default_factory=dict)
    integral_gain: float | None = None
    tracking_times: dict[str, float | None] = field(default_factory=dict)

    def entry(self) -> dict:
        return {
            name: {
                "stable": bool(a.stable),
                "modulus_margin": a.modulus_margin,
                "delay_margin": a.delay_margin,
                "rejection_time": self.rejection_times.get(name),
                "tracking_time": self.tracking_times.get(name),
            }
            for name, a in self.analyses.items()
        }


def verify(task: Task, R, S) -> Verdict:
    """``keep`` on every model, by studio's exact loop analysis and the true steady state."""
    analyses = {
        m.name: m.analyse(R, S, task.delay, task.sampling_time, task.modulus, task.delay_margin) for m in task.models
    }
    ok = all(
        a.stable and meets(a.modulus_margin, task.modulus) and meets(a.delay_margin, task.delay_margin)
        for a in analyses.values()
    )
    times: dict[str, float | None] = {}
    for model, limit in zip(task.models, task.rejection_limits or (None,) * len(task.models)):
        stable = analyses[model.name].stable
        time = model.rejection_time(R, S, task.delay, task.sampling_time) if stable else None
        times[model.name] = time
        if limit is not None:
            ok = ok and time is not None and time <= limit * (1 + 1e-9)
    tracking: dict[str, float | None] = {}
    if task.tracking_limits:
        T = task.tracking_T(R, S)
        for model, limit in zip(task.models, task.tracking_limits):
            stable = analyses[model.name].stable
            time = (
                model.tracking_time(R, S, T, task.reference_model, task.delay, task.sampling_time) if stable else None
            )
            tracking[model.name] = time
            if limit is not None:
                ok = ok and time is not None and time <= limit * (1 + 1e-9)
    gain = None
    if task.integral_gain is not None:
        gain = float(task.integral_gains(R, S)[0])
        ok = ok and bool(task.integral_violation(R, S)[0] == 0)
    return Verdict(bool(ok), analyses, times, gain, tracking)


class Fitness:
    """The GA's batch score: the criterion where the grid margins and the exact stability hold,
    PENALTY (1 + violation) elsewhere."""

    def __init__(self, task: Task, structure: Structure, scale: np.ndarray):
        self.task, self.structure, self.scale = task, structure, scale
        self.M_R, self.M_S, self.S0 = structure.matrices(task.w, task.sampling_time)
        self.responses = [m.response(task.w, task.sampling_time, task.delay) for m in task.models]

    def __call__(self, genes: np.ndarray) -> np.ndarray:
        task, st = self.task, self.structure
        C = genes * self.scale
        Rw = C[:, : st.r_free] @ self.M_R.T
        Sw = self.S0 + C[:, st.r_free :] @ self.M_S.T
        with np.errstate(all="ignore"):
            score = task.distance(task.function_of(Rw, Sw))
            violation = np.zeros(C.shape[0])
            loops = []
            for G in self.responses:
                L = G * Rw / Sw
                dm = np.min(np.abs(1 + L), axis=1)
                violation += np.maximum(0.0, GRID_SAFETY * task.modulus - np.nan_to_num(dm)) / task.modulus
                loops.append(L)
        R, S = st.controllers(C)
        for model, L in zip(task.models, loops):
            with np.errstate(all="ignore"):
                rho = np.nan_to_num(model.radii(R, S, task.delay), nan=np.inf)
            violation += np.where(rho >= 1, rho, 0.0)  # unstable: how far out, so that the search is led back in
            for i in np.nonzero(rho < 1)[0]:
                tau = grid_delay_margin(L[i], task.w)
                violation[i] += max(0.0, GRID_SAFETY * task.delay_margin - tau) / task.delay_margin
        violation += task.integral_violation(R, S)
        score = np.where(np.isfinite(score), score, np.inf)
        return np.where(violation > 0, PENALTY * (1 + violation), score)


def grid_delay_margin(L: np.ndarray, w: np.ndarray) -> float:
    """min PM/w_c over the grid's gain crossovers (linear in log|L| between grid points); inf
    with none. An estimate for the search: the exact delay margin is :func:`verify`'s."""
    m = np.log(np.maximum(np.abs(L), 1e-300))
    idx = np.nonzero(np.signbit(m[:-1]) != np.signbit(m[1:]))[0]
    if not idx.size:
        return float("inf")
    t = m[idx] / (m[idx] - m[idx + 1])
    wc = w[idx] + t * (w[idx + 1] - w[idx])
    Lc = L[idx] + t * (L[idx + 1] - L[idx])
    pm = np.mod(np.angle(Lc) + np.pi, 2 * np.pi)
    return float(np.min(pm / wc))


def equation_error_start(task: Task, structure: Structure, iterations: int = 10) -> np.ndarray:
    """Free coefficients fitted to the criterion by Sanathanan-Koerner iterations: F_r = N/den
    matched to the full loop's F through the linear equation error N - F den, weighted by
    1/|den| of the previous iterate (a start for the GA; the criterion itself is not linear)."""
    M_R, M_S, S0 = structure.matrices(task.w, task.sampling_time)
    G, F = task.target_response, task.full
    if task.criterion == "input_matching":  # -R - F (S + G R) = 0
        M = np.hstack([-(1 + F * G)[:, None] * M_R, -F[:, None] * M_S])
        rhs = F * S0
    else:  # S - F (S + G R) = 0
        M = np.hstack([-(F * G)[:, None] * M_R, (1 - F)[:, None] * M_S])
        rhs = -(1 - F) * S0
    root_w = np.sqrt(task.weights)
    den = np.ones(task.w.size, complex)
    c = np.zeros(structure.size)
    for _ in range(iterations):
        scale = root_w / np.maximum(np.abs(den), 1e-300)
        A = M * scale[:, None]
        c, *_ = np.linalg.lstsq(np.vstack([A.real, A.imag]), np.concatenate([(rhs * scale).real, (rhs * scale).imag]))
        den = S0 + M_S @ c[structure.r_free :] + G * (M_R @ c[: structure.r_free])
    return c


def convolution_matrix(h: np.ndarray, rows: int, columns: int | None = None) -> np.ndarray:
    """T with x @ T = the convolution of x (length ``rows``) with h, cut or padded to ``columns``."""
    h = np.asarray(h, float)
    columns = rows + h.size - 1 if columns is None else columns
    T = np.zeros((rows, max(columns, rows + h.size - 1)))
    for i in range(rows):
        T[i, i : i + h.size] = h
    return T[:, :columns]
