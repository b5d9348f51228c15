"""Paper against studio: each printed number of ``paper.claims`` beside the studio's own value.

Every claim names a results.json path; its value is read from the record's JSON (the numbers
results.json holds, nothing recomputed), compared with the printed one, and given a finding:
"consistent" within the claim's tolerance, else by how much it differs, and the claim's own
note. No sentence about any particular paper lives here: the problem file carries them.
"""

from __future__ import annotations

import math
import re
from typing import Literal

import numpy as np

from studio.errors import ProblemError
from studio.problem.schema import Claim, Problem
from studio.results import ResultsRecord

_STEP = re.compile(r"([^.\[\]]+)|\[(-?\d+)\]|\[(-?\d*):(-?\d*)\]")


# ``paper.values``: each documented name stands for a claim on these paths
_VALUES: dict[str, tuple[str, str, Literal["value", "peak"]]] = {
    "l1_error": ("reduction.baselines.paper.error", "", "value"),
    "steady_state_error": ("reduction.norms.paper.steady_state_error", "", "value"),
    "settling_time": ("control.designs.paper.simulation.rom.nominal.metrics.settling_time", "s", "value"),
    "disturbance_rejection_time_rom": (
        "control.designs.paper.simulation.rom.disturbed.metrics.disturbance_rejection_time",
        "s",
        "value",
    ),
    "disturbance_rejection_time_hom": (
        "control.designs.paper.simulation.hom.disturbed.metrics.disturbance_rejection_time",
        "s",
        "value",
    ),
    "roll_moment_steady": ("control.designs.paper.simulation.hom.nominal.signals.roll_moment[-1]", "N·m", "value"),
    "actuator_extension_steady": (
        "control.designs.paper.simulation.hom.nominal.signals.actuator_extension[-1]",
        "m",
        "value",
    ),
    "roll_moment_peak_disturbed": ("control.designs.paper.simulation.hom.disturbed.signals.roll_moment", "N·m", "peak"),
    "roll_moment_steady_disturbed": (
        "control.designs.paper.simulation.hom.disturbed.signals.roll_moment[-1]",
        "N·m",
        "value",
    ),
    "actuator_extension_peak_disturbed": (
        "control.designs.paper.simulation.hom.disturbed.signals.actuator_extension",
        "m",
        "peak",
    ),
    "actuator_extension_steady_disturbed": (
        "control.designs.paper.simulation.hom.disturbed.signals.actuator_extension[-1]",
        "m",
        "value",
    ),
}


def claims_of(problem: Problem) -> list[Claim]:
    """``paper.claims``, then a claim for each ``paper.values`` name whose path no claim names."""
    paper = problem.paper
    if paper is None:
        return []
    claims = list(paper.claims)
    named = {c.quantity for c in claims}
    for name, printed in paper.values.items():
        known = _VALUES.get(name)
        if known is None:
            continue
        path, unit, statistic = known
        if path not in named:
            claims.append(
                Claim(
                    quantity=path,
                    printed=float(printed),
                    unit=unit,
                    statistic=statistic,
                    label=name,
                    source=paper.source or "paper.values",
                )
            )
    return claims


def paper_comparison(problem: Problem, results: ResultsRecord) -> list[dict]:
    """Rows ``{quantity, path, paper, studio, unit, relative_difference, finding, source, note}``, one per claim."""
    if problem.paper is None:
        return []
    claims = claims_of(problem)
    if not claims:
        return []
    from studio.model.codec import to_json

    data = to_json(results)
    return [_row(claim, data, i) for i, claim in enumerate(claims)]


def resolve(data, path: str, where: str = "quantity"):
    """The value at a results.json ``path`` (``a.b[0].c``, ``[-1]`` the last item, ``[1:]`` a slice).

    >>> resolve({"a": {"b": [1, 2, 3]}}, "a.b[-1]"), resolve({"a": {"b": [1, 2, 3]}}, "a.b[1:]")
    (3, [2, 3])
    """
    value = data
    for key, index, start, stop in _STEP.findall(path):
        try:
            if key:
                value = value[key]
            elif index:
                value = value[int(index)]
            else:
                value = list(value)[int(start) if start else None : int(stop) if stop else None]
        except (KeyError, IndexError, TypeError):
            shown = key or (f"[{index}]" if index else f"[{start}:{stop}]")
            raise ProblemError(
                f"paper.claims: {where}: results.json has no {shown!r} along the path (got {path!r})", key=where
            ) from None
    return value


def _row(claim: Claim, data, i: int) -> dict:
    where = f"paper.claims[{i}].quantity"
    try:
        value = resolve(data, claim.quantity, where)
    except ProblemError as exc:  # a path this run did not produce: a row that says so, the solve stands
        return {
            "quantity": claim.label or claim.quantity,
            "path": claim.quantity,
            "paper": claim.printed,
            "studio": None,
            "unit": claim.unit,
            "relative_difference": None,
            "finding": f"not in results.json ({exc})",
            "source": claim.source,
            "note": claim.note,
        }
    if claim.statistic == "peak":
        series = np.asarray(value, float)
        value = float(series[np.argmax(np.abs(series))]) if series.size else None
    studio, rel, finding = _compare(claim, value, where)
    if claim.note:
        finding = f"{finding}; {claim.note}" if finding else claim.note
    return {
        "quantity": claim.label or claim.quantity,
        "path": claim.quantity,
        "paper": claim.printed,
        "studio": studio,
        "unit": claim.unit,
        "relative_difference": rel,
        "finding": finding,
        "source": claim.source,
        "note": claim.note,
    }


def _compare(claim: Claim, value, where: str):
    """(studio's value, relative difference, finding) of one claim."""
    printed = claim.printed
    if isinstance(printed, bool):
        if not isinstance(value, bool):
            raise ProblemError(
                f"paper.claims: {where}: printed is true/false but the value there is {value!r}", key=where
            )
        return value, None, "consistent" if value == printed else "differs: the paper says the opposite"
    if value is None:
        return None, None, "not computed (null in results.json)"
    if isinstance(printed, list):
        ours = np.asarray(value, float).ravel()
        theirs = np.asarray(printed, float)
        k = min(ours.size, theirs.size)
        if k == 0:
            return None, None, "nothing to compare"
        scale = np.where(theirs[:k] != 0, np.abs(theirs[:k]), 1.0)
        gaps = np.abs(ours[:k] - theirs[:k]) / scale
        worst = float(np.max(gaps))
        finding = (
            "consistent"
            if worst <= claim.tolerance
            else f"differs by up to {100 * worst:.3g}% (item {int(np.argmax(gaps))})"
        )
        return [float(x) for x in ours[:k]], worst, finding
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ProblemError(
            f"paper.claims: {where}: the value at {claim.quantity!r} is not a number (got {type(value).__name__})",
            key=where,
        )
    value = float(value)
    if not math.isfinite(value):
        return value, None, "not finite"
    if printed == 0:
        gap = abs(value)
        return value, None, "consistent" if gap <= claim.tolerance else f"differs by {gap:.3g} (absolute)"
    rel = (value - printed) / abs(printed)
    return value, rel, "consistent" if abs(rel) <= claim.tolerance else f"differs by {100 * rel:+.3g}%"
