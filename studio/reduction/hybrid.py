"""The hybrid: IPOPT from the GA's best and from each baseline of the ROM's order; the best wins.

Every start is refined (a start ten times worse than the best is not: a local method would
not bring it back); the lowest refined error is the hybrid, a tie within the refinements'
accuracy going to balanced truncation, then the GA, then the published ROMs. Where no
refinement beats the GA's own model or a baseline (IPOPT starts inside its box bounds, and a
GA best outside them is clipped first), that model is the hybrid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from studio.errors import NumericalError
from studio.plant.transfer import TransferFunction
from studio.problem.schema import ReductionSpec
from studio.reduction.refine import POLE_SPAN, RefineResult, refine
from studio.reduction.setting import Setting

HOPELESS = 10.0  # a start this many times worse than the best one is not refined
TIE = 1e-9  # relative difference below which two optima found from different starts are the same


@dataclass(frozen=True)
class HybridChoice:
    """The hybrid (normalised), the refinement it came from, its start, the refinements' time."""

    model: TransferFunction | None
    refinement: RefineResult | None
    start: str | None
    seconds: float
    notes: tuple[str, ...] = ()


NO_HYBRID = HybridChoice(None, None, None, 0.0)


def choose_hybrid(
    setting: Setting, spec: ReductionSpec, ga_genes: np.ndarray, ga_model: TransferFunction, baselines: dict
) -> HybridChoice:
    """Refine from the GA's best and every baseline of the order; the hybrid and what it came from."""
    target, criterion, param = setting.target, setting.criterion, setting.param
    notes: list[str] = []
    ga_error = setting.error_of(ga_model)
    baseline_errors = {name: setting.error_of(tf) for name, tf in baselines.items()}
    if ga_error > baseline_errors["balanced_truncation"]:
        notes.append(
            f"the GA alone ({target.error_to_user(criterion, ga_error):.6g}) is worse than balanced truncation "
            f"({target.error_to_user(criterion, baseline_errors['balanced_truncation']):.6g}): the hybrid's refinement "
            "starts from the best of the GA, balanced truncation and the published ROMs of this order"
        )
    runs, skipped_ga = _refinements(setting, spec, ga_genes, ga_error, baselines, baseline_errors, notes)
    if not runs:
        return HybridChoice(None, None, None, 0.0, tuple(notes))
    start = better_start(runs)
    refinement = runs[start]
    model = param.transfer_function(refinement.genes)
    notes += _hybrid_notes(setting, runs, start, skipped_ga, model)
    # the GA's own model counts too: IPOPT starts inside its box bounds, and a GA best outside
    # them is clipped first, which can make the start (and so the refinement) worse than the GA
    candidates = {"ga": ga_error, **baseline_errors}
    models = {"ga": ga_model, **baselines}
    best_baseline = min(candidates, key=lambda name: candidates[name])
    if candidates[best_baseline] < refinement.error:
        # a model IPOPT could not start from (or not improve on) is the best found: it is the hybrid
        model, start = models[best_baseline], best_baseline
        label = "the GA's best" if best_baseline == "ga" else best_baseline.replace("_", " ")
        notes.append(
            f"no refinement beat {label} "
            f"({target.error_to_user(criterion, candidates[best_baseline]):.6g}): the hybrid is that model"
        )
    return HybridChoice(model, refinement, start, sum(run.seconds for run in runs.values()), tuple(notes))


def _refinements(setting, spec, ga_genes, ga_error, baselines, baseline_errors, notes) -> tuple[dict, bool]:
    """IPOPT from every start worth refining: (start name -> refinement, whether the GA was skipped)."""
    starts = {"ga": ga_genes}
    for name, tf in baselines.items():
        try:
            starts[name] = setting.param.from_transfer_function(tf)
        except ValueError:
            pass
    start_errors = {"ga": ga_error, **baseline_errors}
    best_start = min(start_errors[name] for name in starts)
    skipped_ga = start_errors["ga"] > HOPELESS * best_start

    def accurate(genes) -> float:
        return setting.error_of(setting.param.transfer_function(genes))

    runs = {}
    for name, genes in starts.items():
        if start_errors[name] > HOPELESS * best_start:
            notes.append(
                f"IPOPT was not started from {name.replace('_', ' ')}: its error is more than {HOPELESS:g}x that of the "
                "best start, and a local method would not bring it back"
            )
            continue
        try:
            runs[name] = refine(
                setting.stable,
                setting.param,
                genes,
                setting.criterion,
                accurate,
                spec.refine.max_iterations,
                spec.refine.tolerance,
                setting.horizon,
            )
        except NumericalError as exc:
            notes.append(f"the refinement from {name} failed: {exc}")
    return runs, skipped_ga


def _hybrid_notes(setting: Setting, runs: dict, start: str, skipped_ga: bool, model: TransferFunction) -> list[str]:
    """What a reviewer should know of the refinement the hybrid came from."""
    target, criterion = setting.target, setting.criterion
    notes: list[str] = []
    refinement = runs[start]
    mags = np.abs(setting.stable.eigenvalues)
    rom_mags = np.abs(model.poles())
    if np.any(rom_mags >= 0.99 * POLE_SPAN * mags.max()) or np.any(rom_mags <= 1.01 * mags.min() / POLE_SPAN):
        notes.append(
            f"a hybrid ROM pole sits at the edge of the allowed range (within {POLE_SPAN:g}x of the HOM's slowest "
            "and fastest poles): the criterion would push it further, towards a ROM that mimics a feedthrough"
        )
    if not refinement.success:
        notes.append(f"IPOPT returned {refinement.status}: the hybrid keeps the best point found before it")
    # what the GA's own refinement reached is left out: a local optimiser near a saddle can end
    # in another optimum under other BLAS kernels, and the note would change with it
    if start != "ga" and ("ga" in runs or not skipped_ga):
        notes.append(
            f"the hybrid is the refinement from {start.replace('_', ' ')} "
            f"({target.error_to_user(criterion, runs[start].error):.6g}), not from the GA's best"
            if "ga" in runs
            else f"the refinement from the GA's best failed; the hybrid starts from {start.replace('_', ' ')}"
        )
    return notes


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
