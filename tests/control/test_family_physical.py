"""The physical actuator chain as a family: the anti-roll-bar's stiffness, mass and oil volume varied
by 40 %, one synthesised controller for all of them.

The plants come from studio's physical model (eqs. (1)-(4), checked against the paper's eq. (5)
in tests/plant), sampled by studio; each loop's margins are computed here from the returned R, S
and the sampled models' coefficients: numpy's roots, 20001 points and Brent, brentq crossings.
"""

from __future__ import annotations

import copy

import numpy as np
import yaml

import studio
from tests.conftest import PROBLEMS
from tests.control.test_family_synthesis import _delay_margin, _modulus_margin, _stable

VARIED = {"stiff": {"K_arb": 1.4}, "soft": {"K_arb": 0.6}, "heavy": {"M_t": 1.4}, "large_volume": {"V_t": 1.4}}


def _plant() -> dict:
    plant = yaml.safe_load((PROBLEMS / "antiroll_bar_physical.yaml").read_text())["plant"]
    parameters = plant["physical"]["parameters"]
    for k, v in parameters.items():  # YAML 1.1 reads 6.89e6 as text; studio's own loader reads it as a number
        if isinstance(v, str):
            parameters[k] = float(v)
    return plant


def _varied(plant: dict, scale: dict) -> dict:
    out = copy.deepcopy(plant)
    for k, f in scale.items():
        out["physical"]["parameters"][k] *= f
    return out


def test_one_controller_holds_its_margins_on_the_actuator_varied_by_40_percent():
    plant = _plant()
    problem = {
        "name": "actuator_family",
        "plant": plant,
        "models": {name: _varied(plant, scale) for name, scale in VARIED.items()},
        "reduction": {"order": 2, "criterion": "l1", "ga": {"seed": 1}},
        "control": {
            "sampling_time": 0.1,
            "designs": {
                "tuned": {
                    "type": "synthesis",
                    "model": "rom",
                    "robust_over": "all",
                    "goals": {"modulus_margin": 0.5, "delay_margin": 0.1},
                    "scenarios": 1,
                    "search": {
                        "natural_frequencies": [0.5, 1.0, 2.0],
                        "dampings": [1.0],
                        "auxiliary": [0.3],
                        "refine": False,
                    },  # fmt: skip
                }
            },
        },
        "report": {"formats": []},
    }
    results = studio.solve(studio.parse_problem(problem))
    d = results.designs["tuned"]
    assert d.synthesis.outcome == "met"
    R, S = np.asarray(d.R), np.asarray(d.S)
    sampled = {"hom": results.discrete.hom, **results.discrete.models}
    assert set(sampled) == {"hom", *VARIED}
    for model, m in sampled.items():
        A, B = np.asarray(m.den) / m.den[0], np.asarray(m.num) / m.den[0]
        assert _stable(A, B, R, S), model
        assert _modulus_margin(A, B, R, S, 0.1) >= 0.5 * (1 - 1e-6), model
        assert _delay_margin(A, B, R, S, 0.1) >= 0.1 * (1 - 1e-6), model
