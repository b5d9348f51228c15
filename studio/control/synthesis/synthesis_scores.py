"""A synthesised controller's scores: achieved/required per goal and model, the scenario bound, the trade-off."""

from __future__ import annotations

import math

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.margins import analyse_loop
from studio.control.design.rst import RST
from studio.control.synthesis.certificates import scenario_bound
from studio.control.synthesis.search import ScenarioPlant, SynthesisResult
from studio.control.synthesis.synthesis_data import plant_response
from studio.control.synthesis.templates import band_peak, closed_loop_function
from studio.control.synthesis.time_goals import TimeGoals, step_metrics, time_scores

SCENARIO_GRID_POINTS = 600  # the exact check on each scenario plant (as a sweep's)


def goal_scores(analysis, goals: dict) -> dict[str, float]:
    """systune-style scores (achieved/required, >= 1 met) of one loop's ΔM, Δτ and |Sup| peak; 0 for an
    unstable loop (the band templates: :func:`template_scores`)."""
    out = {}
    for goal in ("modulus_margin", "delay_margin", "sup_max_db"):
        required = goals.get(goal)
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


def template_peaks(controller: RST, plant, templates, analysis, delay: int, ts: float) -> dict[str, tuple]:
    """Each band template's (peak, frequency) on one loop (``plant``: (A, B) or a SampledStateSpace),
    over the analysis grid refined between points; the full-band |Sup| template is ``goal_scores``'s."""
    out: dict[str, tuple] = {}
    if not analysis.stable:
        return out
    nyquist = np.pi / ts
    for t in templates:
        if t.goal == "sup_max_db":
            continue

        def values(w, t=t):
            G = plant_response(plant, w, ts, delay)
            K = poly.frequency_response(controller.R, w, ts) / poly.frequency_response(controller.S, w, ts)
            return closed_loop_function(t.function, G, K)

        out[t.goal] = band_peak(t, values, np.asarray(analysis.frequencies, float), nyquist)
    return out


def template_scores(templates, peaks: dict[str, tuple], stable: bool) -> dict[str, float]:
    """bound / peak of each band template (>= 1 met), 0 for an unstable loop."""
    return {t.goal: (float(t.bound / peaks[t.goal][0]) if stable else 0.0) for t in templates if t.goal != "sup_max_db"}


def scenario_scores(
    controller: RST,
    scenarios: tuple[ScenarioPlant, ...],
    delay: int,
    ts: float,
    goals: dict,
    templates=(),
    time_goals: TimeGoals | None = None,
):
    """Every scenario plant's exact loop analysis and scores (the time-domain goals' too, where asked): (scores
    per scenario, analyses)."""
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
        peaks = template_peaks(controller, (s.A, s.B), templates, a, delay, ts)
        score = goal_scores(a, goals) | template_scores(templates, peaks, a.stable)
        if time_goals is not None:
            metrics = step_metrics(controller.R, controller.S, controller.T, (s.A, s.B), delay, ts, time_goals)
            score |= time_scores(metrics, time_goals)
        scores.append(score)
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
