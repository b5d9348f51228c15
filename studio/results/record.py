"""The root record of a solve: what results.json holds, key for key."""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field

from studio.errors import ProblemError
from studio.model.check import Check
from studio.model.codec import OPTIONAL, Json, from_json, key, to_json
from studio.model.control import Control, Design, Discrete
from studio.model.hom import Hom, Polynomials
from studio.model.reduction import Reduction
from studio.problem.schema import Problem


@dataclass(frozen=True)
class ResultsRecord:
    """Everything a solve computed; each field is a top-level key of results.json.

    ``analysis`` is the ``hom`` block (the HOM and its analysis); ``hom`` is the HOM as a
    python-control TransferFunction.
    """

    problem: Problem
    analysis: Hom = field(metadata=key("hom"))
    physical: dict[str, Polynomials] | None = field(default=None, metadata=OPTIONAL)
    reduction: Reduction | None = field(default=None, metadata=OPTIONAL)
    discrete: Discrete | None = field(default=None, metadata=OPTIONAL)
    control: Control | None = field(default=None, metadata=OPTIONAL)
    checks: tuple[Check, ...] = ()
    paper_comparison: tuple[Json, ...] | None = field(default=None, metadata=OPTIONAL)
    provenance: Json = field(default_factory=dict)

    @property
    def hom(self):
        """The continuous HOM as a control.TransferFunction."""
        return self.analysis.tf

    @property
    def designs(self) -> Mapping[str, Design]:
        """Every RST design by name, each able to give its open loop on the HOM and the ROM."""
        from types import MappingProxyType

        if self.control is None:
            return MappingProxyType({})
        return MappingProxyType(self.control.with_plants(self.discrete).designs)

    @property
    def formats(self) -> tuple[str, ...]:
        """The report formats the problem asks for (html and pdf unless it says otherwise)."""
        return report_formats(self.problem)

    def to_dict(self) -> dict:
        """The content of results.json as plain JSON values (a new mapping on every call)."""
        return to_json(self)


def report_formats(problem: Problem) -> tuple[str, ...]:
    """The one place the formats default is written."""
    return problem.report_formats


def report_interactive(problem: Problem) -> bool:
    """Whether report.html draws its figures with Plotly (``report.interactive``, default true)."""
    return problem.report.interactive if problem.report is not None else True


def dump_results(results) -> str:
    """results.json text (strict JSON: no NaN) of a record or of its plain mapping."""
    data = results if isinstance(results, dict) else to_json(results)
    return json.dumps(data, indent=2, allow_nan=False) + "\n"


def read_results(data, source: str = "results.json") -> ResultsRecord:
    """Read (and so validate) a results.json mapping.

    Raises
    ------
    ProblemError
        ``source: key.path: ...`` naming the first missing or malformed key.
    """
    from pydantic import ValidationError

    from studio.problem.load import describe_validation_error

    if not isinstance(data, dict):
        raise ProblemError(f"{source}: not a studio results.json (the top level is not a mapping)")
    for name in ("problem", "hom", "provenance"):
        if name not in data:
            raise ProblemError(f"{source}: {name}: required key is missing")
    try:
        return from_json(ResultsRecord, data, source=source)
    except ValidationError as exc:
        raise ProblemError(f"{source}: problem.{describe_validation_error(exc)}") from None
