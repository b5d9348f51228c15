"""Worst cases of a problem's designs over its uncertainty box (:mod:`studio.robustness`)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from studio.control.analysis.margins import analyse_loop
from studio.infra.engine import LOCAL, Engine
from studio.model.rules import delay_target
from studio.model.worst_case import WorstCase
from studio.problem.schema import Problem
from studio.robustness.delay_set import worst_case_over
from studio.robustness.family import NORMAL_REACH, PlantFamily, plant_families
from studio.robustness.objectives import DEFAULT_BUDGET, Budget
from studio.uncertainty.analysis import SWEEP_GRID_POINTS
from studio.uncertainty.coefficients import described_set
from studio.uncertainty.scenarios import scenario_plant
from studio.workflows.check import with_absolute_model_file


def design_worst_cases(
    problem: Problem,
    controllers: dict[str, tuple[np.ndarray, np.ndarray]],
    budget: Budget = DEFAULT_BUDGET,
    reach: float = NORMAL_REACH,
    source: str = "problem",
    engine: Engine = LOCAL,
) -> dict[str, WorstCase]:
    """Per design (name -> (R, S)), its worst case over the problem's uncertainty box."""
    problem = with_absolute_model_file(problem, source)
    assert problem.control is not None  # a problem with designs
    families = plant_families(problem, reach, source)
    covers = described_set(problem)
    ts, d = problem.control.sampling_time, problem.control.delay
    out = {}
    for name, (R, S) in controllers.items():
        analyses = lambda f, R=R, S=S: plant_margins(problem, f, R, S)  # noqa: E731
        out[name] = replace(worst_case_over(families, R, S, d, ts, budget, analyses, engine), covers=covers)
    return out


def plant_margins(problem: Problem, family: PlantFamily, R, S):
    """studio's own loop analysis of (R, S) on the plant at a point of the box (as a sweep's sample)."""
    assert problem.control is not None
    ts, d = problem.control.sampling_time, problem.control.delay

    def analyse(point: np.ndarray) -> dict:
        plant = scenario_plant(problem, 0, {**family.box.named(point), **family.fixed})
        a = analyse_loop(
            R, S, plant.A, plant.B, d, ts, 0.5, delay_target(ts, None), SWEEP_GRID_POINTS, second_methods=False
        )
        return {"stable": bool(a.stable), "modulus_margin": a.modulus_margin, "delay_margin": a.delay_margin,
                "delay_margin_frequency": _least_delay_crossover(a)}  # fmt: skip

    return analyse


def _least_delay_crossover(a) -> float | None:
    """The gain crossover (rad/s) whose PM/ω is the loop's delay margin."""
    if not a.gain_crossover_frequencies:
        return None
    w = np.asarray(a.gain_crossover_frequencies, float)
    delays = np.radians(np.asarray(a.phase_margins, float) % 360) / w
    return float(w[int(np.argmin(delays))])
