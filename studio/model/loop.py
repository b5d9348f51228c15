"""Records of one loop's analysis: its margins and its curves (``control.designs.<d>.margins`` and ``.curves``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from studio.model.codec import OPTIONAL, Complex, Real
from studio.model.peaks import PeakResolution


@dataclass(frozen=True)
class Margins:
    """Robustness of one loop (``control.designs.<d>.margins.<model>``).

    Margins are None for a loop whose closed-loop poles say it is unstable.

    Examples
    --------
    >>> import control, studio
    >>> gd = control.c2d(control.tf([1.0], [1.0, 1.0]), 0.1)
    >>> m = studio.analyse_loop(gd, studio.place_rst(gd, [0.8]))
    >>> m.stable, m.modulus_margin is not None
    (True, True)
    """

    stable: bool
    """Every closed-loop pole strictly inside the unit circle, beyond its computed error bound."""
    max_pole_modulus: float
    """The largest modulus of the closed-loop poles."""
    closed_loop_poles: Complex
    """The closed-loop poles, z-plane."""
    modulus_margin: float | None
    """Delta M = min |1 + L| over the circle (1/max|Syp|); null for an unstable loop."""
    modulus_margin_frequency: float | None
    """Where the modulus margin is attained, rad/s."""
    delay_margin: float | None
    """The least added delay that destabilises the loop, s, over every gain crossing."""
    delay_margin_samples: float | None
    """The delay margin in sampling periods."""
    gain_margin: float | None
    """The smallest gain margin over every phase crossing (linear)."""
    gain_margin_frequency: float | None
    """Where that gain margin is attained, rad/s."""
    phase_margin: float | None
    """The smallest phase margin over every gain crossing, degrees."""
    phase_margin_frequency: float | None
    """Where that phase margin is attained, rad/s."""
    syp_max_db: float | None
    """Peak of |Syp|, dB."""
    sup_max_db: float | None
    """Peak of |Sup|, dB (the controller's effort and the robustness to additive uncertainty)."""
    typ_max_db: float | None
    """Peak of |Typ|, dB."""
    modulus_template_ok: bool | None
    """The modulus margin meets the targets' template."""
    delay_template_ok: bool | None
    """The delay margin meets the targets' template."""
    meets_targets: bool
    """Stable, and both templates met."""
    grid_points: int
    """Points of the analysis frequency grid (its peaks are then refined between grid points)."""
    note: str | None
    """What limits the analysis of this loop, where something does."""
    gain_margins: Real | None = field(default=None, metadata=OPTIONAL)
    """The gain margin at every phase crossing."""
    phase_crossover_frequencies: Real | None = field(default=None, metadata=OPTIONAL)
    """Every phase crossing, rad/s."""
    phase_margins: Real | None = field(default=None, metadata=OPTIONAL)
    """The phase margin at every gain crossing, degrees."""
    gain_crossover_frequencies: Real | None = field(default=None, metadata=OPTIONAL)
    """Every gain crossing, rad/s."""
    closed_loop_poles_from: str | None = field(default=None, metadata=OPTIONAL)
    """How the closed-loop poles were computed: the characteristic polynomial's roots or the closed-loop matrix's
    eigenvalues."""
    disk_margin: float | None = field(default=None, metadata=OPTIONAL)  # alpha, skew 0
    disk_margin_frequency: float | None = field(default=None, metadata=OPTIONAL)
    """Where the symmetric disk margin is attained, rad/s."""
    disk_gain_margin: Real | None = field(default=None, metadata=OPTIONAL)  # [low, high] gain factors
    disk_phase_margin: float | None = field(default=None, metadata=OPTIONAL)  # degrees
    # "syp", "sup": the frequency grid's peak and AB13DD's, each evaluated at its own frequency
    peak_resolutions: dict[str, PeakResolution] | None = field(default=None, metadata=OPTIONAL)
    """The |Syp| and |Sup| peaks by two methods, each evaluated at its own frequency."""
    time_constant: float | None = field(default=None, metadata=OPTIONAL)  # s, slowest closed-loop pole
    slowest_pole_damping: float | None = field(default=None, metadata=OPTIONAL)
    """Damping of the slowest closed-loop pole's s = ln(z)/Ts."""
    slowest_mode_amplitude: float | None = field(default=None, metadata=OPTIONAL)  # in a unit disturbance step


@dataclass(frozen=True)
class Curves:
    """|Syp|, |Sup|, |Typ| in dB on a decimated frequency grid (rad/s)."""

    w: Real
    syp_db: Real
    sup_db: Real
    typ_db: Real
    loop_re: Real | None = field(default=None, metadata=OPTIONAL)  # L on w: the Nyquist plot
    loop_im: Real | None = field(default=None, metadata=OPTIONAL)
