"""The control stage: every design of the problem, analysed on the ROM and the HOM, simulated."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from studio.control import polynomials as poly
from studio.control.margins import GRID_POINTS, LoopAnalysis, analyse_loop, analyse_sampled_loop
from studio.control.robust import RobustResult, robust_design  # noqa: F401 - the stage needs cvxpy anyway
from studio.control.rst import RST, given, pole_placement
from studio.errors import ProblemError
from studio.plant.discretise import DiscreteTransferFunction
from studio.plant.transfer import TransferFunction
from studio.problem.schema import ControlSpec, GivenDesign, PolePlacementDesign, RobustDesign


@dataclass(frozen=True)
class DesignResult:
    name: str
    kind: str
    controller: RST
    margins: dict[str, LoopAnalysis]
    robust: RobustResult | None = None
    bezout_against: dict | None = None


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

    order = sorted(spec.designs, key=lambda n: ("pole_placement", "given", "robust").index(spec.designs[n].type))
    controllers: dict[str, RST] = {}
    robust_results: dict[str, RobustResult] = {}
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

    targets = _targets(spec)
    designs = {}
    for name in spec.designs:
        design, ctl = spec.designs[name], controllers[name]
        # a robust design is verified on a grid ten times denser than the one it was designed on
        points = max(GRID_POINTS, 10 * design.grid_points) if isinstance(design, RobustDesign) else GRID_POINTS
        tm, td = targets["modulus_margin"], targets["delay_margin"]
        margins = {}
        for model in dict.fromkeys((*discrete, ctl.design_model, "hom")):  # the HOM on its sampled state space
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
        designs[name] = DesignResult(
            name=name, kind=design.type, controller=ctl, margins=margins,
            robust=robust_results.get(name), bezout_against=against,
        )
    return ControlResult(sampling_time=ts, delay=d, designs=designs, targets=targets)


def _targets(spec: ControlSpec) -> dict:
    robust = [dsg for dsg in spec.designs.values() if isinstance(dsg, RobustDesign)]
    dm = robust[0].modulus_margin if robust else 0.5
    tau = robust[0].delay_margin if robust and robust[0].delay_margin is not None else spec.sampling_time
    return {"modulus_margin": dm, "delay_margin": tau}
