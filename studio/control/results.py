"""The control stage's record: :class:`studio.model.control.Control` from the stage's designs."""

from __future__ import annotations

import numpy as np

from studio.control.margins import LoopAnalysis
from studio.control.stage import ControlResult, DesignResult
from studio.model import control as model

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
        robust = model.Robust(status=r.status, solver=r.solver, seconds=r.seconds, Q=r.Q, sup_peak_db=r.sup_peak_db,
                              grid_points=r.grid_points)
    return model.Design(
        kind=d.kind, design_model=ctl.design_model, R=ctl.R, S=ctl.S, T=ctl.T, P=ctl.P, Am=ctl.Am, Bm=ctl.Bm,
        H_S=ctl.H_S, H_R=ctl.H_R, bezout_residual=ctl.bezout_residual, sylvester_condition_number=ctl.condition_number,
        margins={m: margins_record(a, targets.modulus_margin, targets.delay_margin) for m, a in d.margins.items()},
        curves={m: _curves(a) for m, a in d.margins.items()},
        bezout_against=model.BezoutAgainst(**d.bezout_against) if d.bezout_against is not None else None,
        robust=robust,
        simulation=simulation or None,
    )


def margins_record(a: LoopAnalysis, modulus_target: float, delay_target: float) -> model.Margins:
    """One loop's analysis as results.json holds it, judged against the targets."""
    ok = a.stable and a.modulus_margin is not None and a.modulus_margin >= modulus_target
    ok = ok and a.delay_margin is not None and a.delay_margin >= delay_target * (1 - 1e-9)
    return model.Margins(
        stable=a.stable,
        max_pole_modulus=a.max_pole_modulus,
        closed_loop_poles=a.poles,
        modulus_margin=a.modulus_margin,
        modulus_margin_frequency=a.modulus_margin_frequency,
        delay_margin=a.delay_margin,
        delay_margin_samples=a.delay_margin_samples,
        gain_margin=a.gain_margin,
        gain_margin_frequency=a.gain_margin_frequency,
        phase_margin=a.phase_margin,
        phase_margin_frequency=a.phase_margin_frequency,
        syp_max_db=a.syp_max_db,
        sup_max_db=a.sup_max_db,
        typ_max_db=a.typ_max_db,
        modulus_template_ok=a.modulus_template_ok,
        delay_template_ok=a.delay_template_ok,
        meets_targets=bool(ok),
        grid_points=int(a.frequencies.size),
        note=None if a.stable else "unstable closed loop: margins are undefined",
        gain_margins=np.asarray(a.gain_margins, float) if a.stable else None,
        phase_crossover_frequencies=np.asarray(a.phase_crossover_frequencies, float) if a.stable else None,
        phase_margins=np.asarray(a.phase_margins, float) if a.stable else None,
        gain_crossover_frequencies=np.asarray(a.gain_crossover_frequencies, float) if a.stable else None,
        closed_loop_poles_from=a.poles_from,
    )


def _curves(a: LoopAnalysis) -> model.Curves:
    idx = np.unique(np.linspace(0, a.frequencies.size - 1, CURVE_POINTS).astype(int))
    db = lambda x: 20 * np.log10(np.maximum(x[idx], 1e-300))  # noqa: E731
    return model.Curves(w=a.frequencies[idx], syp_db=db(a.syp), sup_db=db(a.sup), typ_db=db(a.typ))
