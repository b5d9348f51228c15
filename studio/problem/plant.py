"""The problem file's ``plant`` section: coefficients, zeros/poles/gain, state space, the physical
actuator model, or a discrete-time plant. Every key is a public contract; its description is the field's docstring."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from studio.problem.types import Coefficient, Finite, NonNegative, Positive, Strict


class Polynomials(Strict):
    """A rational transfer function, coefficients in descending powers of s."""

    num: list[Coefficient] = Field(min_length=1, max_length=101)
    """Numerator, descending powers of s; not all zero, each |c| <= 1e150."""
    den: list[Coefficient] = Field(min_length=1, max_length=101)
    """Denominator, descending powers of s; ``den[0]`` non-zero, degree at least the numerator's (a proper
    plant), order at most 100."""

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
    """Zeros: a number is a real zero, a pair ``[re, im]`` a complex zero whose conjugate is added."""
    poles: list[Root] = Field(min_length=1, max_length=100)
    """Poles, written as the zeros are; order at most 100. The plant is realised as a cascade of first- and
    second-order sections, never expanded."""
    gain: Coefficient
    """G(s) = gain * prod(s - z) / prod(s - p); non-zero."""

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
    """Effective bulk modulus of the oil, N/m^2."""
    A_p: Positive = 0.0123
    """Piston area, m^2."""
    C: NonNegative = 1.0e4
    """Damping of the actuator mounting, N s/m."""
    d_a: Positive = 0.215
    """Lever arm of the actuator, m."""
    d_d: NonNegative = 0.23
    """Lever arm of the damper, m."""
    d_s: NonNegative = 0.535
    """Lever arm of the spring, m."""
    d_T: Positive = 0.93
    """Track width, m."""
    I_arb: Positive = 6.10
    """Inertia of the anti-roll bar, kg m^2."""
    I_p: Positive = 9500.0
    """Roll inertia of the body, kg m^2."""
    k_s: NonNegative = 2.37e5
    """Suspension spring stiffness, N/m."""
    K_arb: Positive = 1.02e6
    """Torsional stiffness of the anti-roll bar, N m/rad."""
    K_h: NonNegative = 1.1033e7
    """Hydraulic stiffness, N/m."""
    K_pe: NonNegative = 4.21e-11
    """Leakage coefficient, (m^3/s)/(N/m^2)."""
    K_x: Positive = 2.5
    """Valve flow gain, (m^3/s)/m."""
    L: Positive = 0.552
    """Length of the bar's lever, m."""
    M_t: Positive = 65.9816
    """Moving mass, kg."""
    B_p: NonNegative = 539.6201
    """Viscous friction of the piston, (kg N/(m rad))^0.5."""
    P_s: Positive = 210.0
    """Supply pressure, bar (not used by the linear model)."""
    V_t: Positive = 0.0014
    """Total volume of oil under compression, m^3."""
    mgh: Finite = 9.176e4
    """Gravity's roll moment per radian, N m (not printed by the paper; this value reproduces its eq. 5)."""
    omega_c: Positive = 30 * 3.141592653589793
    """Bandwidth of the servo valve, rad/s (15 Hz)."""
    alpha: Positive = 0.5949
    """Valve model coefficient alpha of eqs. (3)-(4)."""
    beta: NonNegative = 0.2830
    """Valve model coefficient beta of eqs. (3)-(4)."""
    tau_1: NonNegative = 0.001
    """Fast time constant of the valve model, s."""
    tau_2: Positive = 2.0
    """Slow time constant of the valve model, s."""
    transducer_ratio: bool = False
    """True: eq. (1) with the transducer ratio L/d_a; false: without it, as the paper's eq. (5)."""


class PhysicalPlant(Strict):
    model: Literal["antiroll_bar_actuator"]
    """The physical model: ``antiroll_bar_actuator``, the paper's eqs. (1)-(4)."""
    parameters: AntirollBarParameters = AntirollBarParameters()
    """Its parameters; defaults are the paper's Table 2 and eqs. (3)-(4)."""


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
    """Inline state matrix, n x n (lists of rows, finite)."""
    B: Matrix | None = None
    """Inline input matrix, n x m."""
    C: Matrix | None = None
    """Inline output matrix, p x n."""
    D: Finite | Matrix | None = None
    """Feedthrough, a number or p x m rows; default 0."""
    file: Annotated[str, Field(min_length=1, max_length=4096)] | None = None
    """Instead of the matrices: a MATLAB ``.mat`` (v4-v7, sparse accepted) or numpy ``.npz`` file holding ``A``,
    ``B``, ``C`` and optionally ``D``, relative to the problem file's folder. Read as untrusted input: at most
    512 MB, no pickles."""
    input: Annotated[int, Field(ge=0, le=100_000)] = 0
    """The input channel of a MIMO model (0-based)."""
    output: Annotated[int, Field(ge=0, le=100_000)] = 0
    """The output channel of a MIMO model (0-based)."""
    gain: Positive = 1.0
    """The plant is gain * G(time_scale * s): C and D are scaled by it."""
    time_scale: Positive = 1.0
    """The plant is gain * G(time_scale * s): A and B are divided by it (continuous plants only)."""
    sampling_time: Positive | None = None
    """Sampling period, s: the matrices are then a discrete plant x[k+1] = A x[k] + B u[k]. Default: a continuous
    plant."""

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
    """The sampling period the model was identified at, s; ``control.sampling_time`` must equal it."""
    B: list[Coefficient] = Field(min_length=1, max_length=MAX_ORDER + 1)
    """Numerator, ascending powers of q^-1 (``B[0]`` the feedthrough), as identification tools write it; not all
    zero."""
    A: list[Coefficient] = Field(min_length=1, max_length=MAX_ORDER + 1)
    """Denominator, ascending powers of q^-1; ``A[0]`` non-zero (the model is divided by it)."""
    delay: int = Field(0, ge=0, le=100)
    """d, whole samples: G(q^-1) = q^-d B(q^-1) / A(q^-1)."""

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
    """The plant as continuous polynomials ``{num, den}``."""
    zpk: ZerosPolesGain | None = None
    """The plant as zeros, poles and gain: the well-conditioned way to give a high-order plant."""
    state_space: StateSpaceSpec | None = None
    """The plant as matrices, inline or from a file, continuous or discrete; order at most 2000."""
    physical: PhysicalPlant | None = None
    """A physical model built from its parameters."""
    discrete: DiscretePolynomials | None = None
    """A plant identified in discrete time (ARX, ARMAX, OE, subspace), in q^-1."""
    delay: Annotated[float, Field(ge=0, le=1e9, allow_inf_nan=False)] = 0.0
    """A continuous input delay e^(-s tau), s, kept exactly by every reduced model and by the ZOH. Not with a
    discrete plant."""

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
