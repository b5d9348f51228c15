"""Worst-case robustness of a design over the whole uncertainty box, with certified bounds."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from studio.api.problems import as_problem
from studio.errors import ProblemError
from studio.model.rules import WORST_CASE_REACH
from studio.model.worst_case import WorstCase
from studio.problem.schema import Problem


def worst_case(
    problem: Problem | str | Path,
    design: str | None = None,
    *,
    results=None,
    controller=None,
    tolerance: float = 0.01,
    max_seconds: float = 600.0,
    max_boxes: int = 40_000,
    reach: float = WORST_CASE_REACH,
    workers: int | None = 1,
    scheduler: str | None = None,
) -> WorstCase | dict[str, WorstCase]:
    """Worst-case margins of a design over every plant of the problem's uncertainty box.

    Certified sides (ball arithmetic, no sampling): the modulus margin's and the stability
    margin's ``lower``, the peak of ``|Sup|``'s ``upper``. Attained sides come with the
    ``critical`` plant (parameters and frequency) that attains them.

    Parameters
    ----------
    problem : Problem, str or Path
        A problem with ``control`` and a bounded ``uncertainty`` section (a ``normal`` range is
        taken as mean ± ``reach`` standard deviations).
    design : str, optional
        The design's name; all of them (a dict) if omitted.
    results : Results, optional
        A solve of ``problem`` whose designs to use; the problem is solved (no report) if
        neither this nor ``controller`` is given.
    controller : object with ``R`` and ``S`` (ascending in q^-1), optional
        A controller of your own, analysed as ``design`` (default name "controller").
    tolerance : float
        The relative gap between the certified and the attained bounds to reach.
    max_seconds, max_boxes : float, int
        The branch and bound's limits per bound (the stability margin's takes 5/16 of
        them, or 8 times ``max_boxes`` where its cells are batched: no input delay and a
        relative degree of 2 or more); ``reached`` says whether the tolerance was met. ``max_boxes`` binds
        first by default, so that the same problem gives the same bounds on any machine.
    reach : float
        A ``normal`` range is taken as mean ± ``reach`` standard deviations.
    workers : int or None
        Processes of an embedded Dask cluster for the searches (two run at a time; None: one per
        core; 1: in this process). The bounds are the same for any number.
    scheduler : str, optional
        The address of a running Dask scheduler to use instead.

    Returns
    -------
    WorstCase, or dict of name to WorstCase

    Examples
    --------
    >>> import studio
    >>> p = studio.parse_problem({"name": "w", "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}},
    ...     "control": {"sampling_time": 0.1, "designs": {"pi": {"type": "given", "R": [0.3, -0.25], "S": [1.0, -1.0]}}},
    ...     "uncertainty": {"parameters": {"gain": {"relative": 0.2}}}})
    >>> w = studio.worst_case(p, "pi", controller=studio.Controller(np.array([0.3, -0.25]), np.array([1.0, -1.0]),
    ...     np.ones(1), np.ones(1)))
    >>> w.stable_over_box, w.modulus_margin.lower <= w.modulus_margin.upper
    (True, True)
    """
    from studio.robustness.objectives import Budget
    from studio.uncertainty.engine import engine
    from studio.workflows.robustness import design_worst_cases

    p, source, _ = as_problem(problem, "worst_case")
    if p.control is None or not p.control.designs:
        raise ProblemError(f"{source}: worst_case: the problem has no control.designs")
    if controller is not None:
        controllers = {design or "controller": (np.asarray(controller.R, float), np.asarray(controller.S, float))}
    else:
        if results is None:
            from studio.api.solving import solve

            results = solve(p)
        designs = results.control.designs if results.control is not None else {}
        names = [design] if design is not None else list(designs)
        missing = [n for n in names if n not in designs]
        if missing:
            raise ProblemError(f"{source}: worst_case: no design {missing[0]!r} (designs: {', '.join(designs)})")
        controllers = {n: (np.asarray(designs[n].R, float), np.asarray(designs[n].S, float)) for n in names}
    budget = Budget(tolerance, max_boxes, max_seconds)
    with engine(workers, scheduler) as e:
        out = design_worst_cases(p, controllers, budget, reach, source, e)
    return out[design or "controller"] if (design is not None or controller is not None) else out
