"""The reduction stage for a discrete plant: the GA, then IPOPT, on the impulse-response sequence
(l1, h2, ise) or the unit circle (hinf), discrete balanced truncation and the published models as
baselines, the σ_{r+1} lower bound, the same checks as in continuous time.

The optimisers fit the HOM's part inside the unit circle divided by its peak gain; the part on or
outside the circle, the feedthrough D and the whole-sample delay are kept exactly by every ROM,
so the reported errors are those of the stable parts (the delay cancels in the difference).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from slycot import ab09ad

from studio.errors import NumericalError
from studio.plant.blocks import Block, BlockModal, block_modal
from studio.plant.discrete import DiscretePlant, discrete_from_polynomials, discrete_split, impulse_sequence
from studio.problem.schema import ReductionSpec
from studio.reduction.baselines import hankel_lower_bound
from studio.reduction.checks import check, reduction_checks
from studio.reduction.discrete_norms import discrete_criterion, discrete_error_norms, horizon_samples
from studio.reduction.discrete_refine import refine_discrete
from studio.reduction.discrete_rom import DiscreteFitness, DiscreteParametrisation
from studio.reduction.ga import run_ga
from studio.reduction.stage import BOUNDED_BY_HSV, ReductionRun, RunModel

START_SPREAD = 2.0  # IPOPT starts from each start whose accurate error is within this factor of the best
MAX_GA_SAMPLES = 20_000  # the GA's horizon in samples (the accurate norms go to their own)
HINF_ITERATIONS = 100  # per round: the H-infinity epigraph's iterations beyond it rarely pay


@dataclass(frozen=True)
class DiscreteTarget:
    """The HOM's stable part divided by ``gain_scale`` (no feedthrough), and what every ROM keeps."""

    plant: DiscretePlant
    stable: BlockModal
    unstable: BlockModal
    gain_scale: float

    @property
    def unstable_order(self) -> int:
        return self.unstable.order

    def to_user(self, rom_stable: BlockModal) -> DiscretePlant:
        """The whole ROM: k0 · G_r,n + G_u + D, behind the HOM's delay."""
        k0 = self.gain_scale
        scaled = BlockModal(
            rom_stable.poles, rom_stable.residues * k0, tuple(_scaled(b, k0) for b in rom_stable.blocks), 0.0
        )
        whole = scaled + self.unstable
        whole = BlockModal(whole.poles, whole.residues, whole.blocks, self.plant.rational.D, whole.condition)
        A, B, C, D = whole.state_space()
        return DiscretePlant(whole, self.plant.delay, self.plant.sampling_time, (A, B, C, float(D)))

    def stable_sequence(self, samples: int) -> np.ndarray:
        """h_1 ... h_samples of the HOM's stable part in the user's units: the plant's own recursion
        on its coefficients or matrices (:meth:`DiscretePlant.rational_impulse`), less the modes kept.
        The longest sequence asked for is kept: every accurate evaluation of the optimisers asks again."""
        kept = self.__dict__.get("_sequence")
        if kept is None or kept.size < samples:
            kept = self.plant.rational_impulse(samples + 1)[1:]
            if self.unstable_order:
                kept = kept - impulse_sequence(self.unstable, samples + 1)[1:]
            object.__setattr__(self, "_sequence", kept)
        return kept[:samples]

    def stable_user(self, rom: DiscretePlant) -> BlockModal | None:
        """The stable part of a user-unit ROM without D, or None if it does not keep G_u and the delay."""
        split = discrete_split(rom.rational)
        if rom.delay != self.plant.delay or split.unstable_order != self.unstable_order:
            return None
        if self.unstable_order:
            z = np.exp(1j * np.linspace(0.1, 3.0, 7)) * 1.7
            if not np.allclose(split.unstable(z), self.unstable(z), rtol=1e-8, atol=0):
                return None
        return BlockModal(split.stable.poles, split.stable.residues, split.stable.blocks, 0.0)


def _scaled(blk: Block, k: float) -> Block:
    return Block(blk.A, blk.b, blk.c * k)


def discrete_target(plant: DiscretePlant) -> DiscreteTarget:
    split = plant.split
    stable = BlockModal(split.stable.poles, split.stable.residues, split.stable.blocks, 0.0)
    if stable.order == 0:
        return DiscreteTarget(plant, stable, split.unstable, 1.0)
    theta = np.linspace(0.0, np.pi, 257)
    k0 = max(float(np.max(np.abs(stable(np.exp(1j * theta))))), 1e-300)
    normalised = BlockModal(stable.poles, stable.residues / k0, tuple(_scaled(b, 1 / k0) for b in stable.blocks), 0.0)
    return DiscreteTarget(plant, normalised, split.unstable, k0)


def reduce_discrete(
    plant: DiscretePlant, hsv: np.ndarray | None, spec: ReductionSpec, on_generation=None, previous=None
) -> ReductionRun:
    """Reduce a discrete ``plant`` to ``spec.order`` by the GA, then IPOPT (the hybrid).

    Examples
    --------
    >>> from studio.problem.schema import ReductionSpec
    >>> g = discrete_from_polynomials([0.0, 0.2, 0.1], [1.0, -1.2, 0.35, -0.03], 0, 0.1)
    >>> r = reduce_discrete(g, None, ReductionSpec(order=1, ga={"population": 20, "generations": 20, "elite": 2}))
    >>> r.order, bool(r.hybrid.error <= r.ga.error)
    (1, True)
    """
    target = discrete_target(plant)
    assert isinstance(spec.order, int), "one order here: reduce_at_orders tries several"
    n_u = target.unstable_order
    order = spec.order - n_u
    if order < 1:
        raise NumericalError(
            f"reduction: order {spec.order} leaves no state for the stable part after the {n_u} poles on or "
            "outside the unit circle"
        )
    notes = _notes(plant, target, order)
    dc = float(target.stable(np.array([1.0 + 0j]))[0].real) if spec.match_dc_gain else None
    param = DiscreteParametrisation(order, dc)
    samples = min(horizon_samples(target.stable, 1e-10), MAX_GA_SAMPLES)
    evaluations = spec.ga.population * (spec.ga.generations + 1)
    fitness = DiscreteFitness.build(
        target.stable, param, spec.criterion, samples, evaluations, target.stable_sequence(samples) / target.gain_scale
    )
    t0 = time.perf_counter()
    ga_run = run_ga(
        fitness, initial_range(fitness), spec.ga, np.random.default_rng(spec.ga.seed), on_generation=on_generation
    )
    ga_seconds = time.perf_counter() - t0

    def accurate(genes) -> float:  # normalised units, as the optimisers see the problem
        try:
            v = discrete_criterion(target.stable, param.system(genes), spec.criterion, normalised_sequence)
        except (NumericalError, np.linalg.LinAlgError, ValueError):
            return np.inf
        return float(v) if np.isfinite(v) else np.inf

    def normalised_sequence(n: int) -> np.ndarray:
        return target.stable_sequence(n) / target.gain_scale

    bt = balanced_truncation_discrete(target.stable, order)
    starts = _starts(param, ga_run.best, bt, _padded(previous, order))
    t1 = time.perf_counter()
    refinement, start = _refined(fitness, starts, accurate, spec) if spec.refine.enabled else (None, None)
    hybrid_genes = refinement.genes if refinement is not None else None
    refine_seconds = time.perf_counter() - t1
    models, published = _user_models(target, param, ga_run.best, hybrid_genes, bt, spec)
    norms = _norms_of(target, models, notes)
    value = lambda name: norms[name].value(spec.criterion) if name in norms else None  # noqa: E731
    ga_model = RunModel(models["ga"], value("ga"), ga_seconds)
    hybrid = RunModel(models["hybrid"], value("hybrid"), ga_seconds + refine_seconds) if "hybrid" in models else None
    baselines = {k: RunModel(models[k], value(k)) for k in ["balanced_truncation", *spec.published]}
    best = (hybrid or ga_model).error
    bound = hankel_lower_bound(hsv, order) if hsv is not None and spec.criterion in BOUNDED_BY_HSV else None
    checks = reduction_checks(norms, hsv, {k: _Order(models[k].order) for k in norms}, n_u)
    if hybrid is not None and best is not None:
        # balanced truncation does not match the DC gain: with match_dc_gain only the GA is a rival
        rivals = (ga_model,) if spec.match_dc_gain else (ga_model, baselines["balanced_truncation"])
        checks.append(_hybrid_not_worse(best, [m.error for m in rivals if m.error is not None]))
    return ReductionRun(
        criterion=spec.criterion,
        order=spec.order,
        ga=ga_model,
        ga_run=ga_run,
        hybrid=hybrid,
        refinement=refinement,
        baselines=baselines,
        published=published,
        norms=norms,
        lower_bound=bound,
        gap=(best - bound) / bound if bound and best is not None else None,
        rom_name="hybrid" if hybrid is not None else "ga",
        hybrid_start=start,
        notes=tuple(notes),
        checks=tuple(checks),
        unstable_order=n_u,
        time_scale=1.0,
        gain_scale=target.gain_scale,
        stable_rom=param.system(hybrid_genes if hybrid_genes is not None else ga_run.best),
    )


def _starts(param: DiscreteParametrisation, ga_best, bt: BlockModal, padded: BlockModal | None) -> dict:
    """IPOPT's starts: the GA's best, balanced truncation and the order below's ROM, where representable."""
    starts = {"ga": ga_best}
    for name, system in (("balanced_truncation", bt), ("previous_order", padded)):
        if system is not None:
            try:
                starts[name] = param.from_system(system)
            except ValueError:  # clustered poles: not a sum of distinct factors
                pass
    return starts


def _refined(fitness: DiscreteFitness, starts: dict, accurate, spec: ReductionSpec):
    """IPOPT from every start within START_SPREAD of the most accurate one: (the winner's refinement, its start)."""
    errors = {name: accurate(g) for name, g in starts.items()}
    iterations = spec.refine.max_iterations
    if spec.criterion == "hinf":
        iterations = min(iterations, HINF_ITERATIONS)
    least = min(errors.values())
    runs = {
        name: refine_discrete(fitness, g, accurate, iterations)
        for name, g in starts.items()
        if errors[name] <= START_SPREAD * least or not np.isfinite(least)
    }
    start = _winner(runs)
    return runs[start], start


def _user_models(target: DiscreteTarget, param, ga_best, hybrid_genes, bt: BlockModal, spec: ReductionSpec):
    """Every model of the run in the user's units, and the published models' sources."""
    models = {"ga": target.to_user(param.system(ga_best))}
    if hybrid_genes is not None:
        models["hybrid"] = target.to_user(param.system(hybrid_genes))
    models["balanced_truncation"] = target.to_user(bt)
    published = {}
    ts = target.plant.sampling_time
    for name, p in spec.published.items():
        models[name] = discrete_from_polynomials(p.num, p.den, 0, ts)  # descending z, num padded: q^-1 ascending
        published[name] = {"source": p.source, "error": p.error, "criterion": p.criterion or spec.criterion}
    return models, published


def _norms_of(target: DiscreteTarget, models: dict, notes: list[str]) -> dict:
    """Every norm of every model that keeps the HOM's delay and unstable part (a note for the others)."""
    norms = {}
    hom_stable = _user_stable(target)
    for name, m in models.items():
        part = target.stable_user(m)
        if part is None:
            notes.append(f"the published model {name!r} does not keep the HOM's delay and unstable part: not compared")
            continue
        norms[name] = discrete_error_norms(
            hom_stable, part, target.plant.sampling_time, hom_sequence=target.stable_sequence
        )
    return norms


def _hybrid_not_worse(best: float, others: list[float]):
    worst = min(others) if others else np.inf
    return check(
        "hybrid_not_worse",
        bool(best <= worst * (1 + 1e-9)),
        f"hybrid {best:.6g} against the best of GA and balanced truncation {worst:.6g}",
        "hybrid",
        best,
        worst,
    )


TIE = 1e-9  # refinements whose errors agree to this (relative) are a tie, decided by START_PREFERENCE
START_PREFERENCE = ("balanced_truncation", "previous_order", "ga")


def _winner(runs: dict) -> str:
    """The start whose refinement is best; a tie to :data:`TIE` (rounding decides it otherwise, and
    so the BLAS kernels) goes to the first of :data:`START_PREFERENCE`."""
    best = min(r.error for r in runs.values())
    tied = [k for k, r in runs.items() if r.error <= best * (1 + TIE) + 1e-300]
    return min(tied, key=START_PREFERENCE.index)


@dataclass(frozen=True)
class _Order:
    order: int


def _user_stable(target: DiscreteTarget) -> BlockModal:
    s, k0 = target.stable, target.gain_scale
    return BlockModal(s.poles, s.residues * k0, tuple(_scaled(b, k0) for b in s.blocks), 0.0)


def _notes(plant: DiscretePlant, target: DiscreteTarget, order: int) -> list[str]:
    notes = [f"a discrete plant at Ts = {plant.sampling_time:g} s: the errors are those of the impulse-response "
             "sequence (l1, h2, ise) and of the unit circle (hinf)"]  # fmt: skip
    if plant.rational.D:
        notes.append(f"the HOM's feedthrough D = {plant.rational.D:.6g} is carried by every ROM unchanged")
    if plant.delay:
        notes.append(f"the plant's delay of {plant.delay} sample(s) is kept exactly by every ROM")
    if target.unstable_order:
        notes.append(
            f"the HOM has {target.unstable_order} pole(s) on or outside the unit circle: kept exactly in every ROM; "
            f"the stable part is reduced to order {order} and the reported errors are those of the stable part"
        )
    return notes


def initial_range(fitness: DiscreteFitness) -> tuple[np.ndarray, np.ndarray]:
    """Reflection genes up to a decade slower than the HOM's slowest pole; numerator genes within
    three times the largest impulse-response value."""
    rom = fitness.rom
    rho = float(np.max(np.abs(fitness.hom.eigenvalues)))
    reach = np.arctanh(min(1 - (1 - rho) / 10, 1 - 1e-9))
    scale = 3 * max(float(np.max(np.abs(fitness.sequence))), 1e-300)
    lower = np.r_[np.full(rom.order, -reach), np.full(rom.genes - rom.order, -scale)]
    return lower, -lower


def balanced_truncation_discrete(system: BlockModal, order: int) -> BlockModal:
    """Discrete square-root balanced truncation (SLICOT AB09AD, dico 'D') of a stable system."""
    A, B, C, _ = system.state_space()
    n = A.shape[0]
    nr, Ar, Br, Cr, _ = ab09ad("D", "B", "N", n, 1, 1, A.copy(), B.copy(), C.copy(), nr=order)
    return block_modal(Ar[:nr, :nr], Br[:nr, :], Cr[:, :nr])


def _padded(previous: BlockModal | None, order: int) -> BlockModal | None:
    """The order below's ROM with a real pole of zero residue (the same model, one order up, where
    IPOPT can move the pair apart)."""
    if previous is None or previous.order != order - 1 or previous.blocks:
        return None
    lam = previous.eigenvalues
    p = 0.5 * float(np.min(np.abs(lam))) if lam.size else 0.5
    return BlockModal(np.r_[previous.poles, p + 0j], np.r_[previous.residues, 0.0 + 0j], (), 0.0)


def discrete_absolute_tolerance(spec: ReductionSpec, plant: DiscretePlant) -> float | None:
    """``tolerance`` in the criterion's units: a relative one times the norm of the HOM's part inside
    the unit circle (the part every ROM approximates)."""
    if spec.tolerance is None:
        return None
    if isinstance(spec.tolerance, float | int):
        return float(spec.tolerance)
    target = discrete_target(plant)
    zero = BlockModal(np.array([0.0 + 0j]), np.array([0.0 + 0j]), (), 0.0)
    norm = discrete_error_norms(_user_stable(target), zero, plant.sampling_time).value(spec.criterion)
    assert norm is not None  # every discrete norm is computed
    return float(spec.tolerance.relative * norm)
