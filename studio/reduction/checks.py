"""Checks on every reduction number: inequalities and second methods that must agree.

A failed check is not an exception: it is written to results.json (``checks``) and shown in
the report's summary, so a reviewer sees which number not to trust.
"""

from __future__ import annotations

import numpy as np

from studio.model.check import Check
from studio.model.peaks import PeakResolution
from studio.reduction.baselines import hankel_lower_bound
from studio.reduction.norms import ISE_AGREEMENT, Norms

SLACK = 1e-6  # relative slack of an inequality between two independently computed norms
TAIL_SHARE = 1e-6  # L1 tail beyond the horizon, relative to L1, above which the horizon is too short


def check(name: str, passed: bool | None, detail: str, model: str | None = None, value=None, limit=None) -> Check:
    """One check on the model ``model``."""
    as_float = lambda x: float(x) if x is not None else None  # noqa: E731
    return Check(name, passed, detail, model=model, value=as_float(value), limit=as_float(limit))


def peak_check(name: str, resolution: PeakResolution, model: str | None = None, unit: str = "rad/s") -> Check:
    """Two methods' estimates of one peak, each evaluated at its own frequency: failed only where a
    method's value is not reproduced there, or exceeds every value attained (value: the worst
    relative reproduction error; limit: the evaluation's accuracy)."""
    return check(name, resolution.passed, resolution.detail(unit), model, resolution.worst_reproduction,
                 resolution.accuracy)  # fmt: skip


def reduction_checks(norms: dict[str, Norms], hsv: np.ndarray | None, models: dict, n_u: int = 0) -> list[Check]:
    """sigma_{k+1} <= ||E||_inf <= ||e||_1, AB13DD and the sweep resolved, ISE by two methods, L1 tail."""
    out = []
    for name, n in norms.items():
        hinf = n.hinf if n.hinf is not None and np.isfinite(n.hinf) else None
        if hsv is not None and hinf is not None:
            k = models[name].order - n_u
            bound = hankel_lower_bound(hsv, k)
            out.append(
                check(
                    "hankel_bound",
                    bool(bound <= hinf * (1 + SLACK)),
                    f"sigma_{k + 1} = {bound:.6g} <= ||G - G_r||_inf = {hinf:.6g} (Glover)",
                    name,
                    hinf,
                    bound,
                )
            )
        if hinf is not None and n.l1 is not None:
            tail = n.l1_tail_bound or 0.0
            if tail > TAIL_SHARE * max(n.l1, hinf):
                # the L1 beyond the horizon is not known well enough for the inequality to say anything
                out.append(
                    check(
                        "hinf_below_l1",
                        None,
                        f"skipped: the L1 tail bound {tail:.3g} is not negligible against L1 = {n.l1:.6g}",
                        name,
                        hinf,
                        n.l1,
                    )
                )
            else:
                out.append(
                    check(
                        "hinf_below_l1",
                        bool(hinf <= n.l1 * (1 + SLACK) + tail),
                        f"||G - G_r||_inf = {hinf:.6g} <= ||g - g_r||_1 = {n.l1:.6g}",
                        name,
                        hinf,
                        n.l1,
                    )
                )
        if hinf is not None and n.hinf_resolution is not None:
            out.append(peak_check("hinf_two_methods", n.hinf_resolution, name))
        if n.ise is not None and n.ise_gramian is not None:
            gap = abs(n.ise - n.ise_gramian)
            scale = max(abs(n.ise), abs(n.ise_gramian), 1e-300)
            out.append(
                check(
                    "ise_two_methods",
                    bool(gap <= ISE_AGREEMENT * scale),
                    f"ISE by Gauss-Legendre quadrature {n.ise:.6g} against the Gramian c P c' {n.ise_gramian:.6g}",
                    name,
                    gap / scale,
                    ISE_AGREEMENT,
                )
            )
        if n.l1 is not None and n.l1_tail_bound is not None:
            share = n.l1_tail_bound / n.l1 if n.l1 > 0 else (0.0 if n.l1_tail_bound == 0 else np.inf)
            out.append(
                check(
                    "l1_horizon",
                    bool(share <= TAIL_SHARE),
                    f"L1 tail beyond the horizon {n.horizon:.4g} s is at most {n.l1_tail_bound:.3g} ({share:.2g} of L1)",
                    name,
                    share,
                    TAIL_SHARE,
                )
            )
    return out
