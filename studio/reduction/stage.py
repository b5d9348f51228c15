"""The reduction stage: GA, then IPOPT refinement (the hybrid), baselines, bounds and checks.

The optimisers work on :class:`~studio.reduction.target.Target`: the HOM's stable part in
normalised units (its unstable part is kept exactly, its feedthrough carried unchanged);
every model and number is converted back to the user's units at the end.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from studio.model.check import Check
from studio.plant.blocks import BlockModal
from studio.plant.discrete import DiscretePlant
from studio.plant.realisation import block_realisation
from studio.plant.transfer import TransferFunction
from studio.problem.schema import ReductionSpec
from studio.reduction.baselines import balanced_truncation, hankel_lower_bound
from studio.reduction.checks import check, reduction_checks
from studio.reduction.fitness import BatchFitness
from studio.reduction.ga import GAResult, run_ga
from studio.reduction.hybrid import NO_HYBRID, choose_hybrid
from studio.reduction.norms import Norms, error_norms_between, unmatched_norms
from studio.reduction.refine import RefineResult
from studio.reduction.rom import RomParametrisation
from studio.reduction.setting import Setting, reduction_setting
from studio.reduction.target import rescale_tf

BOUNDED_BY_HSV = ("l1", "hinf")


@dataclass(frozen=True)
class RunModel:
    """A model of the run, as a transfer function (the record holds its coefficients)."""

    tf: TransferFunction | DiscretePlant
    error: float | None
    seconds: float | None = None


@dataclass(frozen=True)
class ReductionRun:
    """What the reduction stage computed, with the optimisers' own results (the GA's run, IPOPT's
    refinement); :func:`studio.reduction.results.reduction_record` turns it into the one record,
    :class:`studio.model.reduction.Reduction`, that the API, the report and results.json share."""

    criterion: str
    order: int
    ga: RunModel
    ga_run: GAResult
    hybrid: RunModel | None
    refinement: RefineResult | None
    baselines: dict[str, RunModel]
    published: dict[str, dict]
    norms: dict[str, Norms]
    lower_bound: float | None
    gap: float | None
    rom_name: str
    hybrid_start: str | None = None
    notes: tuple[str, ...] = field(default=())
    checks: tuple[Check, ...] = field(default=())
    unstable_order: int = 0
    time_scale: float = 1.0
    gain_scale: float = 1.0
    stable_rom: TransferFunction | BlockModal | None = (
        None  # the ROM's stable part in normalised units (a next order's start)
    )

    @property
    def rom(self) -> TransferFunction | DiscretePlant:
        """The ROM later stages use: the hybrid, or the GA's if refinement is off or failed (a
        :class:`~studio.plant.discrete.DiscretePlant` for a discrete plant)."""
        return self.hybrid.tf if self.rom_name == "hybrid" and self.hybrid is not None else self.ga.tf


def reduce_model(
    hom: TransferFunction,
    hsv: np.ndarray | None,
    spec: ReductionSpec,
    on_generation=None,
    previous: TransferFunction | None = None,
) -> ReductionRun:
    """Reduce ``hom`` to ``spec.order`` by the GA, then refine it with IPOPT.

    IPOPT starts from the GA's best and, where it is representable, from balanced truncation;
    the better refinement is the hybrid (``hybrid_start`` says which). Every ``error`` is the
    accurate value of the criterion, in the user's units. ``hsv`` are the Hankel singular
    values of the HOM's stable part (for the lower bound). ``previous`` (a lower order's
    ``stable_rom``) is one more start: itself with a cancelling pole-zero pair, the same model at
    this order, so that the hybrid is never worse than the order below.

    Examples
    --------
    >>> from studio.problem.schema import ReductionSpec
    >>> g = TransferFunction.from_coefficients([2.0, 8.0], [1.0, 7.0, 14.0, 8.0])
    >>> spec = ReductionSpec(order=1, ga={"population": 20, "generations": 20, "elite": 2})
    >>> r = reduce_model(g, None, spec)
    >>> bool(r.hybrid.error <= r.ga.error)
    True
    """
    setting = reduction_setting(hom, spec)
    target, stable, param, criterion, notes = (
        setting.target,
        setting.stable,
        setting.param,
        spec.criterion,
        setting.notes,
    )
    t0 = time.perf_counter()
    ga_run = run_ga(
        BatchFitness.build(stable, param, criterion, spec.ga.population * (spec.ga.generations + 1)),
        initial_range(stable, param),
        spec.ga,
        np.random.default_rng(spec.ga.seed),
        on_generation=on_generation,
    )
    ga_seconds = time.perf_counter() - t0
    ga_stable = param.transfer_function(ga_run.best)
    bt_stable = balanced_truncation(stable, setting.order)
    baselines_n = _baselines_of_the_order(setting, spec, bt_stable)
    if previous is not None and previous.order == setting.order - 1:
        baselines_n["previous_order"] = _with_cancelling_pair(previous)
    outcome = choose_hybrid(setting, spec, ga_run.best, ga_stable, baselines_n) if spec.refine.enabled else NO_HYBRID
    notes += outcome.notes
    hybrid_stable, refinement, start = outcome.model, outcome.refinement, outcome.start
    rom_name = "hybrid" if refinement is not None else "ga"
    hybrid_seconds = ga_seconds + outcome.seconds if refinement is not None else None
    n_u, order = setting.unstable_order, setting.order

    stable_models, user_models, published = _every_model(setting, spec, ga_stable, hybrid_stable, bt_stable)
    norms = _every_norm(setting, hom, stable_models, user_models)
    ga_model = RunModel(user_models["ga"], norms["ga"].value(criterion), ga_seconds)
    hybrid = (
        RunModel(user_models["hybrid"], norms["hybrid"].value(criterion), hybrid_seconds)
        if hybrid_stable is not None
        else None
    )
    baselines = {
        name: RunModel(user_models[name], norms[name].value(criterion))
        for name in ["balanced_truncation", *spec.published]
    }
    best = (hybrid or ga_model).error
    bound = hankel_lower_bound(hsv, order) if hsv is not None and criterion in BOUNDED_BY_HSV else None
    gap = (best - bound) / bound if bound and best is not None else None
    checks = reduction_checks(norms, hsv, {k: user_models[k] for k in norms}, n_u)
    for name, n in norms.items():
        for norm, why in n.failures:
            notes.append(f"the side norm {norm.upper()} of {name} could not be computed ({why}): it is null")
            checks.append(check("side_norm_computed", False, f"{norm}: {why}", name))
    return ReductionRun(
        criterion=criterion,
        order=setting.order + n_u,
        ga=ga_model,
        ga_run=ga_run,
        hybrid=hybrid,
        refinement=refinement,
        baselines=baselines,
        published=published,
        norms=norms,
        lower_bound=bound,
        gap=gap,
        rom_name=rom_name,
        hybrid_start=start,
        notes=tuple(notes),
        checks=tuple(checks),
        unstable_order=n_u,
        time_scale=target.time_scale,
        gain_scale=target.gain_scale,
        stable_rom=hybrid_stable if hybrid_stable is not None else ga_stable,
    )


def _every_model(setting: Setting, spec: ReductionSpec, ga_stable, hybrid_stable, bt_stable):
    """Every model of the run: normalised stable parts (None for a published model that does not
    keep the HOM's unstable part), the same in the user's units, and the published models' sources."""
    target = setting.target
    stable_models: dict[str, BlockModal | None] = {
        "ga": block_realisation(ga_stable),
        **({"hybrid": block_realisation(hybrid_stable)} if hybrid_stable is not None else {}),
        "balanced_truncation": block_realisation(bt_stable),
    }
    user_models = {
        "ga": target.to_user(ga_stable),
        **({"hybrid": target.to_user(hybrid_stable)} if hybrid_stable is not None else {}),
        "balanced_truncation": target.to_user(bt_stable),
    }
    published = {}
    for name, model in spec.published.items():
        tf = TransferFunction.from_coefficients(model.num, model.den)
        user_models[name] = tf
        stable_models[name] = target.normalised_stable_part(tf)
        if stable_models[name] is None:
            setting.notes.append(
                f"the published model {name!r} does not keep the HOM's unstable part: time-domain errors undefined"
            )
        criterion = model.criterion or setting.criterion
        published[name] = {"source": model.source, "error": model.error, "criterion": criterion}
    return stable_models, user_models, published


def _every_norm(setting: Setting, hom: TransferFunction, stable_models: dict, user_models: dict) -> dict[str, Norms]:
    """Every norm of every model, once, in normalised units, then in the user's."""
    norms = {}
    for name, system in stable_models.items():
        if system is None:
            norms[name] = unmatched_norms(hom, user_models[name])
        else:
            computed = error_norms_between(setting.stable, system, setting.horizon, required=setting.criterion)
            norms[name] = setting.target.norms_to_user(computed)
    return norms


def _baselines_of_the_order(setting: Setting, spec: ReductionSpec, bt_stable: TransferFunction) -> dict:
    """Balanced truncation and the published ROMs of the ROM's order, in normalised units: starts
    for IPOPT, and models the hybrid must beat."""
    target = setting.target
    baselines_n = {"balanced_truncation": bt_stable}
    if setting.unstable_order == 0 and not target.feedthrough:
        for name, model in spec.published.items():
            tf = TransferFunction.from_coefficients(model.num, model.den)
            if tf.order == spec.order and tf.relative_degree >= 1 and np.all(tf.poles().real < 0):
                baselines_n[name] = rescale_tf(tf, 1 / target.time_scale, 1 / target.gain_scale)
    return baselines_n


def _with_cancelling_pair(tf: TransferFunction) -> TransferFunction:
    """``tf`` times (s + a)/(s + a), a a real pole twice as fast as its fastest: the same model, one
    order up, where IPOPT can move the pair apart."""
    a = 2.0 * max(float(np.max(np.abs(tf.poles()))), 1e-3) if tf.order else 1.0
    return TransferFunction.from_coefficients(np.polymul(tf.num, [1.0, a]), np.polymul(tf.den, [1.0, a]))


def initial_range(hom: BlockModal, param: RomParametrisation) -> tuple[np.ndarray, np.ndarray]:
    """Initial population range, scaled to the HOM: a decade either side of its r-th slowest pole."""
    mags = np.sort(np.abs(hom.eigenvalues))
    w = mags[min(param.order, mags.size) - 1]
    lo_w, hi_w = w / 10, w * 10
    grid = np.logspace(np.log10(mags[0] / 100), np.log10(mags[-1] * 10), 400)
    dc = abs(float(hom(np.zeros(1))[0].real))
    gain = max(float(np.max(np.abs(hom(1j * grid)))), dc, 1e-300)
    lower, upper = [], []
    for _ in range(param.quadratics):
        lower += [np.log(0.2 * lo_w), 2 * np.log(lo_w)]
        upper += [np.log(4 * hi_w), 2 * np.log(hi_w)]
    if param.linear:
        lower.append(np.log(lo_w))
        upper.append(np.log(hi_w))
    for _ in range(param.quadratics):
        lower += [-2 * gain * w, -2 * gain * w**2]
        upper += [2 * gain * w, 2 * gain * w**2]
    if param.linear:
        lower.append(-2 * gain * w)
        upper.append(2 * gain * w)
    lo_b, hi_b = np.array(lower), np.array(upper)
    if param.dc_gain is not None:
        lo_b, hi_b = lo_b[:-1], hi_b[:-1]
    return lo_b, hi_b
