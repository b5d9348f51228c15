"""RST controller order reduction on python-control plants or on a problem's design."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from studio.api.loops import Controller, discrete_polynomials_of, state_space_of
from studio.api.problems import as_problem, parse_problem
from studio.errors import ProblemError
from studio.problem.reduced import CONTROLLER_GA
from studio.problem.schema import Problem

INTEGRATOR = 1e-9  # |S(1)| below this times sum |S_k|: S holds the integrator 1 - q^-1


def reduce_controller(
    plant_or_problem,
    controller,
    order: int | str = "auto",
    keep: dict | None = None,
    *,
    criterion: str = "output_matching",
    norm: str = "h2",
    delay: int = 0,
    robust_over=None,
    fixed_R=(1.0,),
    fixed_S=None,
    grid_points: int = 300,
    seed: int = 0,
) -> Controller:
    """A lower-degree RST controller whose closed loop stays close to ``controller``'s.

    The GA then IPOPT (the same search as a problem file's ``type: reduced`` design) over the
    free coefficients of R = H_R R', S = H_S S' (deg R = deg S = ``order``), on the distance
    between the full and reduced loops' Sup (``input_matching``) or Syp (``output_matching``),
    with ``keep`` (stability, modulus and delay margins) checked exactly on every model.

    Parameters
    ----------
    plant_or_problem : control.TransferFunction, control.StateSpace, Problem, str or Path
        A discrete SISO plant (the criterion's model and, with ``robust_over``, one of the
        models ``keep`` holds on); or a problem file, whose design named ``controller`` is
        reduced as a ``reduced`` design of the file would be.
    controller : Controller, any object with ``R`` and ``S``, or a design name (with a problem)
    order : int or "auto"
        The degree of R and S; "auto": the least that meets ``keep``.
    keep : dict, optional
        ``modulus_margin`` (default 0.5) and ``delay_margin`` (s, default one sampling period).
    criterion, norm : str
        ``input_matching`` or ``output_matching``; ``h2`` or ``hinf``.
    delay : int
        Extra delay in samples (with a plant).
    robust_over : list of discrete plants, optional
        More plants ``keep`` must hold on (with a plant; the plant itself always counts).
    fixed_R, fixed_S : sequence, optional
        Fixed parts kept exactly; ``fixed_S`` defaults to the integrator 1 - q^-1 where S(1) = 0.
    grid_points : int
        Points of the frequency grid of the criterion.
    seed : int
        The GA's seed.

    Returns
    -------
    Controller
        R, S, T (= P/B(1) on the plant: the tracking of the full design kept), P, and
        ``reduction`` (the fields of results.json's ``control.designs.<name>.reduction``).

    Examples
    --------
    A degree-3 controller that is a degree-1 one times a common factor comes back to degree 1:

    >>> import control, numpy as np, studio
    >>> gd = control.c2d(control.tf([1.0], [1.0, 1.0]), 0.1)
    >>> pi = studio.place_rst(gd, [0.8])
    >>> extra = np.convolve([1.0, -0.3], [1.0, -0.2])
    >>> full = studio.Controller(np.convolve(pi.R, extra), np.convolve(pi.S, extra), pi.T, pi.P)
    >>> small = studio.reduce_controller(gd, full, order=1, keep={"modulus_margin": 0.45, "delay_margin": 0.05})
    >>> small.R.size - 1, small.S.size - 1, small.reduction["meets_keep"]
    (1, 1, True)
    >>> bool(np.allclose(small.R, pi.R, atol=1e-6)), bool(small.reduction["criterion_value"] < 1e-6)
    (True, True)
    """
    if isinstance(plant_or_problem, (Problem, str, Path)):
        return _from_problem(plant_or_problem, controller, order, keep, criterion, norm, robust_over, seed)
    return _from_plant(
        plant_or_problem, controller, order, keep or {}, criterion, norm, delay, robust_over or (), fixed_R, fixed_S,
        grid_points, seed,
    )  # fmt: skip


def _from_plant(plant, controller, order, keep, criterion, norm, delay, robust_over, fixed_R, fixed_S, points, seed):
    import control

    from studio.control.design.rst import RST
    from studio.control.reduction.reduced import reduced_design
    from studio.plant.sampled import sampled_state_space
    from studio.problem.schema import ReducedDesign

    models, sampled, ts = {}, None, None
    for i, p in enumerate((plant, *robust_over)):
        where = "plant_or_problem" if i == 0 else f"robust_over[{i - 1}]"
        A, B, dt = discrete_polynomials_of(p, where)
        if ts is not None and abs(dt - ts) > 1e-12 * ts:
            raise ProblemError(f"{where}: sampling time {dt} differs from the plant's {ts}")
        ts = dt
        models["plant" if i == 0 else f"plant_{i}"] = (A, B)

    if isinstance(plant, control.StateSpace):  # keep on its state space too: exact closed-loop eigenvalues
        sampled = sampled_state_space(*state_space_of(plant)[1], ts)
    R, S = np.asarray(controller.R, float), np.asarray(controller.S, float)
    H_S = np.asarray(fixed_S, float) if fixed_S is not None else _integrator_of(S)
    names = ["plant", *(k for k in models if k != "plant")] + (["hom"] if sampled is not None else [])
    spec = ReducedDesign.model_validate(
        {
            "type": "reduced",
            "from": "controller",
            "order": order,
            "criterion": criterion,
            "norm": norm,
            "keep": keep,
            "robust_over": names,
            "grid_points": points,
            "model": "plant",
        }  # fmt: skip
    )
    spec = spec.model_copy(update={"ga": spec.ga.model_copy(update={"seed": seed})})
    full = RST(R, S, np.ones(1), np.ones(1), np.ones(1), np.ones(1), H_S, np.asarray(fixed_R, float), "plant")
    rst, summary = reduced_design("controller", spec, full, models, sampled, (), delay, ts)
    return Controller(R=rst.R, S=rst.S, T=rst.T, P=rst.P, reduction=summary)


def _integrator_of(S: np.ndarray) -> np.ndarray:
    return np.array([1.0, -1.0]) if abs(np.sum(S)) <= INTEGRATOR * np.sum(np.abs(S)) else np.ones(1)


def _from_problem(problem, design, order, keep, criterion, norm, robust_over, seed) -> Controller:
    from studio.api.solving import solve
    from studio.model.codec import to_json
    from studio.workflows.check import with_absolute_model_file

    p, source, _ = as_problem(problem, "plant_or_problem")
    if isinstance(problem, (str, Path)):
        p = with_absolute_model_file(p, source)  # the copy below is solved from no file
    if p.control is None or not isinstance(design, str) or design not in p.control.designs:
        have = sorted(p.control.designs) if p.control is not None else []
        raise ProblemError(f"controller: with a problem, name one of its designs (have {have}), got {design!r}")
    name = f"{design}_reduced"
    spec = {"type": "reduced", "from": design, "order": order, "criterion": criterion, "norm": norm,
            "keep": keep or {}, "ga": {**CONTROLLER_GA.model_dump(), "seed": seed}}  # fmt: skip
    if robust_over is not None:
        spec["robust_over"] = list(robust_over)
    data = p.model_dump(exclude_none=True, by_alias=True)
    data["control"]["designs"][name] = spec
    data["report"] = {"formats": []}
    data.pop("simulation", None)
    results = solve(parse_problem(data))
    d = results.designs[name]
    return Controller(R=d.R, S=d.S, T=d.T, P=d.P, reduction=to_json(d.reduction))
