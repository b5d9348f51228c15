"""The reduction stage's record: :class:`studio.model.reduction.Reduction` from the stage's run."""

from __future__ import annotations

import numpy as np

from studio.model import reduction as model
from studio.plant.discrete import DiscretePlant
from studio.reduction.orders import OrderedRun
from studio.reduction.stage import ReductionRun


def reduction_record(
    r: ReductionRun, notes: tuple[str, ...] = (), ordered: OrderedRun | None = None
) -> model.Reduction:
    """The record results.json's ``reduction`` holds; ``notes`` are appended to the stage's own;
    ``ordered`` (a reduction at several orders) adds the error-against-order table."""
    run = r.ga_run
    ts = r.ga.tf.sampling_time if isinstance(r.ga.tf, DiscretePlant) else None
    num, den = _coefficients(r.ga.tf)
    ga = model.GaModel(
        sampling_time=ts,
        num=num,
        den=den,
        error=r.ga.error,
        seconds=r.ga.seconds,
        evaluations=run.evaluations,
        generations=run.generations,
        stop_reason=run.stop_reason,
        history=model.History(run.history_best, run.history_mean),
    )
    baselines = {}
    for name, m in r.baselines.items():
        info = r.published.get(name)
        extra = {}
        if info is not None:
            extra = {
                "source": info["source"],
                "published_error": info["error"],
                "published_criterion": info["criterion"],
            }
            if info["error"] is not None and info["criterion"] == r.criterion and m.error is not None:
                extra["relative_difference"] = (m.error - info["error"]) / abs(info["error"])
        num, den = _coefficients(m.tf)
        baselines[name] = model.Baseline(num=num, den=den, error=m.error, sampling_time=ts, **extra)
    hybrid = None
    if r.hybrid is not None:
        ref = r.refinement
        assert ref is not None  # a hybrid is a refinement's outcome
        num, den = _coefficients(r.hybrid.tf)
        hybrid = model.HybridModel(
            sampling_time=ts,
            num=num,
            den=den,
            error=r.hybrid.error,
            seconds=r.hybrid.seconds,
            ipopt=model.Ipopt(
                ref.status, ref.success, ref.iterations, ref.rounds, ref.seconds, np.asarray(ref.history, float)
            ),
            gradient_norm=ref.gradient_norm,
            start=r.hybrid_start,
            improvement_over_ga=(r.ga.error - r.hybrid.error) / r.ga.error
            if r.ga.error and r.hybrid.error is not None
            else None,
        )
    return model.Reduction(
        criterion=r.criterion,
        order=r.order,
        rom_name=r.rom_name,
        ga=ga,
        baselines=baselines,
        lower_bound=r.lower_bound,
        gap=r.gap,
        norms=dict(r.norms),
        notes=tuple(r.notes) + tuple(notes),
        checks=tuple(r.checks),
        unstable_order=r.unstable_order,
        normalisation=model.Normalisation(r.time_scale, r.gain_scale),
        hybrid=hybrid,
        orders=ordered.trials if ordered is not None else None,
        tolerance=ordered.tolerance if ordered is not None else None,
    )


def _coefficients(tf) -> tuple[np.ndarray, np.ndarray]:
    """A ROM's num/den (a discrete ROM's in descending powers of z; a ROM is never above the order
    whose coefficients are formed)."""
    num, den = tf.num, tf.den
    assert num is not None and den is not None  # ROMs are of low order
    return num, den
