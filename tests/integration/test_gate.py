"""The refactor gate (issue 15): results.json of every shipped problem is what it was.

The reference files in ``tests/data/gate/`` were written by ``make_gate.py`` at commit c6087f0,
before the refactor began; they are studio's earlier output, so this test guards against a
change of any number, not for the numbers' correctness (the other tests do that). Wall times
and the provenance differ from run to run and are left out of the comparison.
"""

from __future__ import annotations

import gzip
import json
import math
from pathlib import Path

import pytest

import studio

ROOT = Path(__file__).parents[2]
GATE = ROOT / "tests" / "data" / "gate"
# the problems the gate files were written for (building and beam came later: benchmarks/ runs them)
PROBLEMS = sorted(ROOT / "problems" / f"{p.name.removesuffix('.json.gz')}.yaml" for p in GATE.glob("*.json.gz"))
# run-dependent: wall times (every "seconds" and rate) and the provenance (versions, times)
VOLATILE = {"seconds", "samples_per_second", "provenance"}


def differences(expected, actual, path: str = "") -> list[str]:
    """Every key path where ``actual`` differs from ``expected`` (missing, extra or unequal)."""
    if isinstance(expected, dict) and isinstance(actual, dict):
        out = []
        for key in expected.keys() | actual.keys():
            if key in VOLATILE:
                continue
            where = f"{path}.{key}" if path else key
            if key not in actual:
                out.append(f"{where}: missing")
            elif key not in expected:
                out.append(f"{where}: new key")
            else:
                out += differences(expected[key], actual[key], where)
        return out
    if isinstance(expected, list) and isinstance(actual, list):
        if len(expected) != len(actual):
            return [f"{path}: length {len(actual)} != {len(expected)}"]
        out = []
        for i, (e, a) in enumerate(zip(expected, actual)):
            out += differences(e, a, f"{path}[{i}]")
            if len(out) > 20:
                break
        return out
    if type(expected) is not type(actual) and not (isinstance(expected, (int, float)) and isinstance(actual, (int, float))
                                                   and not isinstance(expected, bool) and not isinstance(actual, bool)):
        return [f"{path}: {actual!r} != {expected!r}"]
    if isinstance(expected, float) and math.isnan(expected) and math.isnan(actual):
        return []
    return [] if expected == actual else [f"{path}: {actual!r} != {expected!r}"]


def test_differences_finds_a_change():
    assert differences({"a": [1.0, 2.0], "seconds": 1}, {"a": [1.0, 2.0], "seconds": 2}) == []
    assert differences({"a": [1.0, 2.0]}, {"a": [1.0, 2.5]}) == ["a[1]: 2.5 != 2.0"]
    assert differences({"a": {"b": 1}}, {"a": {}}) == ["a.b: missing"]
    assert differences({"a": {}}, {"a": {"c": None}}) == ["a.c: new key"]
    assert differences({"a": True}, {"a": 1}) == ["a: 1 != True"]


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
    found = [d for d in differences(expected, json.loads(json.dumps(to_json(record), allow_nan=False))) if not d.endswith(": new key")]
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
