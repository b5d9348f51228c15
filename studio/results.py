"""results.json: plain-JSON conversion and atomic writes.

Complex numbers are stored as ``[re, im]``; non-finite floats as ``null``.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np


def to_jsonable(value):
    """Convert numpy arrays, complex numbers and dataclasses into plain JSON values."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        if value and all(type(v) is float for v in value) and all(map(math.isfinite, value)):
            return list(value)  # the common case (signals, histories), without a call per element
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "biu" or (value.dtype.kind == "f" and np.all(np.isfinite(value))):
            return value.tolist()  # Python bools, ints and finite floats already
        return [to_jsonable(v) for v in value.tolist()]
    if isinstance(value, (complex, np.complexfloating)):
        return [_finite(value.real), _finite(value.imag)]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return _finite(value)
    return value


def _finite(x) -> float | None:
    x = float(x)
    return x if np.isfinite(x) else None


def finite_or_none(x) -> float | None:
    """``x`` as a float, or None where it is None, NaN or infinite (JSON and Parquet nulls)."""
    return None if x is None else _finite(x)


def write_atomic(path: str | Path, data: str | bytes) -> None:
    """Write ``data`` to ``path`` so that readers see either the old file or the whole new one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8"})) as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would outlive the rename
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def dump_results(results: dict) -> str:
    """The results as JSON text (strict JSON: no NaN)."""
    return json.dumps(to_jsonable(results), indent=2, allow_nan=False) + "\n"


# the keys the report reads, by section: a results.json without them cannot be rendered
_REQUIRED = {
    "": ("problem", "hom", "provenance"),
    "hom": ("num", "den", "order", "poles", "zeros", "dc_gain", "stable", "modes", "hankel_singular_values",
            "realisation", "minimality"),
    "hom.minimality": ("minimal", "verdict", "pole_zero_distance", "gramian_condition"),
    "reduction": ("criterion", "order", "ga", "baselines", "lower_bound", "gap", "norms", "notes"),
    "reduction.ga": ("num", "den", "error", "seconds", "history"),
    "discrete": ("sampling_time", "hom"),
    "control": ("sampling_time", "designs"),
}


def validate_results(results, source: str) -> list[str]:
    """Check a results.json mapping before rendering it; returns the report formats.

    Raises
    ------
    ProblemError
        Naming the first missing or malformed key.
    """
    from pydantic import ValidationError

    from studio.errors import ProblemError
    from studio.problem.load import _describe
    from studio.problem.schema import Problem

    if not isinstance(results, dict):
        raise ProblemError(f"{source}: not a studio results.json (the top level is not a mapping)")
    for section, keys in _REQUIRED.items():
        node = results
        for part in filter(None, section.split(".")):
            node = node.get(part) if isinstance(node, dict) else None
        if node is None and section:
            if section.split(".")[0] in results and "." in section:
                raise ProblemError(f"{source}: {section}: required key is missing")
            continue  # an optional stage not run
        if not isinstance(node, dict):
            raise ProblemError(f"{source}: {section or '<top level>'}: must be a mapping")
        for key in keys:
            if key not in node:
                raise ProblemError(f"{source}: {section + '.' if section else ''}{key}: required key is missing")
    try:
        problem = Problem.model_validate(results["problem"])
    except ValidationError as exc:
        raise ProblemError(f"{source}: problem.{_describe(exc)}") from None
    return list(problem.report.formats) if problem.report is not None else ["html", "pdf"]
