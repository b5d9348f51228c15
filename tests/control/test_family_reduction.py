"""A family's synthesised controller reduced, its ``keep`` held on every model of the family.

Every check is computed here from the returned R and S and the test's own models (scipy's ZOH,
coefficients as printed): stability by numpy's roots of A_M S + q^-d B_M R, the modulus margin
on 20001 points refined by Brent, the delay margin from the brentq gain crossings, and the
output-disturbance step y + d = A S / P by recursion (lfilter), its settling the last exit from
±2 % of the step about its final value.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.signal

import studio
from tests.control.test_family_synthesis import (
    FAMILIES,
    _delay_margin,
    _models,
    _modulus_margin,
    _problem,
    _stable,
)
from tests.control.test_time_goals import _closed, _horizon, _last_exit

KEEP = 0.45


def _solved(name: str):
    problem = _problem(name)
    problem["control"]["designs"]["small"] = {
        "type": "reduced",
        "from": "tuned",
        "robust_over": "all",
        "keep": {"modulus_margin": KEEP},
    }
    return studio.solve(studio.parse_problem(problem))


@pytest.mark.parametrize("name", ["arx_fast", "arx_slow", "unstable", "flexible_servo"])
def test_a_family_design_reduced_keeps_its_goals_on_every_model(name):
    ts = FAMILIES[name][0]
    results = _solved(name)
    full, small = results.designs["tuned"], results.designs["small"]
    reduction = small.reduction
    assert reduction.meets_keep and reduction.order < reduction.full_order
    assert set(reduction.robust_over) == set(_models(name))
    R, S = np.asarray(small.R), np.asarray(small.S)
    assert max(R.size, S.size) - 1 == reduction.order < max(np.asarray(full.R).size, np.asarray(full.S).size) - 1
    assert abs(np.sum(S)) <= 1e-9 * np.sum(np.abs(S))  # the integrator is kept
    for model, (A, B) in _models(name).items():
        assert _stable(A, B, R, S), model
        assert _modulus_margin(A, B, R, S, ts) >= KEEP * (1 - 1e-6), model
        assert _delay_margin(A, B, R, S, ts) >= ts * (1 - 1e-6), model
        P = _closed(A, B, R, S)
        y = scipy.signal.lfilter(np.convolve(A, S), P, np.ones(_horizon(P)))
        settled = _last_exit(y, float(np.sum(np.convolve(A, S)) / np.sum(P)), 0.02, ts)
        limit = reduction.keep["rejection_time"][model]
        assert settled <= limit + 1e-9 and math.isfinite(limit), (model, settled, limit)
