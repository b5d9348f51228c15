"""One synthesised controller for a family of models, each model's goals on its own loop.

The corpus: a 4th-order resonance moving from 12 to 6 rad/s (identified at Ts = 0.05 s, d = 2),
a flexible servo whose stiffness varies by +-40 % (continuous models, sampled by studio), ARX
families at two sampling periods, and a family with an unstable pole that moves. Every
reference is computed here by other means from the returned R and S and from models built
here (scipy's ZOH, coefficients rounded as an identification would print them):

* stability: numpy's roots of A_M S + q^-d B_M R;
* modulus margin: min |1 + L| on 20001 points refined by bounded Brent;
* delay margin: min over the crossings |L| = 1 (brentq) of the phase margin over the crossing
  frequency;
* the Bode sensitivity integral: adaptive quadrature (QUADPACK, which handles the integrator's
  logarithmic singularity at w = 0) of ln |Syp|.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate
import scipy.optimize
import scipy.signal
import yaml

import studio
from studio import cli
from studio.errors import ProblemError


def _printed(x) -> float:
    return float(f"{x:.6g}")


def _sampled(num, den, ts, extra_delay=0):
    """(A, B) ascending q^-1 of the ZOH of num/den, B with ``extra_delay`` more samples."""
    nd, dd, _ = scipy.signal.cont2discrete((num, den), ts, method="zoh")
    A, B = dd / dd[0], np.ravel(nd) / dd[0]
    return np.array([_printed(a) for a in A]), np.array(
        [_printed(b) for b in np.concatenate([np.zeros(extra_delay), B])]
    )


def _discrete(num, den, ts, extra_delay=0) -> dict:
    A, B = _sampled(num, den, ts, extra_delay)
    return {"discrete": {"sampling_time": ts, "A": A.tolist(), "B": B.tolist()}}


def _resonance(w1):
    return [w1**2 * 900.0], list(np.polymul([1, 0.1 * w1, w1**2], [1, 9.0, 900.0]))


def _flexible(k):
    w = 10 * math.sqrt(k)
    return [w**2], list(np.polymul([1, 1, 0], [1, 0.06 * w, w**2]))


def _lag(gain, tau):
    return [gain], list(np.polymul([1, 1], [tau, 1]))


def _unstable(a):
    return [4.0], list(np.polymul([1, -a], [1, 4]))


FAMILIES = {
    # the resonance moves from 12 to 6 rad/s; one extra sample of delay (d = 2 with the ZOH's)
    "resonance": (0.05, {"hom": (_resonance(9.0), 1), "light": (_resonance(12.0), 1), "heavy": (_resonance(6.0), 1)},
                  {"modulus_margin": 0.5, "delay_margin": 0.04},
                  {"natural_frequencies": [8.0, 10.7], "dampings": [1.0], "auxiliary": [0.5]}),
    # continuous models, sampled by studio: an integrator and a mode at 7.7 to 11.8 rad/s
    "flexible_servo": (0.02, {"hom": (_flexible(1.0), None), "soft": (_flexible(0.6), None), "stiff": (_flexible(1.4), None)},
                       {"modulus_margin": 0.5, "delay_margin": 0.02},
                       {"natural_frequencies": [0.3, 0.5, 0.8], "dampings": [0.7, 1.0], "auxiliary": [0.3, 0.6]}),
    "arx_fast": (0.02, {"hom": (_lag(1.0, 0.2), 0), "low": (_lag(0.7, 0.12), 0), "high": (_lag(1.4, 0.3), 0)},
                 {"modulus_margin": 0.5, "delay_margin": 0.02},
                 {"natural_frequencies": [1.5, 3.0], "dampings": [1.0], "auxiliary": [0.3]}),
    "arx_slow": (0.1, {"hom": (_lag(1.0, 0.2), 0), "low": (_lag(0.7, 0.12), 0), "high": (_lag(1.4, 0.3), 0)},
                 {"modulus_margin": 0.5, "delay_margin": 0.1},
                 {"natural_frequencies": [1.5, 3.0], "dampings": [1.0], "auxiliary": [0.3]}),
    "unstable": (0.05, {"hom": (_unstable(0.8), 0), "slow": (_unstable(0.5), 0), "fast": (_unstable(1.1), 0)},
                 {"modulus_margin": 0.4, "delay_margin": 0.05},
                 {"natural_frequencies": [2.0, 4.0], "dampings": [1.0], "auxiliary": [0.3]}),
}  # fmt: skip


def _plant(tf, extra, ts) -> dict:
    num, den = tf
    if extra is None:
        return {"transfer_function": {"num": [float(x) for x in num], "den": [float(x) for x in den]}}
    return _discrete(num, den, ts, extra)


def _problem(name: str, conditions: str = "exact", **goals) -> dict:
    ts, models, base_goals, search = FAMILIES[name]
    plants = {m: _plant(tf, extra, ts) for m, (tf, extra) in models.items()}
    design = {
        "type": "synthesis",
        "model": "hom",
        "robust_over": "all",
        "goals": base_goals | goals,
        "scenarios": 1,
        "search": search | {"refine": False, "conditions": conditions},
    }
    return {
        "name": name,
        "plant": plants.pop("hom"),
        "models": plants,
        "control": {"sampling_time": ts, "designs": {"tuned": design}},
    }


def _models(name: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(A, B) of every model as the loop sees it, computed here (a continuous one by scipy's ZOH)."""
    ts, models, _, _ = FAMILIES[name]
    out = {}
    for m, ((num, den), extra) in models.items():
        if extra is None:
            nd, dd, _ = scipy.signal.cont2discrete((num, den), ts, method="zoh")
            out[m] = (dd / dd[0], np.ravel(nd) / dd[0])
        else:
            out[m] = _sampled(num, den, ts, extra)
    return out


def _p(c, z):
    return np.polyval(np.asarray(c)[::-1], z)


def _loop(A, B, R, S, w, ts):
    z = np.exp(-1j * w * ts)  # q^-1 on the circle
    return _p(B, z) * _p(R, z) / (_p(A, z) * _p(S, z))


def _modulus_margin(A, B, R, S, ts) -> float:
    ratio = lambda w: abs(1 + _loop(A, B, R, S, w, ts))  # noqa: E731
    grid = np.linspace(1e-5, np.pi / ts, 20001)
    values = ratio(grid)
    k = int(np.argmin(values))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    best = scipy.optimize.minimize_scalar(ratio, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
    return float(min(best.fun, values[k]))


def _delay_margin(A, B, R, S, ts) -> float:
    """min over the gain crossings of (phase margin in [0, 2 pi)) / crossing frequency."""
    gain = lambda w: abs(_loop(A, B, R, S, w, ts)) - 1  # noqa: E731
    grid = np.linspace(1e-5, np.pi / ts, 200001)
    values = gain(grid)
    out = math.inf
    for k in np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:])):
        wc = scipy.optimize.brentq(gain, grid[k], grid[k + 1], xtol=1e-14)
        phase = (np.angle(_loop(A, B, R, S, wc, ts)) + np.pi) % (2 * np.pi)
        out = min(out, phase / wc)
    return out


def _stable(A, B, R, S) -> bool:
    n = max(len(A) + len(S), len(B) + len(R)) - 1
    P = np.zeros(n)
    P[: len(A) + len(S) - 1] += np.convolve(A, S)
    P[: len(B) + len(R) - 1] += np.convolve(B, R)
    return bool(np.max(np.abs(np.roots(np.trim_zeros(P, "b")))) < 1)


_CACHE: dict = {}


def _solved(name: str):
    if name not in _CACHE:
        _CACHE[name] = studio.solve(studio.parse_problem(_problem(name)))
    return _CACHE[name]


@pytest.mark.parametrize("name", list(FAMILIES))
def test_one_synthesis_meets_its_goals_on_every_model_by_an_independent_check(name):
    ts, _, goals, _ = FAMILIES[name]
    d = _solved(name).designs["tuned"]
    assert d.synthesis.outcome == "met"
    R, S = np.asarray(d.R), np.asarray(d.S)
    for model, (A, B) in _models(name).items():
        assert _stable(A, B, R, S), model
        dm, tau = _modulus_margin(A, B, R, S, ts), _delay_margin(A, B, R, S, ts)
        assert dm >= goals["modulus_margin"] * (1 - 1e-6), (model, dm)
        assert tau >= goals["delay_margin"] * (1 - 1e-6), (model, tau)
        assert d.margins[model].modulus_margin == pytest.approx(dm, rel=1e-6, abs=1e-9)
        assert d.margins[model].delay_margin == pytest.approx(tau, rel=1e-4)


@pytest.mark.parametrize("name", ["resonance", "flexible_servo"])
def test_the_small_gain_envelope_finds_nothing_where_each_models_loop_does(name):
    """The envelope |Delta| around the design model is large near every moving resonance: it
    finds no controller for families the test above proves feasible."""
    with pytest.raises(ProblemError, match="not found"):
        studio.solve(studio.parse_problem(_problem(name, conditions="envelope")))


VERY_UNSTABLE = {"hom": (_unstable(6.0), 0), "fast": (_unstable(8.0), 0)}


def _very_unstable(tmp_path, modulus_margin: float, delay_margin: float = 0.05, frequencies=(6.0, 9.0, 13.0)):
    FAMILIES["very_unstable"] = (
        0.05,
        VERY_UNSTABLE,
        {"modulus_margin": modulus_margin, "delay_margin": delay_margin},
        {"natural_frequencies": list(frequencies), "dampings": [0.8], "auxiliary": [0.3]},
    )
    try:
        problem = _problem("very_unstable")
    finally:
        del FAMILIES["very_unstable"]
    path = tmp_path / "very_unstable.yaml"
    path.write_text(yaml.safe_dump(problem))
    return path, problem


def _error_line(capsys) -> str:
    """The one error line after the progress lines (no traceback)."""
    err = capsys.readouterr().err
    assert "Traceback" not in err
    errors = [line for line in err.splitlines() if line.startswith("error:")]
    assert len(errors) == 1, err
    return errors[0]


def _refused(tmp_path, capsys, problem: dict) -> str:
    """The one error line of ``studio solve`` on ``problem`` (exit 2)."""
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(problem))
    assert cli.main(["solve", str(path), "--out", str(tmp_path / "out")]) == 2
    return _error_line(capsys)


def test_a_modulus_margin_beyond_the_bode_integral_is_infeasible(tmp_path, capsys):
    """A pole at z = e^{8 Ts} on the fast model: the mean of ln |Syp| over the circle is ln |z| for
    every stabilising controller, so none has a modulus margin above 1/|z| (computed here from the
    model's printed A)."""
    path, problem = _very_unstable(tmp_path, modulus_margin=0.68)
    A = np.array(problem["models"]["fast"]["discrete"]["A"])
    bound = 1 / np.prod([abs(r) for r in np.roots(A) if abs(r) > 1])
    assert 0.66 < bound < 0.68  # about e^{-0.4} = 0.6703
    assert cli.main(["solve", str(path), "--out", str(tmp_path / "out")]) == 2
    err = _error_line(capsys)
    assert "control.designs.tuned.goals.modulus_margin: infeasible (got 0.68): on fast" in err
    assert f"above {bound:.4g}" in err and "Bode sensitivity integral" in err


def _log_syp(theta, A, B, R, S):
    return -np.log(np.abs(1 + _loop(A, B, R, S, theta / 0.05, 0.05)))


def test_the_bode_integral_holds_on_a_design_that_stabilises_the_family(tmp_path):
    """The certificate's premise on a real controller: (1/pi) int ln|Syp| = sum ln|p| on each model."""
    _, problem = _very_unstable(tmp_path, modulus_margin=0.4, delay_margin=0.01)
    d = studio.solve(studio.parse_problem(problem)).designs["tuned"]
    R, S = np.asarray(d.R), np.asarray(d.S)
    for model in ("hom", "fast"):
        A = np.array((problem["plant"] if model == "hom" else problem["models"][model])["discrete"]["A"])
        B = np.array((problem["plant"] if model == "hom" else problem["models"][model])["discrete"]["B"])
        assert _stable(A, B, R, S)
        integral = scipy.integrate.quad(_log_syp, 0.0, np.pi, args=(A, B, R, S), limit=2000, epsabs=1e-11)[0] / np.pi
        unstable = sum(math.log(abs(r)) for r in np.roots(A) if abs(r) > 1)
        assert integral == pytest.approx(unstable, abs=1e-5)
        assert d.margins[model].modulus_margin <= math.exp(-unstable)


def test_a_goal_no_candidate_meets_is_not_found_and_says_where_it_stopped(tmp_path, capsys):
    """A delay margin of 1 s on a pole at 8 rad/s: no certificate covers it, so it is 'not found'."""
    path, _ = _very_unstable(tmp_path, modulus_margin=0.3, delay_margin=1.0, frequencies=(9.0,))
    assert cli.main(["solve", str(path), "--out", str(tmp_path / "out")]) == 2
    err = _error_line(capsys)
    assert "not found (got" in err and "infeasible" not in err
    assert "control.designs.tuned." in err
