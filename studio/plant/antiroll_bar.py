"""The hydraulic anti-roll-bar actuator of the paper, eqs. (1)-(5).

Signal chain (input u is the demand fed to the pre-filter)::

    u --PF(4)--> --BW(3)--> x_v --hydraulics(2)--> y_a --roll(1)--> x

``x`` is the output of eq. (5). Eq. (1) carries a factor L/d_a (the displacement
transducer's lever ratio); the printed eq. (5) is reproduced *without* it, so it is off by
default (``transducer_ratio: false``), and with m·g·h = 9.176e4 N·m, a value the paper does
not print.
"""

from __future__ import annotations

from dataclasses import dataclass

from studio.plant.transfer import TransferFunction
from studio.problem.schema import AntirollBarParameters


@dataclass(frozen=True)
class ActuatorChain:
    """The actuator's transfer functions from the input u to each signal."""

    prefilter: TransferFunction
    servo_valve: TransferFunction
    hydraulics: TransferFunction
    roll: TransferFunction
    bar_stiffness_per_extension: float  # K_arb/d_a, N·m per m of actuator extension

    @property
    def spool_displacement(self) -> TransferFunction:
        """u -> x_v (servo-valve spool displacement)."""
        return self.prefilter * self.servo_valve

    @property
    def actuator_extension(self) -> TransferFunction:
        """u -> y_a (actuator extension, m)."""
        return self.spool_displacement * self.hydraulics

    @property
    def roll_moment(self) -> TransferFunction:
        """u -> M = K_arb·y_a/d_a (N·m): the anti-roll bar's moment for the twist y_a/d_a the
        actuator imposes (studio's definition; the paper does not define its roll moment)."""
        ya = self.actuator_extension
        return TransferFunction.from_coefficients(ya.num * self.bar_stiffness_per_extension, ya.den)

    @property
    def output(self) -> TransferFunction:
        """u -> x, the plant of eq. (5)."""
        return self.actuator_extension * self.roll


def actuator_coefficients(p) -> dict[str, tuple[list, list]]:
    """(num, den) of each factor of eqs. (1)-(4), descending powers of s, from the Table 2 parameters.

    Plain arithmetic on ``p``'s attributes (those of :class:`AntirollBarParameters`), so the
    same physics serves floats and the ball arithmetic of :mod:`studio.robustness`.
    """
    four_beta_ap2 = 4 * p.beta_e * p.A_p**2
    a11 = p.V_t * p.M_t / four_beta_ap2
    a12 = p.K_pe * p.M_t / p.A_p**2 + p.V_t * p.B_p / four_beta_ap2
    a13 = 1 + p.K_pe * p.B_p / p.A_p**2 + p.V_t * p.K_h / four_beta_ap2
    a14 = p.K_pe * p.K_h / p.A_p**2
    ratio = p.L / p.d_a if p.transducer_ratio else 1.0
    w2 = p.omega_c**2 * (p.alpha**2 + p.beta**2)
    return {
        "prefilter": ([p.tau_1, 1.0], [p.tau_2, 1.0]),
        "servo_valve": ([w2], [1.0, 2 * p.alpha * p.omega_c, w2]),
        "hydraulics": ([p.K_x / p.A_p], [a11, a12, a13, a14]),
        "roll": (
            [ratio * p.I_arb, 0.0, ratio * p.K_arb],
            [p.I_p + p.I_arb, 2 * p.C * p.d_T * p.d_d, 2 * p.k_s * p.d_s * p.d_T + p.K_arb - p.mgh],
        ),
    }


def antiroll_bar_actuator(p: AntirollBarParameters) -> ActuatorChain:
    """Build the chain of eqs. (1)-(4) from the Table 2 parameters.

    Examples
    --------
    >>> chain = antiroll_bar_actuator(AntirollBarParameters())
    >>> chain.output.order
    8
    """
    factors = {name: TransferFunction.from_coefficients(*nd) for name, nd in actuator_coefficients(p).items()}
    return ActuatorChain(**factors, bar_stiffness_per_extension=p.K_arb / p.d_a)
