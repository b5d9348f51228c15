"""``studio.synthesise``: an RST design from goals, on a problem or on a python-control plant."""

from __future__ import annotations

from pathlib import Path

from studio.errors import ProblemError
from studio.model.control import Design
from studio.problem.schema import Problem


def synthesise(
    problem_or_plant,
    *,
    goals: dict | None = None,
    objective: str = "disturbance_rejection",
    scenarios: int = 200,
    validation_samples: int = 0,
    robust_over: list[str] | None = None,
    model: str | None = None,
    sampling_time: float | None = None,
    integrator: bool = True,
    search: dict | None = None,
    name: str = "synthesised",
    workers: int | None = 1,
    scheduler: str | None = None,
) -> Design:
    """Synthesise an RST controller that meets ``goals`` and optimises ``objective``.

    Parameters
    ----------
    problem_or_plant : Problem, str, Path, control.TransferFunction or control.StateSpace
        A problem (its plant, reduction, sampling time and uncertainty are used; its own
        designs are left out) or a continuous SISO plant (then ``sampling_time`` is needed and
        the design is made on the plant itself).
    goals : dict, optional
        ``modulus_margin`` (default 0.5), ``delay_margin`` (s, default one period), ``sup_max_db``.
    objective : {'disturbance_rejection', 'sup_peak', 'modulus_margin', 'bandwidth'}
    scenarios : int
        Plants drawn from the problem's uncertainty section as constraints (when it has one).
    validation_samples : int
        Held-out plants checked after the design (0: none).
    robust_over : list of str, optional
        Default: as in a problem file, the ROM (where there is one) and the HOM; add
        ``"uncertainty"`` to hold the goals on the uncertainty section's scenario plants too.
    model : str, optional
        The design model: ``rom`` with a reduction, else ``hom``.
    sampling_time : float, optional
        Required for a plant; overrides the problem's.
    integrator : bool
    search : dict, optional
        The ``search`` keys of a synthesis design in the problem file (natural_frequencies, dampings, ...).
    name : str
        The design's name in the results.
    workers, scheduler
        As :func:`studio.solve`: where the candidates and the validation run.

    Returns
    -------
    Design
        As ``results.designs[name]``; ``.scores`` holds the goals' scores per model and
        ``.synthesis`` the search, the validation and the scenario bound.

    Raises
    ------
    ProblemError
        Bad input, or goals that cannot be met (naming the goal, the model and the frequency).

    Examples
    --------
    >>> import control, studio
    >>> d = studio.synthesise(control.tf([1.0], [1.0, 1.0]), sampling_time=0.1, goals={"modulus_margin": 0.5},
    ...                       search={"natural_frequencies": [2.0, 4.0], "dampings": [1.0], "auxiliary": [0.3]})
    >>> d.margins["hom"].stable, d.scores["hom"]["modulus_margin"] >= 1
    (True, True)
    """
    from studio.api.solving import solve
    from studio.problem.load import validate_mapping

    base = _base_mapping(problem_or_plant, sampling_time, name)
    has_rom = "reduction" in base
    control = dict(base.get("control", {}))
    if sampling_time is not None:
        control["sampling_time"] = sampling_time
    design = {
        "type": "synthesis",
        "model": model or ("rom" if has_rom else "hom"),
        "integrator": integrator,
        "goals": goals or {},
        "objective": objective,
        "scenarios": scenarios,
        "validation_samples": validation_samples,
    }
    if robust_over is not None:  # else the problem file's default (control.search.resolved_robust_over)
        design["robust_over"] = robust_over
    if search is not None:
        design["search"] = search
    control["designs"] = {name: design}
    mapping = {**base, "control": control}
    mapping.pop("paper", None)  # the paper's findings are about its own designs
    mapping["report"] = {"formats": []}
    problem = validate_mapping(mapping, "synthesise")
    return solve(problem, workers=workers, scheduler=scheduler).designs[name]


def _base_mapping(problem_or_plant, sampling_time: float | None, name: str) -> dict:
    """The problem (or the plant's) as a mapping a synthesis design is added to."""
    from studio.api.problems import as_problem

    if isinstance(problem_or_plant, (Problem, str, Path)):
        problem, _, _ = as_problem(problem_or_plant, "synthesise")
        base = problem.model_dump(exclude_none=True)
        if "control" not in base and sampling_time is None:
            raise ProblemError("synthesise: the problem has no control section: give sampling_time")
        return base
    from studio.api.reduce import as_coefficients

    if sampling_time is None:
        raise ProblemError("synthesise: sampling_time is needed for a plant")
    num, den = as_coefficients(problem_or_plant)
    return {"name": name, "plant": {"transfer_function": {"num": num, "den": den}}}
