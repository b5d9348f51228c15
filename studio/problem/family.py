"""A family of plant models beside the nominal one: the problem file's ``models`` mapping.

Identification at several operating points gives several models of one plant; one controller
must hold on all of them. Each model has the keys of ``plant``; a continuous one is discretised
by ZOH at ``control.sampling_time``, a discrete one must have been identified at it. The names
join ``hom``, ``rom`` and the published ROMs wherever a design names a model; ``robust_over:
all`` is resolved here to the HOM, the ROM and every model of the family.
"""

from __future__ import annotations

import re
from typing import Any

RESERVED = ("hom", "rom", "all", "uncertainty")
NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_\-]{0,59}$")


def model_names(problem: Any) -> list[str]:
    """Every model a design may name: the HOM, the ROM (with a reduction), the published ROMs, the family."""
    published = list(problem.reduction.published) if problem.reduction is not None else []
    rom = ["rom"] if problem.reduction is not None else []
    return ["hom", *rom, *published, *(problem.models or {})]


def checked_family(problem: Any) -> Any:
    """``problem`` (a :class:`~studio.problem.schema.Problem`) with its family checked and every
    ``robust_over: all`` resolved to model names.

    Raises
    ------
    ValueError
        A family without a control section, a name that shadows another model, or a discrete
        model at another sampling period (the names a design gives are checked against
        :func:`model_names` with the plant, by ``studio.workflows.check``).
    """
    family = problem.models or {}
    published = set(problem.reduction.published) if problem.reduction is not None else set()
    for name, spec in family.items():
        if problem.control is None:
            raise ValueError(f"models: a family of models needs a control section (got {sorted(family)})")
        if name in RESERVED or name in published:
            raise ValueError(
                f"models.{name}: the name is taken by {_taken_by(name)}; give this model another (got {name!r})"
            )
        if not NAME.match(name):
            raise ValueError(
                f"models.{name}: a model's name is a letter then letters, digits, '_' or '-', at most 60 (got {name!r})"
            )
        ts = spec.sampling_time
        if ts is not None and abs(problem.control.sampling_time - ts) > 1e-12 * ts:
            raise ValueError(
                f"models.{name}: a discrete model must be at control.sampling_time {problem.control.sampling_time:g} s "
                f"(got {ts:g})"
            )
    if problem.control is None:
        return problem
    known = model_names(problem)
    designs = dict(problem.control.designs)
    for name, design in problem.control.designs.items():
        over = getattr(design, "robust_over", None)
        if over == "all":
            designs[name] = design.model_copy(update={"robust_over": [m for m in known if m not in published]})
    if designs == dict(problem.control.designs):
        return problem
    control = problem.control.model_copy(update={"designs": designs})
    return problem.model_copy(update={"control": control})


def _taken_by(name: str) -> str:
    return {
        "hom": "the nominal plant",
        "rom": "the reduced model",
        "all": "robust_over's 'all'",
        "uncertainty": "the uncertainty section's plants",
    }.get(name, "a reduction.published model")
