"""Discrete plants end to end: the shipped identified model solved, the order an error budget
chooses, the controller checked on the plant as given, and every bad input refused in one line."""

from __future__ import annotations

import json
from html import unescape

import numpy as np
import pytest
import yaml

import studio
from studio import cli
from studio.problem.schema import ReductionSpec
from tests.conftest import PROBLEMS

SHIPPED = PROBLEMS / "antiroll_bar_discrete.yaml"


def _solve_shipped(tmp_path):
    data = yaml.safe_load(SHIPPED.read_text())
    data["report"] = {"formats": []}
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    assert cli.main(["solve", str(path), "--out", str(tmp_path / "out")]) == 0
    return data, json.loads((tmp_path / "out" / "results.json").read_text())


def test_the_shipped_identified_plant_is_reduced_and_controlled(tmp_path):
    data, results = _solve_shipped(tmp_path)
    B, A = data["plant"]["discrete"]["B"], data["plant"]["discrete"]["A"]
    hom = results["hom"]
    assert hom["sampling_time"] == 0.1 and hom["form"] == "discrete" and hom["stable"]
    assert hom["dc_gain"] == pytest.approx(sum(B) / sum(A), rel=1e-9)
    red = results["reduction"]
    budget = red["tolerance"]
    table = red["orders"]
    met = [t["order"] for t in table if t["hybrid"] <= budget]
    assert red["order"] == met[0]  # the smallest order whose error meets the budget
    assert all(t["hybrid"] > budget for t in table if t["order"] < red["order"])
    assert all(t["lower_bound"] <= t["hybrid"] * (1 + 1e-9) for t in table)
    assert red["hybrid"]["sampling_time"] == 0.1
    assert results["discrete"]["given"] is True
    # the closed loop on the plant as given, from the file's own coefficients: A S + B R stable
    design = results["control"]["designs"]["studio"]
    R, S = np.asarray(design["R"]), np.asarray(design["S"])
    AS, BR = np.convolve(A, S), np.convolve(B, R)  # ascending powers of q^-1 = descending powers of z
    m = max(AS.size, BR.size)
    characteristic = np.pad(AS, (0, m - AS.size)) + np.pad(BR, (0, m - BR.size))
    assert np.max(np.abs(np.roots(characteristic))) < 1
    assert design["margins"]["hom"]["modulus_margin"] > 0.5
    assert not [c for c in results["checks"] if c["passed"] is False]


def test_the_order_chosen_is_the_smallest_meeting_the_budget_by_separate_reductions():
    # well-separated modes: sigma falls by decades, so the budget sits in a wide gap
    A = np.diag([0.9, 0.5, -0.2, 0.05])
    sys = __import__("control").ss(A, [[1.0], [1.0], [1.0], [1.0]], [[1.0, 0.1, 0.01, 0.001]], [[0.0]], 0.1)
    ga = {"population": 40, "generations": 30, "elite": 2, "seed": 1}
    auto = studio.reduce(sys, order="auto", tolerance={"relative": 0.01}, ga=ga)
    budget = auto.tolerance
    errors = {k: studio.reduce(sys, order=k, ga=ga).error for k in (1, 2, 3)}
    smallest = min(k for k, e in errors.items() if e <= budget)
    assert auto.order == smallest


BAD = {
    "A0 zero": ({"discrete": {"sampling_time": 0.1, "B": [0, 1], "A": [0, 1]}}, None, r"A\[0\] must be non-zero"),
    "B zero": ({"discrete": {"sampling_time": 0.1, "B": [0, 0], "A": [1, -0.5]}}, None, r"B is identically zero"),
    "negative ts": ({"discrete": {"sampling_time": -0.1, "B": [0, 1], "A": [1, -0.5]}}, None, r"sampling_time"),
    "delay 101": ({"discrete": {"sampling_time": 0.1, "B": [0, 1], "A": [1, -0.5], "delay": 101}}, None, r"delay"),
    "seconds delay": (
        {"discrete": {"sampling_time": 0.1, "B": [0, 1], "A": [1, -0.5]}, "delay": 0.3},
        None,
        r"delay: a discrete plant's delay is given in whole samples",
    ),
    "time_scale": (
        {"state_space": {"A": [[0.5]], "B": [[1]], "C": [[1]], "sampling_time": 0.1, "time_scale": 2}},
        None,
        r"time_scale applies to a continuous plant only",
    ),
    "other Ts": (
        {"discrete": {"sampling_time": 0.1, "B": [0, 1], "A": [1, -0.5]}},
        {"control": {"sampling_time": 0.05, "designs": {}}},
        r"control.sampling_time must equal the discrete plant's sampling time 0.1 s \(got 0.05\)",
    ),
    "too slow a pole for l1": (
        {"discrete": {"sampling_time": 0.1, "B": [0, 1e-6, 5e-7], "A": [1, -1.4999999, 0.49999995]}},
        None,
        r"reduction.criterion: l1 sums the impulse-response sequence until its slowest pole \(\|z\| = 0.9999999\)",
    ),
    "uncertainty on a discrete state space": (
        {"state_space": {"A": [[0.5]], "B": [[1]], "C": [[1]], "sampling_time": 0.1}},
        {"uncertainty": {"samples": 10, "parameters": {"gain": {"relative": 0.1}}}},
        r"uncertainty: a discrete plant's uncertainty is on its coefficients: give it as plant.discrete",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_discrete_input_is_one_line_and_exit_2(case, tmp_path, capsys):
    plant, extra, pattern = BAD[case]
    data = {"name": "bad", "plant": plant, "reduction": {"order": 1}, **(extra or {})}
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    code = cli.main(["solve", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert code == 2
    errors = [line for line in err.splitlines() if line.startswith("error:")]  # after any progress line
    assert len(errors) == 1 and "Traceback" not in err
    assert str(path) in err or "bad.yaml" in err
    import re

    assert re.search(pattern, err), err
    assert not (tmp_path / "out").exists()


def test_a_discrete_state_space_from_a_model_file(tmp_path):
    A = np.array([[0.8, 0.1], [0.0, 0.4]])
    np.savez(tmp_path / "m.npz", A=A, B=np.array([[1.0], [0.5]]), C=np.array([[1.0, 1.0]]))
    data = {
        "name": "ssd",
        "plant": {"state_space": {"file": "m.npz", "sampling_time": 0.2}},
        "reduction": {"order": 1, "ga": {"population": 20, "generations": 10, "elite": 2}},
        "report": {"formats": []},
    }
    path = tmp_path / "ssd.yaml"
    path.write_text(yaml.safe_dump(data))
    assert cli.main(["solve", str(path), "--out", str(tmp_path / "out")]) == 0
    results = json.loads((tmp_path / "out" / "results.json").read_text())
    assert results["hom"]["sampling_time"] == 0.2
    poles = sorted(complex(*p).real for p in results["hom"]["poles"])
    assert poles == pytest.approx([0.4, 0.8], abs=1e-12)


def test_match_dc_gain_holds_g_of_one():
    import control

    g = control.tf([0.0, 0.2, 0.1], [1.0, -1.2, 0.35, -0.03], 0.1)
    red = studio.reduce(g, order=1, match_dc_gain=True, ga={"population": 30, "generations": 20, "elite": 2})
    assert control.dcgain(red.rom) == pytest.approx(control.dcgain(g), rel=1e-9)


def test_a_spec_order_below_the_unstable_part_is_refused():
    from studio.errors import NumericalError
    from studio.plant.discrete import discrete_from_polynomials
    from studio.reduction.discrete_stage import reduce_discrete

    g = discrete_from_polynomials([0.0, 1.0, 0.5], [1.0, -2.2, 1.2], 0, 0.1)  # poles 1 and 1.2
    with pytest.raises(NumericalError, match="leaves no state for the stable part"):
        reduce_discrete(g, None, ReductionSpec(order=2, ga={"population": 10, "generations": 2, "elite": 1}))


def test_studio_check_builds_and_analyses_a_discrete_plant(capsys):
    assert cli.main(["check", str(SHIPPED)]) == 0
    assert studio.check(SHIPPED).plant.discrete.sampling_time == 0.1


def test_a_mimo_discrete_system_is_refused_by_the_api():
    import control

    sys = control.ss(np.diag([0.5, 0.2]), np.eye(2), np.eye(2), np.zeros((2, 2)), 0.1)
    with pytest.raises(studio.ProblemError, match="must be SISO"):
        studio.reduce(sys, order=1)


def test_a_delay_is_shown_as_a_delay_and_the_z_form_zeros_at_the_origin_exactly(tmp_path):
    """A 4th-order A and B = q^-2 (b2 + b3 q^-1): one finite zero, -b3/b2 (closed form); in the z form
    two zeros at z = 0 (A's degree 4 above B's 2 past the delay), exactly 0, not +-1e-17; the report
    lists the finite zero, the origin's two as one row, and the delay as q^-1."""
    A = [1.0, -1.90129, 1.84019, -1.25689, 0.609571]
    B = [0.0, 0.0, 0.0159255, 0.139055]
    problem = {
        "name": "delayed",
        "plant": {"discrete": {"sampling_time": 0.05, "A": A, "B": B}},
        "report": {"formats": ["html"]},
    }
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(problem))
    assert cli.main(["solve", str(path), "--out", str(tmp_path / "out")]) == 0
    hom = json.loads((tmp_path / "out" / "results.json").read_text())["hom"]
    zeros = sorted((complex(*z) for z in hom["zeros"]), key=abs, reverse=True)
    assert hom["delay_samples"] == 1 and len(zeros) == 3
    assert zeros[0] == pytest.approx(-B[3] / B[2], rel=1e-9)
    assert zeros[1:] == [0j, 0j]
    html = unescape((tmp_path / "out" / "report.html").read_text())
    assert "0 (× 2: A's degree in q⁻¹ above B's" in html and "Delay: q⁻¹ (1 whole sample, 0.05 s)" in html
    assert "e-17" not in html.split("Zeros")[1][:2000]
