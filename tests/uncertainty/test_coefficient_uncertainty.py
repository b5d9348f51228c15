"""An identified discrete plant's coefficient uncertainty: its bad inputs refused in one line
(exit 2, the key named), the covariance read from a file, and a sweep drawn inside the set."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
import yaml

from studio import cli
from tests.control.test_family_synthesis import _refused

BASE = {
    "name": "c",
    "plant": {"discrete": {"sampling_time": 0.1, "A": [1.0, -1.2, 0.5], "B": [0.0, 0.1, 0.25]}},
    "control": {
        "sampling_time": 0.1,
        "designs": {"x": {"type": "given", "model": "hom", "R": [0.8, -0.5], "S": [1.0, -1.0]}},
    },
    "uncertainty": {"samples": 20, "coefficients": {"A": [0.0, 0.01, 0.01], "B": [0.0, 0.003, 0.006]}},
}


def with_section(section: dict, plant: dict | None = None) -> dict:
    problem = copy.deepcopy(BASE)
    problem["uncertainty"] = {"samples": 20, **section}
    if plant is not None:
        problem["plant"] = plant
    return problem


SQUARE = [[1e-4, 0.0, 0.0, 0.0], [0.0, 1e-4, 0.0, 0.0], [0.0, 0.0, 1e-6, 0.0], [0.0, 0.0, 0.0, 1e-6]]
BAD = {
    "negative sigma": (
        {"coefficients": {"A": [0.0, -0.01, 0.01], "B": [0.0, 0.003, 0.006]}},
        r"uncertainty.coefficients.A\[1\]: Input should be greater than or equal to 0 \(got -0.01\)",
    ),
    "sigma on A's leading one": (
        {"coefficients": {"A": [0.1, 0.01, 0.01], "B": [0.0, 0.003, 0.006]}},
        r"uncertainty.coefficients.A\[0\]: A's leading coefficient is fixed: its standard deviation must be 0 \(got 0.1\)",
    ),
    "sigma on B's zero": (
        {"coefficients": {"A": [0.0, 0.01, 0.01], "B": [0.001, 0.003, 0.006]}},
        r"uncertainty.coefficients.B\[0\]: B\[0\] = 0, structure .* must be 0 \(got 0.001\)",
    ),
    "too few sigmas": (
        {"coefficients": {"A": [0.0, 0.01], "B": [0.0, 0.003, 0.006]}},
        r"uncertainty.coefficients.A: one standard deviation per coefficient of plant.discrete.A \(3\) \(got 2\)",
    ),
    "covariance not symmetric": (
        {"covariance": [[1e-4, 1e-5, 0, 0], [0, 1e-4, 0, 0], [0, 0, 1e-6, 0], [0, 0, 0, 1e-6]]},
        r"uncertainty: covariance: not symmetric \(largest \|C - C\^T\| is 1e-05",
    ),
    "covariance indefinite": (
        {"covariance": [[1e-4, 0, 0, 0], [0, -1e-4, 0, 0], [0, 0, 1e-6, 0], [0, 0, 0, 1e-6]]},
        r"uncertainty: covariance: not positive semi-definite \(eigenvalues from -0.0001",
    ),
    "covariance of another size": (
        {"covariance": [r[:3] for r in SQUARE[:3]]},
        r"uncertainty.covariance: 3x3, but the plant has 4 free coefficients \(A\[1\], A\[2\], B\[1\], B\[2\]\)",
    ),
    "covariance not square": (
        {"covariance": [[1e-4, 0.0], [0.0]]},
        r"uncertainty: covariance: a square matrix is needed \(got rows of lengths \[1, 2\]\)",
    ),
    "box and ellipsoid": (
        {"coefficients": {"A": [0.0, 0.01, 0.01], "B": [0.0, 0.003, 0.006]}, "covariance": SQUARE},
        r"uncertainty: .*give coefficients \(a box\) or covariance \(an ellipsoid\), not both",
    ),
    "grid over coefficients": (
        {"coefficients": {"A": [0.0, 0.01, 0.01], "B": [0.0, 0.003, 0.006]}, "sampling": "grid", "points": 3},
        r"uncertainty: .*sampling: grid takes named parameters",
    ),
    "delay twice": (
        {"coefficients": {"A": [0.0, 0.01, 0.01], "B": [0.0, 0.003, 0.006]}, "delay": [1, 1]},
        r"uncertainty: .*delay: each delay once \(got \[1, 1\]\)",
    ),
    "delay as a parameter": (
        {"parameters": {"delay": {"uniform": [1.0, 2.0]}}},
        r"uncertainty.parameters.delay: a discrete plant's delay takes whole samples",
    ),
    "delay beyond 100": (
        {"delay": [1, 101]},
        r"uncertainty.delay\[1\]: Input should be less than or equal to 100 \(got 101\)",
    ),
    "nothing varies": (
        {"coefficients": {"A": [0.0, 0.0, 0.0], "B": [0.0, 0.0, 0.0]}, "worst_case": True},
        r"uncertainty: no coefficient varies \(every standard deviation is 0\)",
    ),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_coefficient_uncertainty_is_one_line_and_exit_2(tmp_path, capsys, case):
    section, pattern = BAD[case]
    import re

    err = _refused(tmp_path, capsys, with_section(section))
    assert re.search(pattern, err), err


@pytest.mark.parametrize(
    ("plant", "section", "pattern"),
    [
        (
            {"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}},
            {"coefficients": {"A": [0.0, 0.01], "B": [0.0, 0.01]}},
            r"uncertainty.coefficients: is for a discrete plant \(plant.discrete\)",
        ),
        (
            {"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}},
            {"parameters": {"gain": {"relative": 0.1}}, "delay": [1, 2]},
            r"uncertainty.delay: is for a discrete plant",
        ),
    ],
)
def test_coefficient_sets_are_for_discrete_plants(tmp_path, capsys, plant, section, pattern):
    import re

    err = _refused(tmp_path, capsys, with_section(section, plant))
    assert re.search(pattern, err), err


def test_covariance_file_errors_name_the_key(tmp_path, capsys):
    """A missing file, a file without the named array and a complex array: one line each."""
    np.savez(tmp_path / "other.npz", something=np.eye(4))
    np.savez(tmp_path / "complex.npz", covariance=np.eye(4) * (1 + 1j))
    cases = {
        "missing.npz": r"uncertainty.covariance.file 'missing.npz'",
        "other.npz": r"uncertainty.covariance.name: the file 'other.npz' holds no array 'covariance'",
        "complex.npz": r"uncertainty.covariance: the array 'covariance' must be real and numeric",
    }
    import re

    for name, pattern in cases.items():
        problem = with_section({"covariance": {"file": name}})
        path = tmp_path / "p.yaml"
        path.write_text(yaml.safe_dump(problem))
        assert cli.main(["check", str(path)]) == 2
        err = [line for line in capsys.readouterr().err.splitlines() if line.startswith("error:")]
        assert len(err) == 1 and re.search(pattern, err[0]), err


def test_a_sweep_over_the_covariance_file_draws_inside_its_ellipsoid(tmp_path, capsys):
    """``studio sweep`` with the covariance in a file beside the problem (its path relative to
    it): every drawn plant lies in the ellipsoid (the quadratic form computed here from the
    file's matrix) and every one is analysed."""
    import pyarrow.parquet as pq
    import scipy.stats

    C = np.diag([1e-4, 1e-4, 1e-6, 4e-6])
    C[0, 1] = C[1, 0] = -0.9e-4
    np.savez(tmp_path / "cov.npz", covariance=C)
    problem = with_section({"covariance": {"file": "cov.npz"}, "confidence": 0.9, "samples": 64})
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(problem))
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "1"]) == 0
    table = pq.read_table(tmp_path / "out" / "sweep" / "samples.parquet").to_pydict()
    columns = [np.asarray(table[k], float) for k in ("A[1]", "A[2]", "B[1]", "B[2]")]
    theta = np.stack(columns, axis=1) - np.array([-1.2, 0.5, 0.1, 0.25])
    forms = np.einsum("ij,jk,ik->i", theta, np.linalg.inv(C), theta)
    assert theta.shape[0] == 64 and np.all(forms <= scipy.stats.chi2.ppf(0.9, 4) * (1 + 1e-9))
    assert all(e is None for e in table["error"])
    summary = json.loads((tmp_path / "out" / "sweep" / "sweep.json").read_text())
    assert summary["samples"] == 64
    # the report's Bode band of the plant holds every drawn plant's |G|, computed here
    band = summary["envelopes"]
    w = np.asarray(band["frequencies"], float)
    q = np.exp(-1j * np.outer(w * 0.1, np.arange(3)))
    A = np.column_stack([np.ones(64), columns[0], columns[1]])
    B = np.column_stack([np.zeros(64), columns[2], columns[3]])
    gain = 20 * np.log10(np.abs((B @ q.T) / (A @ q.T)))
    plant = band["designs"]["x"]["plant_db"]
    assert np.all(gain >= np.asarray(plant["min"]) - 1e-9) and np.all(gain <= np.asarray(plant["max"]) + 1e-9)
    assert np.allclose(gain.min(axis=0), plant["min"], atol=1e-9)
    assert "|Sup| (dB)" in (tmp_path / "out" / "report.html").read_text()


def test_the_identified_servo_is_its_scripts_fit():
    """problems/models/identified_servo.npz is what make_identified_servo.py computes (simulation
    and least squares), and problems/identified_servo.yaml gives its estimate to 6 significant
    digits and its standard deviations to 3; the estimate is the servo's own ZOH coefficients
    (scipy's cont2discrete) within 4 standard deviations each."""
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    spec = importlib.util.spec_from_file_location("make", root / "problems" / "models" / "make_identified_servo.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    theta, covariance = module.identify()
    with np.load(root / "problems" / "models" / "identified_servo.npz", allow_pickle=False) as data:
        np.testing.assert_allclose(data["theta"], theta, rtol=1e-12)
        np.testing.assert_allclose(data["covariance"], covariance, rtol=1e-9)
    problem = yaml.safe_load((root / "problems" / "identified_servo.yaml").read_text())
    plant, sigma = problem["plant"]["discrete"], problem["uncertainty"]["coefficients"]
    np.testing.assert_allclose(plant["A"][1:] + plant["B"][1:], theta, rtol=5e-6)
    np.testing.assert_allclose(sigma["A"][1:] + sigma["B"][1:], np.sqrt(np.diag(covariance)), rtol=5e-3)
    A, B = module.servo()
    assert np.all(np.abs(theta - np.concatenate([A[1:], B[1:]])) <= 4 * np.sqrt(np.diag(covariance)))
