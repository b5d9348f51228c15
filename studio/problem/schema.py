"""The problem-file schema (pydantic v2).

Every key here is a public contract: users' files rely on it. Extend, never rename.
Units and defaults are documented in ``docs/problem-file.md``.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from studio.problem.plant import (  # noqa: F401 - re-exported: the schema's public names
    MAX_ORDER,
    MAX_STATE_SPACE_ORDER,
    PLANT_FORMS,
    AntirollBarParameters,
    DiscretePolynomials,
    PhysicalPlant,
    PlantSpec,
    Polynomials,
    StateSpaceSpec,
    ZerosPolesGain,
    expand_roots,
)
from studio.problem.poles import ClosedLoopPoles, ContinuousPair, Tracking  # noqa: F401
from studio.problem.reduced import KeepSpec, ReducedDesign  # noqa: F401
from studio.problem.reduction import (  # noqa: F401
    AUTO_ORDERS,
    GASettings,
    PublishedModel,
    ReductionSpec,
    RefineSettings,
    RelativeTolerance,
)
from studio.problem.synthesis import SynthesisDesign, SynthesisGoals, SynthesisSearch  # noqa: F401
from studio.problem.types import (  # noqa: F401 - re-exported: the schema's public names
    COEFFICIENT_LIMIT,
    Coefficient,
    Finite,
    Fraction,
    NonNegative,
    Positive,
    Seed,
    Strict,
)
from studio.problem.uncertainty import (  # noqa: F401
    MAX_SAMPLES,
    NormalDistribution,
    NormalParameters,
    RelativeRange,
    UncertaintySpec,
    UniformRange,
)


class PolePlacementDesign(Strict):
    """``model``: ``rom`` (the studio's ROM), ``hom``, or the name of a ``reduction.published`` model."""

    type: Literal["pole_placement"]
    model: str = "rom"
    closed_loop: ClosedLoopPoles
    integrator: bool = True
    fixed_S: list[Coefficient] = Field([1.0], min_length=1, max_length=101)
    open_at_nyquist: bool = False
    notch_frequencies: list[Positive] = Field([], max_length=20)
    fixed_R: list[Coefficient] = Field([1.0], min_length=1, max_length=101)
    tracking: Tracking = Tracking()


class GivenDesign(Strict):
    """Polynomials given outright (e.g. printed in a paper), ascending powers of q^-1."""

    type: Literal["given"]
    model: str = "rom"  # the model on which its achieved P is computed
    R: list[Coefficient] = Field(min_length=1, max_length=201)
    S: list[Coefficient] = Field(min_length=1, max_length=201)
    T: list[Coefficient] | None = Field(None, max_length=201)
    tracking: Tracking = Tracking()
    source: str = ""
    bezout_against: str | None = None  # a pole_placement design whose P these R, S should achieve


class RobustDesign(Strict):
    """Youla-Kucera refinement of a pole-placement design by convex optimisation (cvxpy)."""

    type: Literal["robust"]
    central: str
    tracking: Tracking | None = None  # overrides the central design's reference model
    fir_length: int = Field(6, ge=1, le=60)
    modulus_margin: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 0.5
    delay_margin: Positive | None = None  # s; default one sampling period
    sup_max_db: Finite | None = None
    hom_robustness: bool = True
    grid_points: int = Field(400, ge=20, le=20000)


Design = Annotated[
    PolePlacementDesign | GivenDesign | RobustDesign | SynthesisDesign | ReducedDesign, Field(discriminator="type")
]


class ControlSpec(Strict):
    sampling_time: Positive
    delay: int = Field(0, ge=0, le=100)  # d, samples
    designs: dict[str, Design] = Field({}, max_length=50)

    @model_validator(mode="after")
    def _central_designs_exist(self) -> ControlSpec:
        for name, design in self.designs.items():
            target = design.central if isinstance(design, RobustDesign) else getattr(design, "bezout_against", None)
            if target is not None and not isinstance(self.designs.get(target), PolePlacementDesign):
                key = "central" if isinstance(design, RobustDesign) else "bezout_against"
                raise ValueError(f"designs.{name}.{key} must name a pole_placement design, got {target!r}")
            if isinstance(design, ReducedDesign) and (
                design.from_design not in self.designs or isinstance(self.designs[design.from_design], ReducedDesign)
            ):
                raise ValueError(
                    f"designs.{name}.from must name another design of the file that is not itself reduced, "
                    f"got {design.from_design!r}"
                )
        return self


class DisturbanceSpec(Strict):
    time: NonNegative = 5.0
    size: Finite = 0.1


class SimulationSpec(Strict):
    duration: Positive = 10.0
    reference: Finite = 1.0
    disturbance: DisturbanceSpec | None = DisturbanceSpec()
    noise_std: NonNegative = 0.0
    seed: Seed = 0


REPORT_FORMATS: tuple[Literal["html", "pdf"], ...] = (
    "html",
    "pdf",
)  # every format a report can be written in, the default


class ReportSpec(Strict):
    formats: list[Literal["html", "pdf"]] = ["html", "pdf"]  # REPORT_FORMATS
    interactive: bool = (
        True  # report.html's figures as Plotly plots (about 6 MB), or as the PDF's SVGs (well under 1 MB)
    )


class DiscreteCoefficients(Strict):
    """Printed discrete coefficients, descending powers of z (num padded as printed)."""

    num: list[Finite] = Field(min_length=1)
    den: list[Finite] = Field(min_length=1)


class Claim(Strict):
    """One printed number and the results.json value it is checked against.

    ``quantity`` is a results.json path: keys joined by dots, list items by ``[i]`` (``[-1]``
    the last), e.g. ``control.designs.paper.simulation.hom.nominal.signals.roll_moment[-1]``.
    ``printed``: a number, a list (compared item by item: the largest difference), or a bool.
    ``statistic: peak`` takes the signed value of largest magnitude of a list first.
    """

    quantity: str = Field(min_length=1, max_length=300)
    printed: Finite | bool | list[Finite] = Field(union_mode="left_to_right")
    source: str = Field("", max_length=300)
    tolerance: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.01  # relative (absolute where printed is 0)
    note: str = Field("", max_length=1000)
    unit: str = Field("", max_length=40)
    statistic: Literal["value", "peak"] = "value"
    label: str = Field("", max_length=200)  # what the report calls it (default: the path)


class PaperValues(Strict):
    """Numbers a paper prints, carried so the studio can set its own values beside them."""

    source: str = ""
    discrete_hom: DiscreteCoefficients | None = None
    discrete_rom: DiscreteCoefficients | None = None
    closed_loop_polynomial: list[Finite] | None = None  # printed P, ascending q^-1
    values: dict[str, Finite] = {}  # printed figures kept for reference only (``claims`` are checked)
    claims: list[Claim] = Field([], max_length=500)


class Problem(Strict):
    """A whole problem file."""

    name: str = Field(min_length=1, max_length=200)  # and at most 200 bytes in UTF-8: a folder name
    description: str | None = None
    plant: PlantSpec
    reduction: ReductionSpec | None = None
    control: ControlSpec | None = None
    simulation: SimulationSpec | None = None
    report: ReportSpec | None = None
    paper: PaperValues | None = None
    uncertainty: UncertaintySpec | None = None

    @property
    def report_formats(self) -> tuple[str, ...]:
        """The formats a solve writes: ``report.formats``, by default :data:`REPORT_FORMATS`."""
        return tuple(self.report.formats) if self.report is not None else REPORT_FORMATS

    @field_validator("name")
    @classmethod
    def _usable_as_folder(cls, name: str) -> str:
        if "/" in name or "\\" in name or "\0" in name or name.strip() in {"", ".", ".."}:
            raise ValueError(f"name must be usable as a folder name (no '/', '\\', NUL, '.' or '..'), got {name!r}")
        if len(name.encode("utf-8")) > 200:
            raise ValueError(f"name is {len(name.encode('utf-8'))} bytes in UTF-8, above the 200 a folder name allows")
        if any(ord(ch) < 32 for ch in name):
            raise ValueError("name must not hold control characters")
        return name

    @model_validator(mode="after")
    def _discrete_plant_fits(self) -> Problem:
        ts = self.plant.sampling_time
        if ts is None:
            return self
        if self.control is not None and abs(self.control.sampling_time - ts) > 1e-12 * ts:
            raise ValueError(
                f"control.sampling_time must equal the discrete plant's sampling time {ts:g} s "
                f"(got {self.control.sampling_time:g})"
            )
        if self.uncertainty is not None:
            raise ValueError("uncertainty: not supported for a discrete plant yet (give a continuous plant)")
        return self
