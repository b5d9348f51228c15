"""The problem-file schema (pydantic v2).

Every key here is a public contract: users' files rely on it. Extend, never rename.
Units and defaults are documented in ``docs/problem-file.md``.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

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


class Polynomials(Strict):
    """A rational transfer function, coefficients in descending powers of s."""

    num: list[Coefficient] = Field(min_length=1, max_length=101)
    den: list[Coefficient] = Field(min_length=1, max_length=101)

    @model_validator(mode="after")
    def _proper(self) -> Polynomials:
        if self.den[0] == 0:
            raise ValueError(f"leading denominator coefficient den[0] must be non-zero, got {self.den[0]}")
        if not any(self.num):
            raise ValueError("numerator is identically zero")
        num_degree = len(self.num) - 1 - next(i for i, c in enumerate(self.num) if c != 0)
        if num_degree > len(self.den) - 1:
            raise ValueError(
                f"improper transfer function: numerator degree {num_degree} > denominator degree {len(self.den) - 1}"
            )
        return self


Root = Coefficient | Annotated[list[Coefficient], Field(min_length=2, max_length=2)]


class ZerosPolesGain(Strict):
    """G(s) = gain · prod(s - zeros) / prod(s - poles); a pair ``[re, im]`` is a complex root
    whose conjugate is added. For high orders this is the well-conditioned way to give a plant:
    the expanded polynomial of 1/(s+1)^12 has already lost its poles."""

    zeros: list[Root] = Field([], max_length=100)
    poles: list[Root] = Field(min_length=1, max_length=100)
    gain: Coefficient

    @model_validator(mode="after")
    def _proper(self) -> ZerosPolesGain:
        if self.gain == 0:
            raise ValueError("gain must be non-zero")
        nz, np_ = _root_count(self.zeros), _root_count(self.poles)
        if nz > np_:
            raise ValueError(f"improper: {nz} zeros > {np_} poles")
        for key in ("zeros", "poles"):
            for i, r in enumerate(getattr(self, key)):
                if isinstance(r, list) and r[1] == 0:
                    raise ValueError(f"{key}[{i}] = {r} has a zero imaginary part: give a real root as a number")
        return self


def _root_count(roots) -> int:
    return sum(2 if isinstance(r, list) else 1 for r in roots)


def expand_roots(roots) -> list[complex]:
    """Numbers and [re, im] pairs (with their conjugates) as complex roots."""
    out: list[complex] = []
    for r in roots:
        if isinstance(r, list):
            out += [complex(r[0], r[1]), complex(r[0], -r[1])]
        else:
            out.append(complex(r))
    return out


class AntirollBarParameters(Strict):
    """Table 2 of the paper, plus the constants of eqs. (1), (3) and (4).

    ``mgh`` (m·g·h, N·m) is not printed in the paper; 9.176e4 reproduces eq. (5).
    ``transducer_ratio`` multiplies eq. (1) by L/d_a; the default (False) is the convention
    under which eq. (5) is reproduced.
    """

    beta_e: Positive = 6.89e6
    A_p: Positive = 0.0123
    C: NonNegative = 1.0e4
    d_a: Positive = 0.215
    d_d: NonNegative = 0.23
    d_s: NonNegative = 0.535
    d_T: Positive = 0.93
    I_arb: Positive = 6.10
    I_p: Positive = 9500.0
    k_s: NonNegative = 2.37e5
    K_arb: Positive = 1.02e6
    K_h: NonNegative = 1.1033e7
    K_pe: NonNegative = 4.21e-11
    K_x: Positive = 2.5
    L: Positive = 0.552
    M_t: Positive = 65.9816
    B_p: NonNegative = 539.6201
    P_s: Positive = 210.0
    V_t: Positive = 0.0014
    mgh: Finite = 9.176e4
    omega_c: Positive = 30 * 3.141592653589793
    alpha: Positive = 0.5949
    beta: NonNegative = 0.2830
    tau_1: NonNegative = 0.001
    tau_2: Positive = 2.0
    transducer_ratio: bool = False


class PhysicalPlant(Strict):
    model: Literal["antiroll_bar_actuator"]
    parameters: AntirollBarParameters = AntirollBarParameters()


MAX_ORDER = 100  # coefficients and zpk: the polynomial forms stop being meaningful beyond
MAX_STATE_SPACE_ORDER = 2000
Row = Annotated[list[Finite], Field(min_length=1, max_length=MAX_STATE_SPACE_ORDER)]
Matrix = Annotated[list[Row], Field(min_length=1, max_length=MAX_STATE_SPACE_ORDER)]


class StateSpaceSpec(Strict):
    """dx/dt = A x + B u, y = C x + D u: matrices inline (lists of rows) or from a file.

    ``file`` is a MATLAB ``.mat`` (v4-v7; sparse matrices accepted) or numpy ``.npz`` holding
    ``A``, ``B``, ``C`` and optionally ``D`` (default 0), relative to the problem file's
    folder; ``input`` and ``output`` pick one channel of a MIMO model (0-based). ``gain`` and
    ``time_scale`` make the plant gain·G(time_scale·s) (the ``uncertainty`` section's
    parameters of the same names perturb them).
    """

    A: Matrix | None = None
    B: Matrix | None = None
    C: Matrix | None = None
    D: Finite | Matrix | None = None
    file: Annotated[str, Field(min_length=1, max_length=4096)] | None = None
    input: Annotated[int, Field(ge=0, le=100_000)] = 0
    output: Annotated[int, Field(ge=0, le=100_000)] = 0
    gain: Positive = 1.0
    time_scale: Positive = 1.0

    @model_validator(mode="after")
    def _one_source(self) -> StateSpaceSpec:
        inline = [k for k in ("A", "B", "C", "D") if getattr(self, k) is not None]
        if self.file is not None and inline:
            raise ValueError(f"give either file or the matrices inline, not both (got file and {', '.join(inline)})")
        if self.file is None:
            missing = [k for k in ("A", "B", "C") if getattr(self, k) is None]
            if missing:
                raise ValueError(f"give file, or A, B and C inline (missing {', '.join(missing)})")
        return self


class PlantSpec(Strict):
    """Exactly one of ``transfer_function``, ``zpk``, ``state_space`` or ``physical``."""

    transfer_function: Polynomials | None = None
    zpk: ZerosPolesGain | None = None
    state_space: StateSpaceSpec | None = None
    physical: PhysicalPlant | None = None
    delay: Annotated[float, Field(ge=0, le=1e9, allow_inf_nan=False)] = 0.0  # s, a continuous input delay

    @model_validator(mode="after")
    def _exactly_one(self) -> PlantSpec:
        given = [k for k in ("transfer_function", "zpk", "state_space", "physical") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                f"give exactly one of transfer_function, zpk, state_space or physical, got {given or 'none'}"
            )
        order = None
        if self.transfer_function is not None:
            order = len(self.transfer_function.den) - 1
        elif self.zpk is not None:
            order = _root_count(self.zpk.poles)
        if order is not None and order > MAX_ORDER:
            raise ValueError(f"plant order {order} is above the supported {MAX_ORDER}")
        return self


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
