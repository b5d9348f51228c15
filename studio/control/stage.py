"""The control stage: every design of the problem, analysed on the ROM and the HOM, simulated."""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.margins import GRID_POINTS, LoopAnalysis, analyse_loop, analyse_sampled_loop
from studio.control.design.robust import RobustResult, robust_design  # noqa: F401 - the stage needs cvxpy anyway
from studio.control.design.rst import RST, given, pole_placement
from studio.control.synthesis.templates import templates_of
from studio.control.synthesis.time_goals import step_metrics, time_scores
from studio.errors import ProblemError
from studio.infra.engine import LOCAL, Engine
from studio.model.rules import delay_target, goal_met
from studio.model.worst_case import WorstCase
from studio.plant.discretise import DiscreteTransferFunction
from studio.plant.sampled import SampledStateSpace
from studio.plant.transfer import TransferFunction
from studio.problem.schema import (
    ControlSpec,
    GivenDesign,
    PolePlacementDesign,
    ReducedDesign,
    RobustDesign,
    SynthesisDesign,
)


@dataclass(frozen=True)
class DesignResult:
    name: str
    kind: str
    controller: RST
    margins: dict[str, LoopAnalysis]
    robust: RobustResult | None = None
    bezout_against: dict | None = None
    synthesis: dict | None = None  # the search, the scores, the bound (:func:`_synthesis_summary`)
    worst_case: WorstCase | None = None  # over the uncertainty box, where a certification computed it
    reduction: Any = None  # a reduced design's search (control.reduce_search.ReductionOutcome)


@dataclass(frozen=True)
class ControlResult:
    sampling_time: float
    delay: int
    designs: dict[str, DesignResult]
    targets: dict


@dataclass(frozen=True)
class FamilyModel:
    """One model of the problem's family: the plant as built, and sampled at the control period."""

    plant: Any  # a continuous TransferFunction (its rational part) or a DiscretePlant, for the simulations
    sampled: DiscreteTransferFunction
    delay: float = 0.0  # s, the input delay in front of ``plant`` (in ``sampled`` already)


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
    scenarios: tuple = ()  # ScenarioPlant (studio.control.synthesis.search), drawn from the uncertainty section
    scenario_seed: int | None = None
    scenario_seconds: float = 0.0  # drawing and sampling them
    added: dict[str, tuple] = field(default_factory=dict)  # design -> critical plants its certification added
    engine: Engine = LOCAL  # where a synthesis runs its candidates
    family: dict[str, FamilyModel] = field(default_factory=dict)  # the problem's ``models``
    disturbance_through: str = "output"  # simulation.disturbance.through: "output" or "plant_denominator"


# a robust design refines a central one made before it; a reduced design reduces any other
ORDER = ("pole_placement", "given", "robust", "synthesis", "reduced")


@dataclass(frozen=True)
class _DesignModels:
    """The polynomial models designs are made on (the ROM, published ROMs, the HOM and the
    family's models where their coefficient lists are accurate), and the models every design is
    checked on: the ROM, the HOM and the family, each on its sampled state space where it has no
    accurate coefficients (the HOM always)."""

    polynomials: dict[str, tuple[np.ndarray, np.ndarray]]
    checked: tuple[str, ...]  # the models every design is analysed on
    sampled: dict[str, SampledStateSpace]  # the checked models analysed on their state space
    hom_coefficient_error: float

    @property
    def hom(self) -> SampledStateSpace:
        return self.sampled["hom"]

    def of(self, name: str, model: str) -> tuple[np.ndarray, np.ndarray]:
        if model == "hom" and "hom" not in self.polynomials:
            raise ProblemError(
                f"control.designs.{name}.model: the HOM's sampled model has no accurate coefficient list "
                f"(off by {self.hom_coefficient_error:.2g} of its peak): design on the rom (got 'hom')"
            )
        if model not in self.polynomials:
            raise ProblemError(f"control.designs.{name}.model: no such model here (got {model!r})")
        return self.polynomials[model]


def design_controllers(spec: ControlSpec, models: Models) -> ControlResult:
    """Design and analyse every design in ``spec.designs`` (:mod:`studio.simulate.stage` simulates them).

    Pole-placement designs first, then given ones, then robust ones (they refine a central one).
    """
    plants = _design_models(models)
    controllers: dict[str, RST] = {}
    robust_results: dict[str, RobustResult] = {}
    syntheses: dict = {}  # name -> control.search.SynthesisResult
    reductions: dict = {}  # name -> control.reduce_search.ReductionOutcome
    for name in sorted(spec.designs, key=lambda n: ORDER.index(spec.designs[n].type)):
        design = spec.designs[name]
        if isinstance(design, RobustDesign):
            robust_results[name] = _robust(name, design, spec, plants, controllers)
            controllers[name] = robust_results[name].controller
        elif isinstance(design, SynthesisDesign):
            syntheses[name] = _synthesised(name, design, spec, plants, models)
            controllers[name] = syntheses[name].controller
        elif isinstance(design, ReducedDesign):
            controllers[name], reductions[name] = _reduced(name, design, spec, plants, models, controllers)
        else:
            controllers[name] = _placed(name, design, spec, plants)
    targets = _targets(spec)
    designs = {}
    for name, design in spec.designs.items():
        ctl = controllers[name]
        margins = _margins_on_every_model(design, ctl, spec, plants, targets)
        summary = None
        if isinstance(design, SynthesisDesign):
            summary = _synthesis_summary(name, design, syntheses[name], margins, models, spec.delay, spec.sampling_time)
        designs[name] = DesignResult(
            name=name,
            kind=design.type,
            controller=ctl,
            margins=margins,
            robust=robust_results.get(name),
            bezout_against=_bezout_against(design, ctl, controllers),
            synthesis=summary,
            reduction=reductions.get(name),
        )
    return ControlResult(sampling_time=spec.sampling_time, delay=spec.delay, designs=designs, targets=targets)


def resynthesise(spec: ControlSpec, models: Models, result: ControlResult, name: str) -> ControlResult:
    """``result`` with the synthesis design ``name`` searched again on ``models`` (its scenarios
    and the plants ``models.added`` gives it), the other designs kept."""
    design = spec.designs[name]
    assert isinstance(design, SynthesisDesign)
    plants = _design_models(models)
    synthesis = _synthesised(name, design, spec, plants, models)
    margins = _margins_on_every_model(design, synthesis.controller, spec, plants, result.targets)
    summary = _synthesis_summary(name, design, synthesis, margins, models, spec.delay, spec.sampling_time)
    redone = DesignResult(name, design.type, synthesis.controller, margins, synthesis=summary)
    return ControlResult(result.sampling_time, result.delay, {**result.designs, name: redone}, result.targets)


def design_scenarios(name: str, design: SynthesisDesign, models: Models) -> tuple:
    """The scenario plants a synthesis design is made on: its share of the drawn ones and the
    critical plants a certification added."""
    if "uncertainty" not in (design.robust_over or ()):
        return ()
    return tuple(models.scenarios[: design.scenarios]) + tuple(models.added.get(name, ()))


def _design_models(models: Models) -> _DesignModels:
    """Design models are polynomials (low order); the HOM is analysed as its sampled state space."""
    polynomials = {}
    if models.hom_d.coefficients_accurate:
        polynomials["hom"] = poly.plant_polynomials(models.hom_d)
    if models.rom_d is not None:
        polynomials["rom"] = poly.plant_polynomials(models.rom_d)
    polynomials |= {k: poly.plant_polynomials(g) for k, g in models.published.items()}
    assert models.hom_d.ss is not None  # every sampled HOM keeps its state space
    sampled = {"hom": models.hom_d.ss}
    for name, member in models.family.items():
        if member.sampled.coefficients_accurate:
            polynomials[name] = poly.plant_polynomials(member.sampled)
        else:
            assert member.sampled.ss is not None
            sampled[name] = member.sampled.ss
    checked = (*(["rom"] if models.rom_d is not None else []), "hom", *models.family)
    return _DesignModels(polynomials, checked, sampled, models.hom_d.coefficient_error)


def _placed(name: str, design, spec: ControlSpec, plants: _DesignModels) -> RST:
    """A pole-placement or given design on its model."""
    A, B = plants.of(name, design.model)
    if isinstance(design, PolePlacementDesign):
        return pole_placement(design, A, B, spec.delay, spec.sampling_time, f"control.designs.{name}")
    return given(design, A, B, spec.delay, spec.sampling_time, design.model)


def _robust(name: str, design: RobustDesign, spec: ControlSpec, plants: _DesignModels, controllers) -> RobustResult:
    """The convex refinement of a central design, on the central design's model."""
    central = spec.designs[design.central]
    assert isinstance(central, PolePlacementDesign)  # the schema refuses any other central design
    A, B = plants.of(name, central.model)
    models = {**plants.sampled, **plants.polynomials}  # each model's coefficients where they are accurate
    return robust_design(
        controllers[design.central], design, A, B, plants.hom, spec.delay, spec.sampling_time, f"control.designs.{name}",
        models,
    )  # fmt: skip


def _synthesised(name: str, design: SynthesisDesign, spec: ControlSpec, plants: _DesignModels, models: Models):
    """A design from goals, its candidates run on the models' engine."""
    from studio.control.synthesis.search import synthesise_design

    A, B = plants.of(name, design.model)
    others = {k: v for k, v in plants.polynomials.items() if k != design.model}
    scenarios = design_scenarios(name, design, models)
    hom_polynomials = plants.polynomials.get("hom")
    return synthesise_design(
        design, name, A, B, spec.delay, spec.sampling_time, others, scenarios, plants.hom, hom_polynomials,
        models.engine, models.disturbance_through,
    )  # fmt: skip


def _reduced(name: str, design: ReducedDesign, spec: ControlSpec, plants: _DesignModels, models: Models, controllers):
    """Another design's controller reduced (GA + IPOPT on the closed-loop match)."""
    from studio.control.reduction.reduced import reduced_design

    scenarios = models.scenarios if "uncertainty" in (design.robust_over or ()) else ()
    return reduced_design(
        name, design, controllers[design.from_design], plants.polynomials, plants.hom, scenarios, spec.delay,
        spec.sampling_time,
    )  # fmt: skip


def _margins_on_every_model(design, ctl: RST, spec: ControlSpec, plants: _DesignModels, targets: dict) -> dict:
    """The loop on every checked model (the ROM, the HOM on its sampled state space, the family),
    the design model and a synthesis's ``robust_over`` models, each on a grid ten times denser
    than a robust design's own."""
    points = GRID_POINTS
    if isinstance(design, RobustDesign):
        points = max(GRID_POINTS, 10 * design.grid_points)
    elif isinstance(design, SynthesisDesign):
        points = max(GRID_POINTS, 10 * design.search.grid_points)
    tm, td, d, ts = targets["modulus_margin"], targets["delay_margin"], spec.delay, spec.sampling_time
    extra = (
        [m for m in (design.robust_over or ()) if m in plants.polynomials]
        if isinstance(design, SynthesisDesign | ReducedDesign | RobustDesign)
        else []
    )
    margins = {}
    for model in dict.fromkeys((*plants.checked, ctl.design_model, *extra)):
        if model in plants.sampled:
            margins[model] = analyse_sampled_loop(ctl.R, ctl.S, plants.sampled[model], d, tm, td, points)
        else:
            A, B = plants.polynomials[model]
            margins[model] = analyse_loop(ctl.R, ctl.S, A, B, d, ts, tm, td, points)
    return margins


def _bezout_against(design, ctl: RST, controllers: dict[str, RST]) -> dict | None:
    """A given design's P set against another design's (the paper's printed R, S check)."""
    if not isinstance(design, GivenDesign) or design.bezout_against is None:
        return None
    target_P = controllers[design.bezout_against].P
    residual = poly.add(ctl.P, -target_P)
    return {"design": design.bezout_against, "P": target_P, "residual": float(np.max(np.abs(residual)))}


def _search_plant(data, model: str, design_model: str):
    """A model's plant as the synthesis searched on it: (A, B) or its sampled state space."""
    if model == design_model:
        return (data.A, data.B)
    return data.plants[data.labels.index(model)]


def _targets(spec: ControlSpec) -> dict:
    robust = [dsg for dsg in spec.designs.values() if isinstance(dsg, RobustDesign)]
    if robust:
        dm, tau = robust[0].modulus_margin, robust[0].delay_margin
    else:
        goals = [dsg.goals for dsg in spec.designs.values() if isinstance(dsg, SynthesisDesign)]
        dm, tau = (goals[0].modulus_margin, goals[0].delay_margin) if goals else (0.5, None)
    return {"modulus_margin": dm, "delay_margin": delay_target(spec.sampling_time, tau)}


def _synthesis_summary(
    name: str, design: SynthesisDesign, result, margins: dict, models: Models, d: int, ts: float
) -> dict:
    """The search, the chosen poles and Q, and the goals' scores on every model (exact analyses)."""
    from studio.control.synthesis import search, synthesis_scores

    t0 = time.perf_counter()
    goals: dict[str, Any] = {
        "modulus_margin": design.goals.modulus_margin,
        "delay_margin": delay_target(ts, design.goals.delay_margin),
        "sup_max_db": design.goals.sup_max_db,
    }
    templates = templates_of(design.goals, ts, f"control.designs.{name}")
    goals["templates"] = [t.record() for t in templates if t.goal != "sup_max_db"]
    robust_over = search.resolved_robust_over(design, {m: None for m in margins})
    on = [design.model] + [m for m in robust_over if m not in ("uncertainty", design.model)]
    scores, peaks, measures = {}, {}, {}
    timed = result.data.time_goals
    if timed is not None:
        goals |= timed.asked() | {"settling_band": timed.settling_band}
    for m in on:
        if m in margins:
            plant = _search_plant(result.data, m, design.model)
            peaks[m] = synthesis_scores.template_peaks(result.controller, plant, templates, margins[m], d, ts)
            scores[m] = synthesis_scores.goal_scores(margins[m], goals) | synthesis_scores.template_scores(
                templates, peaks[m], margins[m].stable
            )
            if timed is not None:
                c = result.controller
                measured = step_metrics(c.R, c.S, c.T, plant, d, ts, timed)
                measures[m] = {g: getattr(measured, g) for g in timed.asked()}
                scores[m] |= time_scores(measured, timed)
    worst, met, scenario_analysis = None, None, None
    scenarios = design_scenarios(name, design, models)
    added = len(models.added.get(name, ())) if scenarios else 0
    if scenarios:
        per, analyses = synthesis_scores.scenario_scores(result.controller, scenarios, d, ts, goals, templates, timed)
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
            "critical_added": added,
            "meeting_all_goals": met,
            "seed": models.scenario_seed,
            "seconds": models.scenario_seconds if scenarios else 0.0,
        },
        "bound": synthesis_scores.bound(result, len(scenarios) - added, design.confidence),
        "time_measures": measures or None,
        "template_peaks": {
            t.goal: {m: {"peak_db": 20 * np.log10(p[t.goal][0]), "frequency": p[t.goal][1]} for m, p in peaks.items()}
            for t in templates
            if t.goal != "sup_max_db"
        },
        "poles": {"natural_frequency": c.natural_frequency, "damping": c.damping, "auxiliary": c.auxiliary},
    }
