"""The uncertainty of an identified discrete plant's coefficients: a box or an ellipsoid.

An identified model q^-d B(q^-1)/A(q^-1) comes with a standard deviation per coefficient, or
with the covariance of its free coefficients: A[1:], then B from its first to its last non-zero
coefficient (A's leading coefficient and B's zeros are structure, not estimates). Its set is

* the box: each coefficient within ``scale`` standard deviations of its value, or
* the ellipsoid of the estimate: (θ - θ0)^T Σ^-1 (θ - θ0) <= χ²_n(``confidence``), the region
  that holds the true coefficients with that probability for a Gaussian estimate.

Draws are uniform in the set: in the box, each coefficient by its own unit coordinate; in the
ellipsoid, θ0 + L ρ^(1/n) z/|z| (z normal from n unit coordinates, ρ the last one, L L^T =
χ² Σ), so every draw is in the set and the set's certified bounds cover them all.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from studio.errors import ProblemError
from studio.problem.schema import CovarianceFile, Problem
from studio.problem.uncertainty import checked_covariance

KEY = "uncertainty"


@dataclass(frozen=True)
class CoefficientSet:
    """The free coefficients' names (``A[i]``, ``B[i]``), values, and their set.

    ``half``: each coefficient's half-width, the box's or the ellipsoid's bounding box's;
    ``factor``: for the ellipsoid, L with L L^T = χ²·Σ (None for a box)."""

    names: tuple[str, ...]
    nominal: np.ndarray
    half: np.ndarray
    factor: np.ndarray | None = None

    @property
    def shape(self) -> str:
        return "box" if self.factor is None else "ellipsoid"

    @property
    def varying(self) -> tuple[str, ...]:
        """The coefficients whose range is not a single value."""
        return tuple(n for n, h in zip(self.names, self.half) if h > 0)

    @property
    def unit_dimensions(self) -> int:
        """Unit coordinates per draw: one per coefficient, and one more for the ellipsoid's radius."""
        return len(self.names) + (self.factor is not None)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The box, or the ellipsoid's bounding box."""
        return self.nominal - self.half, self.nominal + self.half

    def draw(self, unit: np.ndarray) -> np.ndarray:
        """Coefficients uniform in the set from points of the unit cube, (draws, :attr:`unit_dimensions`)."""
        import scipy.special

        n = len(self.names)
        if self.factor is None:
            return self.nominal + self.half * (2 * unit[:, :n] - 1)
        z = scipy.special.ndtri(np.clip(unit[:, :n], 1e-16, 1 - 1e-16))
        norms = np.linalg.norm(z, axis=1, keepdims=True)
        direction = np.where(norms > 0, z / np.where(norms > 0, norms, 1.0), 0.0)
        radius = unit[:, [n]] ** (1.0 / n)
        return self.nominal + (radius * direction) @ self.factor.T

    def inside(self, values: np.ndarray, slack: float = 1e-9) -> np.ndarray:
        """Whether each row of ``values`` lies in the set (to a relative ``slack``)."""
        values = np.atleast_2d(values)
        if self.factor is None:
            return np.all(np.abs(values - self.nominal) <= self.half * (1 + slack), axis=1)
        u = np.linalg.lstsq(self.factor, (values - self.nominal).T, rcond=None)[0]
        return np.sum(u * u, axis=0) <= 1 + slack


def described_set(problem: Problem) -> str:
    """The uncertainty set in words, as a worst case's ``covers`` says it."""
    spec = problem.uncertainty
    assert spec is not None
    cset = coefficient_set(problem)
    if cset is None:
        what = f"the box of {', '.join(spec.parameters)}" if spec.parameters else "the plant's coefficients"
    elif cset.factor is None:
        what = f"the box of {', '.join(cset.varying)}, each within {spec.scale:g} standard deviations"
    else:
        what = (f"the ellipsoid of {100 * spec.confidence:g} % confidence of the covariance of "
                f"{', '.join(cset.names)} (searched on its principal axes)")  # fmt: skip
    if spec.delay:
        what += f", at each delay of {sorted(spec.delay)} samples"
    return what


def free_coefficients(problem: Problem) -> list[tuple[str, float]]:
    """(name, value) of the discrete plant's free coefficients: A[1:], then B's non-zero ones."""
    spec = problem.plant.discrete
    assert spec is not None  # only a discrete plant has coefficients
    out = [(f"A[{i}]", float(a)) for i, a in enumerate(spec.A) if i]
    out += [(f"B[{i}]", float(b)) for i, b in enumerate(spec.B) if b != 0]
    return out


def coefficient_set(problem: Problem, source: str = "problem") -> CoefficientSet | None:
    """The set the problem's ``uncertainty.coefficients`` or ``covariance`` describes (None for
    neither); ProblemError naming the key where it does not fit the plant."""
    spec = problem.uncertainty
    if spec is None or (spec.coefficients is None and spec.covariance is None):
        return None
    free = free_coefficients(problem)
    names = tuple(n for n, _ in free)
    nominal = np.array([v for _, v in free])
    if spec.coefficients is not None:
        return CoefficientSet(names, nominal, spec.scale * _deviations(problem, source))
    assert spec.covariance is not None
    C = _covariance(spec.covariance, source)
    if C.shape[0] != len(names):
        raise ProblemError(
            f"{source}: {KEY}.covariance: {C.shape[0]}x{C.shape[0]}, but the plant has {len(names)} free coefficients "
            f"({', '.join(names)})"
        )
    import scipy.stats

    chi2 = float(scipy.stats.chi2.ppf(spec.confidence, len(names)))
    eigenvalues, vectors = np.linalg.eigh(C)
    factor = vectors * np.sqrt(np.maximum(eigenvalues, 0.0) * chi2)
    return CoefficientSet(names, nominal, np.sqrt(np.maximum(np.diag(C), 0.0) * chi2), factor)


def _deviations(problem: Problem, source: str) -> np.ndarray:
    """The standard deviations of the free coefficients, each list checked against the plant."""
    spec, plant = problem.uncertainty, problem.plant.discrete
    assert spec is not None and spec.coefficients is not None and plant is not None
    out = []
    for key in ("A", "B"):
        given, values = getattr(spec.coefficients, key), getattr(plant, key)
        where = f"{source}: {KEY}.coefficients.{key}"
        if len(given) != len(values):
            raise ProblemError(
                f"{where}: one standard deviation per coefficient of plant.discrete.{key} ({len(values)}) (got {len(given)})"
            )
        for i, (sigma, value) in enumerate(zip(given, values)):
            fixed = (key == "A" and i == 0) or (key == "B" and value == 0)
            if fixed and sigma != 0:
                what = "A's leading coefficient" if key == "A" else f"B[{i}] = 0, structure (a delay or a zero)"
                raise ProblemError(f"{where}[{i}]: {what} is fixed: its standard deviation must be 0 (got {sigma:g})")
            if not fixed:
                out.append(sigma)
    return np.array(out, float)


def _covariance(given, source: str) -> np.ndarray:
    """The covariance matrix, inline or from its file (relative to the problem file's folder),
    checked symmetric positive semi-definite."""
    key = f"{source}: {KEY}.covariance"
    matrix = given
    if isinstance(given, CovarianceFile):
        from studio.plant.state_space import read_model_file

        path = Path(given.file)
        if not path.is_absolute() and Path(source).is_file():
            path = Path(source).parent / path
        arrays = read_model_file(path, given.file, (given.name,), f"{source}: {KEY}.covariance")
        if given.name not in arrays:
            raise ProblemError(f"{key}.name: the file {given.file!r} holds no array {given.name!r}")
        matrix = np.asarray(arrays[given.name])
        if matrix.dtype.kind not in "biuf":
            raise ProblemError(f"{key}: the array {given.name!r} must be real and numeric (got {matrix.dtype})")
        matrix = matrix.astype(float)
    try:
        return checked_covariance(matrix, key)
    except ValueError as exc:
        raise ProblemError(str(exc)) from None
