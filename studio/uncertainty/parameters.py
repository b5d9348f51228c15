"""Which parameters a plant has, their nominal values and physical limits, and perturbed plants.

* physical plants: any numeric key of ``plant.physical.parameters``; limits from the schema
  (``beta_e`` must stay positive, ``C`` non-negative, ...);
* transfer-function plants: ``gain`` (scales num), ``time_scale`` (G(k s)), ``num[i]``, ``den[i]``;
* zpk plants: ``gain`` and ``time_scale``;
* state-space plants: ``gain`` and ``time_scale`` (``plant.state_space.gain``/``time_scale``,
  nominal 1 unless the file sets them);
* discrete plants (``plant.discrete``): the free coefficients ``A[i]`` (i >= 1) and ``B[i]`` (B's
  non-zero ones), unlimited (an identified coefficient's sign is an estimate, not structure), and
  ``delay`` (whole samples) where ``uncertainty.delay`` gives its set.

Gains and time scales are factors (nominal 1) and must stay positive; a coefficient may not
change sign, since its sign is part of the plant's structure.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
from annotated_types import Ge, Gt

from studio.errors import ProblemError
from studio.problem.schema import AntirollBarParameters, Problem, RelativeRange, UniformRange

NORMAL_REACH = 6.0  # a normal range reaches mean ± 6 std: beyond, 2e-9 per sample (recorded, never fatal)
_COEFFICIENT = re.compile(r"^(num|den)\[(\d+)\]$")
_DISCRETE_COEFFICIENT = re.compile(r"^(A|B)\[(\d+)\]$")


@dataclass(frozen=True)
class UncertainParameterInfo:
    name: str
    nominal: float
    lower_limit: float | None  # the value must stay above (strict) or at/above (not strict) this
    strict: bool
    upper_limit: float | None = None  # a negative coefficient must stay below 0 (its sign is structure)

    def allows(self, value: float) -> bool:
        if not np.isfinite(value):
            return False
        if self.lower_limit is not None and (value <= self.lower_limit if self.strict else value < self.lower_limit):
            return False
        return self.upper_limit is None or value < self.upper_limit


def parameter_space(problem: Problem) -> dict[str, UncertainParameterInfo]:
    """Every parameter an ``uncertainty`` block may name for this plant."""
    plant = problem.plant
    if plant.discrete is not None:
        from studio.uncertainty.coefficients import free_coefficients

        out = {n: UncertainParameterInfo(n, v, None, False) for n, v in free_coefficients(problem)}
        out["delay"] = UncertainParameterInfo("delay", float(plant.discrete.delay), 0.0, False)
        return out
    if plant.physical is not None:
        values = plant.physical.parameters
        out = {}
        for name, field in AntirollBarParameters.model_fields.items():
            value = getattr(values, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                continue
            limit, strict = None, False
            for m in field.metadata:
                if isinstance(m, Gt):
                    limit, strict = float(m.gt), True  # type: ignore[arg-type]
                elif isinstance(m, Ge):
                    limit, strict = float(m.ge), False  # type: ignore[arg-type]
            out[name] = UncertainParameterInfo(name, float(value), limit, strict)
        return out
    ss = plant.state_space
    nominal = {"gain": ss.gain, "time_scale": ss.time_scale} if ss is not None else {"gain": 1.0, "time_scale": 1.0}
    out = {k: UncertainParameterInfo(k, float(v), 0.0, True) for k, v in nominal.items()}
    if plant.transfer_function is not None:
        for key in ("num", "den"):
            for i, c in enumerate(getattr(plant.transfer_function, key)):
                if c == 0:
                    continue  # a structural zero stays zero: perturbing it changes the order
                name = f"{key}[{i}]"
                out[name] = (
                    UncertainParameterInfo(name, float(c), 0.0, True)
                    if c > 0
                    else UncertainParameterInfo(name, float(c), None, True, 0.0)
                )
    return out


def check_uncertainty(problem: Problem, source: str) -> None:
    """One-line ProblemError for an unknown parameter or a range reaching a non-physical value."""
    spec = problem.uncertainty
    if spec is None:
        return
    if problem.control is None or not problem.control.designs:
        raise ProblemError(
            f"{source}: uncertainty: needs control.designs to analyse on the perturbed plants (got none)"
        )
    space = parameter_space(problem)
    if problem.plant.discrete is not None:
        _check_discrete(problem, source)
    for name, dist in spec.parameters.items():
        key = f"{source}: uncertainty.parameters.{name}"
        if name == "delay" and problem.plant.discrete is not None:
            raise ProblemError(
                f"{key}: a discrete plant's delay takes whole samples: give uncertainty.delay: [d1, d2, ...]"
            )
        if name not in space:
            known = ", ".join(list(space)[:8]) + (", ..." if len(space) > 8 else "")
            raise ProblemError(f"{key}: unknown parameter for this plant (known: {known}) (got {name!r})")
        info = space[name]
        low, high, what = _reach(dist, info)
        if low is None:
            raise ProblemError(f"{key}: a relative range of a zero nominal value is empty (got {_shown(dist)})")
        if info.upper_limit is not None and high >= info.upper_limit:
            raise ProblemError(
                f"{key}: the range {what} reaches {high:.6g}, changing the coefficient's sign (got {_shown(dist)})"
            )
        if info.lower_limit is not None and (low <= info.lower_limit if info.strict else low < info.lower_limit):
            bound = f"{'>' if info.strict else '>='} {info.lower_limit:g}"
            raise ProblemError(
                f"{key}: the range {what} reaches {low:.6g}, but {name} must be {bound} (got {_shown(dist)})"
            )


def _check_discrete(problem: Problem, source: str) -> None:
    """The coefficient set fits the plant, and every delay of ``uncertainty.delay`` is supported."""
    from studio.uncertainty.coefficients import coefficient_set

    coefficient_set(problem, source)
    spec, control = problem.uncertainty, problem.control
    assert spec is not None and control is not None
    if spec.delay is not None and max(spec.delay) + control.delay > 100:
        raise ProblemError(
            f"{source}: uncertainty.delay: {max(spec.delay)} samples with control.delay {control.delay}, above the 100 "
            f"supported (got {spec.delay})"
        )


def _reach(dist, info: UncertainParameterInfo) -> tuple[float | None, float, str]:
    if isinstance(dist, RelativeRange):
        if info.nominal == 0:
            return None, 0.0, ""
        a, b = sorted((info.nominal * (1 - dist.relative), info.nominal * (1 + dist.relative)))
        return a, b, f"±{dist.relative:g} of {info.nominal:g}"
    if isinstance(dist, UniformRange):
        return dist.uniform[0], dist.uniform[1], f"[{dist.uniform[0]:g}, {dist.uniform[1]:g}]"
    n = dist.normal
    return n.mean - NORMAL_REACH * n.std, n.mean + NORMAL_REACH * n.std, f"mean ± {NORMAL_REACH:g} std"


def _shown(dist) -> str:
    return repr(dist.model_dump())


def perturbed_problem(problem: Problem, values: dict[str, float]) -> Problem:
    """The problem with its plant's parameters replaced by ``values`` (names of :func:`parameter_space`).

    Raises ProblemError where a drawn value is non-physical (a normal draw beyond its reach).
    """
    space = parameter_space(problem)
    for name, v in values.items():
        if not space[name].allows(v):
            raise ProblemError(f"uncertainty.parameters.{name}: drawn value {v:.6g} is non-physical")
    plant = problem.plant
    if plant.discrete is not None:
        return _perturbed_discrete(problem, values)
    if plant.physical is not None:
        params = plant.physical.parameters.model_copy(update={k: float(v) for k, v in values.items()})
        return problem.model_copy(
            update={
                "plant": plant.model_copy(update={"physical": plant.physical.model_copy(update={"parameters": params})})
            }
        )
    if plant.state_space is not None:  # the values replace the spec's gain and time scale
        spec = plant.state_space.model_copy(update={k: float(v) for k, v in values.items()})
        return problem.model_copy(update={"plant": plant.model_copy(update={"state_space": spec})})
    gain, k = float(values.get("gain", 1.0)), float(values.get("time_scale", 1.0))
    if plant.zpk is not None:
        z = plant.zpk
        # G(k s) = gain prod(k s - z)/prod(k s - p) = gain k^(nz - np) prod(s - z/k)/prod(s - p/k)
        scale = lambda roots: [[r[0] / k, r[1] / k] if isinstance(r, list) else r / k for r in roots]  # noqa: E731
        nz = sum(2 if isinstance(r, list) else 1 for r in z.zeros)
        npl = sum(2 if isinstance(r, list) else 1 for r in z.poles)
        new = z.model_copy(
            update={"zeros": scale(z.zeros), "poles": scale(z.poles), "gain": z.gain * gain * k ** (nz - npl)}
        )
        return problem.model_copy(update={"plant": plant.model_copy(update={"zpk": new})})
    tf = plant.transfer_function
    assert tf is not None  # the other plant forms returned above
    coefficients = {"num": list(tf.num), "den": list(tf.den)}
    for name, v in values.items():
        m = _COEFFICIENT.match(name)
        if m:
            coefficients[m.group(1)][int(m.group(2))] = float(v)
    for key in ("num", "den"):  # G(k s): the coefficient of s^m takes k^m
        c = coefficients[key]
        coefficients[key] = [ci * k ** (len(c) - 1 - i) for i, ci in enumerate(c)]
    coefficients["num"] = [ci * gain for ci in coefficients["num"]]
    perturbed = tf.model_copy(update=coefficients)
    return problem.model_copy(update={"plant": plant.model_copy(update={"transfer_function": perturbed})})


def _perturbed_discrete(problem: Problem, values: dict[str, float]) -> Problem:
    """The discrete plant with the coefficients ``A[i]``, ``B[i]`` and the ``delay`` of ``values``."""
    spec = problem.plant.discrete
    assert spec is not None
    update: dict = {"A": list(spec.A), "B": list(spec.B)}
    for name, v in values.items():
        m = _DISCRETE_COEFFICIENT.match(name)
        if m:
            update[m.group(1)][int(m.group(2))] = float(v)
        elif name == "delay":
            update["delay"] = int(round(v))
    plant = problem.plant.model_copy(update={"discrete": spec.model_copy(update=update)})
    return problem.model_copy(update={"plant": plant})


def sampled_polynomials(problem: Problem, values: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """A (monic) and B in ascending powers of q^-1, the plant's delay in B, of the plant at
    ``values``: a discrete plant's own polynomials, a continuous plant's ZOH at
    ``control.sampling_time``. ProblemError where the values are not physical."""
    from studio.control import polynomials as poly
    from studio.plant.build import build_plant
    from studio.plant.discretise import zoh

    perturbed = perturbed_problem(problem, values)
    spec = perturbed.plant.discrete
    if spec is not None:
        A = np.asarray(spec.A, float)
        B = np.concatenate([np.zeros(spec.delay), np.asarray(spec.B, float)])
        return A / A[0], B / A[0]
    assert problem.control is not None
    plant = build_plant(perturbed.plant)
    return poly.plant_polynomials(
        zoh(plant.hom, problem.control.sampling_time, plant.delay, keep_coefficients=True, measure=False)
    )
