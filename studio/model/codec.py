"""One serialiser and one reader for every record of the result model.

A record is a frozen dataclass whose fields are the keys of its results.json block. The
field's annotation says how its value is stored:

* ``Real`` / ``Complex``: a numpy array; stored as a list (a real matrix as a list of rows,
  complex numbers as ``[re, im]``, non-finite values as ``null``);
* a record class, ``dict[str, X]``, ``tuple[X, ...]`` or ``X | None`` of those;
* ``Json``: any plain JSON value (a list of check entries, the provenance), kept as read;
* ``float``, ``int``, ``bool``, ``str``: scalars (``float`` also takes ``null`` for NaN/∞).

``field(metadata=OPTIONAL)`` marks a key written only when the value is not None (absent
keys read as None), ``metadata=written_with("source")`` one written whenever another field
is set; ``metadata=key("rom")`` stores a field under another key; fields with
``metadata=CONTEXT`` are not stored at all (they are filled in by the record's owner).
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from functools import cache
from typing import Annotated, Any, NoReturn, Union

import numpy as np

from studio.errors import ProblemError

Real = Annotated[np.ndarray, "real"]
Complex = Annotated[np.ndarray, "complex"]
Json = Annotated[Any, "json"]

OPTIONAL = types.MappingProxyType({"optional": True})
CONTEXT = types.MappingProxyType({"context": True})


def key(name: str, optional: bool = False) -> dict:
    """Field metadata: store the field under ``name`` in results.json."""
    return {"key": name, "optional": optional}


def written_with(partner: str) -> dict:
    """Field metadata: an optional key written (null or not) whenever field ``partner`` is set."""
    return {"optional": True, "with": partner}


def to_json(value):
    """A record (or any model value) as plain JSON values: dicts, lists, floats, strings, None."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        out = {}
        hints = _hints(type(value))
        for f in _fields(type(value)):
            v = getattr(value, f.name)
            if v is None and f.metadata.get("optional"):
                partner = f.metadata.get("with")
                if partner is None or getattr(value, partner) is None:
                    continue
            out[f.metadata.get("key", f.name)] = _write(v, hints[f.name])
        return out
    return _write(value, Json)


def from_json(cls, data, path: str = "", source: str = "results.json"):
    """Read a record of class ``cls`` from plain JSON ``data``.

    Raises
    ------
    ProblemError
        ``source: key.path: ...`` naming the first missing or mistyped key.
    """
    return _read(data, cls, path, source)


# ----------------------------------------------------------------------------- internals


@cache
def _hints(cls) -> dict:
    return typing.get_type_hints(cls, include_extras=True)


@cache
def _fields(cls) -> tuple:
    return tuple(f for f in dataclasses.fields(cls) if not f.metadata.get("context"))


def _kind(hint):
    """('real' | 'complex' | 'json' | 'record' | 'dict' | 'tuple' | 'optional' | 'scalar', argument)."""
    origin = typing.get_origin(hint)
    if origin is Annotated:
        return typing.get_args(hint)[1], None
    if origin in (Union, types.UnionType):
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        return ("optional", args[0]) if len(args) == 1 else ("scalar", tuple(args))
    if origin is dict:
        return "dict", typing.get_args(hint)[1]
    if origin is tuple:
        return "tuple", typing.get_args(hint)[0]
    if dataclasses.is_dataclass(hint):
        return "record", hint
    if hasattr(hint, "model_validate"):
        return "pydantic", hint
    return "scalar", (hint,)


def _write(value, hint):
    if value is None:
        return None
    kind, arg = _kind(hint)
    if kind == "optional":
        return _write(value, arg)
    if kind == "record":
        return to_json(value)
    if kind == "pydantic":
        return value.model_dump(mode="json")
    if kind == "dict":
        return {str(k): _write(v, arg) for k, v in value.items()}
    if kind == "tuple":
        return [_write(v, arg) for v in value]
    if kind == "real":
        a = np.asarray(value, float)
        return a.tolist() if np.all(np.isfinite(a)) else np.where(np.isfinite(a), a, None).tolist()
    if kind == "complex":
        return [[_finite(z.real), _finite(z.imag)] for z in np.asarray(value, complex).ravel().tolist()]
    return plain(value)


def plain(value):
    """Numpy scalars, arrays and complex numbers inside a JSON value as plain JSON values."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        if value and all(type(v) is float for v in value) and all(map(math.isfinite, value)):
            return list(value)
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "biu" or (value.dtype.kind == "f" and np.all(np.isfinite(value))):
            return value.tolist()
        return [plain(v) for v in value.tolist()]
    if isinstance(value, (complex, np.complexfloating)):
        return [_finite(value.real), _finite(value.imag)]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return _finite(value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return to_json(value)
    return value


def _finite(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def finite_or_none(x) -> float | None:
    """``x`` as a float, or None where it is None, NaN or infinite (JSON and Parquet nulls)."""
    return None if x is None else _finite(x)


def _fail(source: str, path: str, message: str) -> NoReturn:
    raise ProblemError(f"{source}: {path or '<top level>'}: {message}")


def _read(data, hint, path: str, source: str):
    kind, arg = _kind(hint)
    if kind == "optional":
        return None if data is None else _read(data, arg, path, source)
    if kind == "json":
        return data
    if kind == "record":
        if not isinstance(data, dict):
            _fail(source, path, "must be a mapping")
        hints, values = _hints(arg), {}
        for f in _fields(arg):
            name = f.metadata.get("key", f.name)
            where = f"{path}.{name}" if path else name
            if name not in data:
                if f.metadata.get("optional") or f.default is not dataclasses.MISSING:
                    continue
                _fail(source, where, "required key is missing")
            values[f.name] = _read(data[name], hints[f.name], where, source)
        return arg(**values)
    if kind == "pydantic":
        return arg.model_validate(data)  # its ValidationError is worded by the caller (studio.results)
    if kind == "dict":
        if not isinstance(data, dict):
            _fail(source, path, "must be a mapping")
        return {k: _read(v, arg, f"{path}.{k}", source) for k, v in data.items()}
    if kind == "tuple":
        if not isinstance(data, list):
            _fail(source, path, "must be a list")
        return tuple(_read(v, arg, f"{path}[{i}]", source) for i, v in enumerate(data))
    if kind in ("real", "complex"):
        return _array(data, kind, path, source)
    return _scalar(data, arg, path, source)


def _array(data, kind: str, path: str, source: str) -> np.ndarray:
    if not isinstance(data, list):
        _fail(source, path, "must be a list of numbers")
    if kind == "real" and data and all(isinstance(row, list) for row in data):  # a matrix, by rows
        rows = [_array(row, kind, f"{path}[{i}]", source) for i, row in enumerate(data)]
        if len({r.shape for r in rows}) > 1:
            _fail(source, path, "must be a list of rows of one length")
        return np.array(rows, float)
    try:
        if kind == "real":
            return np.array([np.nan if x is None else float(x) for x in data], float)
        return np.array(
            [complex(np.nan if p[0] is None else p[0], np.nan if p[1] is None else p[1]) for p in data], complex
        )
    except (TypeError, ValueError, IndexError):
        _fail(source, path, "must be a list of " + ("numbers" if kind == "real" else "[re, im] pairs"))


def _scalar(data, types_: tuple, path: str, source: str):
    if data is None and float in types_:
        return math.nan
    for t in types_:
        if t is float and isinstance(data, (int, float)) and not isinstance(data, bool):
            return data  # kept as read: an int stays an int, so the file round-trips exactly
        if t is int and isinstance(data, int) and not isinstance(data, bool):
            return data
        if t is bool and isinstance(data, bool):
            return data
        if t is str and isinstance(data, str):
            return data
        if t is complex and isinstance(data, list) and len(data) == 2:
            return complex(*(math.nan if x is None else x for x in data))
        if t not in (float, int, bool, str, complex):
            return data
    names = " or ".join(getattr(t, "__name__", str(t)) for t in types_)
    _fail(source, path, f"must be {names} (got {type(data).__name__})")
