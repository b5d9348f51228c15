"""The control stage's self-checks: disk margins against their bound, synthesis goals and
certificates, reductions' margins and baselines (one :class:`studio.model.check.Check` each)."""

from __future__ import annotations

from studio.model.check import Check
from studio.reduction.checks import peak_check


def control_checks(control) -> list[Check]:
    """Each stable loop's disk margin against the bound its modulus margin implies
    (|S - T|/2 = |S - 1/2| <= 1/dM + 1/2, so alpha >= 2 dM/(2 + dM)), the |Syp| and |Sup| peaks by
    two methods, and each synthesis's goals."""
    out = []
    for name, d in control.designs.items():
        for model, m in d.margins.items():
            for kind, resolution in (m.peak_resolutions or {}).items():
                out.append(peak_check(f"{kind}_peak_two_methods", resolution, f"{name}.{model}"))
            if m.disk_margin is None or m.modulus_margin is None:
                continue
            bound = 2 * m.modulus_margin / (2 + m.modulus_margin)
            out.append(
                Check(
                    "disk_margin_bound",
                    bool(m.disk_margin >= bound * (1 - 1e-9)),
                    f"disk margin {m.disk_margin:.6g} against 2 dM/(2 + dM) = {bound:.6g} (dM = {m.modulus_margin:.6g})",
                    model=f"{name}.{model}",
                    value=m.disk_margin,
                    limit=bound,
                )
            )
        if d.synthesis is not None:
            lowest = min(
                ((v, f"{model} {goal}") for model, sc in d.synthesis.scores.items() for goal, v in sc.items()),
                default=(None, ""),
            )
            out.append(
                Check(
                    "synthesis_goals",
                    d.synthesis.all_goals_met,
                    f"the lowest goal score (achieved/required) is {lowest[1]}'s",
                    model=name,
                    value=lowest[0],
                    limit=1.0,
                )
            )
            certificate = d.synthesis.certificate
            if certificate is not None:
                out.append(Check("synthesis_certificate", bool(certificate["certified"]), certificate["statement"],
                                 model=name))  # fmt: skip
        if d.reduction is not None:
            out += _reduction_checks(name, d.reduction)
    return out


def _reduction_checks(name: str, r) -> list[Check]:
    """A reduced design keeps its margins on every model, and no baseline that does is closer."""
    keep = r.keep
    out = [
        Check(
            "reduction_keep",
            bool(r.meets_keep),
            f"degree {r.order}: stable with ΔM >= {keep['modulus_margin']:.6g} and Δτ >= {keep['delay_margin']:.6g} s "
            f"on {', '.join(r.robust_over)} (exact loop analysis)",
            model=name,
        )
    ]
    rivals = {k: b["criterion_value"] for k, b in r.baselines.items() if b.get("available") and b["meets_keep"]}
    if rivals and r.meets_keep:
        best = min(rivals, key=lambda k: rivals[k])
        out.append(
            Check(
                "reduction_beats_baselines",
                bool(r.criterion_value <= rivals[best] * (1 + 1e-9)),
                f"criterion {r.criterion_value:.6g} against the best baseline that keeps the margins ({best}, "
                f"{rivals[best]:.6g})",
                model=name,
                value=r.criterion_value,
                limit=rivals[best],
            )
        )
    return out
