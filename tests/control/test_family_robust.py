"""A robust design (Youla refinement of a pole placement) holding its margins on every model of a family.

The central pole placement is made on the nominal model; the robust design keeps its poles there
and holds ΔM and Δτ on every model's own loop. The checks are the family tests' own, computed
from the returned R and S and the test's models: numpy's roots, 20001 points and Brent, brentq
crossings.
"""

from __future__ import annotations

import numpy as np
import pytest

import studio
from tests.control.test_family_synthesis import FAMILIES, _delay_margin, _models, _modulus_margin, _problem, _stable
from tests.control.test_time_goals import _closed

CENTRAL = {  # fast enough that the central design misses ΔM >= 0.5 on every model (checked below)
    "arx_fast": {"poles": [0.6, 0.6], "auxiliary": [0.3]},
    "unstable": {"poles": [0.6, 0.6], "auxiliary": [0.3]},
}


def _solved(name: str, robust: dict):
    problem = _problem(name)
    problem["control"]["designs"] = {
        "central": {"type": "pole_placement", "model": "hom", "closed_loop": CENTRAL[name]},
        "robust": {"type": "robust", "central": "central", "robust_over": "all", **robust},
    }
    return studio.solve(studio.parse_problem(problem)).designs


@pytest.mark.parametrize("name", list(CENTRAL))
def test_a_robust_design_holds_its_margins_on_every_model_of_the_family(name):
    ts = FAMILIES[name][0]
    designs = _solved(name, {"fir_length": 8, "modulus_margin": 0.5, "delay_margin": ts})
    central, robust = designs["central"], designs["robust"]
    R, S = np.asarray(robust.R), np.asarray(robust.S)
    A0, B0 = _models(name)["hom"]
    P = _closed(A0, B0, R, S)
    assert np.allclose(P[: len(central.P)], central.P, atol=1e-9) and np.allclose(P[len(central.P) :], 0, atol=1e-9)
    held = []
    for model, (A, B) in _models(name).items():
        assert _stable(A, B, R, S), model
        assert _modulus_margin(A, B, R, S, ts) >= 0.5 * (1 - 1e-6), model
        assert _delay_margin(A, B, R, S, ts) >= ts * (1 - 1e-6), model
        Rc, Sc = np.asarray(central.R), np.asarray(central.S)
        held.append(_stable(A, B, Rc, Sc) and _modulus_margin(A, B, Rc, Sc, ts) >= 0.5)
    assert robust.robust.robust_over == ["hom", *[m for m in _models(name) if m != "hom"]]
    assert not all(held), "the central design meets the margins on every model: the test would pass without Q"
