"""The gate: results.json of every shipped problem is what it was, on any machine.

The reference files in ``tests/data/gate/`` were written by ``make_gate.py``; they are studio's
earlier output, so this test guards against a change of any number, not for the numbers'
correctness (the other tests do that). Each number is compared with a tolerance fitted to its
accuracy (``gate_tolerance``), so the gate passes under any BLAS kernel set and still fails on a
real change.
"""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import pytest

import studio
from tests.integration.gate_tolerance import differences

ROOT = Path(__file__).parents[2]
GATE = ROOT / "tests" / "data" / "gate"
# the problems the gate files were written for (building and beam came later: benchmarks/ runs them)
PROBLEMS = sorted(ROOT / "problems" / f"{p.name.removesuffix('.json.gz')}.yaml" for p in GATE.glob("*.json.gz"))


def test_differences_finds_a_change():
    assert differences({"a": [1.0, 2.0], "seconds": 1}, {"a": [1.0, 2.0], "seconds": 2}) == []
    assert differences({"a": [1.0, 2.0]}, {"a": [1.0, 2.5]}) == ["a[1]: 2.5 != 2.0"]
    assert differences({"a": {"b": 1}}, {"a": {}}) == ["a.b: missing"]
    assert differences({"a": {}}, {"a": {"c": None}}) == ["a.c: new key"]
    assert differences({"a": True}, {"a": 1}) == ["a: 1 != True"]
    assert differences({"a": 1.0}, {"a": 1.0 + 1e-9}) == []  # rounding of a different computation
    assert differences({"a": 1.0}, {"a": 1.0 + 1e-5}) == ["a: 1.00001 != 1.0"]
    one = {"stage": "s", "model": "hom", "name": "x", "passed": True}
    two = {"stage": "s", "model": "hom", "name": "y", "passed": True}
    assert differences({"checks": [one]}, {"checks": [two, one]}) == ["checks.('s', 'hom', 'y'): new key"]
    assert differences({"checks": [one]}, {"checks": [{**one, "passed": False}]}) == [
        "checks.('s', 'hom', 'x').passed: False != True"
    ]


def test_each_number_gets_the_tolerance_of_its_kind():
    # a model number to 1e-6, an optimised design's number to 1e-3
    assert differences({"hom": {"gain": 2.0}}, {"hom": {"gain": 2.0 * (1 + 1e-5)}})
    assert not differences({"control": {"gain": 2.0}}, {"control": {"gain": 2.0 * (1 + 1e-5)}})
    assert differences({"control": {"gain": 2.0}}, {"control": {"gain": 2.01}})
    # a list element near a zero crossing within 1e-6 of the list's scale; dB to 1e-3 dB
    assert not differences({"hom": {"y": [1.0, 1e-12]}}, {"hom": {"y": [1.0, 1e-7]}})
    assert differences({"hom": {"y": [1.0, 1e-12]}}, {"hom": {"y": [1.0, 1e-5]}})
    assert not differences({"hom": {"peak_db": 0.0}}, {"hom": {"peak_db": 5e-4}})
    # an overshoot in %: 1.6e-10 % is a monotone response's rounding (SandyBridge against Haswell)
    assert not differences({"metrics": {"overshoot": 1.57e-11}}, {"metrics": {"overshoot": 1.61e-10}})
    assert differences({"metrics": {"overshoot": 1.57e-11}}, {"metrics": {"overshoot": 1e-6}})
    # rounding-level numbers to their order of magnitude, a check's value to 1 % of its limit
    assert not differences({"hom": {"bezout_residual": 1e-15}}, {"hom": {"bezout_residual": 4e-15}})
    assert differences({"hom": {"bezout_residual": 1e-15}}, {"hom": {"bezout_residual": 1e-3}})
    check = {"stage": "s", "model": None, "name": "x", "passed": True, "limit": 1e-6}
    assert not differences({"checks": [{**check, "value": 3e-9}]}, {"checks": [{**check, "value": 5e-9}]})
    assert differences({"checks": [{**check, "value": 3e-9}]}, {"checks": [{**check, "value": 5e-7}]})
    # numbers in a sentence to the digits printed; a condition number beyond 1/eps to its magnitude
    assert not differences({"n": "condition number 6.05e+31, rank 3"}, {"n": "condition number 4.63e+31, rank 3"})
    assert differences({"n": "rank 3"}, {"n": "rank 4"})
    assert differences({"n": "error 4.70851"}, {"n": "error 4.80851"})
    # an optimiser's path is not compared, its optimum is
    assert not differences(
        {"ipopt": {"iterations": 28, "history": [1.0, 0.5]}}, {"ipopt": {"iterations": 45, "history": [1.0]}}
    )
    # closed-loop poles as sets, those within 0.01 of z = 0 aside
    assert not differences(
        {"closed_loop_poles": [[0.5, 0.1], [0.5, -0.1], [1e-3, 0.0]]},
        {"closed_loop_poles": [[0.5, -0.1], [0.5, 0.1], [-1e-3, 2e-3], [-1e-3, -2e-3]]},
    )
    assert differences({"closed_loop_poles": [[0.5, 0.1]]}, {"closed_loop_poles": [[0.5, 0.2]]})


@pytest.mark.parametrize("path", PROBLEMS, ids=[p.stem for p in PROBLEMS])
def test_results_unchanged(path):
    reference = GATE / f"{path.stem}.json.gz"
    with gzip.open(reference, "rt", encoding="utf-8") as handle:
        expected = json.load(handle)
    actual = json.loads(json.dumps(studio.solve(path).to_dict(), allow_nan=False))
    # keys are extended, never renamed: a new key is allowed, a missing or changed one is not
    found = [d for d in differences(expected, actual) if not d.endswith(": new key")]
    assert not found, f"{len(found)} difference(s), first: " + "; ".join(found[:10])


@pytest.mark.parametrize("path", PROBLEMS, ids=[p.stem for p in PROBLEMS])
def test_reader_and_writer_round_trip_every_key(path):
    """read_results (the validator) then the codec's writer give back every key of the gate file."""
    from studio.model.codec import to_json
    from studio.results import read_results

    with gzip.open(GATE / f"{path.stem}.json.gz", "rt", encoding="utf-8") as handle:
        expected = json.load(handle)
    record = read_results(expected, path.stem)
    assert record.analysis.order == expected["hom"]["order"]
    found = [
        d
        for d in differences(expected, json.loads(json.dumps(to_json(record), allow_nan=False)))
        if not d.endswith(": new key")
    ]
    assert not found, "; ".join(found[:10])


def test_reader_names_a_mistyped_key():
    from studio.results import read_results

    with gzip.open(GATE / "shamash8.json.gz", "rt", encoding="utf-8") as handle:
        data = json.load(handle)
    data["reduction"]["ga"]["evaluations"] = "many"
    with pytest.raises(studio.ProblemError, match=r"reduction\.ga\.evaluations: must be int"):
        read_results(data, "r.json")
    data["reduction"]["ga"]["evaluations"] = 1
    del data["reduction"]["norms"]
    with pytest.raises(studio.ProblemError, match=r"r\.json: reduction\.norms: required key is missing"):
        read_results(data, "r.json")
