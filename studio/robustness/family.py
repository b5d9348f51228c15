"""A plant family: the plant's transfer function as factors whose coefficients are functions of
the uncertain parameters, evaluated alike on floats and on balls (python-flint ``arb``).

The box comes from the problem's ``uncertainty`` section: a ``relative`` range is nominal·(1 ± r),
a ``uniform`` range its two ends, a ``normal`` range mean ± ``reach`` standard deviations.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from types import SimpleNamespace

import numpy as np

from studio.errors import ProblemError
from studio.model.rules import WORST_CASE_REACH
from studio.plant.antiroll_bar import actuator_coefficients
from studio.plant.state_space import state_space_matrices
from studio.problem.schema import Problem, RelativeRange, StateSpaceSpec, UniformRange
from studio.robustness.realisation import MAX_ORDER, enclosed_transfer_function, midpoints
from studio.uncertainty.coefficients import CoefficientSet, coefficient_set
from studio.uncertainty.parameters import parameter_space

NORMAL_REACH = WORST_CASE_REACH

Factors = list[tuple[list, list]]  # (num, den) per factor, descending powers of s


@dataclass(frozen=True)
class Ellipsoid:
    """An ellipsoid origin + axes·u, |u| <= 1, of the parameters ``names``: a box's coordinates
    are then u (the ellipsoid's principal axes, scaled to its radius)."""

    names: tuple[str, ...]
    origin: np.ndarray
    axes: np.ndarray  # (parameters, axes): the columns are the principal semi-axes

    def named(self, u: np.ndarray) -> dict[str, float]:
        return dict(zip(self.names, map(float, self.origin + self.axes @ np.asarray(u, float))))

    def coordinates(self, parameters: dict) -> np.ndarray:
        """u of the named parameters (least squares: exact for a point of the ellipsoid's span)."""
        theta = np.array([parameters[n] for n in self.names]) - self.origin
        return np.linalg.lstsq(self.axes, theta, rcond=None)[0]


@dataclass(frozen=True)
class ParameterBox:
    """The uncertain parameters' names, nominal point and ranges; ``limits`` are physical (open).

    With an ``ellipsoid``, the set is the ball |u - nominal| <= the half-width (the same in every
    dimension) that the box bounds, u the ellipsoid's coordinates: a search discards the cells
    outside it and attains values at its points only."""

    names: tuple[str, ...]
    nominal: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    limits: tuple[tuple[float | None, float | None], ...]
    ellipsoid: Ellipsoid | None = None

    def scaled(self, k: float) -> ParameterBox:
        """The box scaled by ``k`` about its nominal point (clipped to nothing: check ``physical``)."""
        lo = self.nominal - k * (self.nominal - self.lower)
        hi = self.nominal + k * (self.upper - self.nominal)
        return replace(self, lower=lo, upper=hi)

    def halves(self) -> tuple[ParameterBox, ParameterBox]:
        """The box cut in two across its widest range (relative to the nominal values)."""
        dim = int(np.argmax((self.upper - self.lower) / np.maximum(np.abs(self.nominal), 1e-300)))
        mid = (self.lower[dim] + self.upper[dim]) / 2
        upper, lower = self.upper.copy(), self.lower.copy()
        upper[dim], lower[dim] = mid, mid
        return replace(self, upper=upper), replace(self, lower=lower)

    def reached(self, lower: np.ndarray, upper: np.ndarray) -> float:
        """The least k for which k·set (about the nominal point) meets the cell [lower, upper]: the
        box's largest relative reach, or the ball's distance to the cell."""
        up, down = self.upper - self.nominal, self.nominal - self.lower
        reach = np.zeros(lower.size)
        with np.errstate(divide="ignore", invalid="ignore"):
            above, below = lower > self.nominal, upper < self.nominal
            reach[above] = (lower[above] - self.nominal[above]) / up[above]
            reach[below] = (self.nominal[below] - upper[below]) / down[below]
        if not reach.size:
            return 0.0
        return float(np.linalg.norm(reach)) if self.ellipsoid is not None else float(reach.max())

    def holds(self, lower: np.ndarray, upper: np.ndarray) -> bool:
        """Whether the cell meets the set (the box itself, or its ball)."""
        return self.ellipsoid is None or self.reached(lower, upper) <= 1 + 1e-12

    def into(self, point: np.ndarray) -> np.ndarray:
        """The point, or for a ball a point outside it drawn radially onto its sphere."""
        if self.ellipsoid is None:
            return point
        half = np.where(self.upper > self.nominal, self.upper - self.nominal, 1.0)
        radius = float(np.linalg.norm((point - self.nominal) / half))
        return point if radius <= 1 else self.nominal + (point - self.nominal) / (radius * (1 + 1e-15))

    def named(self, point: np.ndarray) -> dict[str, float]:
        """The plant's parameters by name (an ellipsoid's coordinates turned into its parameters)."""
        if self.ellipsoid is not None:
            return self.ellipsoid.named(point)
        return {n: float(v) for n, v in zip(self.names, point)}

    def point_of(self, parameters: dict) -> np.ndarray:
        """The box's coordinates of the named parameters (the inverse of :meth:`named`)."""
        if self.ellipsoid is not None:
            return self.ellipsoid.coordinates(parameters)
        return np.array([parameters[n] for n in self.names], float)

    @property
    def physical(self) -> bool:
        """Whether every value in the (closed) box respects the parameters' physical limits."""
        for lo, hi, (low_limit, high_limit) in zip(self.lower, self.upper, self.limits):
            if low_limit is not None and lo <= low_limit:
                return False
            if high_limit is not None and hi >= high_limit:
                return False
        return True

    def largest_physical_scale(self) -> float:
        """The supremum of k for which :meth:`scaled` stays physical (inf if unlimited)."""
        k = np.inf
        for nom, lo, hi, (low_limit, high_limit) in zip(self.nominal, self.lower, self.upper, self.limits):
            if low_limit is not None and nom > lo:
                k = min(k, (nom - low_limit) / (nom - lo))
            if high_limit is not None and hi > nom:
                k = min(k, (high_limit - nom) / (hi - nom))
        return float(k)


@dataclass(frozen=True)
class PlantFamily:
    """The plant as factors of parameters: ``factors(values)`` reads every number it uses from
    ``values`` (``constants`` updated with the uncertain parameters' values), so that ball
    arithmetic sees exact inputs; ``delay``: the continuous input delay (s), not uncertain.
    A discrete family (``sampling_time`` its period) has one factor (B, A), ascending powers of
    q^-1, the plant's delay in B."""

    box: ParameterBox
    constants: dict[str, float]
    factors: Callable[[dict], Factors]
    delay: float
    reach: float | None  # the normal ranges' reach in standard deviations, if any
    sampling_time: float | None = None  # a discrete family's sampling period, s
    fixed: dict[str, float] = field(default_factory=dict)  # parameters outside the box, one value ({"delay": d})

    def values(self, uncertain: dict, number: Callable = float) -> dict:
        """Every value ``factors`` reads, the constants converted by ``number``."""
        return {**{k: number(v) for k, v in self.constants.items()}, **uncertain}

    def plant_factors(self, point: np.ndarray, number: Callable = float) -> Factors:
        """The factors at a point of the box (a float array in ``box.names`` order)."""
        return self.factors(self.values(dict(zip(self.box.names, map(number, point))), number))


def plant_family(
    problem: Problem, reach: float = NORMAL_REACH, source: str = "problem", key: str = "worst_case"
) -> PlantFamily:
    """The family of plants the problem's ``uncertainty`` section describes (errors name ``key``)."""
    spec = problem.uncertainty
    if spec is None:
        raise ProblemError(f"{source}: {key}: needs an uncertainty section (got none)")
    if problem.plant.discrete is not None:
        return _discrete_family(problem, reach, source)
    box, has_normal = _parameter_box(problem, reach, source, key)
    constants, factors = _factors_of(problem, source, key)
    nominal_factors = factors({**constants, **dict(zip(box.names, box.nominal))})
    degree = sum(len(den) - len(num) for num, den in nominal_factors)
    if degree < 1:
        raise ProblemError(f"{source}: {key}: the plant must be strictly proper for its ZOH (relative degree {degree})")
    return PlantFamily(box, constants, factors, float(problem.plant.delay), reach if has_normal else None)


def plant_families(
    problem: Problem, reach: float = NORMAL_REACH, source: str = "problem", key: str = "worst_case"
) -> tuple[PlantFamily, ...]:
    """The families of :func:`plant_family`, one per delay of ``uncertainty.delay`` (each with
    ``fixed = {"delay": d}``), or the one family."""
    from studio.uncertainty.parameters import perturbed_problem

    spec = problem.uncertainty
    delays = spec.delay if spec is not None and spec.delay is not None else None
    if delays is None:
        return (plant_family(problem, reach, source, key),)
    out = []
    for d in sorted(delays):
        family = plant_family(perturbed_problem(problem, {"delay": float(d)}), reach, source, key)
        out.append(replace(family, fixed={"delay": float(d)}))
    return tuple(out)


def _parameter_box(problem: Problem, reach: float, source: str, key: str = "worst_case") -> tuple[ParameterBox, bool]:
    """The box of ``uncertainty.parameters`` (and whether a normal range is in it)."""
    spec = problem.uncertainty
    assert spec is not None
    space = parameter_space(problem)
    names, nominal, lower, upper, limits = [], [], [], [], []
    has_normal = False
    for name, dist in spec.parameters.items():
        if name not in space:
            raise ProblemError(f"{source}: uncertainty.parameters.{name}: unknown parameter for this plant")
        info = space[name]
        if isinstance(dist, RelativeRange):
            a, b = sorted((info.nominal * (1 - dist.relative), info.nominal * (1 + dist.relative)))
            centre = info.nominal
        elif isinstance(dist, UniformRange):
            a, b = dist.uniform
            centre = info.nominal if a <= info.nominal <= b else (a + b) / 2
        else:
            has_normal = True
            a, b = dist.normal.mean - reach * dist.normal.std, dist.normal.mean + reach * dist.normal.std
            centre = dist.normal.mean
        names.append(name)
        nominal.append(centre)
        lower.append(a)
        upper.append(b)
        limits.append((info.lower_limit, info.upper_limit))
    box = ParameterBox(tuple(names), np.array(nominal), np.array(lower), np.array(upper), tuple(limits))
    if not box.physical:
        raise ProblemError(
            f"{source}: {key}: the box reaches a non-physical value (normal ranges taken as mean ± {reach:g} std)"
        )
    return box, has_normal


def _discrete_family(problem: Problem, reach: float, source: str) -> PlantFamily:
    """The family of a discrete plant over its coefficients' box, its covariance's ellipsoid
    (:func:`_ellipsoid_family`), or the ranges ``uncertainty.parameters`` gives its coefficients."""
    spec, plant = problem.uncertainty, problem.plant.discrete
    assert spec is not None and plant is not None
    coefficients = coefficient_set(problem, source)
    if coefficients is not None and coefficients.factor is not None:
        return _ellipsoid_family(problem, coefficients)
    if coefficients is not None:
        lower, upper = coefficients.bounds()
        keep = [i for i, n in enumerate(coefficients.names) if n in coefficients.varying]
        names = tuple(coefficients.names[i] for i in keep)
        box = ParameterBox(names, coefficients.nominal[keep], lower[keep], upper[keep], ((None, None),) * len(keep))
        has_normal = False
    else:
        box, has_normal = _parameter_box(problem, reach, source)
    if not box.names and not spec.delay:
        raise ProblemError(f"{source}: uncertainty: no coefficient varies (every standard deviation is 0)")
    constants, polynomials = _discrete_factors(plant, lambda values, name: values[name])
    return PlantFamily(box, constants, polynomials, 0.0, reach if has_normal else None, plant.sampling_time)


def _discrete_factors(plant, coefficient: Callable) -> tuple[dict[str, float], Callable[[dict], Factors]]:
    """Every coefficient of the discrete plant as a constant, and its one factor (B with its delay,
    A), each coefficient read by ``coefficient(values, name)``."""
    constants = {f"A[{i}]": float(a) for i, a in enumerate(plant.A)}
    constants.update({f"B[{i}]": float(b) for i, b in enumerate(plant.B)})
    n_a, n_b, delay = len(plant.A), len(plant.B), plant.delay

    def polynomials(values: dict) -> Factors:
        B = [0.0] * delay + [coefficient(values, f"B[{i}]") for i in range(n_b)]
        return [(B, [coefficient(values, f"A[{i}]") for i in range(n_a)])]

    return constants, polynomials


def _ellipsoid_family(problem: Problem, coefficients: CoefficientSet) -> PlantFamily:
    """The family over the ellipsoid of a covariance, in its coordinates u (θ = θ0 + L u, |u| <= 1):
    the box [-1, 1]^r of its r principal axes of non-zero length, searched on its ball."""
    plant = problem.plant.discrete
    assert plant is not None and coefficients.factor is not None
    lengths = np.linalg.norm(coefficients.factor, axis=0)
    axes = coefficients.factor[:, lengths > 1e-14 * max(float(lengths.max()), 1e-300)]
    rank = axes.shape[1]
    names = tuple(f"axis[{j + 1}]" for j in range(rank))
    ellipsoid = Ellipsoid(coefficients.names, coefficients.nominal, axes)
    box = ParameterBox(names, np.zeros(rank), -np.ones(rank), np.ones(rank), ((None, None),) * rank, ellipsoid)
    where = {n: i for i, n in enumerate(coefficients.names)}
    origin = [float(x) for x in coefficients.nominal]
    columns = [[float(x) for x in row] for row in axes]

    def coefficient(values: dict, name: str):
        i = where.get(name)
        if i is None:
            return values[name]
        out = origin[i]
        for j, weight in enumerate(columns[i]):
            if weight:
                out = values[names[j]] * weight + out
        return out

    constants, polynomials = _discrete_factors(plant, coefficient)
    return PlantFamily(box, constants, polynomials, 0.0, None, plant.sampling_time)


def _factors_of(problem: Problem, source: str, key: str) -> tuple[dict[str, float], Callable[[dict], Factors]]:
    """The constants and the factor function of the problem's plant form."""
    plant = problem.plant
    if plant.physical is not None:
        base = {k: v for k, v in plant.physical.parameters.model_dump().items() if not isinstance(v, bool)}
        ratio = bool(plant.physical.parameters.transducer_ratio)

        def physical(values: dict) -> Factors:
            return list(actuator_coefficients(SimpleNamespace(**values, transducer_ratio=ratio)).values())

        return {k: float(v) for k, v in base.items()}, physical
    scale = {"gain": 1.0, "time_scale": 1.0}
    if plant.transfer_function is not None:
        tf = plant.transfer_function
        constants = {**scale, **{f"num[{i}]": c for i, c in enumerate(tf.num)}}
        constants.update({f"den[{i}]": c for i, c in enumerate(tf.den)})
        n_num, n_den = len(tf.num), len(tf.den)

        def coefficients(values: dict) -> Factors:
            k = values["time_scale"]
            num = [values["gain"] * c for c in _with_time_scale([values[f"num[{i}]"] for i in range(n_num)], k)]
            return [(num, _with_time_scale([values[f"den[{i}]"] for i in range(n_den)], k))]

        return constants, coefficients
    if plant.zpk is not None:
        z = plant.zpk
        constants = {**scale, "zpk.gain": float(z.gain)}
        kinds = {}
        for key in ("zeros", "poles"):
            for i, r in enumerate(getattr(z, key)):
                kinds[f"{key}[{i}]"] = isinstance(r, list)
                constants[f"{key}[{i}].re"] = float(r[0]) if isinstance(r, list) else float(r)
                constants[f"{key}[{i}].im"] = float(r[1]) if isinstance(r, list) else 0.0

        def zpk(values: dict) -> Factors:
            k = values["time_scale"]
            factors = [([values["zpk.gain"] * values["gain"]], [1.0])]
            for name, pair in kinds.items():
                a, b = values[f"{name}.re"], values[f"{name}.im"]
                factor = _with_time_scale([1.0, -2 * a, a * a + b * b] if pair else [1.0, -a], k)
                factors.append((factor, [1.0]) if name.startswith("zeros") else ([1.0], factor))
            return factors

        return constants, zpk
    assert plant.state_space is not None  # the schema asks for exactly one plant form
    return _state_space_factors(plant.state_space, source, key)


def _state_space_factors(spec: StateSpaceSpec, source: str, key: str) -> tuple[dict[str, float], Callable]:
    """One factor from the realisation's enclosed transfer function: balls where the values are
    balls or jets, their centres where the values are floats (the plant named by a point)."""
    A, B, C, D = state_space_matrices(spec.model_copy(update={"gain": 1.0, "time_scale": 1.0}))
    if A.shape[0] > MAX_ORDER:
        raise ProblemError(
            f"{source}: {key}: a state-space plant of order above {MAX_ORDER} is not covered by the enclosures "
            f"(reduce it, or give its transfer function) (got order {A.shape[0]})"
        )
    balls = enclosed_transfer_function(A, B, C, D)
    centres = tuple(midpoints(c) for c in balls)

    def realisation(values: dict) -> Factors:
        k, gain = values["time_scale"], values["gain"]
        num, den = centres if isinstance(k, float) and isinstance(gain, float) else balls
        return [([gain * c for c in _with_time_scale(num, k)], _with_time_scale(den, k))]

    return {"gain": spec.gain, "time_scale": spec.time_scale}, realisation


def _with_time_scale(coefficients: list, k) -> list:
    """The coefficients of p(k s): the coefficient of s^m takes k^m."""
    n = len(coefficients) - 1
    return [c * k ** (n - i) if n - i else c for i, c in enumerate(coefficients)]
