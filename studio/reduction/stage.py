"""The reduction stage: GA, then IPOPT refinement (the hybrid), baselines, bounds and checks.

The optimisers work on :class:`~studio.reduction.target.Target`: the HOM's stable part in
normalised units (its unstable part is kept exactly, its feedthrough carried unchanged);
every model and number is converted back to the user's units at the end.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from studio.errors import NumericalError
from studio.model.check import Check
from studio.plant.blocks import BlockModal
from studio.plant.realisation import block_realisation
from studio.plant.transfer import TransferFunction
from studio.problem.schema import ReductionSpec
from studio.reduction.baselines import balanced_truncation, hankel_lower_bound
from studio.reduction.checks import check, reduction_checks
from studio.reduction.fitness import BatchFitness
from studio.reduction.ga import GAResult, run_ga
from studio.reduction.norms import Norms, error_norms_between, unmatched_norms
from studio.reduction.refine import POLE_SPAN, RefineResult, refine
from studio.reduction.rom import RomParametrisation
from studio.reduction.target import build_target, rescale_tf

BOUNDED_BY_HSV = ("l1", "hinf")
HOPELESS = 10.0  # a start this many times worse than the best one is not refined
TIE = 1e-9  # relative difference below which two optima found from different starts are the same


@dataclass(frozen=True)
class RunModel:
    """A model of the run, as a transfer function (the record holds its coefficients)."""

    tf: TransferFunction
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

    @property
    def rom(self) -> TransferFunction:
        """The ROM later stages use: the hybrid, or the GA's if refinement is off or failed."""
        return (self.hybrid if self.rom_name == "hybrid" else self.ga).tf


def reduce_model(
    hom: TransferFunction, hsv: np.ndarray | None, spec: ReductionSpec, on_generation=None
) -> ReductionRun:
    """Reduce ``hom`` to ``spec.order`` by the GA, then refine it with IPOPT.

    IPOPT starts from the GA's best and, where it is representable, from balanced truncation;
    the better refinement is the hybrid (``hybrid_start`` says which). Every ``error`` is the
    accurate value of the criterion, in the user's units. ``hsv`` are the Hankel singular
    values of the HOM's stable part (for the lower bound).

    Examples
    --------
    >>> from studio.problem.schema import ReductionSpec
    >>> g = TransferFunction.from_coefficients([2.0, 8.0], [1.0, 7.0, 14.0, 8.0])
    >>> spec = ReductionSpec(order=1, ga={"population": 20, "generations": 20, "elite": 2})
    >>> r = reduce_model(g, None, spec)
    >>> bool(r.hybrid.error <= r.ga.error)
    True
    """
    target = build_target(hom)
    notes: list[str] = []
    if target.feedthrough:
        notes.append(f"the HOM's feedthrough D = {target.feedthrough:.6g} is carried by every ROM unchanged")
    n_u = target.unstable_order
    order = spec.order - n_u
    if order < 1:
        raise NumericalError(
            f"reduction: order {spec.order} leaves no state for the stable part after the {n_u} unstable or marginal poles"
        )
    if n_u:
        shown = ", ".join(f"{p.real:.4g}{p.imag:+.4g}j" for p in target.unstable_poles[:4])
        notes.append(
            f"the HOM has {n_u} unstable or marginal pole(s) ({shown}): kept exactly in every ROM; the stable part is "
            f"reduced to order {order} and the reported errors are those of the stable part"
        )
    stable = target.stable
    dc = None
    if spec.match_dc_gain:
        dc = float(stable(np.zeros(1))[0].real)
    param = RomParametrisation(order, dc)
    criterion = spec.criterion
    horizon = spec.horizon * target.time_scale if spec.horizon is not None else None

    def error_of(tf: TransferFunction) -> float:
        """The accurate criterion of a normalised stable ROM (inf where it cannot be computed)."""
        try:
            v = error_norms_between(stable, block_realisation(tf), horizon, only=criterion).value(criterion)
        except NumericalError:
            return np.inf
        return float(v) if v is not None and np.isfinite(v) else np.inf

    def accurate(genes) -> float:
        return error_of(param.transfer_function(genes))

    rng = np.random.default_rng(spec.ga.seed)
    t0 = time.perf_counter()
    ga_run = run_ga(
        BatchFitness.build(stable, param, criterion),
        initial_range(stable, param),
        spec.ga,
        rng,
        on_generation=on_generation,
    )
    ga_seconds = time.perf_counter() - t0
    ga_stable = param.transfer_function(ga_run.best)

    bt_stable = balanced_truncation(stable, order)
    hybrid_stable, refinement, rom_name, start = None, None, "ga", None
    hybrid_seconds = None

    # the baselines of the ROM's order, in normalised units: starts for IPOPT, and models the hybrid must beat
    baselines_n = {"balanced_truncation": bt_stable}
    if n_u == 0 and not target.feedthrough:
        for name, model in spec.published.items():
            tf = TransferFunction.from_coefficients(model.num, model.den)
            if tf.order == spec.order and tf.relative_degree >= 1 and np.all(tf.poles().real < 0):
                baselines_n[name] = rescale_tf(tf, 1 / target.time_scale, 1 / target.gain_scale)
    baseline_errors = {name: error_of(tf) for name, tf in baselines_n.items()}
    ga_error = error_of(ga_stable)
    if ga_error > baseline_errors["balanced_truncation"]:
        notes.append(
            f"the GA alone ({target.error_to_user(criterion, ga_error):.6g}) is worse than balanced truncation "
            f"({target.error_to_user(criterion, baseline_errors['balanced_truncation']):.6g}): the hybrid's refinement "
            "starts from the best of the GA, balanced truncation and the published ROMs of this order"
        )
    if spec.refine.enabled:
        # IPOPT from the GA's best and from each baseline of this order; the best is the hybrid
        starts = {"ga": ga_run.best}
        for name, tf in baselines_n.items():
            try:
                starts[name] = param.from_transfer_function(tf)
            except ValueError:
                pass
        runs = {}
        start_errors = {"ga": ga_error, **baseline_errors}
        best_start = min(start_errors[name] for name in starts)
        skipped_ga = start_errors["ga"] > HOPELESS * best_start
        for name, genes in starts.items():
            if start_errors[name] > HOPELESS * best_start:
                notes.append(
                    f"IPOPT was not started from {name.replace('_', ' ')}: its error is more than {HOPELESS:g}x that of the "
                    "best start, and a local method would not bring it back"
                )
                continue
            try:
                runs[name] = refine(
                    stable,
                    param,
                    genes,
                    criterion,
                    accurate,
                    spec.refine.max_iterations,
                    spec.refine.tolerance,
                    horizon,
                )
            except NumericalError as exc:
                notes.append(f"the refinement from {name} failed: {exc}")
        if runs:
            start = better_start(runs)
            refinement = runs[start]
            hybrid_seconds = ga_seconds + sum(run.seconds for run in runs.values())
            hybrid_stable = param.transfer_function(refinement.genes)
            rom_name = "hybrid"
            mags = np.abs(stable.eigenvalues)
            rom_mags = np.abs(hybrid_stable.poles())
            if np.any(rom_mags >= 0.99 * POLE_SPAN * mags.max()) or np.any(rom_mags <= 1.01 * mags.min() / POLE_SPAN):
                notes.append(
                    f"a hybrid ROM pole sits at the edge of the allowed range (within {POLE_SPAN:g}x of the HOM's slowest "
                    "and fastest poles): the criterion would push it further, towards a ROM that mimics a feedthrough"
                )
            if not refinement.success:
                notes.append(f"IPOPT returned {refinement.status}: the hybrid keeps the best point found before it")
            if start != "ga" and (
                not skipped_ga and "ga" not in runs or "ga" in runs and _beats(runs[start], runs["ga"])
            ):
                notes.append(
                    f"the refinement from {start.replace('_', ' ')} ({target.error_to_user(criterion, runs[start].error):.6g}) "
                    f"beat the one from the GA's best ({target.error_to_user(criterion, runs['ga'].error):.6g})"
                    if "ga" in runs
                    else f"the refinement from the GA's best failed; the hybrid starts from {start.replace('_', ' ')}"
                )
            # the GA's own model counts too: IPOPT starts inside its box bounds, and a GA best outside
            # them is clipped first, which can make the start (and so the refinement) worse than the GA
            candidates = {"ga": ga_error, **baseline_errors}
            models = {"ga": ga_stable, **baselines_n}
            best_baseline = min(candidates, key=candidates.get)
            if candidates[best_baseline] < refinement.error:
                # a model IPOPT could not start from (or not improve on) is the best found: it is the hybrid
                hybrid_stable, start = models[best_baseline], best_baseline
                label = "the GA's best" if best_baseline == "ga" else best_baseline.replace("_", " ")
                notes.append(
                    f"no refinement beat {label} "
                    f"({target.error_to_user(criterion, candidates[best_baseline]):.6g}): the hybrid is that model"
                )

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
            notes.append(
                f"the published model {name!r} does not keep the HOM's unstable part: time-domain errors undefined"
            )
        published[name] = {"source": model.source, "error": model.error, "criterion": model.criterion or criterion}

    # every norm of every model, once, in normalised units, then in the user's
    norms = {}
    for name, system in stable_models.items():
        if system is None:
            norms[name] = unmatched_norms(hom, user_models[name])
        else:
            norms[name] = target.norms_to_user(error_norms_between(stable, system, horizon, required=criterion))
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
        order=spec.order,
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
    )


def better_start(runs: dict) -> str:
    """The refinement the hybrid takes: the lowest error, where two are tied (within
    :data:`TIE`, the refinements' accuracy) the first of balanced truncation, the GA, then the
    published ROMs. A tie decided by rounding would pick another start on another machine."""
    preference = [k for k in ("balanced_truncation", "ga") if k in runs] + [
        k for k in runs if k not in ("balanced_truncation", "ga")
    ]
    start = preference[0]
    for name in preference[1:]:
        if _beats(runs[name], runs[start]):
            start = name
    return start


def _beats(run, other) -> bool:
    return run.error < other.error * (1 - TIE)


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
    lower, upper = np.array(lower), np.array(upper)
    if param.dc_gain is not None:
        lower, upper = lower[:-1], upper[:-1]
    return lower, upper
