"""Records of the reduction stage (results.json ``reduction``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from studio.model.check import Check, counts
from studio.model.codec import CONTEXT, OPTIONAL, Real, key, written_with
from studio.model.hom import transfer_function
from studio.model.peaks import PeakResolution


@dataclass(frozen=True)
class ReducedModel:
    """A reduced-order model: coefficients (descending powers of s) and its accurate ``error``.

    Examples
    --------
    >>> import control, studio
    >>> red = studio.reduce(control.tf([1.0], [1.0, 3.0, 2.0]), order=1, ga={"population": 20, "generations": 10, "elite": 2})
    >>> red.ga.rom.dt, bool(red.ga.error >= red.hybrid.error)
    (0, True)
    """

    num: Real
    den: Real
    error: float | None
    seconds: float | None = field(default=None, metadata=OPTIONAL)
    sampling_time: float | None = field(default=None, metadata=OPTIONAL)  # a discrete ROM's (num/den in z)

    @property
    def rom(self):
        """The ROM as a control.TransferFunction (discrete at ``sampling_time`` for a discrete plant)."""
        return transfer_function(self.num, self.den, self.sampling_time)


@dataclass(frozen=True)
class History:
    """Best and mean fitness per GA generation."""

    best: Real
    mean: Real


@dataclass(frozen=True)
class GaModel(ReducedModel):
    """The GA's best model, with the run's bookkeeping."""

    evaluations: int = 0
    generations: int = 0
    stop_reason: str = ""
    history: History | None = None


@dataclass(frozen=True)
class Ipopt:
    """The IPOPT refinement's outcome."""

    status: str
    success: bool
    iterations: int
    rounds: int
    seconds: float
    history: Real


@dataclass(frozen=True)
class HybridModel(ReducedModel):
    """The hybrid: the GA's (or balanced truncation's) model refined by IPOPT."""

    ipopt: Ipopt | None = None
    gradient_norm: float | None = None
    start: str | None = None
    improvement_over_ga: float | None = None


@dataclass(frozen=True)
class Baseline(ReducedModel):
    """Balanced truncation or a published ROM; published ones carry their printed figure."""

    source: str | None = field(default=None, metadata=OPTIONAL)
    published_error: float | None = field(default=None, metadata=written_with("source"))
    published_criterion: str | None = field(default=None, metadata=written_with("source"))
    relative_difference: float | None = field(default=None, metadata=OPTIONAL)


@dataclass(frozen=True)
class Norms:
    """Every error norm of one model against the HOM, with the second methods behind them.

    The reduction stage computes it (:func:`studio.reduction.norms.error_norms_between`) and
    results.json holds it as it is; ``failures`` (side norms that could not be computed, with
    why) become the reduction's notes and checks, not a key of their own.
    """

    l1: float | None
    ise: float | None
    h2: float | None
    hinf: float | None
    hinf_frequency: float | None
    steady_state_error: float | None
    l1_tail_bound: float | None
    horizon: float | None
    zero_crossings: int | None
    ise_gramian: float | None = None
    """ISE by its second method, the Gramian c P c′. (The two H∞ methods below each give a value attained at a
    frequency, a lower estimate of the supremum: `hinf` and `hinf_frequency` are the largest value found by
    evaluating |E| at each method's frequency and refining about it.)"""
    hinf_sweep: float | None = None
    """The refined frequency sweep's H∞ value: the largest |E(jω)| on a log grid through every pole's frequency,
    refined between its grid neighbours (a value attained)."""
    # AB13DD's value where the peak attained exceeds it: hinf is then the attained one (nearer the truth)
    hinf_ab13dd: float | None = field(default=None, metadata=OPTIONAL)
    """SLICOT AB13DD's H∞ value, written only where it is below the peak attained."""
    # AB13DD and the sweep, each evaluated directly at its own frequency and refined there
    hinf_resolution: PeakResolution | None = field(default=None, metadata=OPTIONAL)
    """`{value, frequency, accuracy, estimates: [{method, value, frequency, evaluated}]}`: each method's value
    and frequency with |E| evaluated directly there (`evaluated`); `value` is the peak reported; a method
    whose `value` differs from its `evaluated` by more than `accuracy` (relative) fails `hinf_two_methods`."""
    failures: tuple[tuple[str, str], ...] = field(default=(), metadata=CONTEXT)

    def value(self, criterion: str) -> float | None:
        """The norm a criterion names ('l1', 'ise', 'h2', 'hinf')."""
        return getattr(self, criterion)


@dataclass(frozen=True)
class Normalisation:
    """The units the optimisers worked in: t' = t / time_scale, G' = G / gain_scale."""

    time_scale: float
    """Ω0 (rad/s) and k0 of the internal normalisation."""
    gain_scale: float
    """k0 of the internal normalisation."""


@dataclass(frozen=True)
class OrderTrial:
    """One order of an error-against-order table: each model's error in the criterion (None
    where it was not obtained), the HSV bounds (``lower_bound`` σ_{r+1} for L1 and H∞,
    ``upper_bound`` balanced truncation's 2 Σ_{k>r} σ_k for H∞; None where they bound nothing)
    and the seconds the order took."""

    order: int
    hybrid: float | None
    ga: float | None
    balanced_truncation: float | None
    lower_bound: float | None
    upper_bound: float | None
    seconds: float


@dataclass(frozen=True)
class Reduction:
    """The reduction stage's results (the ``reduction`` key of results.json).

    ``rom_name`` says which model the later stages use (``chosen``): the hybrid, or the GA's
    where refinement is off or failed.

    Examples
    --------
    >>> import control, studio
    >>> red = studio.reduce(control.tf([1.0], [1.0, 3.0, 2.0]), order=1, ga={"population": 20, "generations": 10, "elite": 2})
    >>> red.criterion, red.order, sorted(red.baselines)
    ('l1', 1, ['balanced_truncation'])
    """

    criterion: str
    """As in the problem."""
    order: int
    """The order of the ROM kept."""
    rom_name: str = field(metadata=key("rom"))
    """`hybrid` or `ga`: the ROM later stages use."""
    ga: GaModel
    """`{num, den, error, seconds, evaluations, generations, stop_reason, history: {best, mean}}`; history holds
    the GA's internal (cheap-grid) fitness per generation, `error` the accurate criterion."""
    baselines: dict[str, Baseline]
    lower_bound: float | None
    """Σ_{r+1}, a bound no order-r model beats (for `l1` and `hinf`; else null)."""
    gap: float | None
    """(hybrid error − lower_bound)/lower_bound."""
    norms: dict[str, Norms]
    notes: tuple[str, ...]
    """Findings (IPOPT failure, which start won, a start not refined, the GA alone worse than balanced
    truncation, a baseline or the GA's best kept as the hybrid, side norms not computed, feedthrough). An
    ISE/H2 side norm whose time grid is out of reach (a stiff error) is the Gramian's c P c' alone (then no
    `ise_two_methods` check for that model)."""
    checks: tuple[Check, ...]
    """The reduction's entries of `checks`."""
    unstable_order: int
    """Unstable poles kept exactly; `reduction.order` counts them."""
    normalisation: Normalisation
    hybrid: HybridModel | None = field(default=None, metadata=OPTIONAL)
    """`{num, den, error, seconds (GA + IPOPT), ipopt: {status, success, iterations, rounds, seconds},
    gradient_norm, start, improvement_over_ga}`; `start` is `ga`, `balanced_truncation` or a published model's
    name: the refinement that won, or the model the hybrid is when no refinement beat it (a baseline, or the
    GA's best itself: IPOPT starts inside its box bounds, so a GA best outside them can refine to something
    worse)."""
    # with order: auto or orders: every order reduced at, and the absolute error budget of auto
    orders: tuple[OrderTrial, ...] | None = field(default=None, metadata=OPTIONAL)
    """With `order: auto` or `orders`: one entry per order tried, ascending (each order's IPOPT also starts from
    the order below's ROM with a cancelling pole-zero pair, `hybrid.start` `previous_order` where that start
    won, so the hybrid's error never increases with the order), `{order, hybrid, ga, balanced_truncation,
    lower_bound, upper_bound, seconds}` (each model's error in the criterion at that order, each order its own
    GA + IPOPT run; `lower_bound` σ_{r+1} for `l1` and `hinf`, `upper_bound` balanced truncation's 2 Σ_{k>r}
    σ_k for `hinf`, else null); `reduction.order` is the order kept and every other key of `reduction` is that
    order's run."""
    tolerance: float | None = field(default=None, metadata=OPTIONAL)
    """The absolute error budget `order: auto` used (a relative one times the norm of the HOM's stable part); check
    `order_budget` says whether the order kept meets it."""

    @property
    def chosen(self) -> ReducedModel:
        """The model the later stages use (the one place that rule is written)."""
        return self.hybrid if self.rom_name == "hybrid" and self.hybrid is not None else self.ga

    @property
    def rom(self):
        """The chosen ROM as a continuous control.TransferFunction."""
        return self.chosen.rom

    @property
    def error(self) -> float | None:
        """The chosen ROM's accurate error under the criterion."""
        return self.chosen.error

    def __repr__(self) -> str:
        """One line per model and the checks counted (the full record is in ``to_json``)."""
        rows = []
        if self.hybrid is not None:
            how = f"from {self.hybrid.start}" if self.hybrid.start else ""
            if self.hybrid.ipopt is not None:
                how += f", IPOPT {self.hybrid.ipopt.status} after {self.hybrid.ipopt.iterations} iterations"
            rows.append(("hybrid", self.hybrid.error, how.lstrip(", ")))
        rows.append(("ga", self.ga.error, f"{self.ga.generations} generations"))
        rows += [(name, b.error, "") for name, b in self.baselines.items()]
        width = max(len(name) for name, _, _ in rows)
        lines = [f"<Reduction {self.criterion.upper()} to order {self.order}: the ROM is {self.rom_name}"]
        for name, err, how in rows:
            value = f"{err:.6g}" if err is not None else "null"
            lines.append(f"  {name:<{width}}  error {value}" + (f"  ({how})" if how else ""))
        passed, failed, skipped = counts(self.checks).values()
        bound = f"lower bound sigma_(r+1) {self.lower_bound:.6g}; " if self.lower_bound is not None else ""
        lines.append(
            f"  {bound}checks: {passed} passed, {failed} failed, {skipped} skipped; {len(self.notes)} note(s)>"
        )
        return "\n".join(lines)
