"""The peaks of |Syp| and |Sup| by a second method: SLICOT AB13DD on the closed loop's own
polynomials, resolved against the frequency grid's refined peaks by evaluating each at its own
frequency (:func:`studio.plant.peaks.resolve_peak`). The larger value attained is the one
reported; the modulus margin is 1 / the |Syp| peak."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from studio.control import polynomials as poly
from studio.control.analysis.closed_loop import disturbance_system
from studio.control.analysis.crossings import SampledLoop, sensitivity
from studio.errors import NumericalError
from studio.model.peaks import PeakResolution
from studio.plant.peaks import ab13dd_peak, resolve_peak
from studio.plant.realisation import controllable_canonical
from studio.plant.sampled import SampledStateSpace

SECOND_METHOD_ORDER = 400  # AB13DD on the closed loop up to this order

SecondMethod = Callable[[str], "tuple[float, float] | None"]  # "syp" | "sup" -> (peak, rad/s) or None


def ab13dd_on_ratio(num, den, sampling_time: float) -> tuple[float, float] | None:
    """AB13DD's peak of |num/den| on the unit circle (polynomials in q^-1, den(0) != 0) and its
    frequency in rad/s; None where SLICOT fails or the degree is above
    :data:`SECOND_METHOD_ORDER`."""
    size = max(len(num), len(den))
    num, den = (np.pad(np.asarray(p, float), (0, size - len(p))) for p in (num, den))
    if size - 1 > SECOND_METHOD_ORDER or size < 2:
        return None
    # q^-1 coefficients of equal length are z's, descending; not balanced: diagonal scaling of the
    # companion form (up to 1e14 for a loop with poles near z = 0) led AB13DD to a lower local peak
    A, B, C, D = controllable_canonical(num, den)
    try:
        value, theta = ab13dd_peak("D", A, B, C, D)
    except NumericalError:
        return None
    return value, theta / sampling_time


def polynomial_second_method(A, R, S, P, sampling_time: float) -> SecondMethod:
    """AB13DD on Syp = A S/P and Sup = A R/P, from the loop's polynomials."""
    ratios = {"syp": poly.mul(A, S), "sup": poly.mul(A, R)}
    return lambda kind: ab13dd_on_ratio(ratios[kind], P, sampling_time)


def state_space_second_method(R, S, plant: SampledStateSpace, delay: int) -> SecondMethod:
    """AB13DD on the closed loop's state space from an output disturbance (to y + d: Syp; to u:
    -Sup), for a plant given by its sampled state space of order up to :data:`SECOND_METHOD_ORDER`."""
    if plant.order + delay + max(len(R), len(S)) > SECOND_METHOD_ORDER:
        return lambda kind: None
    M, N, syp, sup = disturbance_system(R, S, plant, delay)
    outputs = {"syp": syp, "sup": sup}

    def method(kind):
        C, D = outputs[kind]
        try:
            value, theta = ab13dd_peak("D", M, N.reshape(-1, 1), C.reshape(1, -1), float(D))
        except NumericalError:
            return None
        return value, theta / plant.sampling_time

    return method


def resolved_loop_peaks(analysis, loop: SampledLoop, second: SecondMethod, sampling_time: float):
    """``analysis`` with the |Syp| and |Sup| peaks resolved against ``second``'s
    (``peak_resolutions``); unchanged for an unstable loop or where the second method gives nothing."""
    if not analysis.stable or analysis.modulus_margin is None:
        return analysis
    nyquist = np.pi / sampling_time
    grid_sup = (10 ** (analysis.sup_max_db / 20), analysis.sup_max_frequency)
    estimates = {"syp": (1 / analysis.modulus_margin, analysis.modulus_margin_frequency), "sup": grid_sup}
    resolutions: dict[str, PeakResolution] = {}
    for kind, (value, where) in estimates.items():
        other = second(kind)
        if other is not None:
            estimated = [("frequency grid", value, where), ("AB13DD", *other)]
            resolutions[kind] = resolve_peak(sensitivity(loop, kind), estimated, nyquist)
    if not resolutions:
        return analysis
    changes: dict = {"peak_resolutions": resolutions}
    syp = resolutions.get("syp")
    if syp is not None and syp.passed and syp.value > 1 / analysis.modulus_margin:
        changes.update(modulus_margin=1 / syp.value, modulus_margin_frequency=syp.frequency)
    sup = resolutions.get("sup")
    if sup is not None and sup.passed and sup.value > grid_sup[0]:
        changes["sup_max_db"] = float(20 * np.log10(sup.value))
    return replace(analysis, **changes)
