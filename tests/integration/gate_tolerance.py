"""The gate's comparison: each number of results.json against a tolerance fitted to its accuracy.

results.json is the same on one machine for the same file and seed; across machines (other CPUs,
other BLAS kernels: ``OPENBLAS_CORETYPE=SandyBridge``) rounding differs, and each number moves by
what its computation amplifies rounding to. The rules, by what a number is:

* a model of the plant alone (HOM, balanced truncation, the GA's deterministic search, the ZOH):
  relative 1e-6;
* a number downstream of an optimiser (IPOPT's hybrid, cvxpy's robust and synthesised
  designs): the optimum is flat, its point is known to about the solver's tolerance, so
  relative 1e-3 (a real change of a design moves its numbers by far more);
* an element of a list (a curve, a signal, a coefficient list) also within 1e-6 of the list's
  largest magnitude (a value near a zero crossing has no relative accuracy); dB within 1e-3 dB;
* a number below 1e-10 (the shipped problems' scales are near 1) is rounding: zero; a percentage
  (an overshoot: 100 times a relative excess) below 1e-8;
* a rounding-level number (a residual, a coefficient error, a condition number beyond 1/eps, a
  check's value measured against its limit): its order of magnitude, or the check's limit;
* a number inside a sentence: to the three digits printed;
* counts and strings: exactly, except what an optimiser's path decides (IPOPT's iterations,
  rounds, history and final gradient norm) and run-dependent keys (wall times, provenance).

Closed-loop poles are compared as sets, the roots within 0.01 of z = 0 aside (a k-fold root
there spreads by eps^(1/k)).
"""

from __future__ import annotations

import math
import re

import numpy as np

# run-dependent (wall times, provenance) or set by the optimiser's path, not by its optimum
VOLATILE = {"seconds", "samples_per_second", "provenance", "iterations", "rounds", "gradient_norm"}
VOLATILE_PATHS = (re.compile(r"ipopt\.history"),)
ROUNDING_KEYS = re.compile(r"(residual|coefficient_error|condition)$")
# the smallest HSV are known to about 1e-8 of sigma_1 (shamash8: 1.0e-8 or 4.8e-17 by the BLAS
# kernels, 5.1e-11 in 50 digits): sigma_min/sigma_max compares as the HSV list does
RELATIVE_TO_SIGMA_1 = {"hsv_ratio"}
OPTIMISED = re.compile(
    r"^(reduction\.(hybrid|norms\.hybrid)|discrete\.rom|control\.|sweep|paper_comparison|checks|reduction\.checks)"
)
MODEL_RTOL, OPTIMISED_RTOL, LIST_ATOL, DB_ATOL = 1e-6, 1e-3, 1e-6, 1e-3
ABS_TOL = 1e-10  # the shipped problems' scales are near 1: below this a number is rounding (an overshoot of 1e-12)
PERCENT = {"overshoot"}  # 100 x a relative quantity: its rounding floor is 100 ABS_TOL (1.6e-10 % under SandyBridge)
TEXT_RTOL = 5e-3  # numbers printed to three or more significant digits
CLUSTER = 1e-3  # roots closer than this to each other are compared as a cluster
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def differences(expected, actual, path: str = "", scale: float | None = None) -> list[str]:
    """Every key path where ``actual`` differs from ``expected`` beyond its tolerance."""
    if isinstance(expected, dict) and isinstance(actual, dict):
        return _dict_differences(expected, actual, path)
    if path.endswith("closed_loop_poles") and isinstance(expected, list) and isinstance(actual, list):
        return _root_set_differences(expected, actual, path)
    if path.endswith("checks") and isinstance(expected, list) and isinstance(actual, list):
        # a check is named by (stage, model, name): new checks are allowed, as new keys are
        return _dict_differences(_checks_by_name(expected), _checks_by_name(actual), path)
    if isinstance(expected, list) and isinstance(actual, list):
        return _list_differences(expected, actual, path)
    if isinstance(expected, str) and isinstance(actual, str):
        return [] if _same_text(expected, actual) else [f"{path}: {actual!r} != {expected!r}"]
    if _is_number(expected) and _is_number(actual):
        return (
            [] if _same_number(float(expected), float(actual), path, scale) else [f"{path}: {actual!r} != {expected!r}"]
        )
    return [] if expected == actual and type(expected) is type(actual) else [f"{path}: {actual!r} != {expected!r}"]


def _dict_differences(expected: dict, actual: dict, path: str) -> list[str]:
    out = []
    for key in expected.keys() | actual.keys():
        where = f"{path}.{key}" if path else str(key)
        if key in VOLATILE or any(p.search(where) for p in VOLATILE_PATHS):
            continue
        if key not in actual:
            out.append(f"{where}: missing")
        elif key not in expected:
            out.append(f"{where}: new key")
        elif (
            isinstance(expected, dict) and "limit" in expected and key == "value" and _is_number(expected.get("limit"))
        ):
            out += _check_value(expected, actual, where)
        else:
            out += differences(expected[key], actual[key], where)
    return out


def _check_value(expected: dict, actual: dict, where: str) -> list[str]:
    """A check's value: what counts is where it stands against its limit (``passed`` is compared
    exactly); within 1 % of the limit, or as a model number."""
    e, a, limit = expected["value"], actual.get("value"), float(expected["limit"])
    if not (_is_number(e) and _is_number(a)):
        return differences(e, a, where)
    if abs(float(a) - float(e)) <= 0.01 * abs(limit) or _same_number(float(e), float(a), where, None):
        return []
    return [f"{where}: {a!r} != {e!r} (limit {limit!r})"]


def _list_differences(expected: list, actual: list, path: str) -> list[str]:
    if len(expected) != len(actual):
        return [f"{path}: length {len(actual)} != {len(expected)}"]
    numbers = [abs(x) for x in expected if _is_number(x) and math.isfinite(x)]
    scale = max(numbers) if numbers else None
    out = []
    for i, (e, a) in enumerate(zip(expected, actual, strict=True)):
        out += differences(e, a, f"{path}[{i}]", scale)
        if len(out) > 20:
            break
    return out


def _same_number(e: float, a: float, path: str, scale: float | None) -> bool:
    if math.isnan(e) or math.isnan(a):
        return math.isnan(e) and math.isnan(a)
    if math.isinf(e) or math.isinf(a):
        return e == a
    key = re.sub(r"\[\d+\]$", "", path).rsplit(".", 1)[-1]
    if ROUNDING_KEYS.search(key):
        return _same_magnitude(e, a)
    rtol = OPTIMISED_RTOL if OPTIMISED.search(path) else MODEL_RTOL
    atol = max(LIST_ATOL * scale if scale is not None else 0.0, ABS_TOL)
    if key in RELATIVE_TO_SIGMA_1:
        atol = LIST_ATOL
    if key in PERCENT:
        atol = max(atol, 100 * ABS_TOL)
    if key.endswith("_db"):
        atol = max(atol, DB_ATOL)
    return abs(a - e) <= rtol * abs(e) + atol


def _same_magnitude(e: float, a: float) -> bool:
    """A rounding-level number: within a factor of 100, or both below 1e-12 of 1."""
    if abs(e) <= 1e-12 and abs(a) <= 1e-12:
        return True
    if e == 0 or a == 0 or (e > 0) != (a > 0):
        return False
    return abs(math.log10(abs(a)) - math.log10(abs(e))) <= 2


def _same_text(e: str, a: str) -> bool:
    """The same sentence, its numbers to the digits printed (a condition number beyond 1/eps, or
    a rounding-level agreement, to its order of magnitude)."""
    if NUMBER.sub("#", e) != NUMBER.sub("#", a):
        return False
    for x, y in zip(NUMBER.findall(e), NUMBER.findall(a), strict=True):
        x, y = float(x), float(y)
        if abs(x) < 1e-6 and abs(y) < 1e-6:  # rounding-level agreements, small HSV ratios
            continue
        if abs(x) >= 1e15:
            if not _same_magnitude(x, y):
                return False
        elif abs(y - x) > TEXT_RTOL * abs(x) + 1e-12:
            return False
    return True


def _root_set_differences(expected: list, actual: list, path: str) -> list[str]:
    """Roots away from z = 0 as sets: each within 1e-5, or, in a cluster of k within 1e-3 of each
    other, within (1e-12)^(1/k) (rounding splits a k-fold root by its k-th root; the cluster's
    mean, which rounding leaves alone, still within 1e-5)."""

    def big(roots):
        return sorted((r for r in roots if abs(_complex(r)) > 0.01), key=_root_key)

    e, a = big(expected), big(actual)
    if len(e) != len(a):
        return [f"{path}: {len(a)} roots away from z = 0 != {len(e)}"]
    ez, az = np.array([_complex(x) for x in e]), np.array([_complex(x) for x in a])
    out = []
    for i, z in enumerate(ez):
        cluster = np.abs(ez - z) < CLUSTER
        k = int(cluster.sum())
        near = az[np.abs(az - z) < CLUSTER]
        if near.size != k or abs(near.mean() - ez[cluster].mean()) > 1e-5:
            out.append(
                f"{path}: the {k} root(s) near {z:.6g}: {near.size} found, mean {near.mean() if near.size else None}"
            )
        elif np.min(np.abs(az - z)) > max(1e-5, 1e-12 ** (1 / k)):
            out.append(f"{path}[{i}] (sorted): no root within {max(1e-5, 1e-12 ** (1 / k)):.1g} of {z:.8g}")
    return out


def _complex(root) -> complex:
    return complex(*root) if isinstance(root, list) else complex(root)


def _root_key(root) -> tuple:
    z = _complex(root)
    return (round(z.real, 4), round(abs(z.imag), 4), z.imag)


def _checks_by_name(checks: list) -> dict:
    return {(c.get("stage"), c.get("model"), c.get("name")): c for c in checks}


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)
