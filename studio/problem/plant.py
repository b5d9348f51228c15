"""The problem file's ``plant`` section: coefficients, zeros/poles/gain, state space, the physical
actuator model, or a discrete-time plant. Every key is a public contract (docs/problem-file.md)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from studio.problem.types import Coefficient, Finite, NonNegative, Positive, Strict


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
    sampling_time: Positive | None = None  # s: x_{k+1} = A x_k + B u_k, a discrete plant (default continuous)

    @model_validator(mode="after")
    def _one_source(self) -> StateSpaceSpec:
        inline = [k for k in ("A", "B", "C", "D") if getattr(self, k) is not None]
        if self.file is not None and inline:
            raise ValueError(f"give either file or the matrices inline, not both (got file and {', '.join(inline)})")
        if self.file is None:
            missing = [k for k in ("A", "B", "C") if getattr(self, k) is None]
            if missing:
                raise ValueError(f"give file, or A, B and C inline (missing {', '.join(missing)})")
        if self.sampling_time is not None and self.time_scale != 1.0:
            raise ValueError(
                f"time_scale applies to a continuous plant only (got {self.time_scale:g} with sampling_time)"
            )
        return self


class DiscretePolynomials(Strict):
    """G(q^-1) = q^-delay B(q^-1)/A(q^-1) at ``sampling_time`` s, coefficients in ascending powers
    of q^-1 as identification tools write them (ARX, ARMAX, OE): A = [1, a1, ...], B = [b0, b1, ...]."""

    sampling_time: Positive
    B: list[Coefficient] = Field(min_length=1, max_length=MAX_ORDER + 1)
    A: list[Coefficient] = Field(min_length=1, max_length=MAX_ORDER + 1)
    delay: int = Field(0, ge=0, le=100)  # d, whole samples

    @model_validator(mode="after")
    def _usable(self) -> DiscretePolynomials:
        if self.A[0] == 0:
            raise ValueError(f"A[0] must be non-zero (A(q^-1) = A[0] + A[1] q^-1 + ...), got {self.A[0]}")
        if not any(self.B):
            raise ValueError("B is identically zero")
        return self


class PlantSpec(Strict):
    """Exactly one of ``transfer_function``, ``zpk``, ``state_space``, ``physical`` or ``discrete``."""

    transfer_function: Polynomials | None = None
    zpk: ZerosPolesGain | None = None
    state_space: StateSpaceSpec | None = None
    physical: PhysicalPlant | None = None
    discrete: DiscretePolynomials | None = None
    delay: Annotated[float, Field(ge=0, le=1e9, allow_inf_nan=False)] = 0.0  # s, a continuous input delay

    @property
    def sampling_time(self) -> float | None:
        """A discrete plant's sampling time (``discrete`` or a ``state_space`` with one), else None."""
        if self.discrete is not None:
            return self.discrete.sampling_time
        return self.state_space.sampling_time if self.state_space is not None else None

    @model_validator(mode="after")
    def _exactly_one(self) -> PlantSpec:
        given = [k for k in PLANT_FORMS if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                f"give exactly one of transfer_function, zpk, state_space, physical or discrete, got {given or 'none'}"
            )
        order = None
        if self.transfer_function is not None:
            order = len(self.transfer_function.den) - 1
        elif self.zpk is not None:
            order = _root_count(self.zpk.poles)
        if order is not None and order > MAX_ORDER:
            raise ValueError(f"plant order {order} is above the supported {MAX_ORDER}")
        if self.sampling_time is not None and self.delay:
            raise ValueError(
                f"delay: a discrete plant's delay is given in whole samples (discrete.delay, or in B), not in "
                f"seconds (got plant.delay = {self.delay:g})"
            )
        return self


PLANT_FORMS = ("transfer_function", "zpk", "state_space", "physical", "discrete")
