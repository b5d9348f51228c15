"""``studio check``: the problem validated, its plant built and analysed, and the checks that
need the built plant (the schema alone cannot see them)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from studio.errors import ProblemError
from studio.plant.analysis import HomAnalysis, analyse_hom
from studio.plant.build import Plant, build_discrete_plant, build_plant
from studio.plant.discrete import DiscretePlant
from studio.plant.discrete_analysis import analyse_discrete
from studio.problem.family import model_names
from studio.problem.schema import CovarianceFile, Problem
from studio.uncertainty.parameters import check_uncertainty


def with_absolute_model_file(problem: Problem, source: str = "<problem>") -> Problem:
    """The problem with a relative ``plant.state_space.file`` (and ``uncertainty.covariance.file``) made absolute (from the problem
    file's folder, ``source``, or the working folder), so that the perturbed plants of an
    uncertainty section, built anywhere, read the same file."""
    folder = model_folder(source) or Path.cwd()
    spec = problem.plant.state_space
    if spec is not None and spec.file is not None and not Path(spec.file).is_absolute():
        resolved = str((folder / spec.file).resolve())
        plant = problem.plant.model_copy(update={"state_space": spec.model_copy(update={"file": resolved})})
        problem = problem.model_copy(update={"plant": plant})
    section = problem.uncertainty
    covariance = section.covariance if section is not None else None
    if section is not None and isinstance(covariance, CovarianceFile) and not Path(covariance.file).is_absolute():
        absolute = covariance.model_copy(update={"file": str((folder / covariance.file).resolve())})
        problem = problem.model_copy(update={"uncertainty": section.model_copy(update={"covariance": absolute})})
    return problem


def model_folder(source: str) -> Path | None:
    """The folder a relative model file is read from: the problem file's (None: the working folder)."""
    path = Path(source)
    return path.parent if path.is_file() else None


def prepare_plant(problem: Problem, source: str = "<problem>") -> tuple[Plant, HomAnalysis]:
    """Build and analyse the HOM, and check the problem against it (``studio check`` stops here).

    A model file (``plant.state_space.file``) is read relative to the problem file's folder
    (``source``), or to the working folder for a problem given in memory."""
    try:
        plant = build_plant(problem.plant, model_folder(source))
    except ProblemError as exc:
        raise ProblemError(f"{source}: {exc}") from None
    hom = analyse_hom(plant.hom)
    check_against_plant(problem, hom, plant.hom.order, source)
    return plant, hom


def prepare_discrete_plant(problem: Problem, source: str = "<problem>") -> tuple[DiscretePlant, HomAnalysis]:
    """Build and analyse a discrete plant (``plant.discrete``, or ``plant.state_space`` with a
    ``sampling_time``), and check the problem against it."""
    try:
        plant = build_discrete_plant(problem.plant, model_folder(source))
    except ProblemError as exc:
        raise ProblemError(f"{source}: {exc}") from None
    hom = analyse_discrete(plant)
    check_against_plant(problem, hom, plant.order, source)
    _check_sequence_length(problem, plant, source)
    if problem.control is not None and plant.delay + problem.control.delay > 100:
        raise ProblemError(
            f"{source}: plant.discrete.delay: {plant.delay} samples with control.delay {problem.control.delay}, "
            "above the 100 supported"
        )
    return plant, hom


def _check_sequence_length(problem: Problem, plant: DiscretePlant, source: str) -> None:
    """A sequence criterion (l1, h2, ise) sums the impulse response until its slowest mode has died
    out: refuse one that would need more samples than the norms sum."""
    from studio.reduction.discrete_norms import MAX_SAMPLES, TAIL_TOLERANCE, decay_samples
    from studio.reduction.discrete_stage import discrete_target

    if problem.reduction is None or problem.reduction.criterion == "hinf":
        return
    stable = discrete_target(plant).stable
    needed = decay_samples(stable, TAIL_TOLERANCE)
    if needed > MAX_SAMPLES:
        rho = float(np.max(np.abs(stable.eigenvalues)))
        raise ProblemError(
            f"{source}: reduction.criterion: {problem.reduction.criterion} sums the impulse-response sequence until "
            f"its slowest pole (|z| = {rho:.10g}) has decayed by {TAIL_TOLERANCE:g}: {needed:.3g} samples, above the "
            f"{MAX_SAMPLES} supported; use hinf, or a model at a longer sampling period "
            f"(got {problem.reduction.criterion})"
        )


MAX_SIMULATION_SAMPLES = 200_000
MAX_GA_BYTES = 2 * 1024**3  # the largest array the GA's fitness may build for one population


def check_against_plant(problem: Problem, hom: HomAnalysis, order: int, source: str) -> None:
    """Raise :class:`ProblemError` where the problem asks what this plant cannot give."""
    _check_design_models(problem, source)
    if not (
        np.all(np.isfinite(hom.poles))
        and np.all(np.isfinite(hom.zeros))
        and np.isfinite(hom.dc_gain) | (hom.unstable_order > 0)
    ):
        raise ProblemError(
            f"{source}: plant: coefficients too extreme to analyse in double precision (non-finite poles or zeros)"
        )
    if (
        problem.control is not None
        and problem.plant.delay / problem.control.sampling_time + problem.control.delay > 100
    ):
        raise ProblemError(
            f"{source}: plant.delay: {problem.plant.delay / problem.control.sampling_time:.3g} sampling periods "
            f"(with control.delay, above the 100 supported) (got {problem.plant.delay:g})"
        )
    if problem.control is not None and problem.simulation is not None:
        samples = problem.simulation.duration / problem.control.sampling_time
        if samples > MAX_SIMULATION_SAMPLES:
            raise ProblemError(
                f"{source}: simulation.duration: {samples:.3g} sampling periods, above the {MAX_SIMULATION_SAMPLES} limit "
                f"(got {problem.simulation.duration:g})"
            )
    if problem.uncertainty is not None:
        check_uncertainty(problem, source)
        if problem.uncertainty.worst_case is not None:
            from studio.robustness.family import plant_family

            plant_family(problem, problem.uncertainty.worst_case.reach, source, key="uncertainty.worst_case")
    spec = problem.reduction
    if spec is None:
        return
    orders = spec.candidate_orders(order, hom.unstable_order)
    key = "reduction.orders" if spec.orders is not None else "reduction.order"
    if not orders:  # auto, with no order between the unstable part's and the HOM's
        raise ProblemError(
            f"{source}: reduction.order: auto has no order to try between the {hom.unstable_order} unstable or marginal "
            f"pole(s) and the HOM order {order} (got auto)"
        )
    if max(orders) >= order:
        raise ProblemError(f"{source}: {key}: must be below the HOM order {order} (got {max(orders)})")
    needed = _fitness_bytes(spec.criterion, spec.ga.population, max(orders))
    if needed > MAX_GA_BYTES:
        raise ProblemError(
            f"{source}: reduction.ga.population: {spec.ga.population} individuals of order {max(orders)} need about "
            f"{needed / 1024**3:.1f} GiB for the fitness, above the {MAX_GA_BYTES / 1024**3:.0f} GiB limit (got {spec.ga.population})"
        )
    if hom.unstable_order and min(orders) <= hom.unstable_order:
        raise ProblemError(
            f"{source}: {key}: must exceed the {hom.unstable_order} unstable or marginal pole(s), which every ROM "
            f"keeps exactly (got {min(orders)})"
        )
    if spec.match_dc_gain and hom.unstable_order == 0 and hom.dc_gain == 0:
        raise ProblemError(
            f"{source}: reduction.match_dc_gain: the HOM has a zero at the origin (DC gain 0), so there is no DC gain to "
            "match (got true)"
        )


def _fitness_bytes(criterion: str, population: int, order: int) -> int:
    """Peak temporary of one fitness call: H-infinity builds population x order x frequencies
    complex responses (about 400 + 7 per order), ISE/H2 population x order x order cross terms;
    the compiled L1 kernel streams its samples and holds only population x 1200 reals."""
    if criterion == "hinf":
        return population * order * (400 + 7 * order) * 16 * 2
    if criterion in ("ise", "h2"):
        return population * order * order * 16 * 2
    return population * 1200 * 8 * 2


def _check_design_models(problem: Problem, source: str) -> None:
    if problem.control is None:
        return
    allowed = set(model_names(problem))
    for name, design in problem.control.designs.items():
        model = getattr(design, "model", None)
        if model is not None and model not in allowed:
            why = "needs a reduction section" if model == "rom" else f"must be one of {sorted(allowed)}"
            raise ProblemError(f"{source}: control.designs.{name}.model: {why} (got {model!r})")
        for other in getattr(design, "robust_over", None) or ():
            if other == "uncertainty" and problem.uncertainty is None:
                raise ProblemError(
                    f"{source}: control.designs.{name}.robust_over: 'uncertainty' needs an uncertainty "
                    "section in the problem file (got 'uncertainty')"
                )
            if other != "uncertainty" and other not in allowed:
                why = (
                    "needs a reduction section"
                    if other == "rom"
                    else f"must name one of {sorted(allowed | {'uncertainty'})}"
                )
                raise ProblemError(f"{source}: control.designs.{name}.robust_over: {why} (got {other!r})")
