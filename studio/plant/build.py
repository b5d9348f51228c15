"""Problem plant spec -> the high-order model (and, for a physical model, its signal chain)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from studio.errors import ProblemError
from studio.plant.antiroll_bar import ActuatorChain, antiroll_bar_actuator
from studio.plant.discrete import DiscretePlant, discrete_from_polynomials, discrete_from_state_space
from studio.plant.realisation import state_space_plant
from studio.plant.state_space import state_space_matrices
from studio.plant.transfer import TransferFunction
from studio.problem.schema import PlantSpec, expand_roots


@dataclass(frozen=True)
class Plant:
    hom: TransferFunction  # the rational part
    chain: ActuatorChain | None = None
    delay: float = 0.0  # s, a continuous input delay e^{-s delay} in front of ``hom``


def build_plant(spec: PlantSpec, base: Path | None = None) -> Plant:
    """Build the HOM from a validated plant spec (a model file is read relative to ``base``).

    Examples
    --------
    >>> from studio.problem.schema import PlantSpec, expand_roots
    >>> build_plant(PlantSpec(transfer_function={"num": [1.0], "den": [1.0, 1.0]})).hom.order
    1
    """
    if spec.transfer_function is not None:
        hom = TransferFunction.from_coefficients(spec.transfer_function.num, spec.transfer_function.den)
        return Plant(hom=hom, delay=spec.delay)
    if spec.zpk is not None:
        z, p = expand_roots(spec.zpk.zeros), expand_roots(spec.zpk.poles)
        return Plant(hom=TransferFunction.from_zpk(z, p, spec.zpk.gain), delay=spec.delay)
    if spec.sampling_time is not None:
        raise ProblemError("plant: a discrete plant is built by build_discrete_plant (no continuous HOM)")
    if spec.state_space is not None:
        return Plant(hom=state_space_plant(*state_space_matrices(spec.state_space, base)), delay=spec.delay)
    assert spec.physical is not None  # the schema asks for exactly one plant form
    chain = antiroll_bar_actuator(spec.physical.parameters)
    return Plant(hom=chain.output, chain=chain, delay=spec.delay)


def build_discrete_plant(spec: PlantSpec, base: Path | None = None) -> DiscretePlant:
    """Build a discrete plant: ``discrete`` (B, A in ascending powers of q^-1, delay) or a
    ``state_space`` with ``sampling_time``.

    Examples
    --------
    >>> spec = PlantSpec(discrete={"sampling_time": 0.1, "B": [0.0, 0.5], "A": [1.0, -0.5], "delay": 2})
    >>> g = build_discrete_plant(spec)
    >>> g.order, g.delay, g.sampling_time
    (1, 2, 0.1)
    """
    if spec.discrete is not None:
        d = spec.discrete
        return discrete_from_polynomials(d.B, d.A, d.delay, d.sampling_time)
    assert spec.state_space is not None and spec.state_space.sampling_time is not None  # a discrete plant
    A, B, C, D = state_space_matrices(spec.state_space, base)
    return discrete_from_state_space(A, B, C, D, spec.state_space.sampling_time)
