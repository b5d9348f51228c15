"""The synthesis design of the control stage: the search, the chosen controller, its scores.

:mod:`studio.control.synthesis.inner` holds the inner cone program, :mod:`studio.control.synthesis.objectives`
the measured objectives and :mod:`studio.control.synthesis.certificates` the certificate of unmet goals
and the scenario bound; this module builds their data from the stage's models,
runs the candidates (through an :class:`~studio.infra.engine.Engine`: here, or on a Dask cluster's workers),
picks the best and scores it on every model exactly (closed-loop eigenvalues and margins).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.margins import frequency_grid
from studio.control.design.rst import RST, reference_model
from studio.control.synthesis.grid_rounds import GRID_ALLOWANCE, Goals, checked_between_points
from studio.control.synthesis.inner import (
    MAXIMISED,
    OBJECTIVE_UNITS,
    Candidate,
    Outcome,
    SynthesisData,
    central_controller,
    closed_loop_for,
    controller_of,
    evaluate,
    polished,
)
from studio.control.synthesis.search_outcomes import not_found_error, refuse_certified_infeasible
from studio.control.synthesis.synthesis_data import plant_response
from studio.control.synthesis.templates import templates_of
from studio.control.synthesis.time_goals import time_goals_of
from studio.errors import ProblemError
from studio.infra.engine import LOCAL, Engine
from studio.model.rules import delay_target
from studio.problem.schema import SynthesisDesign

ITSE_CAP = 2000  # samples of the inner problem's disturbance step response, at most


@dataclass(frozen=True)
class ScenarioPlant:
    """One plant drawn from the uncertainty section, sampled: (A, B) ascending q^-1."""

    index: int
    parameters: dict
    A: np.ndarray
    B: np.ndarray
    frequency: float | None = None  # rad/s where a certification found this plant critical (joins the grid)


@dataclass(frozen=True)
class SynthesisResult:
    controller: RST
    candidate: Candidate
    fir_length: int
    q: np.ndarray
    objective: float
    outcomes: tuple[Outcome, ...]
    data: SynthesisData
    seconds: float  # the search (and, once scored by the stage, the scoring)
    grid_points: int
    search_seconds: float = 0.0


def resolved_robust_over(spec: SynthesisDesign, models: dict) -> list[str]:
    """``robust_over`` as given, or by default the ROM (where there is one) and the HOM."""
    if spec.robust_over is not None:
        return list(spec.robust_over)
    return [m for m in ("rom", "hom") if m == "hom" or m in models or m == spec.model]


def synthesise_design(
    spec: SynthesisDesign,
    name: str,
    A,
    B,
    delay: int,
    ts: float,
    models: dict,
    scenarios: tuple[ScenarioPlant, ...],
    hom,
    hom_polynomials,
    engine: Engine = LOCAL,
    through: str = "output",
) -> SynthesisResult:
    """Search P and Q for ``spec`` on the design model (A, B).

    Parameters
    ----------
    models : dict
        name -> (A, B) of every polynomial model ``robust_over`` may name (the design model aside).
    scenarios : tuple of ScenarioPlant
        The scenario plants (``robust_over`` holding ``uncertainty``).
    hom : SampledStateSpace
        The sampled HOM (its response for ``robust_over: hom``; the objective's loop).
    hom_polynomials : (A, B) or None
        The HOM's coefficients where they are accurate (the objective's simulation is then a filter).
    through : {"output", "plant_denominator"}
        How the ``rejection_time`` goal's disturbance step enters.
    """
    where = f"control.designs.{name}"
    t0 = time.perf_counter()
    robust_over = resolved_robust_over(spec, models)
    if "uncertainty" in robust_over and not scenarios:
        raise ProblemError(
            f"{where}.robust_over: 'uncertainty' needs an uncertainty section in the problem file",
            key=f"{where}.robust_over",
        )
    A, B = np.asarray(A, float), np.asarray(B, float)
    templates = templates_of(spec.goals, ts, where)
    refuse_certified_infeasible(spec, robust_over, (A, B), models, hom_polynomials, scenarios, delay, where, templates)
    scenario_poles = _representative_poles([poly.roots_z(s.A) for s in scenarios])
    model_poles = [poly.roots_z(models[m][0]) for m in robust_over if m in models]
    poles = np.concatenate([hom.poles, poly.roots_z(A), scenario_poles, *model_poles])
    w = frequency_grid(ts, poles, points=spec.search.grid_points)
    critical = [s.frequency for s in scenarios if s.frequency is not None and 0 < s.frequency < np.pi / ts]
    edges = [e for t in templates for e in (t.low, t.high) if e is not None and 0 < e < np.pi / ts]
    w = np.unique(np.concatenate([w[w > 0], critical, edges]))  # a band's edge is on the grid: a peak can sit there
    nyquist = np.pi / ts
    frequencies = spec.search.natural_frequencies or list(np.geomspace(nyquist / 100, 0.4 * nyquist, 14))

    def on_grid(w: np.ndarray) -> SynthesisData:
        G_hom = hom.frequency_response(w) * np.exp(-1j * w * ts * delay)
        mismatches = _mismatches(
            spec, robust_over, (A, B), models, scenarios, G_hom, w, delay, ts, hom, hom_polynomials, where
        )
        data = _search_data(spec, A, B, delay, ts, w, mismatches, G_hom, (hom, hom_polynomials), frequencies, templates)
        return replace(data, time_goals=time_goals_of(spec, ts, through, data, where))

    data = on_grid(w)
    try:
        central_controller(
            data, closed_loop_for(data, Candidate(frequencies[0], spec.search.dampings[0], spec.search.auxiliary[0]))
        )
    except ProblemError as exc:
        raise ProblemError(f"{where}: {exc}", key=where) from None
    outcomes, best = _searched(spec, data, frequencies, engine, where)
    goals = Goals(spec.goals.modulus_margin, delay_target(ts, spec.goals.delay_margin), templates)
    data, best = checked_between_points(goals, data, polished(data, best), on_grid)
    assert best.q is not None and best.fir_length is not None and best.objective is not None  # feasible
    return SynthesisResult(
        controller=_controller(spec, data, best, B, ts),
        candidate=best.candidate,
        fir_length=best.fir_length,
        q=best.q,
        objective=best.objective,
        outcomes=tuple(outcomes),
        data=data,
        seconds=time.perf_counter() - t0,
        grid_points=w.size,
        search_seconds=time.perf_counter() - t0,
    )


def _mismatches(spec, robust_over, design, models, scenarios, G_hom, w, delay, ts, hom, hom_polynomials, where):
    """The labels, relative mismatches G_M/G - 1 on ``w`` and plants of every ``robust_over`` model."""
    G = plant_response(design, w, ts, delay)
    labels, deltas, plants, scenario_rows = [], [], [], []
    for model in robust_over:
        if model == spec.model:
            continue
        if model == "uncertainty":
            for s in scenarios:
                labels.append(f"scenario {s.index} ({_parameters_text(s.parameters)})")
                deltas.append(plant_response((s.A, s.B), w, ts, delay) / G - 1)
                plants.append((s.A, s.B))
                scenario_rows.append(True)
        elif model == "hom":
            labels.append("hom")
            deltas.append(G_hom / G - 1)
            plants.append(hom_polynomials if hom_polynomials is not None else hom)
            scenario_rows.append(False)
        elif model in models:
            plant = tuple(np.asarray(c, float) for c in models[model])
            labels.append(model)
            deltas.append(plant_response(plant, w, ts, delay) / G - 1)
            plants.append(plant)
            scenario_rows.append(False)
        else:
            raise ProblemError(
                f"{where}.robust_over: no model {model!r} here (have {sorted({*models, 'hom', 'uncertainty'})})",
                key=f"{where}.robust_over",
            )
    return labels, deltas, tuple(plants), tuple(scenario_rows)


def _search_data(spec, A, B, delay, ts, w, mismatches, G_hom, hom_models, frequencies, templates) -> SynthesisData:
    """The search's problem as plain arrays, the goals tightened by the grid's allowance (``hom_models``: the
    sampled HOM and its coefficients or None)."""
    hom, hom_polynomials = hom_models
    tau = delay_target(ts, spec.goals.delay_margin)
    horizon = int(
        min(ITSE_CAP, max(100, math.ceil(6 * 4 / (min(spec.search.dampings + [1.0]) * min(frequencies) * ts))))
    )
    labels, deltas, plants, scenario_rows = mismatches
    return SynthesisData(
        A=A,
        B=B,
        delay=delay,
        sampling_time=ts,
        H_S=np.array([1.0, -1.0]) if spec.integrator else np.ones(1),
        H_R=np.array([1.0, 1.0]) if spec.open_at_nyquist else np.ones(1),
        w=w,
        modulus_margin=spec.goals.modulus_margin * (1 + GRID_ALLOWANCE),
        delay_margin=tau * (1 + GRID_ALLOWANCE),
        templates=tuple(t.tightened(1 + GRID_ALLOWANCE) for t in templates),
        objective=spec.objective,
        labels=tuple(labels),
        delta=np.array(deltas) if deltas else np.zeros((0, w.size), complex),
        hom_polynomials=hom_polynomials,
        hom_response=G_hom,
        hom_system=None if hom_polynomials is not None else hom,
        fir_lengths=tuple(sorted(set(spec.search.fir_lengths))),
        horizon=horizon,
        conditions=spec.search.conditions,
        plants=plants,
        scenario_rows=scenario_rows,
    )


def _searched(spec, data: SynthesisData, frequencies, engine: Engine, where: str) -> tuple[list[Outcome], Outcome]:
    """Every candidate's outcome and the best.

    With scenario plants (always on the envelope) beside named models, the envelope's search runs
    first, as cheap as it always was; each named model's own loop is searched where it finds
    nothing (and polishes its best afterwards).
    """
    if data.exact_rows().size and data.envelope_rows().size:
        outcomes, best = _search_pass(spec, replace(data, conditions="envelope"), frequencies, engine)
        if best is not None:
            return outcomes, best
    outcomes, best = _search_pass(spec, data, frequencies, engine)
    if best is None:
        raise not_found_error(data, outcomes, spec, where)
    return outcomes, best


def _search_pass(spec, data: SynthesisData, frequencies, engine: Engine) -> tuple[list[Outcome], Outcome | None]:
    """Every candidate's outcome (a second, finer pass about the best where asked) and the best, if any."""
    candidates = [
        Candidate(float(f), float(z), float(a))
        for f in frequencies
        for z in spec.search.dampings
        for a in spec.search.auxiliary
    ]
    outcomes = _run(engine, data, candidates)
    feasible = [o for o in outcomes if o.q is not None and o.meets_time_goals]
    if feasible and spec.search.refine:
        best = _best(feasible, spec.objective)
        more = [
            Candidate(float(f), z, a)
            for f in _between(frequencies, best.candidate.natural_frequency)
            for z in spec.search.dampings
            for a in spec.search.auxiliary
        ]
        outcomes += _run(engine, data, more)
        feasible = [o for o in outcomes if o.q is not None]
    meeting = [o for o in feasible if o.meets_time_goals]
    return outcomes, _best(meeting, spec.objective) if meeting else None


def _controller(spec, data: SynthesisData, best: Outcome, B, ts: float) -> RST:
    """The RST of the best candidate, T for the tracking reference model."""
    assert best.q is not None
    P = closed_loop_for(data, best.candidate)
    R, S = controller_of(data, P, best.q)
    sol = central_controller(data, P)
    Am, Bm = reference_model(spec.tracking, ts)
    return RST(
        R=R,
        S=S,
        T=P / poly.at_one(B),
        P=P,
        Am=Am,
        Bm=Bm,
        H_S=data.H_S,
        H_R=data.H_R,
        design_model=spec.model,
        bezout_residual=sol.residual,
        condition_number=sol.condition_number,
    )


def _run(engine: Engine, data: SynthesisData, candidates: list[Candidate]) -> list[Outcome]:
    k = max(1, min(engine.chunks, len(candidates)))
    parts = [candidates[i::k] for i in range(k)]
    results = engine.starmap(evaluate, [(data, part) for part in parts])
    by_candidate = {o.candidate: o for part in results for o in part}
    return [by_candidate[c] for c in candidates]  # the candidates' own order, whatever the workers did


def _best(feasible: list[Outcome], objective: str) -> Outcome:
    sign = -1.0 if objective in MAXIMISED else 1.0

    def rank(o: Outcome):
        value = o.objective if o.objective is not None and math.isfinite(o.objective) else math.inf * sign
        return (sign * value, -(o.worst_modulus_margin or 0.0), o.fir_length)

    return min(feasible, key=rank)


def _between(frequencies, best: float) -> list[float]:
    """Two geometric points between ``best`` and each of its neighbours in the search grid."""
    f = sorted(frequencies)
    i = f.index(best) if best in f else int(np.argmin(np.abs(np.log(np.array(f) / best))))
    out = []
    for j in (i - 1, i + 1):
        if 0 <= j < len(f):
            out += list(np.geomspace(best, f[j], 4)[1:3])
    return out


def _representative_poles(pole_sets: list[np.ndarray], count: int = 11) -> np.ndarray:
    """Complex poles at the quantiles of the scenarios' resonance frequencies (the grid densifies there)."""
    if not pole_sets:
        return np.empty(0, complex)
    allp = np.concatenate(pole_sets)
    allp = allp[(np.abs(allp.imag) > 0) & (allp.imag > 0)]
    if not allp.size:
        return np.empty(0, complex)
    order = np.argsort(np.angle(allp))
    idx = np.unique(np.linspace(0, allp.size - 1, count).astype(int))
    return allp[order][idx]


def _parameters_text(parameters: dict) -> str:
    return ", ".join(f"{k}={v:.5g}" for k, v in parameters.items())


__all__ = ["OBJECTIVE_UNITS", "ScenarioPlant", "SynthesisResult", "synthesise_design"]
