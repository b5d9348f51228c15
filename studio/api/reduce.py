"""``studio.reduce``: the reduction stage on a python-control plant."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from studio.errors import ProblemError
from studio.model.reduction import Reduction


def as_coefficients(plant, where: str = "plant") -> tuple[list[float], list[float]]:
    """A continuous SISO control.TransferFunction / StateSpace or (num, den) -> coefficient lists."""
    import control

    if isinstance(plant, tuple) and len(plant) == 2:
        num, den = (np.atleast_1d(np.asarray(x, dtype=float)) for x in plant)
    elif isinstance(plant, (control.TransferFunction, control.StateSpace)):
        if plant.ninputs != 1 or plant.noutputs != 1:
            raise ProblemError(f"{where}: must be SISO (got {plant.noutputs} outputs x {plant.ninputs} inputs)")
        if plant.dt not in (0, None):
            raise ProblemError(f"{where}: must be continuous (got a discrete system, dt = {plant.dt})")
        tf = control.ss2tf(plant) if isinstance(plant, control.StateSpace) else plant
        num, den = np.ravel(tf.num[0][0]).astype(float), np.ravel(tf.den[0][0]).astype(float)
    else:
        raise ProblemError(
            f"{where}: expected a control.TransferFunction, control.StateSpace or (num, den), got {type(plant).__name__}"
        )
    return [float(x) for x in num], [float(x) for x in den]


def reduce(
    plant,
    order: int | str,
    criterion: str = "l1",
    seed: int = 0,
    ga: Mapping | None = None,
    refine: bool | Mapping = True,
    match_dc_gain: bool = False,
    horizon: float | None = None,
    tolerance: float | Mapping | None = None,
    orders: list[int] | None = None,
) -> Reduction:
    """Reduce a continuous SISO plant by the GA, then IPOPT (the hybrid), as ``reduction`` does.

    Parameters
    ----------
    plant : control.TransferFunction, control.StateSpace or (num, den)
        Continuous, SISO; coefficients in descending powers of s.
    order : int or "auto"
        ROM order (counting any unstable poles, which are kept exactly), or ``"auto"``: the
        smallest order whose error meets ``tolerance``.
    criterion : {'l1', 'ise', 'h2', 'hinf'}
        The error norm minimised.
    seed : int
        The GA's seed (``reduction.ga.seed``).
    ga : mapping, optional
        Other ``reduction.ga`` keys (population, generations, ...; the paper's Table 1 by default).
    refine : bool or mapping
        IPOPT refinement on/off, or ``reduction.refine`` keys.
    match_dc_gain : bool
        Constrain the ROM's DC gain to the HOM's (``reduction.match_dc_gain``).
    horizon : float, optional
        Time horizon of the time-domain norms in seconds (``reduction.horizon``).
    tolerance : float or {"relative": r}, optional
        ``order="auto"``'s error budget in the criterion: absolute, or relative to the HOM's norm.
    orders : list of int, optional
        Orders to reduce at (``auto``'s candidates, or the table beside ``order``); the result's
        ``orders`` lists each order's errors and bounds.

    Returns
    -------
    Reduction
        ``.rom`` and ``.error`` (the hybrid's, else the GA's), ``.ga``, ``.hybrid``,
        ``.baselines``, ``.lower_bound``: the same record as ``studio.solve(...).reduction``.

    Raises
    ------
    ProblemError
        For a MIMO, discrete or non-finite plant, or a bad setting.

    Examples
    --------
    >>> import control, studio
    >>> g = control.tf([2.0, 8.0], [1.0, 7.0, 14.0, 8.0])
    >>> red = studio.reduce(g, order=1, ga={"population": 20, "generations": 20, "elite": 2})
    >>> bool(red.error <= red.baselines["balanced_truncation"].error)
    True
    """
    from studio.problem.load import validate_mapping
    from studio.reduction import reduce_model
    from studio.reduction.orders import reduce_at_orders
    from studio.reduction.results import reduction_record
    from studio.workflows.check import prepare_plant

    num, den = as_coefficients(plant)
    spec: dict[str, Any] = {
        "order": order,
        "criterion": criterion,
        "match_dc_gain": match_dc_gain,
        "ga": {**(ga or {}), "seed": seed},
    }
    if horizon is not None:
        spec["horizon"] = horizon
    if tolerance is not None:
        spec["tolerance"] = dict(tolerance) if isinstance(tolerance, Mapping) else tolerance
    if orders is not None:
        spec["orders"] = list(orders)
    spec["refine"] = dict(refine) if isinstance(refine, Mapping) else {"enabled": bool(refine)}
    # the same validation as a problem file's plant.transfer_function and reduction
    problem = validate_mapping(
        {"name": "api", "plant": {"transfer_function": {"num": num, "den": den}}, "reduction": spec}, "reduce"
    )
    built, hom = prepare_plant(problem, source="reduce")
    reduction = problem.reduction
    assert reduction is not None  # given just above
    if reduction.order == "auto" or reduction.orders is not None:
        ordered = reduce_at_orders(built.hom, hom.hankel_singular_values, reduction, hom.unstable_order)
        return reduction_record(ordered.run, (), ordered)
    return reduction_record(reduce_model(built.hom, hom.hankel_singular_values, reduction))
