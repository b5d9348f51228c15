"""Solve: every stage a problem asks for, in order, into one :class:`~studio.results.ResultsRecord`.

Each stage is a library function returning a frozen result; this module only sequences them
and turns each into its record (the results.json block it becomes).
"""

from __future__ import annotations

import functools
import platform
import time
from collections.abc import Callable
from dataclasses import replace
from importlib import metadata

import numpy as np

from studio.compare import compare_coefficients
from studio.errors import ProblemError
from studio.infra.engine import LOCAL, Engine
from studio.infra.events import SILENT, Events
from studio.infra.version import __version__
from studio.model.control import Discrete, DiscreteModel
from studio.plant.analysis import HomAnalysis
from studio.plant.build import Plant
from studio.plant.discrete import DiscretePlant
from studio.plant.discrete_analysis import discrete_hom_record
from studio.plant.discretise import zoh, zoh_coefficients_check, zoh_dc_check
from studio.plant.record import hom_record, polynomials
from studio.plant.transfer import TransferFunction
from studio.problem import Problem
from studio.problem.schema import PLANT_FORMS
from studio.results import ResultsRecord
from studio.workflows.check import prepare_discrete_plant, prepare_plant, with_absolute_model_file
from studio.workflows.control_checks import control_checks
from studio.workflows.discrete import GIVEN_NOTE, as_sampled_model, discrete_reduction
from studio.workflows.family import family_models

# the reduction (casadi) and control (cvxpy) stages are imported when a problem asks for them

_DEPENDENCIES = ("numpy", "scipy", "control", "slycot", "casadi", "cvxpy", "pydantic", "matplotlib")


def solve(
    problem: Problem,
    source: str = "<problem>",
    events: Events = SILENT,
    problem_file: str | None = None,
    engine: Engine = LOCAL,
) -> ResultsRecord:
    """Run every stage the problem asks for.

    ``events`` receives a line per stage, each GA generation and, before the control stage
    starts, the record of the plant and the reduction (the report draws their figures
    meanwhile); ``problem_file`` (the file's text) goes into the provenance; ``engine`` runs a
    synthesis's candidates and its validation (on a Dask cluster's workers, or here).
    """
    say = events.say
    problem = with_absolute_model_file(problem, source)
    timings: dict[str, float] = {}
    with _timed(timings, "plant"):
        say("building and analysing the high-order model")
        plant, hom, parts = _plant_stage(problem, source)
    checks = [c.at("plant") for c in hom.checks]

    reduction, rom = None, None
    if problem.reduction is not None:
        from studio.reduction.results import reduction_record

        spec = problem.reduction
        say(
            f"reducing to order {spec.order} by {spec.criterion.upper()}: GA {spec.ga.population} x {spec.ga.generations}"
            + (", then IPOPT" if spec.refine.enabled else "")
        )
        with _timed(timings, "reduction"):
            reduction, ordered = _reduction_stage(plant, hom, spec, events)
        rom = reduction.rom
        notes: tuple[str, ...] = ()
        if isinstance(plant, Plant) and plant.delay:
            notes = (
                f"the plant's input delay of {plant.delay:.6g} s is kept exactly by every ROM: a common delay shifts the "
                "impulse-response error in time, so every norm is that of the rational parts",
            )
        parts["reduction"] = reduction_record(reduction, notes, ordered)
        checks += [c.at("reduction") for c in reduction.checks]

    if problem.control is not None:
        if events.partial is not None:
            events.partial(ResultsRecord(problem=problem, **parts, provenance=_provenance(timings)))
        ts = problem.control.sampling_time
        with _timed(timings, "discretise"):
            if isinstance(plant, DiscretePlant):
                say(GIVEN_NOTE)
                hom_d, rom_d, published_d = _given_models(plant, rom, reduction)
            else:
                say(f"ZOH discretisation at Ts = {ts:g} s")
                assert rom is None or isinstance(rom, TransferFunction)  # a continuous plant's ROM
                hom_d, rom_d, published_d = _zoh_models(plant.hom, rom, reduction, ts, plant.delay)
                checks += _zoh_checks(plant.hom, hom_d, rom, rom_d)
            family = family_models(problem, source)
        rom_name = reduction.rom_name if reduction else None
        parts["discrete"] = _discrete(problem, hom_d, rom_d, published_d, rom_name, family)
        if problem.control.designs:
            say(f"RST designs: {', '.join(problem.control.designs)}")
            with _timed(timings, "control"):
                try:
                    parts["control"] = _control(
                        problem, plant, hom_d, rom, rom_d, published_d, family, engine, say, source
                    )
                except ProblemError as exc:  # a design's own error names its key; the file goes in front
                    if str(exc).startswith(f"{source}:"):
                        raise
                    raise ProblemError(f"{source}: {exc}", key=exc.key) from None

    if parts.get("control") is not None:
        checks += [c.at("control") for c in control_checks(parts["control"])]
        if problem.uncertainty is not None and problem.uncertainty.worst_case is not None:
            with _timed(timings, "worst_case"):
                parts["control"] = _worst_cases(problem, parts["control"], source, say, engine)
    parts["checks"] = tuple(checks)
    failed = [c for c in checks if c.failed]
    if failed:
        say(f"warning: {len(failed)} failed check(s): " + "; ".join(f"{c.name} ({c.where})" for c in failed[:5]))
    from studio.paper import paper_comparison

    record = ResultsRecord(problem=problem, **parts)
    comparison = paper_comparison(problem, record)
    provenance = _provenance(timings)
    if problem_file is not None:
        provenance["problem_file"] = problem_file
    return replace(record, paper_comparison=tuple(comparison) if comparison else None, provenance=provenance)


def _plant_stage(problem: Problem, source: str) -> tuple[Plant | DiscretePlant, HomAnalysis, dict]:
    """The HOM built and analysed, and its records (``analysis``, and ``physical`` for a physical model)."""
    form = next(k for k in PLANT_FORMS if getattr(problem.plant, k) is not None)
    if problem.plant.sampling_time is not None:
        discrete, hom = prepare_discrete_plant(problem, source)
        return discrete, hom, {"analysis": discrete_hom_record(discrete, hom, form)}
    plant, hom = prepare_plant(problem, source)
    parts: dict = {"analysis": hom_record(plant.hom, hom, plant.delay, form)}
    if plant.chain is not None:
        parts["physical"] = {
            s: polynomials(getattr(plant.chain, s)) for s in ("spool_displacement", "actuator_extension", "output")
        }
    return plant, hom, parts


def _reduction_stage(plant: Plant | DiscretePlant, hom: HomAnalysis, spec, events: Events):
    """The reduction at the spec's order, or at each of its orders: (the run kept, the orders' run or None)."""
    from studio.reduction import reduce_model
    from studio.reduction.orders import reduce_at_orders

    hsv = hom.hankel_singular_values
    if isinstance(plant, DiscretePlant):
        return discrete_reduction(plant, hsv, spec, hom.unstable_order, events)
    if spec.order == "auto" or spec.orders is not None:
        ordered = reduce_at_orders(plant.hom, hsv, spec, hom.unstable_order, events.generation)
        return ordered.run, ordered
    return reduce_model(plant.hom, hsv, spec, events.generation), None


def _given_models(plant, rom, reduction) -> tuple:
    """A discrete plant's models as given: the HOM, the ROM and the published ROMs."""
    published = {k: as_sampled_model(reduction.baselines[k].tf) for k in reduction.published} if reduction else {}
    return as_sampled_model(plant), as_sampled_model(rom) if rom is not None else None, published


def _zoh_models(hom, rom, reduction, ts: float, tau: float) -> tuple:
    """The ZOH of the HOM, the ROM and the published ROMs (the plant's delay included)."""
    hom_d = zoh(hom, ts, tau)
    rom_d = zoh(rom, ts, tau, keep_coefficients=True) if rom is not None else None
    published = (
        {k: zoh(reduction.baselines[k].tf, ts, tau, keep_coefficients=True) for k in reduction.published}
        if reduction
        else {}
    )
    return hom_d, rom_d, published


def _zoh_checks(hom, hom_d, rom, rom_d) -> list:
    checks = [
        zoh_dc_check(hom, hom_d).at("discretise", "hom"),
        zoh_coefficients_check(hom_d).at("discretise", "hom"),
    ]
    if rom is not None and rom_d is not None:
        checks += [
            zoh_dc_check(rom, rom_d).at("discretise", "rom"),
            zoh_coefficients_check(rom_d).at("discretise", "rom"),
        ]
    return checks


def _control(
    problem: Problem,
    plant,
    hom_d,
    rom,
    rom_d,
    published_d,
    family: dict,
    engine: Engine,
    say: Callable[[str], None],
    source: str,
):
    from studio.control import Models, design_controllers
    from studio.control.results import control_record
    from studio.problem.schema import ReducedDesign, SynthesisDesign
    from studio.simulate.stage import simulate_designs

    outputs = {}
    if getattr(plant, "chain", None) is not None:
        outputs = {"actuator_extension": plant.chain.actuator_extension, "roll_moment": plant.chain.roll_moment}
    assert problem.control is not None  # the control stage runs for a control section only
    synthesis = {n: d for n, d in problem.control.designs.items() if isinstance(d, SynthesisDesign)}
    scenarios: tuple = ()
    scenario_seed, scenario_seconds = None, 0.0
    wanted = max(
        (
            d.scenarios
            for d in problem.control.designs.values()
            if isinstance(d, SynthesisDesign | ReducedDesign) and "uncertainty" in (d.robust_over or ())
        ),
        default=0,
    )
    if wanted and problem.uncertainty is not None:
        from studio.uncertainty.scenarios import scenario_plants

        say(f"drawing {wanted} scenario plants from the uncertainty section")
        t0 = time.perf_counter()
        scenario_seed, scenarios = scenario_plants(problem, wanted)
        scenario_seconds = time.perf_counter() - t0
    models = Models(
        hom=plant.hom if isinstance(plant, Plant) else plant,
        hom_d=hom_d,
        rom=rom,
        rom_d=rom_d,
        outputs=outputs,
        published=published_d,
        plant_delay=plant.delay if isinstance(plant, Plant) else plant.delay * hom_d.sampling_time,
        scenarios=scenarios, scenario_seed=scenario_seed, scenario_seconds=scenario_seconds,
        engine=engine,
        family=family,
        disturbance_through=problem.disturbance_through,
    )  # fmt: skip
    if synthesis:
        say(
            f"synthesis from goals: {', '.join(synthesis)}"
            + (f" on {engine.workers} Dask workers" if engine.kind == "dask" else "")
        )
    control = design_controllers(problem.control, models)
    control = _certified(problem, control, models, synthesis, say, source, engine)
    control = _validated(problem, control, synthesis, engine, say)
    simulations = None
    if problem.simulation is not None:
        rng = np.random.default_rng(problem.simulation.seed)
        controllers = {name: d.controller for name, d in control.designs.items()}
        simulations = simulate_designs(
            controllers, models, problem.simulation, control.sampling_time, control.delay, rng
        )
    return control_record(control, simulations)


def _worst_cases(problem: Problem, control, source: str, say: Callable[[str], None], engine: Engine):
    """Every design's certified worst case over the uncertainty box, into its record."""
    from studio.robustness.objectives import Budget
    from studio.workflows.robustness import design_worst_cases

    assert problem.uncertainty is not None and problem.uncertainty.worst_case is not None  # asked for
    spec = problem.uncertainty.worst_case
    say(f"worst cases over the uncertainty box: {', '.join(control.designs)} (ball arithmetic)")
    budget = Budget(spec.tolerance, spec.max_boxes, spec.max_seconds)
    todo = {name: d for name, d in control.designs.items() if d.worst_case is None}  # a certification made some
    controllers = {name: (np.asarray(d.R), np.asarray(d.S)) for name, d in todo.items()}
    cases = design_worst_cases(problem, controllers, budget, spec.reach, source, engine)
    designs = {name: replace(d, worst_case=cases[name]) if name in cases else d for name, d in control.designs.items()}
    return replace(control, designs=designs)


def _certified(
    problem: Problem, control, models, synthesis: dict, say: Callable[[str], None], source: str, engine: Engine
):
    """Each synthesis over ``uncertainty`` certified over the box where the problem asks for
    worst cases (:mod:`studio.workflows.certify`)."""
    spec = problem.uncertainty.worst_case if problem.uncertainty is not None else None
    over_box = [n for n, d in synthesis.items() if "uncertainty" in (d.robust_over or ())]
    if spec is None or not over_box:
        return control
    from studio.robustness.objectives import Budget
    from studio.workflows.certify import certify_syntheses

    say(f"certifying {', '.join(over_box)} over the uncertainty box (at most certify_rounds re-searches)")
    budget = Budget(spec.tolerance, spec.max_boxes, spec.max_seconds)
    return certify_syntheses(problem, control, models, budget, spec.reach, source, say, engine)


def _validated(problem: Problem, control, synthesis: dict, engine: Engine, say: Callable[[str], None]):
    """Each synthesised design checked on its held-out plants (the sweep engine), into its summary."""
    if not synthesis or problem.uncertainty is None:
        return control
    from studio.uncertainty.scenarios import validate

    designs = dict(control.designs)
    for name, spec in synthesis.items():
        if not spec.validation_samples:
            continue
        say(f"validating {name} on {spec.validation_samples} held-out plants")
        d = designs[name]
        out = validate(
            problem, name, d.controller, d.synthesis["goals"], spec.validation_samples, control.targets, engine
        )
        designs[name] = replace(d, synthesis={**d.synthesis, "validation": out})
    return replace(control, designs=designs)


def _published_label(problem: Problem, name: str) -> str:
    """A published model's ``label`` from the problem file, else its key."""
    published = problem.reduction.published if problem.reduction is not None else {}
    return (published[name].label if name in published else None) or name


def _discrete(problem: Problem, hom_d, rom_d, published_d: dict, rom_name: str | None, family: dict) -> Discrete:
    """ZOH models, and the printed section 4.1 coefficients beside them where the file has them."""
    paper = problem.paper
    hom_zeros = hom_d.ss.zeros()
    hom = DiscreteModel(
        num=hom_d.num,
        den=hom_d.den,
        poles=hom_d.poles(),
        zeros=hom_zeros,
        gain=hom_d.ss.gain(hom_zeros),
        coefficient_error=hom_d.coefficient_error if np.isfinite(hom_d.coefficient_error) else None,
        paper=_printed_against(paper.discrete_hom, hom_d)
        if paper is not None and paper.discrete_hom is not None
        else None,
    )
    rom = None
    if rom_d is not None:
        printed = None
        if paper is not None and paper.discrete_rom is not None:
            # the printed discrete ROM is the paper's own ROM discretised: compare like with like where the file has it
            own = published_d.get("paper", rom_d)
            printed = {
                **_printed_against(paper.discrete_rom, own),
                "compared_with": f"{_published_label(problem, 'paper')}, discretised by studio"
                if "paper" in published_d
                else rom_name,
            }
        rom = DiscreteModel(
            model=rom_name, num=rom_d.num, den=rom_d.den, poles=rom_d.poles(), zeros=rom_d.zeros(), paper=printed
        )
    given = True if problem.plant.sampling_time is not None else None
    models = {
        name: DiscreteModel(num=m.sampled.num, den=m.sampled.den, poles=m.sampled.poles(), zeros=m.sampled.zeros())
        for name, m in family.items()
    }
    return Discrete(sampling_time=hom_d.sampling_time, hom=hom, rom=rom, given=given, models=models or None)


def _printed_against(printed, model) -> dict:
    from studio.model.codec import plain

    return plain(
        {"num": compare_coefficients(printed.num, model.num), "den": compare_coefficients(printed.den, model.den)}
    )


def _provenance(timings: dict[str, float]) -> dict:
    return {
        "studio_version": __version__,
        "python": platform.python_version(),
        "dependencies": dict(_versions()),
        "seconds": timings,
    }


@functools.lru_cache(maxsize=1)
def _versions() -> tuple[tuple[str, str | None], ...]:
    """The dependencies' installed versions, looked up once per process (the record of the
    plant and reduction sent to the report carries a provenance too)."""
    found: list[tuple[str, str | None]] = []
    for name in _DEPENDENCIES:
        try:
            found.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            found.append((name, None))
    return tuple(found)


class _timed:
    def __init__(self, timings: dict, name: str):
        self.timings, self.name = timings, name

    def __enter__(self):
        self.start = time.perf_counter()

    def __exit__(self, *exc):
        self.timings[self.name] = time.perf_counter() - self.start
        return False
