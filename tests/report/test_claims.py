"""paper.claims (issue 18): the "paper against studio" rows come from the problem file, for any paper."""

from __future__ import annotations

import re

import pytest

import studio
from studio.errors import ProblemError
from studio.paper import resolve
from tests.conftest import ROOT


def _problem(claims, values=None):
    paper = {"claims": claims}
    if values:
        paper["values"] = values
    return studio.parse_problem(
        {
            "name": "claims",
            "plant": {"transfer_function": {"num": [2.0], "den": [1.0, 3.0, 2.0]}},
            "control": {
                "sampling_time": 0.1,
                "designs": {"pp": {"type": "pole_placement", "model": "hom", "closed_loop": {"poles": [0.8, 0.7]}}},
            },
            "paper": paper,
            "report": {"formats": []},
        }
    )


@pytest.fixture(scope="module")
def rows():
    claims = [
        {"quantity": "hom.dc_gain", "printed": 1.0, "source": "a closed form: 2/2"},  # exact
        {"quantity": "hom.dc_gain", "printed": 1.1, "tolerance": 0.05, "label": "DC gain, off"},
        {"quantity": "hom.poles[0]", "printed": [-1.0, 0.0], "tolerance": 1e-9},  # a list claim
        {"quantity": "control.designs.pp.margins.hom.stable", "printed": True},
        {
            "quantity": "control.designs.pp.bezout_residual",
            "printed": 0,
            "tolerance": 1e-9,
            "note": "solved to rounding",
        },
        {"quantity": "control.designs.nope.R", "printed": [1.0]},
        {"quantity": "hom.den[1:]", "printed": [3.0, 2.0], "tolerance": 1e-12},
    ]
    problem = _problem(claims)
    return studio.solve(problem).paper_comparison


def test_a_claim_within_its_tolerance_is_consistent(rows):
    assert rows[0]["studio"] == pytest.approx(1.0) and rows[0]["finding"] == "consistent"
    assert rows[0]["source"] == "a closed form: 2/2" and rows[0]["path"] == "hom.dc_gain"


def test_a_claim_beyond_its_tolerance_says_by_how_much(rows):
    assert rows[1]["quantity"] == "DC gain, off"
    assert rows[1]["relative_difference"] == pytest.approx((1.0 - 1.1) / 1.1)
    assert rows[1]["finding"] == "differs by -9.09%"


def test_list_bool_zero_and_slice_claims(rows):
    first_pole = rows[2]["studio"]  # [re, im] of hom.poles[0]: -1 or -2, in the order results.json holds them
    assert abs(first_pole[1]) < 1e-12 and (rows[2]["finding"] == "consistent") == (abs(first_pole[0] + 1) < 1e-9)
    assert rows[3]["studio"] is True and rows[3]["finding"] == "consistent"
    assert rows[4]["finding"] == "consistent; solved to rounding" and rows[4]["relative_difference"] is None
    assert rows[6]["finding"] == "consistent" and rows[6]["studio"] == [3.0, 2.0]


def test_a_path_the_run_did_not_produce_is_a_row_that_says_so(rows):
    assert rows[5]["studio"] is None and rows[5]["finding"].startswith("not in results.json")
    assert "'nope'" in rows[5]["finding"] and "paper.claims[5].quantity" in rows[5]["finding"]


def test_resolve_names_the_missing_step():
    data = {"a": {"b": [1, 2]}}
    assert resolve(data, "a.b[1]") == 2 and resolve(data, "a.b[:1]") == [1]
    with pytest.raises(ProblemError, match=r"paper.claims: q: results.json has no 'c' along the path \(got 'a.c'\)"):
        resolve(data, "a.c", "q")
    with pytest.raises(ProblemError, match=r"no '\[5\]'"):
        resolve(data, "a.b[5]", "q")


def test_a_number_claim_on_a_mapping_is_bad_input():
    with pytest.raises(ProblemError, match=r"paper.claims\[0\].quantity: the value at 'hom' is not a number"):
        studio.solve(_problem([{"quantity": "hom", "printed": 1.0}]))


@pytest.mark.parametrize(
    "claim, message",
    [
        ({"quantity": "", "printed": 1.0}, "quantity"),
        ({"quantity": "hom.dc_gain", "printed": "1.0"}, "printed"),
        ({"quantity": "hom.dc_gain", "printed": 1.0, "tolerance": -1}, "tolerance"),
        ({"quantity": "hom.dc_gain", "printed": 1.0, "statistic": "mean"}, "statistic"),
        ({"quantity": "hom.dc_gain"}, "printed"),
    ],
)
def test_bad_claims_are_refused_by_the_schema(claim, message):
    with pytest.raises(ProblemError, match=message):
        _problem([claim])


def test_paper_values_still_stand_for_claims():
    problem = studio.parse_problem(
        {
            "name": "values",
            "plant": {"transfer_function": {"num": [2.0], "den": [1.0, 3.0, 2.0]}},
            "reduction": {
                "order": 1,
                "ga": {"population": 20, "generations": 10, "seed": 1},
                "published": {"paper": {"num": [1.0], "den": [1.0, 1.0]}},
            },
            "paper": {"values": {"l1_error": 0.5}},
            "report": {"formats": []},
        }
    )
    rows = studio.solve(problem).paper_comparison
    assert [r["path"] for r in rows] == ["reduction.baselines.paper.error"] and rows[0]["quantity"] == "l1_error"


def test_the_antiroll_bar_findings_come_from_its_claims_and_no_paper_sentence_is_in_the_code():
    problem = studio.load_problem(ROOT / "problems" / "antiroll_bar.yaml")
    assert len(problem.paper.claims) >= 15 and not problem.paper.values
    code = (ROOT / "studio" / "paper.py").read_text()
    for sentence in ("eq. (9)", "the printed 0.050", "coarse trapezoid", "Bezout equation", "the paper reports"):
        assert sentence not in code
    notes = " ".join(c.note for c in problem.paper.claims)
    assert "coarse trapezoid" in notes and "Bezout equation" in notes
    assert all(re.match(r"^[a-z_]+(\.[A-Za-z0-9_]+|\[-?\d*:?-?\d*\])*$", c.quantity) for c in problem.paper.claims)
