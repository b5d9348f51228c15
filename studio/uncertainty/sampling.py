"""Sample designs: every sample's parameter values, drawn up front from the seed.

Each sampling maps points u in (0, 1)^P through each parameter's inverse distribution
function: Latin hypercube (scipy ``qmc.LatinHypercube``), plain Monte Carlo, or a full grid of
stratum midpoints (the last parameter varies fastest).
"""

from __future__ import annotations

import numpy as np

from studio.problem.schema import RelativeRange, UncertaintySpec, UniformRange
from studio.uncertainty.coefficients import CoefficientSet
from studio.uncertainty.parameters import UncertainParameterInfo


def draw_samples(
    spec: UncertaintySpec, space: dict[str, UncertainParameterInfo], coefficients: CoefficientSet | None = None
) -> tuple[list[str], np.ndarray]:
    """Parameter names and their values, one row per sample (``spec.sample_count`` rows): the
    named parameters, the ``coefficients`` set's (uniform in its box or ellipsoid) and the delay
    (uniform over ``spec.delay``), in that order (:func:`drawn_names`).

    Examples
    --------
    >>> from studio.problem.schema import UncertaintySpec
    >>> from studio.uncertainty.parameters import UncertainParameterInfo
    >>> spec = UncertaintySpec(samples=4, seed=1, parameters={"gain": {"uniform": [1.0, 2.0]}})
    >>> names, values = draw_samples(spec, {"gain": UncertainParameterInfo("gain", 1.0, 0.0, True)})
    >>> names, values.shape, bool(np.all((values >= 1) & (values <= 2)))
    (['gain'], (4, 1), True)
    """
    import scipy.stats  # here, not at import: sweep workers only need :func:`sample_stream`

    names = list(spec.parameters)
    rng = np.random.default_rng(spec.seed)
    n, p = spec.sample_count, len(names)
    dims = p + (coefficients.unit_dimensions if coefficients is not None else 0) + (spec.delay is not None)
    if spec.sampling == "latin_hypercube":
        unit = scipy.stats.qmc.LatinHypercube(d=dims, rng=rng).random(n)
    elif spec.sampling == "monte_carlo":
        unit = rng.random((n, dims))
    else:
        counts = [int(spec.points[k] if isinstance(spec.points, dict) else spec.points or 1) for k in names]
        axes = [(np.arange(c) + 0.5) / c for c in counts]
        unit = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, p)
    columns = [_inverse(spec.parameters[name], space[name].nominal, unit[:, j]) for j, name in enumerate(names)]
    if coefficients is not None:
        drawn = coefficients.draw(unit[:, p : p + coefficients.unit_dimensions])
        columns += list(drawn.T)
    if spec.delay is not None:
        choices = np.asarray(sorted(spec.delay), float)
        columns.append(choices[np.minimum((unit[:, -1] * choices.size).astype(int), choices.size - 1)])
    return drawn_names(spec, coefficients), np.stack(columns, axis=1) if columns else np.empty((n, 0))


def drawn_names(spec: UncertaintySpec, coefficients: CoefficientSet | None = None) -> list[str]:
    """The names of :func:`draw_samples`' columns."""
    names = list(spec.parameters) + (list(coefficients.names) if coefficients is not None else [])
    return names + (["delay"] if spec.delay is not None else [])


def _inverse(dist, nominal: float, u: np.ndarray) -> np.ndarray:
    if isinstance(dist, RelativeRange):
        return nominal * (1 + dist.relative * (2 * u - 1))
    if isinstance(dist, UniformRange):
        low, high = dist.uniform
        return low + (high - low) * u
    import scipy.special

    return dist.normal.mean + dist.normal.std * scipy.special.ndtri(u)


def sample_stream(seed: int, index: int) -> np.random.Generator:
    """The random stream of sample ``index``: child ``index`` of ``SeedSequence(seed).spawn``,
    built without spawning the others (the same spawn key)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))
