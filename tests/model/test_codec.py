"""The result model's codec: every field kind written and read back, absent and optional keys, errors."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest

from studio.errors import ProblemError
from studio.model.codec import CONTEXT, OPTIONAL, Complex, Json, Real, from_json, key, to_json, written_with


@dataclass(frozen=True)
class Leaf:
    x: float | None
    n: int


@dataclass(frozen=True)
class Node:
    name: str = field(metadata=key("label"))
    values: Real
    roots: Complex
    leaves: dict[str, Leaf]
    items: tuple[Leaf, ...]
    free: Json
    flag: bool
    z: complex
    note: str | None = field(default=None, metadata=OPTIONAL)
    source: str | None = field(default=None, metadata=OPTIONAL)
    printed: float | None = field(default=None, metadata=written_with("source"))
    owner: str = field(default="", metadata=CONTEXT)


def node(**kw) -> Node:
    base = dict(
        name="a",
        values=np.array([1.0, np.inf, -2.5]),
        roots=np.array([1 + 2j, -3j]),
        leaves={"p": Leaf(np.float64(0.5), 3)},
        items=(Leaf(None, 1),),
        free={"k": [1, "x", None]},
        flag=np.bool_(True),
        z=complex(0.25, -1.0),
    )
    return Node(**{**base, **kw})


def test_written_as_plain_json_with_renamed_absent_and_partnered_keys():
    out = to_json(node())
    # the JSON form worked out by hand: non-finite -> null, complex -> [re, im], key renamed
    assert out == {
        "label": "a",
        "values": [1.0, None, -2.5],
        "roots": [[1.0, 2.0], [0.0, -3.0]],
        "leaves": {"p": {"x": 0.5, "n": 3}},
        "items": [{"x": None, "n": 1}],
        "free": {"k": [1, "x", None]},
        "flag": True,
        "z": [0.25, -1.0],
    }
    assert type(out["flag"]) is bool and type(out["leaves"]["p"]["x"]) is float
    with_source = to_json(node(source="eq. 9"))
    assert with_source["source"] == "eq. 9" and with_source["printed"] is None  # written with its partner, even null
    assert "owner" not in with_source and "note" not in with_source


def test_read_back_equal():
    back = from_json(Node, to_json(node(note="n")))
    assert back.name == "a" and back.note == "n" and back.source is None and back.owner == ""
    np.testing.assert_array_equal(back.values, [1.0, np.nan, -2.5])  # a null reads as NaN
    np.testing.assert_array_equal(back.roots, [1 + 2j, -3j])
    assert back.leaves["p"] == Leaf(0.5, 3) and back.items == (Leaf(None, 1),) and back.z == complex(0.25, -1.0)
    assert to_json(back) == to_json(node(note="n"))


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d.pop("label"), "label: required key is missing"),
        (lambda d: d.update(values="x"), "values: must be a list of numbers"),
        (lambda d: d.update(roots=[[1.0]]), r"roots: must be a list of \[re, im\] pairs"),
        (lambda d: d["leaves"].update(p=[1]), "leaves.p: must be a mapping"),
        (lambda d: d["items"][0].update(n=1.5), r"items\[0\].n: must be int \(got float\)"),
        (lambda d: d.update(flag=1), r"flag: must be bool \(got int\)"),
        (lambda d: d.update(items={}), "items: must be a list"),
    ],
)
def test_a_bad_key_is_named(mutate, message):
    data = to_json(node())
    mutate(data)
    with pytest.raises(ProblemError, match=rf"^f\.json: {message}"):
        from_json(Node, data, source="f.json")


def test_not_a_mapping():
    with pytest.raises(ProblemError, match="<top level>: must be a mapping"):
        from_json(Node, [1, 2])
