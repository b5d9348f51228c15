"""The problem-file schema (pydantic v2).

Every key here is a public contract: users' files rely on it. Extend, never rename.
Each field's docstring is its description in the generated problem-file reference.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from studio.problem.family import checked_family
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
    ModelNames,
    NonNegative,
    Positive,
    Seed,
    Strict,
)
from studio.problem.uncertainty import (  # noqa: F401
    MAX_SAMPLES,
    CoefficientDeviations,
    CovarianceFile,
    NormalDistribution,
    NormalParameters,
    RelativeRange,
    UncertaintySpec,
    UniformRange,
)


class PolePlacementDesign(Strict):
    """``model``: ``rom`` (the studio's ROM), ``hom``, or the name of a ``reduction.published`` model."""

    type: Literal["pole_placement"]
    """``pole_placement``: R and S from the Bezout equation A H_S S' + q^-d B H_R R' = P, T = P/B(1)."""
    model: str = "rom"
    """The design model: ``rom``, ``hom`` or a ``reduction.published`` name."""
    closed_loop: ClosedLoopPoles
    """The closed-loop poles P."""
    integrator: bool = True
    """H_S includes 1 - q^-1 (no steady-state error)."""
    fixed_S: list[Coefficient] = Field([1.0], min_length=1, max_length=101)
    """A further fixed factor of H_S, ascending powers of q^-1."""
    open_at_nyquist: bool = False
    """H_R includes 1 + q^-1: no controller gain at half the sampling frequency."""
    notch_frequencies: list[Positive] = Field([], max_length=20)
    """H_R includes 1 - 2 cos(w Ts) q^-1 + q^-2 for each frequency, rad/s (opens the loop there)."""
    fixed_R: list[Coefficient] = Field([1.0], min_length=1, max_length=101)
    """A further fixed factor of H_R, ascending powers of q^-1."""
    tracking: Tracking = Tracking()
    """The reference model."""


class GivenDesign(Strict):
    """Polynomials given outright (e.g. printed in a paper), ascending powers of q^-1."""

    type: Literal["given"]
    """``given``: a controller written out, analysed as any other."""
    model: str = "rom"
    """The model on which its achieved P is computed."""
    R: list[Coefficient] = Field(min_length=1, max_length=201)
    """R, ascending powers of q^-1."""
    S: list[Coefficient] = Field(min_length=1, max_length=201)
    """S, ascending powers of q^-1."""
    T: list[Coefficient] | None = Field(None, max_length=201)
    """T, ascending powers of q^-1. Default: P/B(1)."""
    tracking: Tracking = Tracking()
    """The reference model."""
    source: str = ""
    """Where the controller comes from."""
    bezout_against: str | None = None
    """A ``pole_placement`` design whose P these R and S should achieve: the residual is reported."""


class RobustDesign(Strict):
    """Youla-Kucera refinement of a pole-placement design by convex optimisation (cvxpy)."""

    type: Literal["robust"]
    """``robust``: Youla-Kucera refinement of a central design by convex optimisation."""
    central: str
    """The central ``pole_placement`` design."""
    tracking: Tracking | None = None
    """The reference model. Default: the central design's."""
    fir_length: int = Field(6, ge=1, le=60)
    """Length of the FIR parameter Q."""
    modulus_margin: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 0.5
    """Target modulus margin on the design model and (with ``hom_robustness``) the HOM."""
    delay_margin: Positive | None = None
    """Target delay margin on both models, s. Default: one sampling period."""
    sup_max_db: Finite | None = None
    """Bound on the peak of |Sup|, dB; null: none."""
    hom_robustness: bool = True
    """Hold the margins on the HOM's own loop too (the default of ``robust_over``: ``[hom]``, or none)."""
    robust_over: ModelNames | None = None
    """The models the margins hold on besides the design model, each by its own closed loop: ``hom``, ``rom``,
    published and family names, or ``all``. Default: the HOM if ``hom_robustness``, else none."""
    grid_points: int = Field(400, ge=20, le=20000)
    """The design frequency grid; the verification uses ten times more."""


Design = Annotated[
    PolePlacementDesign | GivenDesign | RobustDesign | SynthesisDesign | ReducedDesign, Field(discriminator="type")
]


class ControlSpec(Strict):
    sampling_time: Positive
    """The ZOH sampling period Ts, s."""
    delay: int = Field(0, ge=0, le=100)
    """The plant's delay d in whole samples (q^-d)."""
    designs: dict[str, Design] = Field({}, max_length=50)
    """RST designs by name, each with a ``type``: ``pole_placement``, ``given``, ``robust``, ``synthesis`` or
    ``reduced``."""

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
    """When the output disturbance step starts, s."""
    size: Finite = 0.1
    """Its size, as a fraction of the reference."""
    through: Literal["output", "plant_denominator"] = "output"
    """How the step enters: added to the output (``output``), or filtered by 1/A of each model first
    (``plant_denominator``, the way an identified ARX model's noise enters); the synthesis's ``rejection_time``
    goal uses the same path."""


class SimulationSpec(Strict):
    duration: Positive = 10.0
    """Simulated time, s."""
    reference: Finite = 1.0
    """Amplitude of the reference step."""
    disturbance: DisturbanceSpec | None = DisturbanceSpec()
    """An output disturbance step added to the plant output; null: none."""
    noise_std: NonNegative = 0.0
    """Standard deviation of the measurement noise added to the sampled output."""
    seed: Seed = 0
    """Seed of the noise generator."""


REPORT_FORMATS: tuple[Literal["html", "pdf"], ...] = (
    "html",
    "pdf",
)  # every format a report can be written in, the default


class ReportSpec(Strict):
    formats: list[Literal["html", "pdf"]] = ["html", "pdf"]
    """Report files to write."""
    interactive: bool = True
    """``report.html``'s figures as interactive Plotly plots (about 6 MB), or, false, as the PDF's vector SVGs
    (well under 1 MB). ``curves.parquet`` is written either way."""


class DiscreteCoefficients(Strict):
    """Printed discrete coefficients, descending powers of z (num padded as printed)."""

    num: list[Finite] = Field(min_length=1)
    """Numerator, descending powers of z."""
    den: list[Finite] = Field(min_length=1)
    """Denominator, descending powers of z."""


class Claim(Strict):
    """One printed number and the results.json value it is checked against.

    ``quantity`` is a results.json path: keys joined by dots, list items by ``[i]`` (``[-1]``
    the last), e.g. ``control.designs.paper.simulation.hom.nominal.signals.roll_moment[-1]``.
    ``printed``: a number, a list (compared item by item: the largest difference), or a bool.
    ``statistic: peak`` takes the signed value of largest magnitude of a list first.
    """

    quantity: str = Field(min_length=1, max_length=300)
    """A results.json path: keys joined by dots, list items ``[i]``, ``[-1]`` the last, slices ``[1:]``."""
    printed: Finite | bool | list[Finite] = Field(union_mode="left_to_right")
    """The printed value: a number, a list compared item by item, or true/false."""
    source: str = Field("", max_length=300)
    """Where it is printed."""
    tolerance: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.01
    """Relative tolerance (absolute where ``printed`` is 0)."""
    note: str = Field("", max_length=1000)
    """The author's finding, shown after studio's."""
    unit: str = Field("", max_length=40)
    """The unit shown beside the value."""
    statistic: Literal["value", "peak"] = "value"
    """``peak``: compare the signed value of largest magnitude of a list."""
    label: str = Field("", max_length=200)
    """What the report calls it. Default: the path."""


class PaperValues(Strict):
    """Numbers a paper prints, carried so the studio can set its own values beside them."""

    source: str = ""
    """Where the numbers come from."""
    discrete_hom: DiscreteCoefficients | None = None
    """The printed ZOH model of the HOM."""
    discrete_rom: DiscreteCoefficients | None = None
    """The printed ZOH model of the ROM."""
    closed_loop_polynomial: list[Finite] | None = None
    """The printed closed-loop polynomial P, ascending powers of q^-1."""
    values: dict[str, Finite] = {}
    """Printed figures by name, each standing for a claim on a fixed path of the design named ``paper``."""
    claims: list[Claim] = Field([], max_length=500)
    """Every printed number to check: the report's 'Paper against studio' section is built from these."""


class Problem(Strict):
    """A whole problem file."""

    name: str = Field(min_length=1, max_length=200)
    """Problem name, also the output folder ``reports/<name>/``: no ``/``, ``\\``, ``.`` or ``..``, at most 200
    bytes in UTF-8."""
    description: str | None = None
    """Free text."""
    plant: PlantSpec
    """The high-order model (HOM): exactly one of its forms."""
    models: dict[str, PlantSpec] | None = Field(None, min_length=1, max_length=50)
    """A family of models of the same plant (operating points, loads, identification runs), by name, each with
    the keys of ``plant``: every design is analysed on each, and a design's ``model`` and ``robust_over`` may
    name them. Continuous models are discretised by ZOH at ``control.sampling_time``; discrete ones must be
    at it."""
    reduction: ReductionSpec | None = None
    """Model reduction; skipped when absent."""
    control: ControlSpec | None = None
    """Discretisation and control design; skipped when absent."""
    simulation: SimulationSpec | None = None
    """Closed-loop simulation of every design on every model; skipped when absent."""
    report: ReportSpec | None = None
    """Report output. Default: HTML and PDF."""
    paper: PaperValues | None = None
    """Numbers a paper prints, compared with studio's own."""
    uncertainty: UncertaintySpec | None = None
    """Parameter uncertainty: ``studio sweep``'s samples, and the certified worst case of ``studio solve``."""

    @property
    def report_formats(self) -> tuple[str, ...]:
        """The formats a solve writes: ``report.formats``, by default :data:`REPORT_FORMATS`."""
        return tuple(self.report.formats) if self.report is not None else REPORT_FORMATS

    @property
    def disturbance_through(self) -> str:
        """How the simulation's disturbance step enters (a synthesis's ``rejection_time`` uses the same path)."""
        d = self.simulation.disturbance if self.simulation is not None else None
        return d.through if d is not None else "output"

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
    def _family_fits(self) -> Problem:
        return checked_family(self)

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
        if self.uncertainty is not None and self.plant.discrete is None:
            raise ValueError(
                "uncertainty: a discrete plant's uncertainty is on its coefficients: give it as plant.discrete "
                "(B and A in q^-1), not as a discrete state space"
            )
        return self

    @model_validator(mode="after")
    def _coefficient_sets_on_discrete(self) -> Problem:
        spec = self.uncertainty
        if spec is None or self.plant.discrete is not None:
            return self
        given = [k for k in ("coefficients", "covariance", "delay") if getattr(spec, k) is not None]
        if given:
            raise ValueError(
                f"uncertainty.{given[0]}: is for a discrete plant (plant.discrete); a continuous plant's "
                "uncertainty is on its parameters"
            )
        return self
