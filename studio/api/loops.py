"""RST pole placement and loop analysis on a discrete python-control plant."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from studio.errors import ProblemError
from studio.model.loop import Margins
from studio.model.rules import delay_target

LoopInfo = Margins


@dataclass(frozen=True)
class Controller:
    """R, S, T and the closed-loop polynomial P, ascending powers of q^-1.

    Examples
    --------
    >>> import control, studio
    >>> c = studio.place_rst(control.c2d(control.tf([1.0], [1.0, 1.0]), 0.1), [0.8])
    >>> float(c.S[0]), round(float(sum(c.S)), 12)  # S(1) = 0: the integrator
    (1.0, 0.0)
    """

    R: np.ndarray
    S: np.ndarray
    T: np.ndarray
    P: np.ndarray
    condition_number: float | None = None
    reduction: dict | None = None  # from studio.reduce_controller: its search (results.json's keys)


def discrete_polynomials_of(plant_d, where: str = "plant_d") -> tuple[np.ndarray, np.ndarray, float]:
    """(A, B, Ts) of a discrete SISO control.TransferFunction or StateSpace."""
    import control

    from studio.control.polynomials import from_z_coefficients

    if isinstance(plant_d, control.StateSpace):
        state_space_of(plant_d, where)  # checked: SISO, discrete, finite matrices
        tf = control.ss2tf(plant_d)
    else:
        _check_discrete(plant_d, (control.TransferFunction,), where)
        tf = plant_d
    num, den = np.ravel(tf.num[0][0]).astype(float), np.ravel(tf.den[0][0]).astype(float)
    if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))) or den[0] == 0:
        raise ProblemError(f"{where}: coefficients must be finite with a non-zero leading denominator coefficient")
    if num.size > den.size:
        raise ProblemError(f"{where}: improper (numerator degree {num.size - 1} > denominator degree {den.size - 1})")
    A, B = from_z_coefficients(num, den)
    return A, B, float(plant_d.dt)


def _check_discrete(plant_d, kinds: tuple, where: str) -> None:
    """A SISO discrete python-control system of one of ``kinds``, or a ProblemError saying why not."""
    if not isinstance(plant_d, kinds):
        raise ProblemError(
            f"{where}: expected a discrete control.TransferFunction or StateSpace, got {type(plant_d).__name__}"
        )
    if plant_d.ninputs != 1 or plant_d.noutputs != 1:
        raise ProblemError(f"{where}: must be SISO")
    if plant_d.dt in (0, None) or plant_d.dt is True:
        raise ProblemError(f"{where}: must be discrete with a sampling time (got dt = {plant_d.dt})")


def state_space_of(plant_d, where: str = "plant_d"):
    """(Ts, (A, B, C, D)) of a discrete SISO control.StateSpace, checked."""
    import control

    _check_discrete(plant_d, (control.StateSpace,), where)
    mats = [np.asarray(m, float) for m in (plant_d.A, plant_d.B, plant_d.C, plant_d.D)]
    if not all(np.all(np.isfinite(m)) for m in mats):
        raise ProblemError(f"{where}: the matrices must be finite")
    return float(plant_d.dt), (mats[0], mats[1], mats[2], float(mats[3].ravel()[0]))


def _pole_list(poles, auxiliary) -> list[complex]:
    out = []
    for p in poles:
        p = complex(p[0], p[1]) if isinstance(p, (list, tuple)) else complex(p)
        if not np.isfinite(p) or abs(p) >= 1:
            raise ProblemError(f"poles: {p} is not inside the unit circle")
        out += [p] if p.imag == 0 else [p, p.conjugate()]
    for a in auxiliary or []:
        if not np.isfinite(a) or abs(a) >= 1:
            raise ProblemError(f"auxiliary: {a} is not inside the unit circle")
        out.append(complex(a))
    return out


def place_rst(plant_d, poles, integrator: bool = True, auxiliary=None, delay: int = 0) -> Controller:
    """RST pole placement on a discrete plant, by the same function a ``pole_placement`` design calls.

    Parameters
    ----------
    plant_d : control.TransferFunction
        Discrete SISO plant (its ``dt`` is the sampling time).
    poles : list
        Dominant closed-loop poles in z: a number is real, a complex number (or ``[re, im]``)
        adds its conjugate.
    integrator : bool
        H_S = 1 - q^-1 (zero steady-state error).
    auxiliary : list, optional
        Further real poles; by default poles at z = 0 fill P up to the Bezout degree.
    delay : int
        Extra delay in samples (``control.delay``).

    Returns
    -------
    Controller
        R, S, T (= P/B(1)) and P, ascending powers of q^-1.

    Raises
    ------
    ProblemError
        For a non-discrete plant, poles outside the unit circle, or a common root of A and B.

    Examples
    --------
    >>> import control, studio
    >>> gd = control.c2d(control.tf([1.0], [1.0, 1.0]), 0.1)
    >>> c = studio.place_rst(gd, [0.8])
    >>> [round(float(x), 6) for x in c.P]
    [1.0, -0.8, 0.0]
    """
    from studio.control import polynomials as poly
    from studio.control.design.rst import place

    A, B, _ = discrete_polynomials_of(plant_d)
    H_S = np.array([1.0, -1.0]) if integrator else np.ones(1)
    degree = (poly.trim(poly.mul(A, H_S)).size - 1) + (poly.trim(poly.shift(B, delay)).size - 1) - 1
    P = poly.from_roots(_pole_list(poles, auxiliary))
    if P.size - 1 < degree:
        P = np.pad(P, (0, degree - (P.size - 1)))  # auxiliary poles at z = 0
    sol, T = place(A, B, P, H_S, np.ones(1), delay, where="place_rst")
    return Controller(R=sol.R, S=sol.S, T=T, P=np.asarray(P, float), condition_number=sol.condition_number)


def analyse_loop(
    plant_d, ctrl: Controller, delay: int = 0, modulus_margin: float = 0.5, delay_margin: float | None = None
) -> Margins:
    """Closed-loop poles and margins of an RST controller on a discrete plant.

    The definitions and the record are those of results.json (``control.designs.<d>.margins``):
    modulus margin min ``|1 + L|``, delay margin min PM/w_c (s), gain and phase margins (the
    reported ones and every crossing: ``gain_margins`` at ``phase_crossover_frequencies``,
    ``phase_margins`` at ``gain_crossover_frequencies``). For a ``control.StateSpace`` the
    closed-loop poles are the eigenvalues of the closed-loop state matrix and the responses come
    from the state space; for a transfer function they are the roots of P = A S + q^-d B R
    (a polynomial in z cannot hold poles crowded near z = 1: pass the state space there).

    Parameters
    ----------
    plant_d : control.TransferFunction or control.StateSpace
        Discrete SISO plant.
    ctrl : Controller
        From :func:`place_rst`, or any object with R and S (ascending q^-1).
    delay : int
        Extra delay in samples.
    modulus_margin, delay_margin : float, optional
        The targets ``meets_targets`` and the templates are judged against (default 0.5 and
        one sampling period, as a problem file's).

    Returns
    -------
    Margins
        ``.stable``, ``.max_pole_modulus``, ``.modulus_margin``, ``.delay_margin``,
        ``.gain_margin``, ``.phase_margin``, ``.closed_loop_poles``, ...

    Raises
    ------
    ProblemError
        For a non-discrete plant.

    Examples
    --------
    >>> import control, studio
    >>> gd = control.c2d(control.tf([1.0], [1.0, 1.0]), 0.1)
    >>> info = studio.analyse_loop(gd, studio.place_rst(gd, [0.8]))
    >>> info.stable, round(info.max_pole_modulus, 6)
    (True, 0.8)
    """
    import control

    from studio.control.analysis.margins import analyse_loop as analyse
    from studio.control.analysis.margins import analyse_sampled_loop
    from studio.control.results import margins_record
    from studio.plant.sampled import sampled_state_space

    R, S = np.asarray(ctrl.R, float), np.asarray(ctrl.S, float)
    if isinstance(plant_d, control.StateSpace):
        ts, matrices = state_space_of(plant_d)
        tau = delay_target(ts, delay_margin)
        a = analyse_sampled_loop(R, S, sampled_state_space(*matrices, ts), delay, modulus_margin, tau)  # type: ignore[call-arg]
    else:
        A, B, ts = discrete_polynomials_of(plant_d)
        tau = delay_target(ts, delay_margin)
        a = analyse(R, S, A, B, delay, ts, modulus_margin, tau)
    return margins_record(a, modulus_margin, tau)
