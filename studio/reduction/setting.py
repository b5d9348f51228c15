"""What the reduction's optimisers work on: the HOM's stable part in normalised units.

Its unstable part is kept exactly by every ROM and its feedthrough carried unchanged; the
GA and IPOPT fit the stable part, through one parametrisation, by one accurate criterion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from studio.errors import NumericalError
from studio.plant.blocks import BlockModal
from studio.plant.realisation import block_realisation
from studio.plant.transfer import TransferFunction
from studio.problem.schema import ReductionSpec
from studio.reduction.norms import error_norms_between
from studio.reduction.rom import RomParametrisation
from studio.reduction.target import Target, build_target


@dataclass(frozen=True)
class Setting:
    """What the optimisers work on: the HOM's stable part in normalised units, the ROM's
    parametrisation and the accurate criterion on normalised models."""

    target: Target
    stable: BlockModal
    param: RomParametrisation
    order: int  # of the stable part
    unstable_order: int
    horizon: float | None  # normalised
    criterion: str
    notes: list[str]

    def error_of(self, tf: TransferFunction) -> float:
        """The accurate criterion of a normalised stable ROM (inf where it cannot be computed)."""
        try:
            v = error_norms_between(self.stable, block_realisation(tf), self.horizon, only=self.criterion).value(
                self.criterion
            )
        except NumericalError:
            return np.inf
        return float(v) if v is not None and np.isfinite(v) else np.inf


def reduction_setting(hom: TransferFunction, spec: ReductionSpec) -> Setting:
    """The normalised target, the order left for its stable part, the parametrisation; the notes
    a feedthrough and an unstable part call for."""
    target = build_target(hom)
    notes: list[str] = []
    if target.feedthrough:
        notes.append(f"the HOM's feedthrough D = {target.feedthrough:.6g} is carried by every ROM unchanged")
    n_u = target.unstable_order
    assert isinstance(spec.order, int), "one order here: reduction.orders.reduce_at_orders tries several"
    order = spec.order - n_u
    if order < 1:
        raise NumericalError(
            f"reduction: order {spec.order} leaves no state for the stable part after the {n_u} unstable or marginal poles"
        )
    if n_u:
        shown = ", ".join(f"{p.real:.4g}{p.imag:+.4g}j" for p in target.unstable_poles[:4])
        notes.append(
            f"the HOM has {n_u} unstable or marginal pole(s) ({shown}): kept exactly in every ROM; the stable part is "
            f"reduced to order {order} and the reported errors are those of the stable part"
        )
    dc = float(target.stable(np.zeros(1))[0].real) if spec.match_dc_gain else None
    horizon = spec.horizon * target.time_scale if spec.horizon is not None else None
    return Setting(target, target.stable, RomParametrisation(order, dc), order, n_u, horizon, spec.criterion, notes)
