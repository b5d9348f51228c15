"""studio.reduce_controller (issue 26): on a python-control plant (transfer function or state
space), on a problem's design, and its refusals."""

from __future__ import annotations

import control
import numpy as np
import pytest

import studio
from studio.errors import ProblemError
from tests.control.independent import check

TS = 0.1


def _full():
    """A degree-4 controller: a PI on 1/(s+1) times a stable common factor of degree 3."""
    gd = control.c2d(control.tf([1.0], [1.0, 1.0]), TS)
    pi = studio.place_rst(gd, [0.8])
    F = np.convolve(np.convolve([1.0, -0.3], [1.0, -0.2]), [1.0, 0.1])
    return gd, pi, studio.Controller(np.convolve(pi.R, F), np.convolve(pi.S, F), pi.T, pi.P)


def test_a_transfer_function_plant_gets_its_degree_one_controller_back():
    gd, pi, full = _full()
    small = studio.reduce_controller(gd, full, order="auto", keep={"modulus_margin": 0.45, "delay_margin": 0.05})
    assert small.reduction["order"] == 1 and small.reduction["meets_keep"]
    assert np.allclose(small.R, pi.R, rtol=1e-6) and np.allclose(small.S, pi.S, atol=1e-8)
    A, B = np.array([1.0, -np.exp(-TS)]), np.array([0.0, 1 - np.exp(-TS)])  # the ZOH of 1/(s+1), closed form
    rho, dm, _, _ = check(A, B, small.R, small.S, TS)
    assert rho < 1 and dm >= 0.45 * (1 - 2e-3)
    assert np.allclose(np.convolve(A, small.S) + np.convolve(B, small.R)[:3], small.P[:3], atol=1e-9)


def test_a_state_space_plant_is_checked_on_its_own_eigenvalues():
    gd, pi, full = _full()
    small = studio.reduce_controller(control.ss(gd), full, order=2, keep={"modulus_margin": 0.45, "delay_margin": 0.05})
    assert set(small.reduction["robust_over"]) == {"plant", "hom"}
    assert small.R.size - 1 <= 2 and small.S.size - 1 <= 2 and small.reduction["criterion_value"] < 1e-6


def test_more_plants_in_robust_over_and_their_refusals():
    gd, _, full = _full()
    other = control.c2d(control.tf([1.2], [1.0, 1.0]), TS)
    small = studio.reduce_controller(gd, full, order=1, keep={"modulus_margin": 0.4, "delay_margin": 0.05},
                                     robust_over=[other])  # fmt: skip
    assert small.reduction["robust_over"] == ["plant", "plant_1"]
    with pytest.raises(ProblemError, match=r"robust_over\[0\]: sampling time 0.2 differs from the plant's 0.1"):
        studio.reduce_controller(gd, full, order=1, robust_over=[control.c2d(control.tf([1.0], [1.0, 1.0]), 0.2)])
    with pytest.raises(ProblemError, match="plant_or_problem: must be discrete"):
        studio.reduce_controller(control.tf([1.0], [1.0, 1.0]), full, order=1)


def test_a_problem_design_is_reduced_as_the_problem_file_would():
    data = {
        "name": "api_reduction",
        "plant": {"transfer_function": {"num": [2.0], "den": [1.0, 3.0, 2.0]}},
        "report": {"formats": []},
        "control": {"sampling_time": TS, "designs": {
            "central": {"type": "pole_placement", "model": "hom", "closed_loop": {"poles": [0.7, 0.6]}},
            "full": {"type": "robust", "central": "central", "fir_length": 4, "hom_robustness": False},
        }},
    }  # fmt: skip
    small = studio.reduce_controller(studio.parse_problem(data), "full", order=3)
    data["control"]["designs"]["r"] = {"type": "reduced", "from": "full", "order": 3}
    d = studio.solve(studio.parse_problem(data)).designs["r"]
    assert np.allclose(small.R, d.R, rtol=1e-9, atol=1e-12) and np.allclose(small.S, d.S, rtol=1e-9, atol=1e-12)
    assert small.reduction["order"] == 3 and small.reduction["from"] == "full"
    with pytest.raises(ProblemError, match="controller: with a problem, name one of its designs"):
        studio.reduce_controller(studio.parse_problem(data), "nowhere")


def test_a_problem_file_path_is_reduced_too(tmp_path):
    import yaml

    data = {
        "name": "api_reduction_file",
        "plant": {"transfer_function": {"num": [2.0], "den": [1.0, 3.0, 2.0]}},
        "control": {"sampling_time": TS, "designs": {
            "central": {"type": "pole_placement", "model": "hom", "closed_loop": {"poles": [0.7, 0.6]}},
            "full": {"type": "robust", "central": "central", "fir_length": 4, "hom_robustness": False},
        }},
    }  # fmt: skip
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    from_file = studio.reduce_controller(path, "full", order=3)
    from_object = studio.reduce_controller(studio.parse_problem(data), "full", order=3)
    assert np.allclose(from_file.R, from_object.R, rtol=1e-12) and np.allclose(from_file.S, from_object.S, rtol=1e-12)
