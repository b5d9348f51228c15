"""Templates on frequency bands: an upper bound on |Syp|, |Sup| or |Typ| between two frequencies.

A synthesis's ``goals.templates`` and its ``sup_max_db`` (the full-band |Sup| template) become
:class:`Template` values; the inner problem imposes each on its band of the design grid, the
check between grid points and the scores measure each loop's peak over the band.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from studio.errors import ProblemError

FUNCTIONS = ("Syp", "Sup", "Typ")


@dataclass(frozen=True)
class Template:
    """|function| <= 10^(max_db/20) for low <= w <= high (rad/s; high None: the Nyquist frequency).

    ``goal`` is the key of the goals it comes from (``sup_max_db`` or ``templates[<i>]``).
    """

    goal: str
    function: str
    max_db: float
    low: float = 0.0
    high: float | None = None

    @property
    def bound(self) -> float:
        """The bound, linear."""
        return 10 ** (self.max_db / 20)

    def mask(self, w: np.ndarray) -> np.ndarray:
        """Which of the frequencies ``w`` lie in the band."""
        return (w >= self.low) & (w <= (math.inf if self.high is None else self.high))

    def tightened(self, factor: float) -> Template:
        """The same template with its bound divided by ``factor``."""
        return Template(self.goal, self.function, self.max_db - 20 * math.log10(factor), self.low, self.high)

    def record(self) -> dict:
        """The template as results.json and the problem file write it (``to`` null: Nyquist)."""
        return {"goal": self.goal, "function": self.function, "max_db": self.max_db, "from": self.low, "to": self.high}

    def band_text(self) -> str:
        """The band in words."""
        if self.low == 0 and self.high is None:
            return "every frequency"
        top = "Nyquist" if self.high is None else f"{self.high:.4g} rad/s"
        return f"{self.low:.4g} rad/s to {top}"

    def text(self) -> str:
        """The template as a goal reads: |Syp| ≤ 10 dB from 50.27 rad/s to Nyquist."""
        where = "" if self.low == 0 and self.high is None else f" from {self.band_text()}"
        return f"|{self.function}| ≤ {self.max_db:g} dB{where}"


def templates_of(goals, sampling_time: float, where: str) -> tuple[Template, ...]:
    """The templates of a synthesis's goals: ``sup_max_db`` as the full-band Sup template, then
    ``templates`` in order; a band beyond the Nyquist frequency is refused (exit 2)."""
    out = []
    if goals.sup_max_db is not None:
        out.append(Template("sup_max_db", "Sup", float(goals.sup_max_db)))
    nyquist = math.pi / sampling_time
    for i, t in enumerate(goals.templates):
        if t.low >= nyquist:
            raise ProblemError(
                f"{where}.goals.templates[{i}].from: the band starts at or above the Nyquist frequency "
                f"{nyquist:.6g} rad/s (got {t.low:g})",
                key=f"{where}.goals.templates[{i}].from",
            )
        high = None if t.high is None or t.high >= nyquist else float(t.high)
        out.append(Template(f"templates[{i}]", t.function, float(t.max_db), float(t.low), high))
    return tuple(out)


def closed_loop_function(function: str, G: np.ndarray, K: np.ndarray) -> np.ndarray:
    """|Syp|, |Sup| or |Typ| of the loop with plant response G (delay included) and controller K = R/S."""
    one = 1 + G * K
    top = {"Syp": np.ones_like(one), "Sup": K, "Typ": G * K}[function]
    return np.abs(top / one)


def band_peak(template: Template, values, w: np.ndarray, nyquist: float) -> tuple[float, float]:
    """The peak of ``values(w)`` (a vectorised |function|) over the template's band and its
    frequency: the band's edges and the grid ``w``'s points inside it, each local maximum within
    :data:`NEAR_PEAK` of the largest refined between its neighbours by a bounded scalar search
    (a lower grid point can hide the true peak between two points)."""
    low, high = template.low, nyquist if template.high is None else min(template.high, nyquist)
    inside = w[(w > low) & (w < high)]
    points = np.unique(np.concatenate([[max(low, 1e-12 * nyquist), high], inside]))
    with np.errstate(divide="ignore", invalid="ignore"):
        v = np.nan_to_num(values(points), nan=-np.inf)
    padded = np.concatenate([[-np.inf], v, [-np.inf]])
    local = np.flatnonzero((v >= padded[:-2]) & (v >= padded[2:]) & (v >= NEAR_PEAK * v.max()))
    k = int(np.argmax(v))
    best, at = float(v[k]), float(points[k])
    for j in map(int, local):
        lo, hi = points[max(j - 1, 0)], points[min(j + 1, points.size - 1)]
        if hi > lo:
            res = scipy.optimize.minimize_scalar(
                lambda x: -float(values(np.array([x]))[0]),
                bounds=(lo, hi),
                method="bounded",
                options={"xatol": 1e-10 * hi},
            )
            if np.isfinite(res.fun) and -res.fun > best:
                best, at = float(-res.fun), float(res.x)
    return best, at


NEAR_PEAK = 0.9  # local maxima of the grid above this share of its largest are refined


def zero_frequency_conflict(templates, models: dict[str, tuple], where: str) -> ProblemError | None:
    """A band template that starts at 0 and that integral action rules out on a model, or None.

    With an integrator in S (S(1) = 0) every stabilising controller has R(1) != 0 and, at w = 0,
    Typ = 1 and Sup = A(1)/B(1) on a model with B(1) != 0: a ``Typ`` bound below 0 dB, or a ``Sup``
    bound below |A(1)/B(1)|, on a band from 0 is met by no controller of the structure.
    """
    for t in templates:
        if t.low != 0 or t.function == "Syp":
            continue
        for model, (A, B) in models.items():
            b1 = float(np.sum(B))
            if b1 == 0:
                continue
            at_zero = 1.0 if t.function == "Typ" else abs(float(np.sum(A)) / b1)
            if at_zero > t.bound * (1 + 1e-12):
                key = f"{where}.goals.{t.goal}.max_db" if t.goal != "sup_max_db" else f"{where}.goals.sup_max_db"
                return ProblemError(
                    f"{key}: infeasible (got {t.max_db:g}): on {model} every stabilising controller with integral "
                    f"action has |{t.function}| = {20 * math.log10(at_zero):.4g} dB at 0 rad/s "
                    + ("(Typ(1) = 1)" if t.function == "Typ" else "(Sup(1) = A(1)/B(1), the inverse DC gain)"),
                    key=key,
                )
    return None
