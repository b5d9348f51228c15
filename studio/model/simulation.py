"""Records of the simulations (``control.designs.<d>.simulation.<model>.<scenario>``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from studio.model.codec import OPTIONAL, Real


@dataclass(frozen=True)
class Metrics:
    """Time-domain metrics of one simulation.

    ``settling_time`` and ``disturbance_rejection_time`` are measured at the sampling instants
    against the true steady state (:mod:`studio.control.analysis.settling`): the last exit from ±2 % of the
    step that causes the response (the reference, the disturbance) about its final value, for ever
    after; None where the response has not settled, with the reason in ``settling_note`` and
    ``rejection_note``. ``overshoot`` is relative to the tracking response's final value.
    """

    settling_time: float | None
    """The reference step's settling time, s: its last exit from +-2 % of the step about the true final value
    (the DC gain), for ever after; null where it has not settled."""
    overshoot: float | None
    """Overshoot above the final value, a fraction of the step."""
    steady_state_error: float | None
    """Reference minus the true final value, from the DC gain."""
    final_error: float | None
    """Reference minus the output at the end of the window."""
    disturbance_rejection_time: float | None
    """Time from the disturbance step until its effect stays within +-2 % of the disturbance about the final
    value, s."""
    peak_u: float | None
    """The peak of |u| over the window."""
    intersample_ripple: float | None
    """The largest output deviation between sampling instants (continuous plants)."""
    settling_note: str | None = field(default=None, metadata=OPTIONAL)
    """Why the settling time is null, where it is."""
    rejection_note: str | None = field(default=None, metadata=OPTIONAL)
    """Why the rejection time is null, where it is."""
    final_value: float | None = field(default=None, metadata=OPTIONAL)  # y of the tracking step, settled


@dataclass(frozen=True)
class SimulationRun:
    """One simulation: metrics and signals (t, y, u, error, samples, y*, and any other outputs)."""

    metrics: Metrics
    """`settling_time`: the reference step's last exit from ±2 % of the reference about the loop's true final
    value (`final_value`, the closed loop's DC gain); `disturbance_rejection_time`: the output disturbance's
    last exit from ±2 % of its size about its final value (0 for a design with an integrator), after the
    disturbance; both at the sampling instants, for ever after: the loop's sampled state space is run beyond
    the window until a bound on the rest of the response (the deviation's energy, sqrt(e′Qe) with Q the
    observability Gramian, or its modes' envelopes) is inside the band. A response that does not settle within
    200,000 samples is null, with the reason in `settling_note` / `rejection_note`. `overshoot` is relative to
    `final_value`."""
    signals: dict[str, Real]
