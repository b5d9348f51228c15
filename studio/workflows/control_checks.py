"""The control stage's self-checks: disk margins against their bound, synthesis goals and
certificates, reductions' margins and baselines (one :class:`studio.model.check.Check` each)."""

from __future__ import annotations

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.margins import slowest_pole
from studio.control.analysis.settling import SETTLING_BAND
from studio.model.check import Check
from studio.reduction.checks import peak_check


def control_checks(control) -> list[Check]:
    """Each stable loop's disk margin against the bound its modulus margin implies
    (|S - T|/2 = |S - 1/2| <= 1/dM + 1/2, so alpha >= 2 dM/(2 + dM)), the |Syp| and |Sup| peaks by
    two methods, integral action kept, and each synthesis's goals."""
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
        out += _integral_action_checks(name, d, control.sampling_time)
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


CANCELLATION = 0.05  # |1 - p| of a slow closed-loop pole p near the integrator's z = 1


def _integral_action_checks(name: str, d, sampling_time: float) -> list[Check]:
    """A design with an integrator in S keeps its integral action on each model: failed where the
    slowest closed-loop pole p lies within :data:`CANCELLATION` of z = 1 and its mode, a p^k in the
    unit output-disturbance response, is above the 2 % band (|a| > SETTLING_BAND): the root locus
    of a near-cancelled integrator traps a pole between z = 1 and R's zero there, and the output
    then returns to its final value with that pole's time constant. A slow pole the response does
    not hold (a plant pole the design keeps, which Syp cancels) is not that."""
    S, R = np.asarray(d.S, float), np.asarray(d.R, float)
    if abs(poly.at_one(S)) > 1e-9 * float(np.sum(np.abs(S))):
        return []
    out = []
    for model, m in d.margins.items():
        pole, tau, _ = slowest_pole(m.closed_loop_poles, sampling_time) if m.stable else (None, None, None)
        amplitude = m.slowest_mode_amplitude
        if pole is None or tau is None or amplitude is None:
            continue
        cancelled = abs(1 - pole) < CANCELLATION and amplitude > SETTLING_BAND
        said = (
            f"slowest closed-loop pole z = {_z(pole)} (τ = {tau:.4g} s), its mode {amplitude:.3g} of a unit "
            "output-disturbance step"
        )
        if cancelled:
            said += (
                f": the integral action is nearly cancelled (R(1) = {poly.at_one(R):.3g}), the output returns with τ"
            )
        out.append(Check("integral_action", not cancelled, said, model=f"{name}.{model}", value=amplitude,
                         limit=SETTLING_BAND))  # fmt: skip
    return out


def _time_domain_keep(r) -> str:
    """The reduction's rejection-time bounds and integral gain, as the check's detail says them."""
    keep = r.keep
    limits = {m: t for m, t in (keep.get("rejection_time") or {}).items() if t is not None}
    said = ""
    if limits:
        got = {m: (r.margins.get(m) or {}).get("rejection_time") for m in limits}
        said += "; disturbance rejection " + ", ".join(
            f"{'not settled' if got[m] is None else f'{got[m]:.4g} s'} <= {t:.4g} s on {m}" for m, t in limits.items()
        )
    if keep.get("integral_gain") is not None and r.integral_gain is not None:
        said += (f"; integral gain {r.integral_gain:.4g} within {keep['integral_tolerance']:.0%} of the full "
                 f"design's {keep['integral_gain']:.4g}")  # fmt: skip
    return said


def _z(z: complex) -> str:
    return f"{z.real:.6g}" if abs(z.imag) < 1e-12 else f"{z.real:.6g} {'+' if z.imag >= 0 else '-'} {abs(z.imag):.4g}j"


def _reduction_checks(name: str, r) -> list[Check]:
    """A reduced design keeps its margins on every model, and no baseline that does is closer."""
    keep = r.keep
    out = [
        Check(
            "reduction_keep",
            bool(r.meets_keep),
            f"degree {r.order}: stable with ΔM >= {keep['modulus_margin']:.6g} and Δτ >= {keep['delay_margin']:.6g} s "
            f"on {', '.join(r.robust_over)} (exact loop analysis)" + _time_domain_keep(r),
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
