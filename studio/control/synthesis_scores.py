"""A synthesised controller's scores: achieved/required per goal and model, the scenario bound, the trade-off."""

from __future__ import annotations

import math

from studio.control.certificates import scenario_bound
from studio.control.margins import analyse_loop
from studio.control.rst import RST
from studio.control.search import ScenarioPlant, SynthesisResult

SCENARIO_GRID_POINTS = 600  # the exact check on each scenario plant (as a sweep's)


def goal_scores(analysis, goals: dict) -> dict[str, float]:
    """systune-style scores (achieved/required, >= 1 met) of one loop; 0 for an unstable loop."""
    out = {}
    for goal, required in goals.items():
        if required is None:
            continue
        if not analysis.stable:
            out[goal] = 0.0
        elif goal == "modulus_margin":
            out[goal] = float(analysis.modulus_margin / required)
        elif goal == "delay_margin":
            out[goal] = float(min(analysis.delay_margin / required, 1e6))
        else:
            out[goal] = float(10 ** ((required - analysis.sup_max_db) / 20))
    return out


def scenario_scores(controller: RST, scenarios: tuple[ScenarioPlant, ...], delay: int, ts: float, goals: dict):
    """Every scenario plant's exact loop analysis and scores: (scores per scenario, analyses)."""
    scores, analyses = [], []
    for s in scenarios:
        a = analyse_loop(
            controller.R,
            controller.S,
            s.A,
            s.B,
            delay,
            ts,
            goals["modulus_margin"],
            goals["delay_margin"],
            SCENARIO_GRID_POINTS,
            refine_peaks=False,
        )
        analyses.append(a)
        scores.append(goal_scores(a, goals))
    return scores, analyses


def decision_variables(result: SynthesisResult) -> int:
    """The inner program's scalar unknowns: q and, for a peak objective, its epigraph variable."""
    return result.fir_length + (0 if result.data.objective == "disturbance_rejection" else 1)


def trade_off(result: SynthesisResult) -> list[dict]:
    return [
        {
            "natural_frequency": o.candidate.natural_frequency,
            "damping": o.candidate.damping,
            "auxiliary": o.candidate.auxiliary,
            "fir_length": o.fir_length,
            "objective": o.objective if o.objective is not None and math.isfinite(o.objective) else None,
            "worst_modulus_margin": o.worst_modulus_margin,
            "feasible": o.q is not None,
        }
        for o in result.outcomes
    ]


def bound(result: SynthesisResult, scenarios: int, beta: float) -> dict:
    d = decision_variables(result)
    k = len(result.outcomes)
    return {
        "scenarios": scenarios,
        "decision_variables": d,
        "candidates": k,
        "beta": beta,
        "epsilon": scenario_bound(scenarios, d, beta, k) if scenarios else None,
        "statement": "with probability at least 1 - beta over the scenarios drawn, a new plant of the uncertainty "
        "violates the design's robustness constraints with probability at most epsilon "
        "(Campi-Garatti 2008, beta shared by the candidates searched)",
    }
