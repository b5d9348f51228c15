"""Records of the control stage (results.json ``discrete`` and ``control``)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from studio.model.codec import CONTEXT, OPTIONAL, Complex, Json, Real, key
from studio.model.loop import Curves, Margins
from studio.model.rules import goal_met
from studio.model.simulation import SimulationRun
from studio.model.worst_case import WorstCase


@dataclass(frozen=True)
class DiscreteModel:
    """A ZOH model: coefficients in descending powers of z, equal lengths (= ascending q^-1)."""

    num: Real | None
    """Numerator, descending powers of z; `null` where a coefficient list in z cannot hold the model (above
    order 100, or off by more than 1e-6 of the peak on the unit circle: poles crowded near z = 1); the poles
    are then exp(p Ts) of the continuous ones (and z = 0 per delay state)."""
    den: Real | None
    """Denominator, descending powers of z (= ascending q⁻¹), monic; null where a coefficient list cannot hold the
    model."""
    poles: Complex
    """The model's poles, z-plane (of the sampled state space where no coefficient list is kept)."""
    model: str | None = field(default=None, metadata=OPTIONAL)
    zeros: Complex | None = field(default=None, metadata=OPTIONAL)
    """Zeros of the sampled state space (SLICOT AB08ND)."""
    paper: Json = field(default=None, metadata=OPTIONAL)
    """Printed ROM coefficients against the paper's eq. (9) ROM discretised by studio."""
    gain: float | None = field(default=None, metadata=OPTIONAL)
    """k of G(z) = k Π(z − z_i)/Π(z − p_i)."""
    coefficient_error: float | None = field(default=None, metadata=OPTIONAL)
    """The coefficient list's gap to the sampled state space on the unit circle, relative to the peak."""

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
    """Ts, s."""
    hom: DiscreteModel
    rom: DiscreteModel | None = field(default=None, metadata=OPTIONAL)
    """`{model, num, den, poles, zeros}`: ZOH of the ROM later stages use (its coefficients are always kept: the
    designs need them; `zoh_coefficients` says how good they are)."""
    given: bool | None = field(default=None, metadata=OPTIONAL)
    """`true` where the plant was given in discrete time: `discrete.hom` and `discrete.rom` are then the plant
    and the ROM themselves (no ZOH; no `zoh_*` checks)."""
    models: dict[str, DiscreteModel] | None = field(default=None, metadata=OPTIONAL)
    """The family's models (the problem file's ``models``) at the control sampling time, by name."""


@dataclass(frozen=True)
class Robust:
    """The convex (Youla) refinement's outcome."""

    status: str
    solver: str
    seconds: float
    Q: Real
    sup_peak_db: float | None
    grid_points: int
    robust_over: Json = field(default=None, metadata=OPTIONAL)
    """The models the margins hold on besides the design model, each by its own closed loop."""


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
    template_peaks: Json = field(default=None, metadata=OPTIONAL)
    """Each band template of ``goals.templates`` (by its goal key, ``templates[<i>]``): model -> ``{peak_db,
    frequency}``, the loop's peak of the function over the band and where it lies (rad/s)."""
    time_measures: Json = field(default=None, metadata=OPTIONAL)
    """With time-domain goals: model -> ``{settling_time, overshoot, rejection_time}`` (each goal asked; s, a
    fraction, s; null: not settled) on the design model and every named model of ``robust_over``."""
    outcome: str | None = field(default=None, metadata=OPTIONAL)
    """``met``: every goal holds on the design model, every model of ``robust_over`` and every scenario, by
    the exact analysis; ``not_found``: the search's design misses one there (its scores say which). A search
    that finds no candidate ends the run (exit status 2) with ``not found`` and where the goal binds."""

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
    """The model the design was computed on."""
    R: Real
    """R, ascending powers of q^-1."""
    S: Real
    """S, ascending powers of q^-1."""
    T: Real
    """T, ascending powers of q^-1."""
    P: Real
    """The closed-loop polynomial achieved on the design model, A S + q^-d B R."""
    Am: Real
    """The reference model's denominator."""
    Bm: Real
    """The reference model's numerator."""
    H_S: Real
    """The fixed part of S (the integrator and any fixed factor)."""
    H_R: Real
    """The fixed part of R (the Nyquist opening, the notches, any fixed factor)."""
    bezout_residual: float | None
    """The relative residual of the Bezout equation the design solved."""
    sylvester_condition_number: float | None
    """Condition number of the Sylvester matrix of that equation."""
    margins: dict[str, Margins]
    """The loop's margins on every model it is checked on, by model name."""
    curves: dict[str, Curves]
    """The loop's frequency responses on every model, by model name."""
    bezout_against: BezoutAgainst | None = field(default=None, metadata=OPTIONAL)
    """`{design, P, residual}` (given designs with `bezout_against`)."""
    robust: Robust | None = field(default=None, metadata=OPTIONAL)
    """`{status, solver, seconds, Q, sup_peak_db, grid_points, robust_over}` (robust designs)."""
    synthesis: Synthesis | None = field(default=None, metadata=OPTIONAL)
    """Synthesis designs: `{objective, objective_value, objective_unit, goals, robust_over, natural_frequency,
    damping, auxiliary, fir_length, Q, scores, scenarios, scenario_bound, search, seconds, grid_points,
    worst_scenario, validation, worst_scenario_curves, template_peaks, time_measures, outcome}`. `goals`: `{modulus_margin,
    delay_margin, sup_max_db, templates: [{goal, function, max_db, from, to}]}` (`to` null: Nyquist).
    `scores.<model>.<goal>`: achieved/required (ΔM, Δτ) or required/achieved in linear units (|Sup|, and each
    band template by its key `templates[<i>]`), ≥ 1 met, 0 for an unstable loop, on the design model, each
    model of `robust_over` and `worst_scenario` (the scenario with the lowest score); `scenarios`: `{count,
    critical_added, meeting_all_goals, seed, seconds}` (`count` includes the `critical_added` plants a
    certification added; `scenario_bound` counts the drawn ones only); `certificate` (with
    `uncertainty.worst_case`): `{certified, searches, rounds: [{critical_added, stable_over_box,
    modulus_margin (certified lower), delay_margin (certified lower, s), sup_peak_db (certified upper),
    reached, boxes, seconds, misses: [{goal, required, certified, attained, critical: {parameters,
    frequency}}], note?}], critical_added: [parameters], statement}`, one round per search; a round that is
    not the last may be `screened: true` (`{critical_added, screened, misses}`): a branch and bound towards
    each goal found plants below it (`attained`, `certified` null) before any bound was certified, which is
    all a failing round needs; the last round is always a whole worst case, the design's `worst_case`;
    `worst_scenario`: `{index, parameters, stable, modulus_margin, delay_margin, sup_max_db}`; `search`:
    `{candidates, feasible, seconds, trade_off: [{natural_frequency, damping, auxiliary, fir_length,
    objective, worst_modulus_margin, feasible}]}` (worst_modulus_margin: min |1 + L| on the design grid over
    the design model and every mismatch model); `scenario_bound`: `{scenarios, decision_variables, candidates,
    beta, epsilon, statement}` (Campi–Garatti: Σ_{i<d} C(N, i) ε^i (1 − ε)^{N−i} = β/K); `validation`:
    `{samples, analysed, failed, seed, stable, p_stable, p_stable_wilson95, all_goals, p_all_goals,
    p_all_goals_wilson95, seconds, engine, worst_sample}`; `seconds`: the search and the exact scores
    (`scenarios.seconds` the drawing)."""
    simulation: dict[str, dict[str, SimulationRun]] | None = field(default=None, metadata=OPTIONAL)
    """Time responses by model name, then ``nominal`` or ``disturbed``."""
    worst_case: WorstCase | None = field(default=None, metadata=OPTIONAL)
    """With `uncertainty.worst_case`: `{stability_margin, modulus_margin, delay_margin, sup_peak_db,
    stable_over_box, seconds, boxes, tolerance, reached, normal_reach, notes}` over every plant of the
    uncertainty box. Each bound is `{lower, upper, gap, critical: {parameters: {name: value}, frequency
    (rad/s)}, certified, note?}` with `lower` ≤ the exact worst case ≤ `upper`; `certified` names the side
    proved by enclosures in ball arithmetic (python-flint `arb`/`acb`; the stability margin's cells, where
    batched, in outward-rounded interval arithmetic on numpy arrays, `robustness.intervals`): `lower` for
    `modulus_margin` (min over the box and ω of |1 + L|) and `stability_margin` (the largest scale k of the
    box about its nominal point with every plant stable: the box scaled by `lower` is proved stable by zero
    exclusion; `upper` is a scale at which `critical` is a plant proved unstable by its winding number, null
    if none was found up to the parameters' physical limits or 8), `upper` for `sup_peak_db`; the other side
    is attained by `critical` (rebuild it from its parameters). `delay_margin` (s) is certified `lower` too:
    the least PM/ω over every gain crossover (|L| = 1) of every plant of the box, by branch and bound on
    enclosures of L (a cell with |L| enclosed away from 1 holds no crossover; elsewhere PM/ω ≥
    lower(PM)/upper(ω)); `upper` is attained by `critical` (studio's own loop analysis of the box's vertices
    and the critical plants); both null with a note when no plant of the box has a gain crossover (no delay
    destabilises), `lower` 0 when the box is not proved stable. `gap` = (upper − lower)/|upper|; the attained
    values of `modulus_margin` and `sup_peak_db` are recomputed at `critical` from that plant's own ZOH;
    `nyquist` (views, sampled): `{frequency, nominal, critical}`, L(e^{jωT}) on the nominal and on the modulus
    margin's critical plant (`[re, im]` pairs) at `frequency` (rad/s, log-spaced to the Nyquist frequency, the
    critical frequency included); `margin_map`: `{parameters, x, y, modulus_margin, fixed, influence,
    critical, nominal}`, ΔM = min |1 + L| on `frequency` (0 for an unstable loop) on a grid over the two
    `parameters` whose `influence` (the spread of ΔM along each parameter's range through the critical plant)
    is largest, `modulus_margin` a list of rows indexed [y][x] (for a one-parameter box, a list over `x` and
    `y` empty), every other parameter at its `fixed` value (the critical plant's); a map value below the
    certified bound would be a note `CHECK FAILED`; both absent where the nominal loop is unstable;
    `stable_over_box`: proved; `reached`: the tolerance met within `max_boxes`/`max_seconds`; an unstable
    nominal loop gets null margins and `stability_margin` 0."""
    reduction: ControllerReduction | None = field(default=None, metadata=OPTIONAL)
    """`type: reduced` designs: `{from, order, full_order, criterion, norm, model, criterion_value, meets_keep,
    source, keep, robust_over, margins, baselines, orders, full_margins, search, seconds, notes}`.
    `criterion_value`: the norm of the difference of the full and reduced loops' Syp (output matching) or Sup
    (input matching) on `model`, relative to the full loop's (H2 over log ω between `search.frequency_range`,
    or the peak); `source`: where the controller came from (`ipopt`, `ga`, a baseline or `equation_error`;
    `full` where `auto` found no order); `keep`: `{modulus_margin, delay_margin, rejection_time: {<model>: s
    or null}, tracking: {<model>: s or null}, integral_gain, integral_tolerance}` (s; `integral_gain` the full
    design's, null without an integrator); `integral_gain`: the reduced controller's; `robust_over`: the
    models `keep` held on (`scenario <index>` for uncertainty plants); `margins` and `full_margins`:
    `{<model>: {stable, modulus_margin, delay_margin, rejection_time, tracking_time}}` of the reduced and the
    full controller (exact analysis);
    `baselines.<truncation|balanced_truncation|weighted_balanced_truncation>`: `{available, R, S,
    criterion_value, meets_keep, margins}` or `{available: false, note}`, at the chosen order; `orders`: one
    entry per order tried, from the full degree down: `{order, R, S, criterion_value, margins, hom_stable,
    meets_keep, source, ipopt_status, seconds}` (with `auto`: down to the fixed parts' degree, an order above
    the one kept that missed `keep` searched again from it); `search`: `{requested_order, criterion_budget,
    frequency_range, grid_points, generations, evaluations, ipopt_iterations}`; `seconds`: the whole
    reduction. The checks `reduction_keep` and `reduction_beats_baselines` (no baseline that keeps the margins
    is closer) are in `checks`."""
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
    """Ts, s."""
    delay: int
    """d, the plant's delay in whole samples."""
    targets: Targets
    """The margin targets `{modulus_margin, delay_margin}` the templates use."""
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
