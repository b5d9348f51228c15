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
    """The validated problem, defaults filled in."""
    analysis: Hom = field(metadata=key("hom"))
    """The high-order model (key ``hom``): poles, zeros, gain, modes, Hankel singular values, minimality."""
    physical: dict[str, Polynomials] | None = field(default=None, metadata=OPTIONAL)
    """A physical plant's transfer functions by signal."""
    reduction: Reduction | None = field(default=None, metadata=OPTIONAL)
    """The reduction: the ROM, the GA-only and hybrid models, baselines, norms, orders."""
    discrete: Discrete | None = field(default=None, metadata=OPTIONAL)
    """The ZOH models at the control sampling time."""
    control: Control | None = field(default=None, metadata=OPTIONAL)
    """The designs and their analyses."""
    checks: tuple[Check, ...] = ()
    """Where G(0) is zero), `zoh_coefficients` (the num/den list against the sampled state space on the unit
    circle: failed where they disagree by more than 1e-6 of the peak), `hankel_bound` (σ_{k+1} ≤ ‖G − G_r‖∞),
    `hinf_below_l1`, `hinf_two_methods` (AB13DD and the refined sweep, each evaluated directly at its own
    frequency: passed where each value is reproduced there to 1e-9 and none exceeds the peak attained; the
    detail names the method that missed the top), `syp_peak_two_methods` and `sup_peak_two_methods` (per
    `design.model`: the frequency grid's refined peak of |Syp| and |Sup| against AB13DD on the closed loop,
    resolved the same way), `ise_two_methods` (quadrature against Gramian), `l1_horizon` (tail beyond the
    horizon ≤ 1e-6 of L1), `side_norm_computed` (false where a norm other than the criterion could not be
    computed: it is then `null`, with a note). `hinf_below_l1` is `null` (skipped) where the L1 tail bound is
    not negligible. A failed check is listed in the report's summary."""
    paper_comparison: tuple[Json, ...] | None = field(default=None, metadata=OPTIONAL)
    """`{quantity, paper, studio, unit, relative_difference, finding, path, source, note}`: one row per claim of
    `paper.claims` (and per `paper.values` name): `quantity` the claim's label (or its path), `path` the
    results.json path read, `paper` the printed value, `studio` the value there, `finding` "consistent" within
    the claim's tolerance, else "differs by ...", then the claim's note."""
    provenance: Json = field(default_factory=dict)
    """`studio_version`, `python`, `dependencies`, `seconds` per stage (and `report_figures`: drawing the figures
    on worker processes; `report_figures_ahead`: with `studio solve`, the time the report process spent
    drawing the plant's and the reduction's figures while the control stage ran; `report_html`: the figures
    and the HTML; `report_pdf`: typesetting the PDF with Typst, on a thread while the HTML and curves.parquet
    are written; `sweep` after `studio sweep`), `problem_file` (the file's text)."""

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
