"""The stages of a solve that differ for a plant given in discrete time: the reduction in discrete
time, and the models the control stage uses as given (no ZOH)."""

from __future__ import annotations

from studio.infra.events import Events
from studio.plant.discrete import DiscretePlant
from studio.plant.discretise import DiscreteTransferFunction
from studio.problem.schema import ReductionSpec
from studio.reduction.orders import OrderedRun
from studio.reduction.stage import ReductionRun

GIVEN_NOTE = "the plant is given in discrete time at the controller's sampling period: used as it is (no ZOH)"


def discrete_reduction(
    plant: DiscretePlant, hsv, spec: ReductionSpec, unstable_order: int, events: Events
) -> tuple[ReductionRun, OrderedRun | None]:
    """The reduction of a discrete plant at the spec's order, or at each of its orders."""
    from studio.reduction.discrete_stage import discrete_absolute_tolerance, reduce_discrete
    from studio.reduction.orders import reduce_at_orders

    if spec.order == "auto" or spec.orders is not None:
        budget = discrete_absolute_tolerance(spec, plant)
        ordered = reduce_at_orders(plant, hsv, spec, unstable_order, events.generation, reduce_discrete, budget)
        return ordered.run, ordered
    return reduce_discrete(plant, hsv, spec, events.generation), None


def as_sampled_model(plant: DiscretePlant) -> DiscreteTransferFunction:
    """A discrete plant (or ROM) as the control stage's sampled model: its coefficients where they
    can be formed, its own state space for poles, zeros, margins and closed loops."""
    return DiscreteTransferFunction(
        num=plant.num,
        den=plant.den,
        sampling_time=plant.sampling_time,
        ss=plant.sampled,
        coefficient_error=0.0 if plant.num is not None else float("inf"),
    )
