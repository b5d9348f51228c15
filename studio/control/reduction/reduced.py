"""The ``reduced`` design in the control stage: the task from the problem's models, the RST out."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.margins import frequency_grid, lowest_frequency
from studio.control.design.rst import RST
from studio.control.reduction.reduce_baselines import free_part
from studio.control.reduction.reduce_rst import LoopModel, Task
from studio.control.reduction.reduce_search import ReductionOutcome, reduce_rst
from studio.errors import ProblemError
from studio.model.rules import delay_target
from studio.plant.sampled import SampledStateSpace
from studio.problem.schema import ReducedDesign


def reduced_design(
    name: str,
    design: ReducedDesign,
    full: RST,
    polynomials: dict[str, tuple[np.ndarray, np.ndarray]],
    hom: SampledStateSpace,
    scenarios: tuple,
    delay: int,
    sampling_time: float,
) -> tuple[RST, dict]:
    """The reduced controller of ``full`` as ``design`` asks, and the summary of its search
    (the fields of :class:`studio.model.control.ControllerReduction`).

    ``polynomials`` are the design models by name (the ROM, published ROMs, the HOM where its
    coefficients are accurate); ``hom`` the HOM's sampled state space; ``scenarios`` the
    uncertainty section's plants (ScenarioPlant) for ``robust_over: uncertainty``.
    """
    where = f"control.designs.{name}"
    model = design.model or full.design_model
    if model not in polynomials:
        raise ProblemError(
            f"{where}.model: the criterion needs a model with coefficients: one of {sorted(polynomials)} (got {model!r})",
            key=f"{where}.model",
        )
    target = LoopModel(model, polynomials=polynomials[model])
    models = _keep_models(where, design, polynomials, hom, scenarios)
    H_R, H_S = _fixed_parts(full)
    tau = delay_target(sampling_time, design.keep.delay_margin)
    task = Task(
        R=np.asarray(full.R, float),
        S=np.asarray(full.S, float),
        H_R=H_R,
        H_S=H_S,
        criterion=design.criterion,
        norm=design.norm,
        target=target,
        models=models,
        modulus=design.keep.modulus_margin,
        delay_margin=tau,
        delay=delay,
        sampling_time=sampling_time,
        w=_grid(full, polynomials[model], delay, sampling_time, design.grid_points, _modes(models)),
        ga=design.ga,
        refine=design.refine,
        budget=design.criterion_budget,
    )
    task = replace(task, **_time_domain_keep(task, design, full))
    full_degree = max(full.R.size, full.S.size) - 1
    if isinstance(design.order, int) and design.order >= full_degree:
        raise ProblemError(
            f"{where}.order: {design.order} is not below the degree of {design.from_design!r} ({full_degree})",
            key=f"{where}.order",
        )
    try:
        outcome = reduce_rst(task, design.order, np.random.default_rng(design.ga.seed))
    except ValueError as exc:
        raise ProblemError(f"{where}.order: {exc}", key=f"{where}.order") from None
    R, S = outcome.chosen.R, outcome.chosen.S
    A, B = polynomials[model]
    P = poly.add(poly.mul(A, S), poly.shift(poly.mul(B, R), delay))
    controller = RST(R=R, S=S, T=P / poly.at_one(B), P=P, Am=full.Am, Bm=full.Bm, H_S=H_S, H_R=H_R, design_model=model)
    return controller, _summary(design, outcome, model, task)


REJECTION_ALLOWANCE = (
    1.1  # keep.rejection_time's and keep.tracking's default: the full design's on each model, plus 10 %
)


def _time_domain_keep(task: Task, design: ReducedDesign, full: RST) -> dict:
    """The rejection- and tracking-time bounds on each model (``keep.rejection_time`` and
    ``keep.tracking``, or 10 % above the full design's there; none where the full design itself
    does not settle) and, for an integrator in S, the full design's integral gain."""
    reference = (np.asarray(full.Am, float), np.asarray(full.Bm, float))
    rejection, tracking = [], []
    for m in task.models:
        rejection.append(
            _bound(design.keep.rejection_time, m.rejection_time(task.R, task.S, task.delay, task.sampling_time))
        )
        ts = m.tracking_time(task.R, task.S, np.asarray(full.T, float), reference, task.delay, task.sampling_time)
        tracking.append(_bound(design.keep.tracking, ts))
    integrator = abs(poly.at_one(task.S)) <= 1e-9 * float(np.sum(np.abs(task.S))) and abs(poly.at_one(task.H_S)) <= 1e-9
    gain = float(task.integral_gains(task.R, task.S)[0]) if integrator else None
    return {
        "rejection_limits": tuple(rejection),
        "tracking_limits": tuple(tracking),
        "reference_model": reference,
        "integral_gain": gain,
        "integral_tolerance": design.keep.integral_gain,
    }


def _bound(given: float | None, full: float | None) -> float | None:
    return given if given is not None else (None if full is None else REJECTION_ALLOWANCE * full)


def _summary(design: ReducedDesign, outcome: ReductionOutcome, model: str, task: Task) -> dict:
    chosen = outcome.chosen
    return {
        "from_design": design.from_design,
        "order": chosen.order,
        "full_order": outcome.full_degree,
        "criterion": design.criterion,
        "norm": design.norm,
        "model": model,
        "criterion_value": float(chosen.criterion_value),
        "meets_keep": bool(chosen.verdict.meets),
        "source": chosen.source,
        "keep": {
            "modulus_margin": task.modulus,
            "delay_margin": task.delay_margin,
            "rejection_time": dict(zip([m.name for m in task.models], task.rejection_limits)),
            "tracking": dict(zip([m.name for m in task.models], task.tracking_limits)),
            "integral_gain": task.integral_gain,
            "integral_tolerance": task.integral_tolerance,
        },
        "integral_gain": chosen.verdict.integral_gain,
        "robust_over": [m.name for m in task.models],
        "margins": chosen.verdict.entry(),
        "baselines": outcome.baselines,
        "orders": [_order_entry(s) for s in outcome.orders],
        "full_margins": outcome.full_margins,
        "search": {
            "requested_order": design.order,
            "criterion_budget": design.criterion_budget,
            "frequency_range": [float(task.w[0]), float(task.w[-1])],
            "grid_points": int(task.w.size),
            "generations": sum(s.generations for s in outcome.orders),
            "evaluations": sum(s.evaluations for s in outcome.orders),
            "ipopt_iterations": sum(s.ipopt_iterations for s in outcome.orders),
        },
        "seconds": outcome.seconds,
        "notes": list(outcome.notes),
    }


def _order_entry(s) -> dict:
    margins = s.verdict.entry()
    return {
        "order": s.order,
        "R": s.R,
        "S": s.S,
        "criterion_value": float(s.criterion_value),
        "margins": margins,
        "hom_stable": margins["hom"]["stable"] if "hom" in margins else None,
        "meets_keep": bool(s.verdict.meets),
        "source": s.source,
        "ipopt_status": s.ipopt_status,
        "seconds": s.seconds,
    }


def _keep_models(where, design: ReducedDesign, polynomials, hom, scenarios) -> tuple[LoopModel, ...]:
    models = []
    for m in design.robust_over or (["rom", "hom"] if "rom" in polynomials else ["hom"]):
        if m == "hom" and hom is not None:
            models.append(LoopModel("hom", sampled=hom))
        elif m == "uncertainty":
            if not scenarios:
                raise ProblemError(
                    f"{where}.robust_over: 'uncertainty' needs an uncertainty section in the problem file",
                    key=f"{where}.robust_over",
                )
            models += [LoopModel(f"scenario {s.index}", polynomials=(s.A, s.B)) for s in scenarios[: design.scenarios]]
        elif m in polynomials:
            models.append(LoopModel(m, polynomials=polynomials[m]))
        else:
            raise ProblemError(
                f"{where}.robust_over: no model {m!r} here (have {sorted({*polynomials, 'hom', 'uncertainty'})})",
                key=f"{where}.robust_over",
            )
    return tuple(models)


def _fixed_parts(full: RST) -> tuple[np.ndarray, np.ndarray]:
    """The full design's H_R and H_S where they divide its R and S (kept exactly), else 1."""
    parts = []
    for P, H in ((full.R, full.H_R), (full.S, full.H_S)):
        try:
            free_part(P, H)
            parts.append(np.asarray(H, float))
        except ValueError:
            parts.append(np.ones(1))
    return parts[0], parts[1]


def _modes(models: tuple[LoopModel, ...]) -> np.ndarray:
    """The z-plane poles of every model ``keep`` holds on (a lightly damped mode of the HOM the
    criterion model lacks must be on the grid, or the search would not see |1 + L| dip there)."""
    poles = [m.sampled.poles if m.sampled is not None else poly.roots_z(m.polynomials[0]) for m in models]  # type: ignore[index]
    return np.concatenate([np.asarray(p, complex) for p in poles]) if poles else np.empty(0, complex)


def _grid(full: RST, plant, delay: int, ts: float, points: int, modes: np.ndarray) -> np.ndarray:
    """The analysis grid of the full loop on the criterion model, densified at its modes and at
    those of every model ``keep`` holds on."""
    A, B = plant
    P = poly.add(poly.mul(A, full.S), poly.shift(poly.mul(B, full.R), delay))
    roots = np.concatenate([poly.roots_z(A), poly.roots_z(full.S), poly.roots_z(P), modes])
    lowest = lowest_frequency(np.concatenate([roots, poly.roots_z(B), poly.roots_z(full.R)]), ts)
    return frequency_grid(ts, roots, points, lowest)
