"""The control stage's record: :class:`studio.model.control.Control` from the stage's designs."""

from __future__ import annotations

from dataclasses import fields
from typing import Any

import numpy as np

from studio.control.analysis.margins import LoopAnalysis
from studio.control.stage import ControlResult, DesignResult
from studio.model import control as model
from studio.model.loop import Curves, Margins
from studio.model.rules import goal_met, meets

CURVE_POINTS = 400


def control_record(c: ControlResult, simulations: dict | None = None) -> model.Control:
    """The record results.json's ``control`` holds; ``simulations`` by design from :mod:`studio.simulate.stage`."""
    targets = model.Targets(**c.targets)
    sims = simulations or {}
    return model.Control(
        sampling_time=c.sampling_time,
        delay=c.delay,
        targets=targets,
        designs={name: _design(d, targets, sims.get(name)) for name, d in c.designs.items()},
    )


def _design(d: DesignResult, targets: model.Targets, simulation) -> model.Design:
    ctl = d.controller
    robust = None
    if d.robust is not None:
        r = d.robust
        robust = model.Robust(
            status=r.status,
            solver=r.solver,
            seconds=r.seconds,
            Q=r.Q,
            sup_peak_db=r.sup_peak_db,
            grid_points=r.grid_points,
            robust_over=list(r.robust_over),
        )
    synthesis = _synthesis(d.synthesis) if d.synthesis is not None else None
    return model.Design(
        kind=d.kind,
        design_model=ctl.design_model,
        R=ctl.R,
        S=ctl.S,
        T=ctl.T,
        P=ctl.P,
        Am=ctl.Am,
        Bm=ctl.Bm,
        H_S=ctl.H_S,
        H_R=ctl.H_R,
        bezout_residual=ctl.bezout_residual,
        sylvester_condition_number=ctl.condition_number,
        margins={m: margins_record(a, targets.modulus_margin, targets.delay_margin) for m, a in d.margins.items()},
        curves={m: _curves(a) for m, a in d.margins.items()},
        bezout_against=model.BezoutAgainst(**d.bezout_against) if d.bezout_against is not None else None,
        robust=robust,
        synthesis=synthesis,
        simulation=simulation or None,
        worst_case=d.worst_case,
        reduction=_reduction(d.reduction) if d.reduction is not None else None,
    )


# LoopAnalysis's fields that the record stores under another name, or judges, or leaves to
# the curves; every other field of Margins is LoopAnalysis's own, copied by name (a test
# checks that both lists cover both classes, so a new field cannot be dropped on the way)
RENAMED = {"closed_loop_poles": "poles", "closed_loop_poles_from": "poles_from"}
LISTS = ("gain_margins", "phase_crossover_frequencies", "phase_margins", "gain_crossover_frequencies")
JUDGED = ("meets_targets", "grid_points", "note", "disk_margin", "disk_margin_frequency", "disk_gain_margin",
          "disk_phase_margin")  # fmt: skip
NOT_STORED = (
    "frequencies",
    "syp",
    "sup",
    "typ",
    "loop_response",
    "sup_max_frequency",
)  # the curves hold them, decimated; the |Sup| peak's frequency is in peak_resolutions


def margins_record(a: LoopAnalysis, modulus_target: float, delay_target: float) -> Margins:
    """One loop's analysis as results.json holds it, judged against the targets."""
    ok = a.stable and a.modulus_margin is not None and a.modulus_margin >= modulus_target
    ok = ok and meets(a.delay_margin, delay_target)
    skipped = set(LISTS) | set(JUDGED) | set(RENAMED)
    copied: dict[str, Any] = {f.name: getattr(a, f.name) for f in fields(Margins) if f.name not in skipped}
    lists: dict[str, Any] = {name: np.asarray(getattr(a, name), float) if a.stable else None for name in LISTS}
    return Margins(
        **copied,
        **{name: getattr(a, source) for name, source in RENAMED.items()},
        **lists,
        meets_targets=bool(ok),
        grid_points=int(a.frequencies.size),
        note=None if a.stable else "unstable closed loop: margins are undefined",
        **disk_margins(a.disk_margin if a.stable else None, a.disk_margin_frequency),
    )


def disk_margins(alpha: float | None, frequency: float | None) -> dict:
    """The balanced disk margin alpha and what it guarantees: gains in [(2-a)/(2+a), (2+a)/(2-a)]
    and phases within +-2 atan(a/2), applied at once (Seiler, Packard, Gahinet 2020, skew 0)."""
    if alpha is None:
        return {}
    high = (2 + alpha) / (2 - alpha) if alpha < 2 else np.inf
    return {
        "disk_margin": alpha,
        "disk_margin_frequency": frequency,
        "disk_gain_margin": np.array([(2 - alpha) / (2 + alpha) if alpha < 2 else 0.0, high]),
        "disk_phase_margin": float(np.degrees(2 * np.arctan(alpha / 2))),
    }


def _curves(a: LoopAnalysis) -> Curves:
    """The analysis grid's curves at CURVE_POINTS frequencies evenly spread over its indices,
    plus the peak of |Syp| (the modulus margin's point), |Sup| and |Typ| with a neighbour on each
    side: an index-uniform subset of a grid packed at the resonances would step over them."""
    n = a.frequencies.size
    peaks = [int(np.argmax(np.nan_to_num(x, nan=-np.inf))) for x in (a.syp, a.sup, a.typ)]
    near = np.clip(np.add.outer(peaks, [-1, 0, 1]).ravel(), 0, n - 1)
    idx = np.unique(np.concatenate([np.linspace(0, n - 1, CURVE_POINTS).astype(int), near]))
    db = lambda x: 20 * np.log10(np.maximum(x[idx], 1e-300))  # noqa: E731
    L = a.loop_response[idx] if a.loop_response is not None else None
    return Curves(
        w=a.frequencies[idx],
        syp_db=db(a.syp),
        sup_db=db(a.sup),
        typ_db=db(a.typ),
        loop_re=L.real if L is not None else None,
        loop_im=L.imag if L is not None else None,
    )


def _synthesis(summary: dict) -> model.Synthesis:
    from studio.control.synthesis.inner import OBJECTIVE_UNITS
    from studio.control.synthesis.synthesis_scores import trade_off
    from studio.model.codec import finite_or_none, plain

    r = summary["result"]
    feasible = sum(o.q is not None for o in r.outcomes)
    return model.Synthesis(
        objective=r.data.objective,
        objective_value=finite_or_none(r.objective),
        objective_unit=OBJECTIVE_UNITS[r.data.objective],
        goals=plain(summary["goals"]),
        robust_over=list(summary["robust_over"]),
        natural_frequency=r.candidate.natural_frequency,
        damping=r.candidate.damping,
        auxiliary=r.candidate.auxiliary,
        fir_length=r.fir_length,
        Q=r.q,
        scores=plain(summary["scores"]),
        scenarios=plain(summary["scenarios"]),
        scenario_bound=plain(summary["bound"]),
        search={
            "candidates": len(r.outcomes),
            "feasible": feasible,
            "seconds": r.search_seconds,
            "trade_off": plain(trade_off(r)),
        },
        seconds=r.seconds,
        grid_points=r.grid_points,
        worst_scenario=plain(summary["worst_scenario"]),
        validation=summary.get("validation"),
        certificate=summary.get("certificate"),
        template_peaks=plain(summary.get("template_peaks")) or None,
        time_measures=plain(summary.get("time_measures")),
        worst_scenario_curves=_curves(summary["worst_analysis"]) if summary.get("worst_analysis") is not None else None,
        outcome="met" if all(goal_met(v) for sc in summary["scores"].values() for v in sc.values()) else "not_found",
    )


def _reduction(summary: dict) -> model.ControllerReduction:
    from studio.model.codec import plain

    return model.ControllerReduction(**{k: plain(v) if isinstance(v, (dict, list, tuple)) else v
                                        for k, v in summary.items()})  # fmt: skip
