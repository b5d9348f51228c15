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
RTOL, ATOL = 1e-7, 1e-9


def differences(expected, actual, path: str = "") -> list[str]:
    """Every key path where ``actual`` differs from ``expected`` (missing, extra or unequal)."""
    if isinstance(expected, dict) and isinstance(actual, dict):
        out = []
        for key in expected.keys() | actual.keys():
            if key in VOLATILE:
                continue
            where = f"{path}.{key}" if path else str(key)
            if key not in actual:
                out.append(f"{where}: missing")
            elif key not in expected:
                out.append(f"{where}: new key")
            else:
                out += differences(expected[key], actual[key], where)
        return out
    if path.endswith("closed_loop_poles") and isinstance(expected, list) and isinstance(actual, list):
        # a set of roots: their order depends on the algorithm (roots of P, or eigenvalues); the
        # roots within 0.01 of z = 0 are set by coefficients at rounding level (a k-fold root
        # there spreads by eps^(1/k)), and a k-fold cluster elsewhere moves by the k-th root of a
        # rounding change: compared as sets, the small ones aside, to 1e-5
        big = lambda roots: sorted((r for r in roots if abs(complex(*r) if isinstance(r, list) else r) > 0.01), key=_root_key)  # noqa: E731
        e, a = big(expected), big(actual)
        if len(e) != len(a):
            return [f"{path}: {len(a)} roots away from z = 0 != {len(e)}"]
        far = [i for i, (x, y) in enumerate(zip(e, a)) if abs(complex(*x) - complex(*y)) > 1e-5]
        return [f"{path}[{i}] (sorted): {a[i]!r} != {e[i]!r}" for i in far]
    if path == "checks" and isinstance(expected, list) and isinstance(actual, list):
        # a check is named by (stage, model, name): new checks are allowed, as new keys are
        return differences(_checks_by_name(expected), _checks_by_name(actual), path)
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
    if isinstance(expected, (int, float)) and isinstance(actual, (int, float)) and not isinstance(expected, bool):
        if math.isinf(expected) or math.isinf(actual):
            return [] if expected == actual else [f"{path}: {actual!r} != {expected!r}"]
        # issue 16 moved the ZOH, the HOM's margins and its robust constraints to the sampled state
        # space: the same numbers, computed differently, agree to rounding (documented in docs/results.md)
        return [] if abs(actual - expected) <= RTOL * abs(expected) + ATOL else [f"{path}: {actual!r} != {expected!r}"]
    return [] if expected == actual else [f"{path}: {actual!r} != {expected!r}"]


def _root_key(root) -> tuple:
    return (round(root[0], 6), round(root[1], 6)) if isinstance(root, list) else (round(root, 6), 0.0)


def _checks_by_name(checks: list) -> dict:
    return {(c.get("stage"), c.get("model"), c.get("name")): c for c in checks}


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
    assert differences({"checks": [one]}, {"checks": [{**one, "passed": False}]}) == ["checks.('s', 'hom', 'x').passed: False != True"]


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
