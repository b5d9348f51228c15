"""Records of the control stage (results.json ``discrete`` and ``control``)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from studio.model.codec import CONTEXT, OPTIONAL, Complex, Json, Real, key
from studio.model.peaks import PeakResolution
from studio.model.rules import goal_met
from studio.model.worst_case import WorstCase


@dataclass(frozen=True)
class DiscreteModel:
    """A ZOH model: coefficients in descending powers of z, equal lengths (= ascending q^-1)."""

    num: Real | None
    den: Real | None
    poles: Complex
    model: str | None = field(default=None, metadata=OPTIONAL)
    zeros: Complex | None = field(default=None, metadata=OPTIONAL)
    paper: Json = field(default=None, metadata=OPTIONAL)
    gain: float | None = field(default=None, metadata=OPTIONAL)
    coefficient_error: float | None = field(default=None, metadata=OPTIONAL)

    @property
    def polynomials(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(A, B) in ascending powers of q^-1, A monic; None where the coefficients are not kept."""
        if self.num is None or self.den is None:
            return None
        return self.den / self.den[0], self.num / self.den[0]


@dataclass(frozen=True)
class Discrete:
    """The ZOH models at the control sampling time."""

    sampling_time: float
    hom: DiscreteModel
    rom: DiscreteModel | None = field(default=None, metadata=OPTIONAL)
    given: bool | None = field(default=None, metadata=OPTIONAL)  # true: the plant was given in discrete time (no ZOH)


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
    max_pole_modulus: float
    closed_loop_poles: Complex
    modulus_margin: float | None
    modulus_margin_frequency: float | None
    delay_margin: float | None
    delay_margin_samples: float | None
    gain_margin: float | None
    gain_margin_frequency: float | None
    phase_margin: float | None
    phase_margin_frequency: float | None
    syp_max_db: float | None
    sup_max_db: float | None
    typ_max_db: float | None
    modulus_template_ok: bool | None
    delay_template_ok: bool | None
    meets_targets: bool
    grid_points: int
    note: str | None
    gain_margins: Real | None = field(default=None, metadata=OPTIONAL)
    phase_crossover_frequencies: Real | None = field(default=None, metadata=OPTIONAL)
    phase_margins: Real | None = field(default=None, metadata=OPTIONAL)
    gain_crossover_frequencies: Real | None = field(default=None, metadata=OPTIONAL)
    closed_loop_poles_from: str | None = field(default=None, metadata=OPTIONAL)
    disk_margin: float | None = field(default=None, metadata=OPTIONAL)  # alpha, skew 0
    disk_margin_frequency: float | None = field(default=None, metadata=OPTIONAL)
    disk_gain_margin: Real | None = field(default=None, metadata=OPTIONAL)  # [low, high] gain factors
    disk_phase_margin: float | None = field(default=None, metadata=OPTIONAL)  # degrees
    # "syp", "sup": the frequency grid's peak and AB13DD's, each evaluated at its own frequency
    peak_resolutions: dict[str, PeakResolution] | None = field(default=None, metadata=OPTIONAL)
    time_constant: float | None = field(default=None, metadata=OPTIONAL)  # s, slowest closed-loop pole
    slowest_pole_damping: float | None = field(default=None, metadata=OPTIONAL)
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


@dataclass(frozen=True)
class Robust:
    """The convex (Youla) refinement's outcome."""

    status: str
    solver: str
    seconds: float
    Q: Real
    sup_peak_db: float | None
    grid_points: int


@dataclass(frozen=True)
class Synthesis:
    """A design synthesised from goals (``control.designs.<d>.synthesis``).

    ``scores`` by model (the design model, each of ``robust_over``, ``worst_scenario``) and goal:
    achieved/required (``sup_max_db``: required/achieved in linear units), >= 1 where met.
    """

    objective: str
    objective_value: float | None
    objective_unit: str
    goals: Json
    robust_over: Json
    natural_frequency: float
    damping: float
    auxiliary: float
    fir_length: int
    Q: Real
    scores: Json
    scenarios: Json
    scenario_bound: Json
    search: Json
    seconds: float
    grid_points: int
    worst_scenario: Json = field(default=None, metadata=OPTIONAL)
    validation: Json = field(default=None, metadata=OPTIONAL)
    certificate: Json = field(default=None, metadata=OPTIONAL)
    worst_scenario_curves: Curves | None = field(default=None, metadata=OPTIONAL)

    @property
    def all_goals_met(self) -> bool:
        """Every score on every model (and the worst scenario) at least 1."""
        return all(goal_met(v) for sc in self.scores.values() for v in sc.values())


@dataclass(frozen=True)
class ControllerReduction:
    """A ``reduced`` design's search: what it reduced, to what order, and how well.

    ``criterion_value`` is relative (the norm of the difference between the full and reduced
    loops' Sup or Syp on the criterion model, over the norm of the full one's); ``orders`` has one
    entry per order tried (``order``, ``criterion_value``, ``margins`` by model, ``hom_stable``,
    ``meets_keep``; each model's margins with its ``rejection_time``, s); ``margins`` the reduced loop's by model (as ``keep`` judged them, scenario plants
    included); ``baselines`` each baseline of the full controller at the chosen order.
    """

    from_design: str = field(metadata=key("from"))
    order: int
    full_order: int
    criterion: str
    norm: str
    model: str
    criterion_value: float
    meets_keep: bool
    source: str
    keep: Json
    robust_over: Json
    margins: Json
    baselines: Json
    orders: Json
    full_margins: Json
    search: Json
    seconds: float
    notes: Json
    # R(1)/(S/(1 - q^-1))(1) of the reduced controller, where S holds an integrator (keep.integral_gain)
    integral_gain: float | None = field(default=None, metadata=OPTIONAL)


@dataclass(frozen=True)
class BezoutAgainst:
    """A given controller's P against another design's."""

    design: str
    P: Real
    residual: float


@dataclass(frozen=True)
class Metrics:
    """Time-domain metrics of one simulation.

    ``settling_time`` and ``disturbance_rejection_time`` are measured at the sampling instants
    against the true steady state (:mod:`studio.control.settling`): the last exit from ±2 % of the
    step that causes the response (the reference, the disturbance) about its final value, for ever
    after; None where the response has not settled, with the reason in ``settling_note`` and
    ``rejection_note``. ``overshoot`` is relative to the tracking response's final value.
    """

    settling_time: float | None
    overshoot: float | None
    steady_state_error: float | None
    final_error: float | None
    disturbance_rejection_time: float | None
    peak_u: float | None
    intersample_ripple: float | None
    settling_note: str | None = field(default=None, metadata=OPTIONAL)
    rejection_note: str | None = field(default=None, metadata=OPTIONAL)
    final_value: float | None = field(default=None, metadata=OPTIONAL)  # y of the tracking step, settled


@dataclass(frozen=True)
class SimulationRun:
    """One simulation: metrics and signals (t, y, u, error, samples, y*, and any other outputs)."""

    metrics: Metrics
    signals: dict[str, Real]


@dataclass(frozen=True)
class Design:
    """An RST design: R, S, T, P, Am, Bm, H_S, H_R in ascending powers of q^-1, its margins per model.

    Examples
    --------
    >>> import studio
    >>> p = studio.parse_problem({"name": "d", "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}},
    ...     "control": {"sampling_time": 0.1, "designs": {"pp": {"type": "pole_placement", "model": "hom",
    ...     "closed_loop": {"poles": [0.8]}}}}})
    >>> d = studio.solve(p).designs["pp"]
    >>> d.margins["hom"].stable, d.loop("hom").dt
    (True, 0.1)
    """

    kind: str = field(metadata=key("type"))
    design_model: str
    R: Real
    S: Real
    T: Real
    P: Real
    Am: Real
    Bm: Real
    H_S: Real
    H_R: Real
    bezout_residual: float | None
    sylvester_condition_number: float | None
    margins: dict[str, Margins]
    curves: dict[str, Curves]
    bezout_against: BezoutAgainst | None = field(default=None, metadata=OPTIONAL)
    robust: Robust | None = field(default=None, metadata=OPTIONAL)
    synthesis: Synthesis | None = field(default=None, metadata=OPTIONAL)
    simulation: dict[str, dict[str, SimulationRun]] | None = field(default=None, metadata=OPTIONAL)
    worst_case: WorstCase | None = field(default=None, metadata=OPTIONAL)
    reduction: ControllerReduction | None = field(default=None, metadata=OPTIONAL)
    # filled in by the Control record that holds the design (not stored in results.json)
    name: str = field(default="", metadata=CONTEXT)
    sampling_time: float = field(default=1.0, metadata=CONTEXT)
    delay: int = field(default=0, metadata=CONTEXT)
    plants: Mapping[str, tuple] = field(default_factory=dict, repr=False, metadata=CONTEXT)

    @property
    def scores(self) -> dict | None:
        """A synthesised design's goal scores by model (achieved/required, >= 1 met); None otherwise."""
        return self.synthesis.scores if self.synthesis is not None else None

    def loop(self, model: str = "hom"):
        """The open loop L(z) = q^-d B R / (A S) on ``model`` as a discrete control.TransferFunction."""
        from studio.errors import ProblemError

        if model not in self.plants:
            raise ProblemError(f"design {self.name!r}: no model {model!r} (have {sorted(self.plants)})")
        import control

        A, B = self.plants[model]
        num = np.concatenate([np.zeros(self.delay), np.convolve(B, self.R)])
        den = np.convolve(A, self.S)
        n = max(num.size, den.size)
        num, den = np.pad(num, (0, n - num.size)), np.pad(den, (0, n - den.size))
        return control.tf(num, den, self.sampling_time)  # equal lengths: ascending q^-1 read as descending z


@dataclass(frozen=True)
class Targets:
    """The margins every design is checked against."""

    modulus_margin: float
    delay_margin: float


@dataclass(frozen=True)
class Control:
    """The control stage's results (results.json ``control``)."""

    sampling_time: float
    delay: int
    targets: Targets
    designs: dict[str, Design]

    def with_plants(self, discrete: Discrete | None) -> Control:
        """The designs given their names, sampling time, delay and the discrete (A, B) of the HOM and ROM."""
        plants = {}
        if discrete is not None:
            if discrete.hom.polynomials is not None:
                plants["hom"] = discrete.hom.polynomials
            if discrete.rom is not None and discrete.rom.polynomials is not None:
                plants["rom"] = discrete.rom.polynomials
        designs = {
            n: replace(d, name=n, sampling_time=self.sampling_time, delay=self.delay, plants=plants)
            for n, d in self.designs.items()
        }
        return replace(self, designs=designs)
