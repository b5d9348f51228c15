"""Reduction at several orders: the error-against-order table, and the order an error budget
chooses (``reduction.order: auto`` with ``tolerance``, or ``reduction.orders``)."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from studio.model.reduction import OrderTrial
from studio.plant.realisation import block_realisation, stable_split
from studio.plant.transfer import TransferFunction
from studio.problem.schema import ReductionSpec
from studio.reduction.checks import check
from studio.reduction.norms import error_norms_between
from studio.reduction.stage import BOUNDED_BY_HSV, ReductionRun, reduce_model


@dataclass(frozen=True)
class OrderedRun:
    """The run at the order kept, every order's row, and the absolute budget (auto's)."""

    run: ReductionRun
    trials: tuple[OrderTrial, ...]
    tolerance: float | None
    met: bool | None  # auto: whether the order kept meets the budget


def absolute_tolerance(spec: ReductionSpec, hom: TransferFunction) -> float | None:
    """``tolerance`` in the criterion's units: a relative one times the norm of the HOM's stable
    part (the part every ROM approximates; an unstable part is kept exactly)."""
    if spec.tolerance is None:
        return None
    if isinstance(spec.tolerance, float | int):
        return float(spec.tolerance)
    stable = stable_split(hom).stable
    zero = block_realisation(TransferFunction.from_coefficients([0.0], [1.0, 1.0]))
    norm = error_norms_between(stable, zero, only=spec.criterion).value(spec.criterion)
    assert norm is not None  # the criterion alone raises where it cannot be computed
    return float(spec.tolerance.relative * norm)


def reduce_at_orders(
    hom,
    hsv: np.ndarray | None,
    spec: ReductionSpec,
    unstable_order: int,
    on_generation=None,
    reducer: Callable[..., ReductionRun] = reduce_model,
    budget: float | None = None,
) -> OrderedRun:
    """Reduce at each candidate order (each its own GA + IPOPT, the spec's settings); ``auto``
    stops at the first order whose error meets the budget and keeps it (else the last tried).

    ``reducer`` reduces ``hom`` at one order (:func:`~studio.reduction.stage.reduce_model` for a
    continuous plant, :func:`~studio.reduction.discrete_stage.reduce_discrete` for a discrete one);
    ``budget`` is the absolute tolerance where the caller computed it (default
    :func:`absolute_tolerance`, continuous)."""
    if budget is None:
        budget = absolute_tolerance(spec, hom)
    runs: dict[int, ReductionRun] = {}
    trials = []
    previous = None
    for order in spec.candidate_orders(hom.order, unstable_order):
        t0 = time.perf_counter()
        one = spec.model_copy(update={"order": order, "orders": None, "tolerance": None})
        run = reducer(hom, hsv, one, on_generation, previous)
        previous = run.stable_rom
        runs[order] = run
        trials.append(_trial(run, hsv, order - unstable_order, time.perf_counter() - t0))
        error = _error(run)
        if budget is not None and error is not None and error <= budget:
            break
    if spec.order != "auto":
        return OrderedRun(runs[int(spec.order)], tuple(trials), None, None)
    assert budget is not None  # auto has a tolerance (the schema says so)
    meets = [k for k, r in runs.items() if (e := _error(r)) is not None and e <= budget]
    kept = meets[0] if meets else max(runs)
    error = _error(runs[kept])
    said = (
        f"order: auto kept order {kept}, the smallest whose {spec.criterion.upper()} error {error:.6g} meets the "
        f"budget {budget:.6g}" if meets
        else f"order: auto found no order up to {kept} whose {spec.criterion.upper()} error meets the budget "
        f"{budget:.6g}: order {kept} is kept (error {error if error is not None else float('nan'):.6g})"
    )  # fmt: skip
    verdict = check("order_budget", bool(meets), said, value=error, limit=budget)
    run = replace(runs[kept], notes=(*runs[kept].notes, said), checks=(*runs[kept].checks, verdict))
    return OrderedRun(run, tuple(trials), budget, bool(meets))


def _error(run: ReductionRun) -> float | None:
    return (run.hybrid or run.ga).error


def _trial(run: ReductionRun, hsv: np.ndarray | None, stable_order: int, seconds: float) -> OrderTrial:
    upper = None
    if hsv is not None and run.criterion == "hinf":
        upper = float(2 * np.sum(hsv[stable_order:]))  # Enns, Glover: ‖G − G_bt‖∞ ≤ 2 Σ_{k>r} σ_k
    return OrderTrial(
        order=run.order,
        hybrid=run.hybrid.error if run.hybrid is not None else None,
        ga=run.ga.error,
        balanced_truncation=run.baselines["balanced_truncation"].error,
        lower_bound=run.lower_bound if run.criterion in BOUNDED_BY_HSV else None,
        upper_bound=upper,
        seconds=seconds,
    )
