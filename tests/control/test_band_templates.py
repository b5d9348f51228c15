"""Templates on frequency bands (``goals.templates``), met on every model of a family.

Each case's template binds: the same design without it exceeds the bound on the band (checked
here). The reference peak of each function is computed here from the returned R and S and the
test's own models (scipy's ZOH, coefficients as printed): 200001 points over the band, refined
by bounded Brent about the largest.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import scipy.optimize
import yaml

import studio
from tests.control.test_family_synthesis import FAMILIES, _loop, _models, _p, _problem, _refused


def _function(function, A, B, R, S, w, ts):
    L = _loop(A, B, R, S, w, ts)
    K = _p(R, np.exp(-1j * w * ts)) / _p(S, np.exp(-1j * w * ts))
    return np.abs({"Syp": 1 / (1 + L), "Sup": K / (1 + L), "Typ": L / (1 + L)}[function])


def _band_peak(function, A, B, R, S, ts, low, high) -> float:
    high = np.pi / ts if high is None else high
    w = np.linspace(max(low, 1e-6), high, 200001)
    v = _function(function, A, B, R, S, w, ts)
    k = int(np.argmax(v))
    lo, hi = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
    best = scipy.optimize.minimize_scalar(
        lambda x: -_function(function, A, B, R, S, np.array([x]), ts)[0], bounds=(lo, hi), method="bounded"
    )
    return float(20 * np.log10(max(v[k], -best.fun)))


CASES = {
    "typ_and_syp": ("arx_fast", [{"function": "Typ", "max_db": 0.0, "from": 1.0, "to": 30.0},
                                 {"function": "Syp", "max_db": 3.0, "from": 10.0, "to": 60.0}]),
    "sup_high_band": ("arx_fast", [{"function": "Sup", "max_db": 40.0, "from": 50.0}]),
    "sup_unstable": ("unstable", [{"function": "Sup", "max_db": 25.0, "from": 20.0}]),
    "typ_to_nyquist": ("arx_slow", [{"function": "Typ", "max_db": -6.0, "from": 15.0}]),
}  # fmt: skip

_CACHE: dict = {}


def _solved(family: str, templates: list, conditions: str = "exact"):
    key = (family, yaml.safe_dump(templates), conditions)
    if key not in _CACHE:
        problem = _problem(family, conditions=conditions, templates=copy.deepcopy(templates))
        _CACHE[key] = studio.solve(studio.parse_problem(problem)).designs["tuned"]
    return _CACHE[key]


@pytest.mark.parametrize("case", list(CASES))
def test_each_band_template_holds_on_every_model_and_binds(case):
    family, templates = CASES[case]
    ts = FAMILIES[family][0]
    d = _solved(family, templates)
    free = _solved(family, [])
    assert d.synthesis.outcome == "met"
    R, S = np.asarray(d.R), np.asarray(d.S)
    binds = False
    for i, t in enumerate(templates):
        for model, (A, B) in _models(family).items():
            peak = _band_peak(t["function"], A, B, R, S, ts, t.get("from", 0.0), t.get("to"))
            assert peak <= t["max_db"] + 1e-6, (case, model, t, peak)
            recorded = d.synthesis.template_peaks[f"templates[{i}]"][model]["peak_db"]
            assert recorded == pytest.approx(peak, abs=1e-6)
            assert d.synthesis.scores[model][f"templates[{i}]"] == pytest.approx(10 ** ((t["max_db"] - peak) / 20))
            unconstrained = _band_peak(
                t["function"], A, B, np.asarray(free.R), np.asarray(free.S), ts, t.get("from", 0.0), t.get("to")
            )
            binds |= unconstrained > t["max_db"] + 0.01
    assert binds, "no template changes the design: the test would pass without them"


def test_the_envelope_imposes_band_templates_too():
    family, templates = CASES["sup_high_band"]
    ts = FAMILIES[family][0]
    d = _solved(family, templates, conditions="envelope")
    R, S = np.asarray(d.R), np.asarray(d.S)
    for model, (A, B) in _models(family).items():
        assert _band_peak("Sup", A, B, R, S, ts, 50.0, None) <= 40.0 + 1e-6, model


def test_sup_max_db_is_the_full_band_sup_template():
    """The same bound given either way gives the same controller."""
    problem = _problem("unstable", sup_max_db=50.0)
    by_key = studio.solve(studio.parse_problem(problem)).designs["tuned"]
    as_template = _solved("unstable", [{"function": "Sup", "max_db": 50.0}])
    assert np.allclose(by_key.R, as_template.R, rtol=1e-6, atol=1e-9)
    assert by_key.synthesis.scores["fast"]["sup_max_db"] == pytest.approx(
        as_template.synthesis.scores["fast"]["templates[0]"], rel=1e-6
    )


def test_the_report_draws_each_template_on_its_band():
    from studio.report.plots import sensitivities

    family, templates = CASES["typ_and_syp"]
    d = _solved(family, templates)
    svg = sensitivities(d.curves, 0.5, 0.02, d.synthesis.goals["templates"])
    drawn = {c["curve"]: c for c in svg.curves if c["curve"].startswith(("Typ ≤", "Syp ≤"))}
    assert set(drawn) == {"Typ ≤ 0 dB", "Syp ≤ 3 dB"}
    assert list(drawn["Syp ≤ 3 dB"]["x"]) == [10.0, 60.0] and list(drawn["Syp ≤ 3 dB"]["y"]) == [3.0, 3.0]


def _error(tmp_path, capsys, templates, **goals) -> str:
    return _refused(tmp_path, capsys, _problem("arx_fast", templates=templates, **goals))


def test_integral_action_makes_a_typ_template_below_0_db_from_0_infeasible(tmp_path, capsys):
    """S(1) = 0 forces Typ(1) = 1 for every stabilising controller of the structure."""
    line = _error(tmp_path, capsys, [{"function": "Typ", "max_db": -0.5, "to": 20.0}])
    assert "goals.templates[0].max_db: infeasible (got -0.5)" in line and "Typ(1) = 1" in line


def test_integral_action_bounds_sup_at_0_by_the_inverse_dc_gain(tmp_path, capsys):
    """Sup(1) = A(1)/B(1): the low model (gain 0.7) needs |Sup| >= 1/0.7 = 3.1 dB at 0 rad/s."""
    line = _error(tmp_path, capsys, [], sup_max_db=2.0)
    assert "goals.sup_max_db: infeasible (got 2)" in line
    A, B = _models("arx_fast")["low"]
    assert f"{20 * np.log10(abs(np.sum(A) / np.sum(B))):.4g} dB" in line


@pytest.mark.parametrize(
    "template, says",
    [
        (
            {"function": "Sup", "max_db": 10.0, "from": 200.0},
            "templates[0].from: the band starts at or above the Nyquist",
        ),
        ({"function": "Sup", "max_db": 10.0, "from": 50.0, "to": 20.0}, "the band is empty"),
        ({"function": "Tup", "max_db": 10.0}, "templates[0].function"),
        ({"function": "Sup", "max_db": float("nan")}, "templates[0].max_db"),
        ({"function": "Sup", "max_db": 10.0, "from": -1.0}, "templates[0].from"),
    ],
)
def test_a_bad_template_is_refused_naming_its_key(tmp_path, capsys, template, says):
    assert says in _error(tmp_path, capsys, [template])
