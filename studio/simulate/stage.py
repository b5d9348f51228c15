"""The simulation stage: every design's closed loop on the HOM and the ROM, without and with
the output disturbance, as :class:`studio.model.control.SimulationRun` records; the settling
and rejection times from each loop's sampled state space, to its true steady state."""

from __future__ import annotations

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.loop_system import plant_matrices, rst_loop
from studio.control.analysis.settling import SETTLING_BAND, Settling, settle
from studio.control.design.rst import RST
from studio.control.stage import Models
from studio.control.synthesis.time_goals import disturbance_system, peak_settling
from studio.model.simulation import Metrics as MetricsRecord
from studio.model.simulation import SimulationRun
from studio.problem.schema import SimulationSpec
from studio.simulate.closed_loop import Metrics, Simulation, metrics, simulate


def simulate_designs(
    controllers: dict[str, RST], models: Models, spec: SimulationSpec, ts: float, delay: int, rng: np.random.Generator
) -> dict[str, dict[str, dict[str, SimulationRun]]]:
    """design -> model -> scenario -> run, the designs in the order given (they share ``rng``)."""
    return {name: _runs(ctl, models, spec, ts, delay, rng) for name, ctl in controllers.items()}


def _runs(ctl: RST, models: Models, sim: SimulationSpec, ts: float, delay: int, rng) -> dict:
    out = {}
    plants = {"hom": (models.hom, models.plant_delay)}
    if models.rom is not None:
        plants["rom"] = (models.rom, models.plant_delay)
    plants |= {name: (member.plant, member.delay) for name, member in models.family.items()}
    for model, (plant, plant_delay) in plants.items():
        loop = rst_loop(ctl.R, ctl.S, ctl.T, ctl.Am, ctl.Bm, _sampled_plant(models, model, delay))
        window = int(round(sim.duration / ts))
        tracking = settle(loop.tracking(), sim.reference, ts, at_least=window)
        rejection, denominator = None, None
        through = sim.disturbance.through if sim.disturbance is not None else "output"
        if sim.disturbance is not None:
            rejection = settle(loop.rejection(), sim.disturbance.size * sim.reference, ts, at_least=window)
            if through == "plant_denominator":  # within 2 % of the effect's peak: a step through 1/A is no size
                denominator, polynomials = _denominator(models, model)
                rejection = _through_denominator(loop, ctl, polynomials, delay, ts)
        runs = {}
        scenarios: dict[str, tuple[float, float] | None] = {"nominal": None}
        if sim.disturbance is not None:
            scenarios["disturbed"] = (sim.disturbance.time, sim.disturbance.size)
        for scenario, disturbance in scenarios.items():
            s = simulate(
                ctl,
                plant,
                ts,
                sim.duration,
                sim.reference,
                disturbance,
                sim.noise_std,
                rng,
                delay,
                outputs=models.outputs if model == "hom" else None,
                plant_delay=plant_delay,
                disturbance_filter=denominator,
            )
            m = metrics(s, disturbance[0] if disturbance else None, ts, tracking, rejection if disturbance else None)
            runs[scenario] = run_record(s, m)
        out[model] = runs
    return out


def _through_denominator(loop, ctl: RST, polynomials, delay: int, ts: float) -> Settling:
    """The rejection of a step through 1/A, within 2 % of its peak effect (a model without coefficients: none)."""
    if polynomials is None:
        reason = "a step through 1/A is settled on models with coefficients only"
        return Settling(None, float("nan"), 0.0, 0.0, reason, np.empty(0))
    system = disturbance_system(loop, ctl.R, ctl.S, polynomials, delay, "plant_denominator")
    return peak_settling(system, ts, SETTLING_BAND)


def _denominator(models: Models, model: str) -> tuple[np.ndarray, tuple | None]:
    """The model's sampled A (ascending q^-1) and its (A, B) where it has coefficients; without them, A
    from the sampled state matrix's eigenvalues and None."""
    g = _sampled(models, model)
    if g.num is not None and g.den is not None:
        A, B = poly.plant_polynomials(g)
        return A, (A, B)
    return np.real(np.poly(np.linalg.eigvals(g.ss.matrices[0]))), None


def _sampled(models: Models, model: str):
    g = {"hom": models.hom_d, "rom": models.rom_d}[model] if model in ("hom", "rom") else models.family[model].sampled
    assert g is not None
    return g


def _sampled_plant(models: Models, model: str, delay: int) -> tuple:
    """The model's sampled state space (its own delays, and ``delay`` more samples)."""
    g = _sampled(models, model)
    return plant_matrices(g.ss if g.ss is not None else poly.plant_polynomials(g), delay)


def run_record(s: Simulation, m: Metrics) -> SimulationRun:
    """One simulation as results.json holds it."""
    return SimulationRun(
        metrics=MetricsRecord(
            settling_time=m.settling_time,
            overshoot=m.overshoot,
            steady_state_error=m.steady_state_error,
            final_error=m.final_error,
            disturbance_rejection_time=m.disturbance_rejection_time,
            peak_u=m.peak_u,
            intersample_ripple=m.intersample_ripple,
            settling_note=m.settling_note,
            rejection_note=m.rejection_note,
            final_value=m.final_value,
        ),
        signals={
            "t": s.t,
            "y": s.y,
            "u": s.u,
            "error": s.reference - s.y,
            "t_samples": s.t_samples,
            "y_samples": s.y_samples,
            "y_star": s.y_star,
            **dict(s.extra.items()),
        },
    )
