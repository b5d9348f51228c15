"""sweep.json: what the table of samples says about each design.

* P(stable) with its 95 % Wilson score interval (over the samples that did not fail);
* the 5/50/95 % quantiles of each margin and metric (over the stable samples);
* the worst sample: an unstable one with the largest pole modulus, else the lowest modulus margin;
* the Spearman rank correlation of each parameter with the modulus margin (an unstable loop
  counts as margin 0: it has none).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.stats

from studio.model.codec import finite_or_none
from studio.uncertainty.analysis import CURVES, METRICS

Z95 = 1.959963984540054


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float | None, float | None]:
    """The Wilson score interval of a binomial proportion.

    >>> [round(x, 4) for x in wilson_interval(9, 10)]
    [0.5958, 0.9821]
    """
    if n == 0:
        return None, None
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    lo = 0.0 if successes == 0 else max(0.0, centre - half)  # exact ends: rounding leaves 1e-19 there
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return float(lo), float(hi)


def summarise(
    table, names: list[str], designs: list[str], envelope_min, envelope_max, frequencies, nominal_curves: dict
) -> dict:
    """The sweep.json mapping of a finished sweep (``table``: one row per sample)."""
    cols = {c: table.column(c).to_numpy(zero_copy_only=False) for c in table.column_names if not c.endswith(".poles")}
    ok = np.array([e is None for e in cols["error"]])
    out: dict[str, Any] = {
        "samples": int(table.num_rows),
        "failed": int((~ok).sum()),
        "failures": _failure_examples(table, ok),
        "parameters": names,
        "designs": {},
    }
    for d in designs:
        stable = np.array([bool(x) if x is not None else False for x in cols[f"{d}.stable"]]) & ok
        n = int(ok.sum())
        k = int(stable.sum())
        lo, hi = wilson_interval(k, n)
        entry: dict[str, Any] = {
            "p_stable": k / n if n else None,
            "p_stable_wilson95": [lo, hi],
            "stable": k,
            "analysed": n,
            "quantiles": {},
        }
        for m in METRICS[1:]:
            x = _floats(cols[f"{d}.{m}"])[stable]
            x = x[np.isfinite(x)]
            entry["quantiles"][m] = {
                "count": int(x.size),
                **(
                    {f"q{q}": float(np.quantile(x, q / 100)) for q in (5, 50, 95)}
                    if x.size
                    else {"q5": None, "q50": None, "q95": None}
                ),
            }
        entry["worst"] = _worst(table, cols, names, d, ok, stable)
        margin = np.where(stable, np.nan_to_num(_floats(cols[f"{d}.modulus_margin"]), nan=0.0), 0.0)[ok]
        entry["spearman_modulus_margin"] = {}
        for name in names:
            x = _floats(cols[name])[ok]
            rho = (
                scipy.stats.spearmanr(x, margin).statistic
                if x.size > 2 and np.ptp(x) > 0 and np.ptp(margin) > 0
                else np.nan
            )
            entry["spearman_modulus_margin"][name] = float(rho) if np.isfinite(rho) else None
        out["designs"][d] = entry
    out["envelopes"] = {
        "frequencies": frequencies.tolist(),
        "curves": list(CURVES),
        "designs": {
            d: {
                c: {
                    "min": _list(envelope_min[i, j]),
                    "max": _list(envelope_max[i, j]),
                    "nominal": _list(nominal_curves[d][j]),
                }
                for j, c in enumerate(CURVES)
            }
            for i, d in enumerate(designs)
        },
    }
    return out


def _worst(table, cols, names, d, ok, stable) -> dict | None:
    idx = np.nonzero(ok)[0]
    if not idx.size:
        return None
    rho = _floats(cols[f"{d}.max_pole_modulus"])
    dm = _floats(cols[f"{d}.modulus_margin"])
    unstable = idx[~stable[idx]]
    if unstable.size:
        i = int(unstable[np.nanargmax(rho[unstable])])
    else:
        i = int(idx[np.nanargmin(np.where(np.isfinite(dm[idx]), dm[idx], np.inf))])
    poles = table.column(f"{d}.poles")[i].as_py() or []
    return {
        "sample": int(cols["sample"][i]),
        "parameters": {n: float(cols[n][i]) for n in names},
        "stable": bool(stable[i]),
        "max_pole_modulus": finite_or_none(rho[i]),
        "modulus_margin": finite_or_none(dm[i]),
        "delay_margin": finite_or_none(_floats(cols[f"{d}.delay_margin"])[i]),
        "poles": poles,
    }


def _failure_examples(table, ok) -> list[dict]:
    bad = np.nonzero(~ok)[0][:5]
    return [
        {"sample": int(table.column("sample")[int(i)].as_py()), "error": table.column("error")[int(i)].as_py()}
        for i in bad
    ]


def _floats(x) -> np.ndarray:
    return (
        np.array([np.nan if v is None else float(v) for v in x], dtype=float) if x.dtype == object else x.astype(float)
    )


def _list(a) -> list:
    return [finite_or_none(v) for v in np.asarray(a, float)]
