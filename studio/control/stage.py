"""The control stage: every design of the problem, analysed on the ROM and the HOM, simulated."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from studio.control import polynomials as poly
from studio.control.margins import GRID_POINTS, LoopAnalysis, analyse_loop, analyse_sampled_loop
from studio.control.robust import RobustResult, robust_design  # noqa: F401 - the stage needs cvxpy anyway
from studio.control.rst import RST, given, pole_placement
from studio.errors import ProblemError
from studio.infra.engine import LOCAL, Engine
from studio.model.rules import delay_target, goal_met
from studio.plant.discretise import DiscreteTransferFunction
from studio.plant.transfer import TransferFunction
from studio.problem.schema import ControlSpec, GivenDesign, PolePlacementDesign, RobustDesign, SynthesisDesign


@dataclass(frozen=True)
class DesignResult:
    name: str
    kind: str
    controller: RST
    margins: dict[str, LoopAnalysis]
    robust: RobustResult | None = None
    bezout_against: dict | None = None
    synthesis: dict | None = None  # the search, the scores, the bound (:func:`_synthesis_summary`)


@dataclass(frozen=True)
class ControlResult:
    sampling_time: float
    delay: int
    designs: dict[str, DesignResult]
    targets: dict


@dataclass(frozen=True)
class Models:
    """The continuous and discrete models a design can be made on or checked against."""

    hom: TransferFunction
    hom_d: DiscreteTransferFunction
    rom: TransferFunction | None
    rom_d: DiscreteTransferFunction | None
    outputs: dict[str, TransferFunction] = field(default_factory=dict)  # u -> other signals (HOM)
    published: dict[str, DiscreteTransferFunction] = field(default_factory=dict)  # design-only models
    plant_delay: float = 0.0  # s, the plant's continuous input delay (in every discrete model already)
    scenarios: tuple = ()  # ScenarioPlant (studio.control.search), drawn from the uncertainty section
    scenario_seed: int | None = None
    scenario_seconds: float = 0.0  # drawing and sampling them
    engine: Engine = LOCAL  # where a synthesis runs its candidates


def design_controllers(spec: ControlSpec, models: Models) -> ControlResult:
    """Design and analyse every design in ``spec.designs`` (:mod:`studio.simulate.stage` simulates them).

    Pole-placement designs first, then given ones, then robust ones (they refine a central one).
    """
    ts, d = spec.sampling_time, spec.delay
    # design models are polynomials (low order); the HOM is analysed as its sampled state space
    discrete = {}
    if models.hom_d.coefficients_accurate:
        discrete["hom"] = poly.plant_polynomials(models.hom_d)
    if models.rom_d is not None:
        discrete["rom"] = poly.plant_polynomials(models.rom_d)

    design_models = {**discrete, **{k: poly.plant_polynomials(g) for k, g in models.published.items()}}

    def plant_of(name: str, model: str):
        if model == "hom" and "hom" not in design_models:
            raise ProblemError(
                f"control.designs.{name}.model: the HOM's sampled model has no accurate coefficient list "
                f"(off by {models.hom_d.coefficient_error:.2g} of its peak): design on the rom (got 'hom')"
            )
        if model not in design_models:
            raise ProblemError(f"control.designs.{name}.model: no such model here (got {model!r})")
        return design_models[model]

    order = sorted(
        spec.designs, key=lambda n: ("pole_placement", "given", "robust", "synthesis").index(spec.designs[n].type)
    )
    controllers: dict[str, RST] = {}
    robust_results: dict[str, RobustResult] = {}
    syntheses = {}
    for name in order:
        design = spec.designs[name]
        where = f"control.designs.{name}"
        if isinstance(design, PolePlacementDesign):
            A, B = plant_of(name, design.model)
            controllers[name] = pole_placement(design, A, B, d, ts, where)
        elif isinstance(design, GivenDesign):
            A, B = plant_of(name, design.model)
            controllers[name] = given(design, A, B, d, ts, design.model)
        elif isinstance(design, RobustDesign):
            central = controllers[design.central]
            A, B = plant_of(name, spec.designs[design.central].model)
            result = robust_design(central, design, A, B, models.hom_d.ss, d, ts, where)
            robust_results[name] = result
            controllers[name] = result.controller
        elif isinstance(design, SynthesisDesign):
            from studio.control.search import synthesise_design

            A, B = plant_of(name, design.model)
            others = {k: v for k, v in design_models.items() if k != design.model}
            scenarios = models.scenarios[: design.scenarios] if "uncertainty" in (design.robust_over or ()) else ()
            result = synthesise_design(
                design,
                name,
                A,
                B,
                d,
                ts,
                others,
                scenarios,
                models.hom_d.ss,
                discrete.get("hom"),
                models.engine,
            )
            syntheses[name] = result
            controllers[name] = result.controller

    targets = _targets(spec)
    designs = {}
    for name in spec.designs:
        design, ctl = spec.designs[name], controllers[name]
        # a robust design is verified on a grid ten times denser than the one it was designed on
        points = GRID_POINTS
        if isinstance(design, RobustDesign):
            points = max(GRID_POINTS, 10 * design.grid_points)
        elif isinstance(design, SynthesisDesign):
            points = max(GRID_POINTS, 10 * design.search.grid_points)
        tm, td = targets["modulus_margin"], targets["delay_margin"]
        margins = {}
        extra = (
            [m for m in (design.robust_over or ()) if m in design_models] if isinstance(design, SynthesisDesign) else []
        )
        for model in dict.fromkeys((*discrete, ctl.design_model, *extra, "hom")):  # the HOM on its sampled state space
            if model == "hom":
                margins[model] = analyse_sampled_loop(ctl.R, ctl.S, models.hom_d.ss, d, tm, td, points)
            else:
                A, B = design_models[model]
                margins[model] = analyse_loop(ctl.R, ctl.S, A, B, d, ts, tm, td, points)
        against = None
        if isinstance(design, GivenDesign) and design.bezout_against is not None:
            target_P = controllers[design.bezout_against].P
            residual = poly.add(ctl.P, -target_P)
            against = {"design": design.bezout_against, "P": target_P, "residual": float(np.max(np.abs(residual)))}
        summary = None
        if name in syntheses:
            summary = _synthesis_summary(design, syntheses[name], margins, models, d, ts)
        designs[name] = DesignResult(
            name=name,
            kind=design.type,
            controller=ctl,
            margins=margins,
            robust=robust_results.get(name),
            bezout_against=against,
            synthesis=summary,
        )
    return ControlResult(sampling_time=ts, delay=d, designs=designs, targets=targets)


def _targets(spec: ControlSpec) -> dict:
    robust = [dsg for dsg in spec.designs.values() if isinstance(dsg, RobustDesign)]
    if robust:
        dm, tau = robust[0].modulus_margin, robust[0].delay_margin
    else:
        goals = [dsg.goals for dsg in spec.designs.values() if isinstance(dsg, SynthesisDesign)]
        dm, tau = (goals[0].modulus_margin, goals[0].delay_margin) if goals else (0.5, None)
    return {"modulus_margin": dm, "delay_margin": delay_target(spec.sampling_time, tau)}


def _synthesis_summary(design: SynthesisDesign, result, margins: dict, models: Models, d: int, ts: float) -> dict:
    """The search, the chosen poles and Q, and the goals' scores on every model (exact analyses)."""
    import time
    from dataclasses import replace

    from studio.control import search

    t0 = time.perf_counter()
    goals = {
        "modulus_margin": design.goals.modulus_margin,
        "delay_margin": delay_target(ts, design.goals.delay_margin),
        "sup_max_db": design.goals.sup_max_db,
    }
    robust_over = search.resolved_robust_over(design, {m: None for m in margins})
    on = [design.model] + [m for m in robust_over if m not in ("uncertainty", design.model)]
    scores = {m: search.goal_scores(margins[m], goals) for m in on if m in margins}
    worst, met, scenario_analysis = None, None, None
    scenarios = models.scenarios[: design.scenarios] if "uncertainty" in robust_over else ()
    if scenarios:
        per, analyses = search.scenario_scores(result.controller, scenarios, d, ts, goals)
        k = int(np.argmin([min(sc.values()) for sc in per]))
        met = sum(all(goal_met(v) for v in sc.values()) for sc in per)
        s, a = scenarios[k], analyses[k]
        scores["worst_scenario"] = per[k]
        worst = {
            "index": s.index,
            "parameters": dict(s.parameters),
            "stable": bool(a.stable),
            "modulus_margin": a.modulus_margin,
            "delay_margin": a.delay_margin,
            "sup_max_db": a.sup_max_db,
        }
        scenario_analysis = a
    c = result.candidate
    result = replace(result, seconds=result.seconds + time.perf_counter() - t0)  # the search and the scoring
    return {
        "result": result,
        "goals": goals,
        "robust_over": robust_over,
        "scores": scores,
        "worst_scenario": worst,
        "worst_analysis": scenario_analysis,
        "scenarios": {
            "count": len(scenarios),
            "meeting_all_goals": met,
            "seed": models.scenario_seed,
            "seconds": models.scenario_seconds if scenarios else 0.0,
        },
        "bound": search.bound(result, len(scenarios), design.confidence),
        "poles": {"natural_frequency": c.natural_frequency, "damping": c.damping, "auxiliary": c.auxiliary},
    }
