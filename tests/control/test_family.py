"""A family of plant models (the problem file's ``models``): built, checked and analysed for every design.

References are computed here by other means: the closed-loop poles as the roots of
A_M S + q^-d B_M R from the file's own coefficients (numpy), the modulus margin as
1/max|Syp| on a dense grid refined by bounded Brent, and a continuous model's discrete poles
as exp(p Ts) of its continuous ones (the ZOH maps poles exactly).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize
import scipy.signal
import yaml

import studio
from studio import cli
from tests.conftest import PROBLEMS

FAMILY = PROBLEMS / "servo_family.yaml"
TS = 0.05


@pytest.fixture(scope="module")
def solved():
    return studio.solve(FAMILY)


def _file_models() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(A, B) in ascending q^-1 of the file's discrete models, read from the YAML itself."""
    data = yaml.safe_load(FAMILY.read_text())
    out = {"hom": (np.array(data["plant"]["discrete"]["A"]), np.array(data["plant"]["discrete"]["B"]))}
    light = data["models"]["light"]["discrete"]
    out["light"] = (np.array(light["A"]), np.array(light["B"]))
    # the heavy load's zpk, sampled here by scipy's ZOH (z-polynomials of equal length = ascending q^-1)
    heavy = data["models"]["heavy"]["zpk"]
    re, im = heavy["poles"][0]
    den = np.polymul([1.0, -2 * re, re * re + im * im], [1.0, -heavy["poles"][1]])
    num, den_z, _ = scipy.signal.cont2discrete(([heavy["gain"]], den), TS, method="zoh")
    out["heavy"] = (den_z / den_z[0], np.ravel(num) / den_z[0])
    return out


def _closed_loop_poles(A, B, R, S):
    P = np.polyadd(np.convolve(A, S)[::-1], np.convolve(B, R)[::-1])[::-1]  # ascending q^-1
    return np.roots(P)  # the roots in z of z^n P(z^-1)


def _modulus_margin(A, B, R, S):
    """min over the circle of |1 + L| = |A S + B R| / |A S|, by a dense grid refined by Brent."""

    def ratio(w):
        z = np.exp(-1j * w * TS)
        p = lambda c: np.polyval(np.asarray(c)[::-1], z)  # noqa: E731
        return abs(p(A) * p(S) + p(B) * p(R)) / abs(p(A) * p(S))

    grid = np.linspace(1e-4, np.pi / TS, 20001)
    values = np.array([ratio(w) for w in grid])
    k = int(np.argmin(values))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    best = scipy.optimize.minimize_scalar(ratio, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
    return min(best.fun, values[k])


def test_every_design_is_analysed_and_simulated_on_every_model(solved):
    for design in solved.designs.values():
        assert set(design.margins) >= {"hom", "light", "heavy"}
        assert set(design.simulation) == {"hom", "light", "heavy"}
        assert set(design.curves) >= {"hom", "light", "heavy"}


@pytest.mark.parametrize("design", ["placed", "tuned"])
@pytest.mark.parametrize("model", ["hom", "light", "heavy"])
def test_margins_on_a_family_model_match_an_independent_computation(solved, design, model):
    A, B = _file_models()[model]
    d = solved.designs[design]
    poles = _closed_loop_poles(A, B, d.R, d.S)
    m = d.margins[model]
    assert m.stable == bool(np.max(np.abs(poles)) < 1)
    assert m.max_pole_modulus == pytest.approx(np.max(np.abs(poles)), rel=1e-6)
    assert m.modulus_margin == pytest.approx(_modulus_margin(A, B, d.R, d.S), rel=1e-6)


def test_a_continuous_model_is_discretised_by_zoh(solved):
    continuous = np.array([-1.2 + 5.87878j, -1.2 - 5.87878j, -10.0])
    expected = np.sort_complex(np.exp(continuous * TS))
    poles = np.sort_complex(solved.discrete.models["heavy"].poles)
    assert np.allclose(poles, expected, rtol=0, atol=1e-9)


def test_robust_over_all_holds_the_goals_on_every_model(solved):
    tuned = solved.designs["tuned"]
    assert tuned.synthesis.robust_over == ["hom", "light", "heavy"]
    assert tuned.synthesis.outcome == "met"
    for model, (A, B) in _file_models().items():
        assert np.max(np.abs(_closed_loop_poles(A, B, tuned.R, tuned.S))) < 1, model
        assert _modulus_margin(A, B, tuned.R, tuned.S) >= 0.5 * (1 - 1e-9), model


def test_results_json_carries_the_family(solved, tmp_path):
    d = solved.to_dict()
    assert set(d["discrete"]["models"]) == {"light", "heavy"}
    assert set(d["control"]["designs"]["placed"]["margins"]) >= {"hom", "light", "heavy"}


BASE = """name: f
plant:
  discrete: {sampling_time: 0.05, B: [0, 0.1, 0.05], A: [1, -1.2, 0.5]}
reduction: {order: 1, published: {paper: {num: [0, 0.1], den: [1, -0.8]}}}
control:
  sampling_time: 0.05
  designs:
    d: {type: pole_placement, model: hom, closed_loop: {poles: [0.5, 0.5]}}
"""


@pytest.mark.parametrize(
    "models, says",
    [
        ("models: {}", "models: Dictionary should have at least 1 item"),
        (
            "models: {hom: {discrete: {sampling_time: 0.05, B: [0, 0.1], A: [1, -0.5]}}}",
            "models.hom: the name is taken",
        ),
        (
            "models: {rom: {discrete: {sampling_time: 0.05, B: [0, 0.1], A: [1, -0.5]}}}",
            "models.rom: the name is taken",
        ),
        ("models: {paper: {discrete: {sampling_time: 0.05, B: [0, 0.1], A: [1, -0.5]}}}", "models.paper: the name"),
        ("models: {m: {discrete: {sampling_time: 0.1, B: [0, 0.1], A: [1, -0.5]}}}", "models.m: a discrete model must"),
        ("models: {m: {discrete: {sampling_time: 0.05, B: [0, .nan], A: [1, -0.5]}}}", "models.m.discrete.B[1]"),
        ("models: {m: {discrete: {sampling_time: 0.05, B: [0, 0.1], A: [0, -0.5]}}}", "models.m.discrete: A[0]"),
        ("models: {m: {transfer_function: {num: [1], den: [1, .inf]}}}", "models.m.transfer_function.den[1]"),
        ("models: {'9m': {discrete: {sampling_time: 0.05, B: [0, 0.1], A: [1, -0.5]}}}", "models.9m: a model's name"),
    ],
)
def test_a_bad_family_exits_2_with_one_line(tmp_path, capsys, models, says):
    path = tmp_path / "f.yaml"
    path.write_text(BASE + models + "\n")
    code = cli.main(["check", str(path)])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert says in err and str(path) in err


def test_a_family_needs_a_control_section(tmp_path, capsys):
    path = tmp_path / "f.yaml"
    path.write_text(
        "name: f\nplant: {discrete: {sampling_time: 0.05, B: [0, 0.1], A: [1, -0.5]}}\n"
        "models: {m: {discrete: {sampling_time: 0.05, B: [0, 0.1], A: [1, -0.6]}}}\n"
    )
    assert cli.main(["check", str(path)]) == 2
    assert "models: a family of models needs a control section" in capsys.readouterr().err


def test_robust_over_naming_no_model_exits_2(tmp_path, capsys):
    path = tmp_path / "f.yaml"
    text = BASE.replace(
        "    d: {type: pole_placement, model: hom, closed_loop: {poles: [0.5, 0.5]}}",
        "    d: {type: synthesis, model: hom, robust_over: [hom, nothere]}",
    )
    path.write_text(text + "models: {m: {discrete: {sampling_time: 0.05, B: [0, 0.1], A: [1, -0.6]}}}\n")
    assert cli.main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "control.designs.d.robust_over" in err and "'nothere'" in err and "'m'" in err
