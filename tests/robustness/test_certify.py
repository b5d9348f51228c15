"""A synthesis certified over the whole box (``certify_rounds``): a design made on one scenario
misses its goals on the box, its critical plant joins the scenarios, and the second search holds
on every plant; each claim checked by python-control's ZOH and margins on a dense grid here."""

from __future__ import annotations

import numpy as np
import pytest

import studio
from studio.errors import ProblemError
from studio.model.worst_case import Critical, WorstBound, WorstCase
from studio.workflows import certify
from studio.workflows.certify import goal_misses
from tests.control.test_synthesis import _check, _problem, _sampled, _tf

GOALS = {"modulus_margin": 0.6, "delay_margin": 0.2}
GAIN = 0.4  # the plant's gain within ±40 %


def one_scenario_problem(**design):
    return _problem(
        "certify",
        _tf([1.0], [1.0, 2.0, 1.0]),
        {"robust_over": ["hom", "uncertainty"], "scenarios": 1, "validation_samples": 0, "goals": GOALS, **design},
        uncertainty={
            "samples": 10,
            "seed": 3,
            "parameters": {"gain": {"relative": GAIN}},
            "worst_case": {"max_boxes": 4000, "tolerance": 0.02},
        },
    )


@pytest.fixture(scope="module")
def certified():
    return studio.solve(one_scenario_problem())


def margins_over_the_gain_range(R, S, gains):
    """(max |root of P|, ΔM, Δτ) of the loop on k/(s + 1)^2 for each gain k (python-control's ZOH)."""
    A, B = _sampled([1.0], [1.0, 2.0, 1.0])
    return [_check(A, k * B, np.asarray(R), np.asarray(S))[:3] for k in gains]


def test_a_design_that_misses_on_the_box_is_searched_again_with_its_critical_plant(certified):
    d = certified.control.designs["tuned"]
    c = d.synthesis.certificate
    first, last = c["rounds"][0], c["rounds"][-1]
    assert first["screened"] and {m["goal"] for m in first["misses"]} >= {"modulus_margin"}
    # the first design is not kept: its misses are plants of the box found below the goals
    for miss in first["misses"]:
        assert miss["certified"] is None and miss["attained"] < miss["required"] and miss["critical"] is not None
        assert abs(miss["critical"]["parameters"]["gain"] - 1) <= GAIN * (1 + 1e-12)
    assert len(c["critical_added"]) >= 1 and last["misses"] == [] and c["certified"] is True
    assert c["searches"] == len(c["rounds"]) <= 4 and len(c["critical_added"]) >= c["searches"] - 1
    assert "certified, search" in c["statement"]
    # the record's worst case is the last round's, and it certifies the goals
    w = d.worst_case
    assert w.stable_over_box and w.modulus_margin.lower == last["modulus_margin"] >= GOALS["modulus_margin"]
    assert w.delay_margin.lower == last["delay_margin"] >= GOALS["delay_margin"]
    # the scenario bound counts the drawn scenario only; the scores cover the critical plants too
    scenarios = d.synthesis.scenarios
    assert scenarios["count"] == 1 + scenarios["critical_added"] and scenarios["critical_added"] == len(
        c["critical_added"]
    )
    assert d.synthesis.scenario_bound["scenarios"] == 1
    checks = {(c.model, c.name): c for c in certified.checks}
    assert checks[("tuned", "synthesis_certificate")].passed is True


def test_no_plant_of_a_dense_gain_grid_misses_the_certified_goals(certified):
    d = certified.control.designs["tuned"]
    w = d.worst_case
    gains = np.linspace(1 - GAIN, 1 + GAIN, 41)
    for k, (rho, dm, tau) in zip(gains, margins_over_the_gain_range(d.R, d.S, gains)):
        assert rho < 1, f"gain {k}: unstable"
        # a 40,001-point grid's minimum is at or above the exact one, itself at or above the certified bound
        assert dm >= w.modulus_margin.lower and tau >= w.delay_margin.lower * (1 - 1e-9), k
    # the attained bound is rebuilt from its critical plant
    crit = w.modulus_margin.critical.parameters["gain"]
    (_, dm, _) = margins_over_the_gain_range(d.R, d.S, [crit])[0]
    assert dm == pytest.approx(w.modulus_margin.upper, rel=2e-3)


def test_with_no_round_left_the_run_says_by_how_much_it_misses_and_where():
    res = studio.solve(one_scenario_problem(certify_rounds=0))
    d = res.control.designs["tuned"]
    c = d.synthesis.certificate
    assert c["certified"] is False and len(c["rounds"]) == 1 and c["critical_added"] == []
    miss = next(m for m in c["rounds"][0]["misses"] if m["goal"] == "modulus_margin")
    assert "not certified after 1 search(es)" in c["statement"] and f"{miss['certified']:.4g}" in c["statement"]
    assert f"gain = {miss['critical']['parameters']['gain']:.5g}" in c["statement"]
    # the miss is real: the critical plant, rebuilt here, is below the goal
    (_, dm, _) = margins_over_the_gain_range(d.R, d.S, [miss["critical"]["parameters"]["gain"]])[0]
    assert dm < GOALS["modulus_margin"]
    checks = {(c.model, c.name): c for c in res.checks}
    assert checks[("tuned", "synthesis_certificate")].passed is False


def test_a_search_the_critical_plants_make_infeasible_keeps_the_last_design(monkeypatch):
    def infeasible(*args, **kwargs):
        raise ProblemError("control.designs.tuned.goals.modulus_margin: cannot be met (got 0.6) on scenario 1")

    monkeypatch.setattr(certify, "resynthesise", infeasible)
    res = studio.solve(one_scenario_problem())
    c = res.control.designs["tuned"].synthesis.certificate
    # the screened round found the misses; the kept design's whole worst case closes the rounds
    assert c["certified"] is False and c["searches"] == 1 and c["critical_added"] == []
    assert [r.get("screened", False) for r in c["rounds"]] == [True, False]
    assert "the search with the critical plants added failed" in c["rounds"][-1]["note"]
    assert "cannot be met" in c["statement"] and c["rounds"][-1]["misses"]


def bound(lower, upper, parameters=None):
    critical = Critical(parameters or {"gain": 1.4}, 2.0)
    return WorstBound(lower, upper, None, critical, "lower")


def case(stable=True, dm=(0.7, 0.71), tau=(0.3, 0.31), sup=(10.0, 11.0)):
    return WorstCase(bound(1.0, None), bound(*dm), bound(*tau), bound(*sup), stable, 0.0, 0, 0.01, True, None)


@pytest.mark.parametrize(
    "worst, goals, missed",
    [
        (case(), {**GOALS, "sup_max_db": 12.0}, []),
        (case(dm=(0.55, 0.6)), GOALS, ["modulus_margin"]),
        (case(tau=(0.15, 0.2)), GOALS, ["delay_margin"]),
        (case(sup=(10.0, 12.5)), {**GOALS, "sup_max_db": 12.0}, ["sup_max_db"]),
        (case(sup=(10.0, 12.5)), {**GOALS, "sup_max_db": None}, []),
        (case(stable=False, dm=(0.0, 0.7)), GOALS, ["stable_over_box", "modulus_margin"]),
        (case(tau=(None, None)), GOALS, []),  # no gain crossover on the box: no delay destabilises
    ],
)
def test_the_goals_a_worst_case_misses(worst, goals, missed):
    assert [m["goal"] for m in goal_misses(worst, goals)] == missed


def test_the_report_shows_the_certificate_and_the_worst_case(certified):
    from studio.report.model import build_report

    report = build_report(certified, draw=False)

    def tables(sections):
        for s in sections:
            yield from s.tables
            yield from tables(getattr(s, "subsections", ()))

    captions = [t.caption for t in tables(report.sections)]
    cert = [c for c in captions if c.startswith("Certificate over the whole uncertainty box")]
    assert len(cert) == 1 and certified.control.designs["tuned"].synthesis.certificate["statement"] in cert[0]
    assert "worst_case" in [s.id for s in report.sections]
