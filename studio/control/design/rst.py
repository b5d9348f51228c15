"""RST controllers: S(q^-1) u = T(q^-1) y* - R(q^-1) y, with y* = (Bm/Am) r or y* = r."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from studio.control import polynomials as poly
from studio.control.design.bezout import BezoutSolution, solve_bezout
from studio.control.design.poles import closed_loop_polynomial
from studio.problem.schema import GivenDesign, PolePlacementDesign, Tracking


@dataclass(frozen=True)
class RST:
    R: np.ndarray
    S: np.ndarray
    T: np.ndarray
    P: np.ndarray  # the closed-loop polynomial the design aims at (on its design model)
    Am: np.ndarray  # reference model denominator ([1] for none)
    Bm: np.ndarray
    H_S: np.ndarray
    H_R: np.ndarray
    design_model: str
    bezout_residual: float | None = None
    condition_number: float | None = None


def fixed_parts(spec: PolePlacementDesign, sampling_time: float) -> tuple[np.ndarray, np.ndarray]:
    """H_S (integrator and any extra factor) and H_R (Nyquist opening, notches, extra factor)."""
    H_S = poly.mul([1.0, -1.0] if spec.integrator else [1.0], spec.fixed_S)
    factors = [spec.fixed_R]
    if spec.open_at_nyquist:
        factors.append([1.0, 1.0])
    for w in spec.notch_frequencies:
        factors.append([1.0, -2 * np.cos(w * sampling_time), 1.0])  # zeros at e^{±j w Ts}
    return H_S, poly.mul(*factors)


def reference_model(tracking: Tracking, sampling_time: float) -> tuple[np.ndarray, np.ndarray]:
    """Am and Bm = Am(1)·N/N(1), N the notch polynomial (1 without notches); Am = 1 with no model."""
    if tracking.reference_model is None:
        Am = np.ones(1)
    else:
        Am, _ = closed_loop_polynomial(tracking.reference_model, [1.0], sampling_time)
    notch = poly.mul(*[[1.0, -2 * np.cos(w * sampling_time), 1.0] for w in tracking.notch_frequencies])
    return Am, notch * poly.at_one(Am) / poly.at_one(notch)


def place(A, B, P, H_S=(1.0,), H_R=(1.0,), delay: int = 0, where: str = "place") -> tuple[BezoutSolution, np.ndarray]:
    """RST pole placement on arrays: R and S from the Bezout equation A S + q^-d B R = P, T = P/B(1).

    Parameters
    ----------
    A, B : array_like
        The plant, ascending powers of q^-1 (A monic).
    P : array_like
        The desired closed-loop polynomial.
    H_S, H_R : array_like
        Fixed factors of S (an integrator: ``[1, -1]``) and of R.
    delay : int
        Extra delay d in samples.
    where : str
        What an error message names.

    Returns
    -------
    (BezoutSolution, T)

    Examples
    --------
    >>> sol, T = place([1.0, -0.9], [0.0, 0.1], [1.0, -0.8, 0.0], H_S=[1.0, -1.0])
    >>> [round(float(x), 6) for x in sol.S], [round(float(x), 6) for x in T]
    ([1.0, -1.0], [10.0, -8.0, 0.0])
    """
    sol = solve_bezout(A, B, delay, H_S, H_R, P, where=where)
    return sol, np.asarray(P, float) / poly.at_one(B)


def pole_placement(spec: PolePlacementDesign, A, B, delay: int, sampling_time: float, where: str) -> RST:
    """Design R, S (Bezout) and T = P/B(1) on the model (A, B) as ``spec`` says."""
    H_S, H_R = fixed_parts(spec, sampling_time)
    P, _ = closed_loop_polynomial(spec.closed_loop, A, sampling_time)
    sol, T = place(A, B, P, H_S, H_R, delay, where)
    Am, Bm = reference_model(spec.tracking, sampling_time)
    return RST(
        R=sol.R,
        S=sol.S,
        T=T,
        P=P,
        Am=Am,
        Bm=Bm,
        H_S=H_S,
        H_R=H_R,
        design_model=spec.model,
        bezout_residual=sol.residual,
        condition_number=sol.condition_number,
    )


def given(spec: GivenDesign, A, B, delay: int, sampling_time: float, model: str = "rom") -> RST:
    """A controller taken as given; its P is what it actually achieves on (A, B)."""
    R, S = np.asarray(spec.R, float), np.asarray(spec.S, float)
    P = poly.add(poly.mul(A, S), poly.shift(poly.mul(B, R), delay))
    T = np.asarray(spec.T, float) if spec.T is not None else P / poly.at_one(B)
    Am, Bm = reference_model(spec.tracking, sampling_time)
    return RST(R=R, S=S, T=T, P=P, Am=Am, Bm=Bm, H_S=np.ones(1), H_R=np.ones(1), design_model=model)
