"""The reduction stage laid out under the public ``reduction`` key of results.json."""

from __future__ import annotations

from studio.reduction.stage import Reduction


def reduction_results(r: Reduction) -> dict:
    out = {
        "criterion": r.criterion,
        "order": r.order,
        "rom": r.rom_name,
        "ga": {
            **_model(r.ga),
            "seconds": r.ga.seconds,
            "evaluations": r.ga_run.evaluations,
            "generations": r.ga_run.generations,
            "stop_reason": r.ga_run.stop_reason,
            "history": {"best": r.ga_run.history_best, "mean": r.ga_run.history_mean},
        },
        "baselines": {name: _model(m) for name, m in r.baselines.items()},
        "lower_bound": r.lower_bound,
        "gap": r.gap,
        "norms": {name: _norms(n) for name, n in r.norms.items()},
        "notes": list(r.notes),
        "checks": list(r.checks),
        "unstable_order": r.unstable_order,
        "normalisation": {"time_scale": r.time_scale, "gain_scale": r.gain_scale},
    }
    if r.hybrid is not None:
        ref = r.refinement
        out["hybrid"] = {
            **_model(r.hybrid),
            "seconds": r.hybrid.seconds,
            "ipopt": {
                "status": ref.status,
                "success": ref.success,
                "iterations": ref.iterations,
                "rounds": ref.rounds,
                "seconds": ref.seconds,
                "history": list(ref.history),
            },
            "gradient_norm": ref.gradient_norm,
            "start": r.hybrid_start,
            "improvement_over_ga": (r.ga.error - r.hybrid.error) / r.ga.error if r.ga.error else None,
        }
    for name, info in r.published.items():
        entry = out["baselines"][name]
        entry["source"] = info["source"]
        entry["published_error"] = info["error"]
        entry["published_criterion"] = info["criterion"]
        if info["error"] is not None and info["criterion"] == r.criterion and entry["error"] is not None:
            entry["relative_difference"] = (entry["error"] - info["error"]) / abs(info["error"])
    return out


def _model(m) -> dict:
    return {"num": m.tf.num, "den": m.tf.den, "error": m.error}


def _norms(n) -> dict:
    return {
        "l1": n.l1,
        "ise": n.ise,
        "h2": n.h2,
        "hinf": n.hinf,
        "hinf_frequency": n.hinf_frequency,
        "steady_state_error": n.steady_state_error,
        "l1_tail_bound": n.l1_tail_bound,
        "horizon": n.horizon,
        "zero_crossings": n.zero_crossings,
        "ise_gramian": n.ise_gramian,
        "hinf_sweep": n.hinf_sweep,
    }
