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
    """Reduce a SISO plant by the GA, then IPOPT (the hybrid), as ``reduction`` does.

    Parameters
    ----------
    plant : control.TransferFunction, control.StateSpace or (num, den)
        SISO; continuous (coefficients in descending powers of s), or discrete with a numeric
        ``dt`` (reduced in discrete time: the criteria on the impulse-response sequence and the
        unit circle, the ROM discrete at the same ``dt``).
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
        For a MIMO or non-finite plant, a discrete one without a numeric ``dt``, or a bad setting.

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

    plant_spec = _plant_section(plant)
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
    problem = validate_mapping({"name": "api", "plant": plant_spec, "reduction": spec}, "reduce")
    if problem.plant.sampling_time is not None:
        return _reduce_discrete(problem)
    built, hom = prepare_plant(problem, source="reduce")
    reduction = problem.reduction
    assert reduction is not None  # given just above
    if reduction.order == "auto" or reduction.orders is not None:
        ordered = reduce_at_orders(built.hom, hom.hankel_singular_values, reduction, hom.unstable_order)
        return reduction_record(ordered.run, (), ordered)
    return reduction_record(reduce_model(built.hom, hom.hankel_singular_values, reduction))


def _plant_section(plant) -> dict:
    """The problem file's ``plant`` section of a python-control plant or (num, den)."""
    import control

    if isinstance(plant, (control.TransferFunction, control.StateSpace)) and plant.dt not in (0, None):
        if plant.ninputs != 1 or plant.noutputs != 1:
            raise ProblemError(f"plant: must be SISO (got {plant.noutputs} outputs x {plant.ninputs} inputs)")
        if plant.dt is True or not float(plant.dt) > 0:
            raise ProblemError(f"plant: a discrete system needs a numeric sampling time dt (got dt = {plant.dt})")
        ts = float(plant.dt)
        if isinstance(plant, control.StateSpace):
            A, B, C, D = (np.asarray(m, float) for m in (plant.A, plant.B, plant.C, plant.D))
            matrices = {"A": A.tolist(), "B": B.tolist(), "C": C.tolist(), "D": float(D.ravel()[0])}
            return {"state_space": {**matrices, "sampling_time": ts}}
        b, a = (np.ravel(x[0][0]).astype(float) for x in (plant.num, plant.den))
        padded = np.pad(b, (a.size - b.size, 0)) if b.size < a.size else b
        return {"discrete": {"sampling_time": ts, "B": padded.tolist(), "A": a.tolist()}}
    num, den = as_coefficients(plant)
    return {"transfer_function": {"num": num, "den": den}}


def _reduce_discrete(problem) -> Reduction:
    from studio.reduction.discrete_stage import discrete_absolute_tolerance, reduce_discrete
    from studio.reduction.orders import reduce_at_orders
    from studio.reduction.results import reduction_record
    from studio.workflows.check import prepare_discrete_plant

    plant, hom = prepare_discrete_plant(problem, source="reduce")
    spec = problem.reduction
    hsv = hom.hankel_singular_values
    if spec.order == "auto" or spec.orders is not None:
        budget = discrete_absolute_tolerance(spec, plant)
        ordered = reduce_at_orders(plant, hsv, spec, hom.unstable_order, None, reduce_discrete, budget)
        return reduction_record(ordered.run, (), ordered)
    return reduction_record(reduce_discrete(plant, hsv, spec))
