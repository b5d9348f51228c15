"""Time-domain goals of a synthesis: the reference step's settling and overshoot, the output
disturbance's rejection, on each model's own loop (at the sampling instants).

* settling time: the reference step's last exit from ±``settling_band`` of the step about its
  final value (:func:`studio.control.analysis.settling.settle`, against the true steady state);
* overshoot: (max y - y_inf) / |y_inf|, a fraction, to within 1e-4 (the response is computed until
  no later sample can be further from y_inf);
* rejection time: the last exit of a unit step disturbance's effect on y from ±10 % of its
  peak deviation about its final value. ``through: output`` adds the step to the output
  (y + d = Syp d); ``plant_denominator`` filters it by 1/A first, as an identified ARX model's
  noise enters (y = Syp d / A = S d / P on a model with coefficients).

These goals are not convex: the search keeps the candidates that meet them on the design model
and on every named model of ``robust_over`` (scenario plants are scored on the chosen design).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.loop_system import _observable, padded, plant_matrices, rst_loop
from studio.control.analysis.settling import Settling, StepSystem, last_exit, settle

REJECTION_SHARE = 0.1  # the disturbance's effect within this share of its peak
TAIL_BAND = 0.01  # the responses are computed until every later sample is within this of the step
OVERSHOOT_RESOLUTION = 1e-4  # of the final value: no later sample exceeds the horizon's by more than this
TIME_GOALS = ("settling_time", "overshoot", "rejection_time")


@dataclass(frozen=True)
class TimeGoals:
    """The time-domain goals (None: not asked) and how the disturbance enters."""

    settling_time: float | None = None  # s
    settling_band: float = 0.1
    overshoot: float | None = None  # a fraction
    rejection_time: float | None = None  # s
    through: str = "output"  # or "plant_denominator"
    Am: np.ndarray = field(default_factory=lambda: np.ones(1))  # the reference model
    Bm: np.ndarray = field(default_factory=lambda: np.ones(1))

    def asked(self) -> dict[str, float]:
        """The goals set, by name."""
        return {g: v for g in TIME_GOALS if (v := getattr(self, g)) is not None}


@dataclass(frozen=True)
class StepMetrics:
    """One loop's time-domain measures (None: not settled, or an unstable loop)."""

    settling_time: float | None
    overshoot: float | None
    rejection_time: float | None


def step_metrics(R, S, T, plant, delay: int, ts: float, goals: TimeGoals) -> StepMetrics:
    """The measures ``goals`` asks for on the loop of (R, S, T) and ``plant`` ((A, B) or a sampled state space)."""
    asked = goals.asked()
    loop = rst_loop(R, S, T, goals.Am, goals.Bm, plant_matrices(plant, delay))
    settling = overshoot = rejection = None
    if "settling_time" in asked or "overshoot" in asked:
        band = min(goals.settling_band, TAIL_BAND, OVERSHOOT_RESOLUTION if "overshoot" in asked else 1.0)
        tracked = settle(loop.tracking(), 1.0, ts, band=band)
        if tracked.reason is None:
            t = np.arange(tracked.samples.size) * ts
            settling = last_exit(t, tracked.samples - tracked.final, goals.settling_band)
            if tracked.final != 0:
                overshoot = max(0.0, float((np.max(tracked.samples) - tracked.final) / abs(tracked.final)))
    if "rejection_time" in asked:
        rejection = peak_settling(disturbance_system(loop, R, S, plant, delay, goals.through), ts).time
    return StepMetrics(settling, overshoot, rejection)


def disturbance_system(loop, R, S, plant, delay: int, through: str) -> StepSystem:
    """The unit disturbance step's way to the output: y + d (``loop.rejection()``), or through 1/A.

    For 1/A the plant is realised in observable form, where q^-d B/A and 1/A share their states
    and their output row: the step enters the plant's states by 1/A's input vector and the output
    by its feedthrough 1, so the system is minimal (an integrating A cancels in S/P, it is not a
    mode of the realisation).
    """
    if through == "output":
        return loop.rejection()
    A, B = plant  # the caller passes coefficients for this path
    Bd, A = poly.shift(np.asarray(B, float), delay), np.asarray(A, float)
    F, b_u, c, d_u = _observable(*padded(Bd, A))
    _, b_e, _, d_e = _observable(*padded(np.ones(1), A))
    shaped = rst_loop(R, S, [0.0], [1.0], [1.0], (F, b_u.reshape(-1, 1), c.reshape(1, -1), d_u))
    into_states = np.zeros(shaped.M.shape[0])
    into_states[: F.shape[0]] = b_e
    return StepSystem(shaped.M, into_states + d_e * shaped.N[:, 1], shaped.C, float(d_e * shaped.D[1]))


def peak_settling(system: StepSystem, ts: float, share: float = REJECTION_SHARE) -> Settling:
    """The unit step's settling within ``share`` of its peak deviation about its final value.

    The band is first ``share`` of the peak over a first stretch; the response is then computed
    until a bound puts every later sample inside it. The peak over that horizon is at least the
    first one, so its own band is at least as wide and the last exit from it is final too.
    """
    if system.M.size and np.max(np.abs(np.linalg.eigvals(system.M))) >= 1:
        return settle(system, 1.0, ts)  # says unstable
    first, _ = system.response(FIRST_STRETCH)
    band = share * float(np.max(np.abs(first - system.final)))
    if band <= 0:
        return Settling(0.0, system.final, 0.0, 0.0, None, first)
    s = settle(system, 1.0, ts, band=band)
    if s.reason is not None:
        return s
    deviation = s.samples - s.final
    width = share * float(np.max(np.abs(deviation)))
    exit_time = last_exit(np.arange(deviation.size) * ts, deviation, width)
    return Settling(exit_time, s.final, width, s.horizon, None, s.samples)


FIRST_STRETCH = 512  # samples the peak is first taken over


def time_scores(metrics: StepMetrics, goals: TimeGoals) -> dict[str, float]:
    """required/achieved for each goal asked (>= 1 met; 0 where not settled; 1e6 where achieved is 0)."""
    out = {}
    for goal, required in goals.asked().items():
        achieved = getattr(metrics, goal)
        if achieved is None:
            out[goal] = 0.0
        elif achieved <= 0:
            out[goal] = 1e6
        else:
            out[goal] = float(min(required / achieved, 1e6))
    return out


def worst_time_score(R, S, T, plants: dict, delay: int, ts: float, goals: TimeGoals) -> tuple[float, str, str, float]:
    """(score, goal, model, achieved) of the lowest time score over ``plants`` (name -> plant)."""
    worst = (np.inf, "", "", np.nan)
    for name, plant in plants.items():
        m = step_metrics(R, S, T, plant, delay, ts, goals)
        for goal, score in time_scores(m, goals).items():
            if score < worst[0]:
                achieved = getattr(m, goal)
                worst = (score, goal, name, np.nan if achieved is None else float(achieved))
    return worst


def time_check(data, P, R, S) -> tuple | None:
    """The worst time-domain goal score on the design model and every named model, or None (no such goal);
    ``data`` a :class:`~studio.control.synthesis.synthesis_data.SynthesisData`."""
    goals = data.time_goals
    if goals is None or not goals.asked():
        return None
    plants = {"the design model": (data.A, data.B)}
    plants |= {data.labels[m]: data.plants[m] for m in range(len(data.labels)) if not data.scenario_rows[m]}
    T = P / poly.at_one(data.B)
    return worst_time_score(R, S, T, plants, data.delay, data.sampling_time, goals)


def time_goals_of(spec, ts: float, through: str, data, where: str) -> TimeGoals | None:
    """The synthesis's time-domain goals (None: none asked); ``plant_denominator`` needs every named
    model's coefficients (exit 2 naming the key where one has none)."""
    from studio.control.design.rst import reference_model
    from studio.errors import ProblemError

    g = spec.goals
    goals = TimeGoals(g.settling_time, g.settling_band, g.overshoot, g.rejection_time, through)
    if not goals.asked():
        return None
    if g.rejection_time is not None and through == "plant_denominator":
        lacking = [data.labels[m] for m, p in enumerate(data.plants) if not isinstance(p, tuple)]
        if lacking:
            raise ProblemError(
                f"simulation.disturbance.through: 'plant_denominator' needs each model's A, and {lacking[0]} has "
                f"no accurate coefficient list (got 'plant_denominator' for {where}.goals.rejection_time)",
                key="simulation.disturbance.through",
            )
    Am, Bm = reference_model(spec.tracking, ts)
    return TimeGoals(g.settling_time, g.settling_band, g.overshoot, g.rejection_time, through, Am, Bm)
