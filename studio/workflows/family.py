"""The problem's family of models, built and sampled at the control period."""

from __future__ import annotations

from studio.control.stage import FamilyModel
from studio.errors import ProblemError
from studio.plant.build import build_discrete_plant, build_plant
from studio.plant.discretise import zoh
from studio.problem.schema import Problem
from studio.workflows.check import model_folder
from studio.workflows.discrete import as_sampled_model


def family_models(problem: Problem, source: str) -> dict[str, FamilyModel]:
    """Each model of ``problem.models``: a discrete one as given, a continuous one by ZOH at
    ``control.sampling_time`` (its own delay included)."""
    if not problem.models:
        return {}
    assert problem.control is not None  # the schema refuses a family without a control section
    ts = problem.control.sampling_time
    out = {}
    for name, spec in problem.models.items():
        try:
            if spec.sampling_time is not None:
                discrete = build_discrete_plant(spec, model_folder(source))
                sampled = as_sampled_model(discrete)
                out[name] = FamilyModel(plant=discrete, sampled=sampled, delay=discrete.delay * ts)
            else:
                plant = build_plant(spec, model_folder(source))
                out[name] = FamilyModel(plant=plant.hom, sampled=zoh(plant.hom, ts, plant.delay), delay=plant.delay)
        except ProblemError as exc:
            message = str(exc).removeprefix("plant.")
            raise ProblemError(f"{source}: models.{name}.{message}", key=f"models.{name}") from None
    return out
