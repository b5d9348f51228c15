"""Synthesis designs certified over the whole uncertainty box (``certify_rounds``).

After its search, a synthesis design with ``uncertainty`` in ``robust_over`` gets its worst case
over the box (:mod:`studio.robustness`). Where a certified bound misses a goal, the plants that
attain the missed bounds join the design's scenarios (their critical frequencies join the
design grid) and the search runs again, at most ``certify_rounds`` times. The design that comes
out either meets every goal on every plant of the box, certified, or its record says by how
much the certified bounds miss and on which plants.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from studio.control.stage import ControlResult, Models, resynthesise
from studio.errors import ProblemError
from studio.infra.engine import LOCAL, Engine
from studio.model.worst_case import WorstCase
from studio.problem.schema import Problem, SynthesisDesign
from studio.robustness.delay_set import family_of, violations_over, worst_case_over
from studio.robustness.family import PlantFamily, plant_families
from studio.robustness.objectives import Budget
from studio.uncertainty.coefficients import described_set
from studio.uncertainty.scenarios import scenario_plant
from studio.workflows.robustness import plant_margins

SAME_PLANT = 1e-9  # relative distance under which a critical plant is one already added


def certify_syntheses(
    problem: Problem,
    control: ControlResult,
    models: Models,
    budget: Budget,
    reach: float,
    source: str,
    say: Callable[[str], None],
    engine: Engine = LOCAL,
) -> ControlResult:
    """``control`` with each synthesis design over ``uncertainty`` certified (or re-searched),
    its worst case and its ``synthesis.certificate`` filled in."""
    assert problem.control is not None
    families = plant_families(problem, reach, source)
    for name, design in problem.control.designs.items():
        if isinstance(design, SynthesisDesign) and "uncertainty" in (design.robust_over or ()):
            control = _certified(problem, families, control, models, name, design, budget, say, engine)
    return control


def goal_misses(case: WorstCase, goals: dict) -> list[dict]:
    """The goals a worst case does not certify: each with the required value, the certified
    bound, the attained one and the plant that attains it (``critical``, None if none is known)."""
    misses = []
    if not case.stable_over_box:
        k = case.stability_margin
        misses.append(_miss("stable_over_box", 1.0, k.lower, k.upper, k.critical))
    m = case.modulus_margin
    if m.lower is None or m.lower < goals["modulus_margin"]:
        misses.append(_miss("modulus_margin", goals["modulus_margin"], m.lower, m.upper, m.critical))
    tau = case.delay_margin
    no_crossover = tau.lower is None and tau.upper is None and case.stable_over_box
    if goals.get("delay_margin") is not None and not no_crossover:
        if tau.lower is None or tau.lower < goals["delay_margin"]:
            misses.append(_miss("delay_margin", goals["delay_margin"], tau.lower, tau.upper, tau.critical))
    sup = case.sup_peak_db
    if goals.get("sup_max_db") is not None and (sup.upper is None or sup.upper > goals["sup_max_db"]):
        misses.append(_miss("sup_max_db", goals["sup_max_db"], sup.upper, sup.lower, sup.critical))
    return misses


def _miss(goal: str, required: float, certified, attained, critical) -> dict:
    return {
        "goal": goal,
        "required": required,
        "certified": certified,
        "attained": attained,
        "critical": None
        if critical is None
        else {"parameters": dict(critical.parameters), "frequency": critical.frequency},
    }


def _certified(problem, families: tuple[PlantFamily, ...], control, models, name, design, budget, say,
               engine: Engine):  # fmt: skip
    """One design's rounds of worst case and re-search."""
    assert problem.control is not None
    spec = problem.control
    rounds: list[dict] = []
    added: list = []
    case: WorstCase | None = None
    searches = 1

    def whole(R, S) -> WorstCase:
        analyses = lambda f: plant_margins(problem, f, R, S)  # noqa: E731
        case = worst_case_over(families, R, S, spec.delay, spec.sampling_time, budget, analyses, engine)
        return replace(case, covers=described_set(problem))

    while case is None:
        d = control.designs[name]
        R, S, goals = d.controller.R, d.controller.S, d.synthesis["goals"]
        # a round with a search left is screened first: a failing one needs no whole worst case
        found = violations_over(families, R, S, spec.delay, spec.sampling_time, goals, budget) if (
            len(rounds) < design.certify_rounds) else []  # fmt: skip
        if found:
            misses = [_miss(goal, goals[goal], None, value, critical) for goal, value, critical in found]
            rounds.append(_screened(misses, len(added)))
        else:
            case = whole(R, S)
            misses = goal_misses(case, goals)
            rounds.append(_round(case, misses, len(added)))
            if not misses or len(rounds) > design.certify_rounds:
                break
        stuck = _tightened(problem, families, spec, control, models, name, misses, added, rounds[-1], say)
        if stuck is None:  # nothing to tighten: the kept design's worst case closes the rounds
            if case is None:
                case, note = whole(R, S), rounds[-1]["note"]
                misses = goal_misses(case, goals)
                rounds.append({**_round(case, misses, len(added)), "note": note})
            break
        (control, models, added), case = stuck, None
        searches += 1
    d = control.designs[name]
    certificate = {
        "certified": not misses,
        "rounds": rounds,
        "critical_added": [dict(s.parameters) for s in added],
        "searches": searches,
        "statement": _statement(misses, d.synthesis["goals"], searches) + _note(rounds[-1]),
    }
    assert case is not None  # the rounds end on a whole worst case (with the views of its controller)
    redone = replace(d, synthesis={**d.synthesis, "certificate": certificate}, worst_case=case)
    return replace(control, designs={**control.designs, name: redone})


def _tightened(problem, families, spec, control, models, name, misses, added, last: dict, say):
    """(control, models, added) after a search with the misses' critical plants added, or None
    (with ``last["note"]`` saying why) where there is none to add or that search fails."""
    new = _critical_plants(problem, families, misses, added, models)
    if not new:
        last["note"] = "no new critical plant inside the box to add: the search cannot be tightened"
        return None
    say(
        f"{name}: the certificate misses {', '.join(m['goal'] for m in misses)}; "
        f"search again with {len(added) + len(new)} critical plant(s) among its scenarios"
    )
    tighter = replace(models, added={**models.added, name: tuple(added + new)})
    try:
        return resynthesise(spec, tighter, control, name), tighter, added + new
    except ProblemError as exc:  # the goals cannot be met with these plants: keep the last design
        last["note"] = f"the search with the critical plants added failed: {exc}"
        return None


def _round(case: WorstCase, misses: list[dict], added: int) -> dict:
    return {
        "critical_added": added,
        "stable_over_box": case.stable_over_box,
        "modulus_margin": case.modulus_margin.lower,
        "delay_margin": case.delay_margin.lower,
        "sup_peak_db": case.sup_peak_db.upper,
        "reached": case.reached,
        "boxes": case.boxes,
        "seconds": case.seconds,
        "misses": misses,
    }


def _screened(misses: list[dict], added: int) -> dict:
    """A round that found plants below the goals before any bound was certified."""
    return {"critical_added": added, "screened": True, "misses": misses}


def _critical_plants(problem, families, misses: list[dict], added: list, models: Models) -> list:
    """The sampled plants of the misses' critical parameters inside the box, each once."""
    start = 1 + max([s.index for s in models.scenarios] + [s.index for s in added], default=-1)
    out: list = []
    for miss in misses:
        c = miss["critical"]
        if c is None:
            continue
        box = family_of(families, c["parameters"]).box
        point = box.point_of(c["parameters"])
        if np.any(point < box.lower) or np.any(point > box.upper) or not box.holds(point, point):
            continue  # a destabilising plant outside the box: not a plant the design must hold on
        if any(_same(c["parameters"], s) for s in [*added, *out]):
            continue
        frequency = c["frequency"] if c["frequency"] is not None and math.isfinite(c["frequency"]) else None
        try:
            out.append(scenario_plant(problem, start + len(out), c["parameters"], frequency))
        except ProblemError:
            continue
    return out


def _same(parameters: dict, plant) -> bool:
    if set(parameters) != set(plant.parameters):
        return False
    point = np.array([parameters[n] for n in plant.parameters])
    other = np.array(list(plant.parameters.values()))
    return bool(np.all(np.abs(point - other) <= SAME_PLANT * np.maximum(np.abs(other), 1.0)))


def _note(last: dict) -> str:
    return f" ({last['note']})" if "note" in last else ""


def _statement(misses: list[dict], goals: dict, rounds: int) -> str:
    if not misses:
        said = [f"ΔM ≥ {goals['modulus_margin']:.4g}"]
        if goals.get("delay_margin") is not None:
            said.append(f"Δτ ≥ {goals['delay_margin']:.4g} s")
        if goals.get("sup_max_db") is not None:
            said.append(f"max |Sup| ≤ {goals['sup_max_db']:.4g} dB")
        return f"every plant of the box is stable in the loop with {', '.join(said)} (certified, search {rounds})"
    parts = []
    for m in misses:
        value = "not bounded" if m["certified"] is None else f"{m['certified']:.4g}"
        where = ""
        if m["critical"] is not None:
            where = " at " + ", ".join(f"{k} = {v:.5g}" for k, v in m["critical"]["parameters"].items())
        parts.append(f"{m['goal']} certified {value} against {m['required']:.4g}{where}")
        if m["goal"] == "stable_over_box":
            parts[-1] = f"stability over the box not proved (scale certified {value}){where}"
    return f"not certified after {rounds} search(es): " + "; ".join(parts)
