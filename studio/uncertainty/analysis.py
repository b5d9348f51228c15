"""One sample of a sweep: the perturbed plant, every fixed design checked on it.

Per design: the closed-loop poles, stability, the largest pole modulus, the modulus, delay,
gain and phase margins (:func:`studio.control.analysis.margins.analyse_loop`, on a coarser grid than a
solve's), and the step and disturbance metrics of the loop on the perturbed HOM. The metrics
come from the closed-loop transfer functions at the sampling instants (exact there for the ZOH
model; a solve's simulation also resolves the inter-sample response):

    y_m = (q^-d B T / P) y* + (A S / P) d,    u = (A T / P) y* - (A R / P) d,    y* = (Bm/Am) r.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.signal

from studio.control import polynomials as poly
from studio.control.analysis.loop_system import plant_from_polynomials, rst_loop
from studio.control.analysis.margins import analyse_loop
from studio.control.analysis.settling import settle
from studio.control.design.rst import RST
from studio.model.codec import finite_or_none
from studio.problem.schema import Problem
from studio.uncertainty.coefficients import coefficient_set
from studio.uncertainty.sampling import drawn_names

SWEEP_GRID_POINTS = 600  # margins per sample: the grid is densified around every resonance anyway
ENVELOPE_POINTS = 200
METRICS = (
    "stable",
    "max_pole_modulus",
    "modulus_margin",
    "delay_margin",
    "gain_margin",
    "phase_margin",
    "overshoot",
    "settling_time",
    "peak_u",
    "disturbance_rejection_time",
    "sup_max_db",
)
CURVES = ("plant_db", "loop_db", "loop_phase_deg", "syp_db", "sup_db", "typ_db")


@dataclass(frozen=True)
class SweepContext:
    """What every sample needs, built once from the nominal solve (plain data: cheap to ship)."""

    problem: Problem
    names: tuple[str, ...]
    controllers: dict[str, RST]
    sampling_time: float
    delay: int
    modulus_target: float
    delay_target: float
    duration: float
    reference: float
    disturbance: tuple[float, float] | None
    frequencies: np.ndarray  # the envelopes' common grid, rad/s
    noise_std: float = 0.0  # measurement noise of ``simulation``, drawn from each sample's own stream


def build_context(problem: Problem, controllers: dict[str, RST], targets: dict) -> SweepContext:
    ctl = problem.control
    assert ctl is not None and problem.uncertainty is not None  # a sweep's problem has both (checked on load)
    sim = problem.simulation
    ts = ctl.sampling_time
    nyquist = np.pi / ts
    return SweepContext(
        problem=problem,
        names=tuple(drawn_names(problem.uncertainty, coefficient_set(problem))),
        controllers=controllers,
        sampling_time=ts,
        delay=ctl.delay,
        modulus_target=targets["modulus_margin"],
        delay_target=targets["delay_margin"],
        duration=sim.duration if sim is not None else 10.0,
        reference=sim.reference if sim is not None else 1.0,
        disturbance=(sim.disturbance.time, sim.disturbance.size)
        if sim is not None and sim.disturbance is not None
        else None,
        frequencies=np.logspace(np.log10(nyquist) - 3, np.log10(nyquist), ENVELOPE_POINTS),
        noise_std=sim.noise_std if sim is not None else 0.0,
    )


def analyse_sample(
    context: SweepContext, values: np.ndarray, rng: np.random.Generator | None = None
) -> tuple[dict, dict[str, np.ndarray]]:
    """The row of one sample (``design.metric`` keys) and its curves per design (for envelopes).

    With measurement noise, ``rng`` (the sample's own stream) draws one realisation that every
    design sees, as :func:`studio.simulate.simulate` would draw it."""
    from studio.uncertainty.parameters import sampled_polynomials

    A, B = sampled_polynomials(context.problem, dict(zip(context.names, map(float, values))))
    ts, d = context.sampling_time, context.delay
    n = int(round(context.duration / ts))
    noise = rng.standard_normal(n) * context.noise_std if context.noise_std > 0 and rng is not None else np.zeros(n)
    row: dict[str, Any] = {}
    curves: dict[str, Any] = {}
    for name, ctl in context.controllers.items():
        a = analyse_loop(
            ctl.R,
            ctl.S,
            A,
            B,
            d,
            ts,
            context.modulus_target,
            context.delay_target,
            SWEEP_GRID_POINTS,
            refine_peaks=False,
        )
        row[f"{name}.stable"] = bool(a.stable)
        row[f"{name}.max_pole_modulus"] = a.max_pole_modulus
        row[f"{name}.poles"] = [[float(p.real), float(p.imag)] for p in a.poles]
        for key in ("modulus_margin", "delay_margin", "gain_margin", "phase_margin", "sup_max_db"):
            row[f"{name}.{key}"] = getattr(a, key)
        row.update({f"{name}.{k}": v for k, v in step_metrics(ctl, A, B, context, noise).items()})
        curves[name] = loop_curves(ctl, A, B, d, ts, context.frequencies)
    return row, curves


def step_metrics(ctl: RST, A, B, context: SweepContext, noise: np.ndarray | None = None) -> dict[str, float | None]:
    """Overshoot (% of the final value), settling time and disturbance rejection time (s, against
    the true steady state: :func:`studio.control.analysis.settling.settle`, noise-free) and peak |u|, at the
    sampling instants, of y + d (the noise n enters the
    measurement only: y + d gains -(q^-d B R/P) n, u gains -(A R/P) n)."""
    ts = context.sampling_time
    n = int(round(context.duration / ts))
    t = np.arange(n) * ts
    r = np.full(n, context.reference)
    y_star = scipy.signal.lfilter(ctl.Bm, ctl.Am, r)
    dist = np.zeros(n)
    if context.disturbance is not None:
        dist = np.where(t >= context.disturbance[0] - 1e-12, context.disturbance[1] * context.reference, 0.0)
    AS = poly.mul(A, ctl.S)
    BR = poly.shift(poly.mul(B, ctl.R), context.delay)
    P = poly.add(AS, BR)
    noise = np.zeros(n) if noise is None else noise
    with np.errstate(all="ignore"):
        y = scipy.signal.lfilter(poly.shift(poly.mul(B, ctl.T), context.delay), P, y_star) + scipy.signal.lfilter(
            AS, P, dist
        )
        u = scipy.signal.lfilter(poly.mul(A, ctl.T), P, y_star) - scipy.signal.lfilter(
            poly.mul(A, ctl.R), P, dist + noise
        )
        if np.any(noise):
            y = y - scipy.signal.lfilter(BR, P, noise)
    ref = context.reference
    clean = t < (context.disturbance[0] if context.disturbance is not None else np.inf)
    loop = rst_loop(ctl.R, ctl.S, ctl.T, ctl.Am, ctl.Bm, plant_from_polynomials(A, B, context.delay))
    tracking = settle(loop.tracking(), ref, ts, at_least=n)
    final = tracking.final if np.isfinite(tracking.final) and tracking.final else ref
    out = {
        "overshoot": float(max(0.0, (np.max(y[clean]) - final) / abs(final) * 100)) if ref else 0.0,
        "settling_time": tracking.time,
        "peak_u": float(np.max(np.abs(u))),
        "disturbance_rejection_time": None,
    }
    if context.disturbance is not None and context.disturbance[0] < t[-1]:
        size = context.disturbance[1] * ref
        out["disturbance_rejection_time"] = settle(loop.rejection(), size, ts, at_least=n).time
    return {k: finite_or_none(v) for k, v in out.items()}


def loop_curves(ctl: RST, A, B, d: int, ts: float, w: np.ndarray) -> np.ndarray:
    """(len(CURVES), len(w)): |G|, |L| and arg L, |Syp|, |Sup|, |Typ| on ``w``."""
    fr = lambda p: poly.frequency_response(p, w, ts)  # noqa: E731
    AS, BR = poly.mul(A, ctl.S), poly.shift(poly.mul(B, ctl.R), d)
    P = fr(poly.add(AS, BR))
    with np.errstate(all="ignore"):
        G = fr(B) / fr(A)
        L = fr(BR) / fr(AS)
        db = lambda x: 20 * np.log10(np.maximum(np.abs(x), 1e-300))  # noqa: E731
        return np.array(
            [
                db(G),
                db(L),
                np.degrees(np.unwrap(np.angle(L))),
                db(fr(AS) / P),
                db(fr(poly.mul(A, ctl.R)) / P),
                db(fr(BR) / P),
            ]
        )
