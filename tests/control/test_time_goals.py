"""Time-domain goals of a synthesis, met on every model of a family, and the step through 1/A.

References are computed here from the returned R, S, T and the test's own models, by direct
recursion of the closed loop's transfer functions (scipy's lfilter) over a horizon long enough
for the slowest closed-loop pole to have decayed by 1e-12; the step through 1/A's settling is
checked against a 60-digit recursion (mpmath).
"""

from __future__ import annotations

import copy
import math

import mpmath
import numpy as np
import pytest
import scipy.signal
import yaml

import studio
from studio.control.analysis.loop_system import plant_matrices, rst_loop
from studio.control.analysis.settling import settle
from studio.control.synthesis.time_goals import disturbance_system
from tests.control.test_family_synthesis import FAMILIES, _models, _problem, _refused

WIDE = {"natural_frequencies": [1.5, 3.0, 6.0, 12.0, 20.0], "dampings": [0.7, 1.0]}


def _closed(A, B, R, S, delay=0):
    """P = A S + q^-d B R (ascending q^-1)."""
    Bd = np.concatenate([np.zeros(delay), B])
    n = max(len(A) + len(S), len(Bd) + len(R)) - 1
    P = np.zeros(n)
    P[: len(A) + len(S) - 1] += np.convolve(A, S)
    P[: len(Bd) + len(R) - 1] += np.convolve(Bd, R)
    return np.trim_zeros(P, "b")


def _horizon(P) -> int:
    rho = float(np.max(np.abs(np.roots(P))))  # the slowest closed-loop pole (P ascending q^-1: descending z)
    return int(math.ceil(12 * math.log(10) / -math.log(rho))) + 200


def _last_exit(y, final, band, ts):
    outside = np.flatnonzero(np.abs(y - final) > band)
    return 0.0 if not outside.size else (outside[-1] + 1) * ts


def _tracking(A, B, d):
    """y for a unit reference step: q^-d B T Bm / (P Am), and its final value."""
    R, S, T = (np.asarray(x) for x in (d.R, d.S, d.T))
    P = _closed(A, B, R, S)
    num, den = np.convolve(np.convolve(B, T), d.Bm), np.convolve(P, d.Am)
    N = _horizon(P)
    y = scipy.signal.lfilter(num, den, np.ones(N))
    return y, float(np.sum(num) / np.sum(den))


def _rejection_through_denominator(A, B, d):
    """y for a unit step through 1/A: S/P, final S(1)/P(1)."""
    R, S = np.asarray(d.R), np.asarray(d.S)
    P = _closed(A, B, R, S)
    y = scipy.signal.lfilter(S, P, np.ones(_horizon(P)))
    return y, float(np.sum(S) / np.sum(P))


_CACHE: dict = {}


def _solved(goals: dict, through: str = "output", search=WIDE):
    key = (yaml.safe_dump(goals), through, yaml.safe_dump(search))
    if key not in _CACHE:
        problem = _problem("arx_fast", **copy.deepcopy(goals))
        problem["control"]["designs"]["tuned"]["search"] |= search
        problem["simulation"] = {"duration": 3.0, "disturbance": {"time": 1.0, "size": 0.1, "through": through}}
        _CACHE[key] = studio.solve(studio.parse_problem(problem)).designs["tuned"]
    return _CACHE[key]


def test_settling_and_overshoot_goals_hold_on_every_model_and_bind():
    ts = FAMILIES["arx_fast"][0]
    goals = {"settling_time": 0.2, "overshoot": 0.05}
    d, free = _solved(goals), _solved({})
    assert d.synthesis.outcome == "met"
    missed = False
    for model, (A, B) in _models("arx_fast").items():
        y, final = _tracking(A, B, d)
        overshoot = (np.max(y) - final) / abs(final)
        settling = _last_exit(y, final, 0.1, ts)
        assert overshoot <= 0.05 + 1e-9 and settling <= 0.2 + 1e-9, model
        measured = d.synthesis.time_measures[model]
        assert measured["overshoot"] == pytest.approx(overshoot, abs=1e-9)
        assert measured["settling_time"] == pytest.approx(settling, abs=1e-9)
        y_free, final_free = _tracking(A, B, free)
        missed |= (np.max(y_free) - final_free) / abs(final_free) > 0.05
    assert missed, "the unconstrained design meets the goal already: the test would pass without it"


def test_a_rejection_goal_through_the_plant_denominator_holds_and_binds():
    """The step enters through 1/A (an ARX model's noise): y = S/P d, the effect within 10 % of its peak."""
    ts = FAMILIES["arx_fast"][0]
    d, free = _solved({"rejection_time": 0.8}, "plant_denominator"), _solved({}, "plant_denominator")
    assert d.synthesis.outcome == "met"
    slow = False
    for model, (A, B) in _models("arx_fast").items():
        y, final = _rejection_through_denominator(A, B, d)
        t = _last_exit(y, final, 0.1 * np.max(np.abs(y - final)), ts)
        assert t <= 0.8 + 1e-9, model
        assert d.synthesis.time_measures[model]["rejection_time"] == pytest.approx(t, abs=1e-9)
        y_free, final_free = _rejection_through_denominator(A, B, free)
        slow |= _last_exit(y_free, final_free, 0.1 * np.max(np.abs(y_free - final_free)), ts) > 0.8
    assert slow


def test_the_simulated_disturbance_goes_through_one_over_a():
    """At the samples the disturbed run minus the nominal one is size x (S/P) of the delayed step."""
    d = _solved({}, "plant_denominator")
    ts = FAMILIES["arx_fast"][0]
    k0 = int(round(1.0 / ts))
    for model, (A, B) in _models("arx_fast").items():
        runs = d.simulation[model]
        diff = np.asarray(runs["disturbed"].signals["y_samples"]) - np.asarray(runs["nominal"].signals["y_samples"])
        R, S = np.asarray(d.R), np.asarray(d.S)
        expected = 0.1 * scipy.signal.lfilter(S, _closed(A, B, R, S), np.ones(diff.size - k0))
        assert np.allclose(diff[k0:], expected, rtol=1e-7, atol=1e-9), model
        assert np.allclose(diff[:k0], 0.0, atol=1e-12)


def test_a_step_through_one_over_a_settles_on_an_ill_conditioned_loop():
    """The flexible servo (an integrator and a mode near z = 1 at Ts = 0.02 s): its loop's M^j grows by
    1e21 before it decays, where blocked products lose every digit; the settling against a 60-digit
    recursion of S/P."""
    problem = _problem("flexible_servo")
    d = studio.solve(studio.parse_problem(problem)).designs["tuned"]
    R, S = np.asarray(d.R), np.asarray(d.S)
    A, B = _models("flexible_servo")["hom"]
    loop = rst_loop(R, S, [0.0], [1.0], [1.0], plant_matrices((A, B), 0))
    found = settle(disturbance_system(loop, R, S, (A, B), 0, "plant_denominator"), 1.0, 0.02, band=0.02)
    assert found.reason is None
    mpmath.mp.dps = 60
    P = [mpmath.mpf(float(v)) for v in _closed(A, B, R, S)]
    Sm = [mpmath.mpf(float(v)) for v in S]
    n = int(round(found.time / 0.02)) + 400
    y: list = []
    for k in range(n):
        acc = sum(Sm[: k + 1]) - sum(P[i] * y[k - i] for i in range(1, min(len(P), k + 1)))
        y.append(acc / P[0])
    exact = np.array([float(v) for v in y])
    assert np.allclose(found.samples[:n], exact, rtol=1e-6, atol=1e-6)
    assert found.time == pytest.approx(_last_exit(exact, 0.0, 0.02, 0.02), abs=1e-12)


def _error(tmp_path, capsys, goals=None, simulation=None) -> str:
    problem = _problem("arx_fast", **(goals or {}))
    if simulation is not None:
        problem["simulation"] = simulation
    return _refused(tmp_path, capsys, problem)


def test_a_time_goal_no_candidate_meets_is_not_found(tmp_path, capsys):
    line = _error(tmp_path, capsys, {"settling_time": 0.001})
    assert "goals.settling_time: not found (got 0.001)" in line and "not a proof" in line


@pytest.mark.parametrize(
    "goals, simulation, says",
    [
        ({"settling_band": 1.5}, None, "settling_band"),
        ({"overshoot": -0.1}, None, "overshoot"),
        ({"rejection_time": 0.0}, None, "rejection_time"),
        ({}, {"disturbance": {"through": "input"}}, "through"),
    ],
)
def test_bad_time_goals_are_refused_naming_the_key(tmp_path, capsys, goals, simulation, says):
    assert says in _error(tmp_path, capsys, goals, simulation)


def test_scenario_plants_are_scored_on_the_time_goals_too():
    """The chosen design's worst scenario carries the time scores; each is recomputed here, by recursion, on
    the scenario plant rebuilt from its parameters."""
    from studio.uncertainty.scenarios import scenario_plant
    from tests.conftest import PROBLEMS

    data = yaml.safe_load((PROBLEMS / "antiroll_bar_synthesis.yaml").read_text())
    tuned = data["control"]["designs"]["tuned"]
    tuned |= {"scenarios": 20, "validation_samples": 0}
    tuned["goals"] |= {"settling_time": 30.0, "overshoot": 0.5}
    data["control"]["designs"] = {"tuned": tuned}
    data["report"] = {"formats": []}
    problem = studio.parse_problem(yaml.safe_dump(data))  # YAML text: studio's loader reads 6.89e6 as a number
    d = studio.solve(problem).designs["tuned"]
    worst = d.synthesis.worst_scenario
    scores = d.synthesis.scores["worst_scenario"]
    assert {"settling_time", "overshoot"} <= set(scores)
    s = scenario_plant(problem, worst["index"], worst["parameters"])
    y, final = _tracking(s.A, s.B, d)
    settling = _last_exit(y, final, 0.1, 0.1)
    assert scores["settling_time"] == pytest.approx(min(30.0 / settling, 1e6), rel=1e-9)
    overshoot = max(0.0, (np.max(y) - final) / abs(final))  # measured to 1e-4 of the final value by studio
    assert scores["overshoot"] >= min(0.5 / (overshoot + 1e-4), 1e6) and (scores["overshoot"] >= 1) == (
        overshoot <= 0.5
    )
