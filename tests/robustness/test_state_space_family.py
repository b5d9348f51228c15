"""State-space plants with uncertain ``gain`` and ``time_scale``: the enclosed transfer function
against the realisation's own resolvent, the worst case against studio's loop analysis of the
state-space plants on a grid, the sweep against the same plant given by coefficients, and the
refusals."""

from __future__ import annotations

import numpy as np
import pyarrow.parquet as pq
import pytest
import scipy.signal

import studio
from studio.cli import main
from studio.errors import ProblemError
from studio.plant.build import build_plant
from studio.robustness.branch import minimise
from studio.robustness.family import plant_family
from studio.robustness.objectives import loop_of, modulus_at, modulus_bounds
from studio.robustness.realisation import MAX_ORDER, enclosed_transfer_function
from studio.uncertainty.parameters import perturbed_problem
from studio.workflows.robustness import plant_margins

NUM, DEN = [2.0, 3.0], [1.0, 2.0, 5.0, 4.0]
UNCERTAINTY = {"gain": {"relative": 0.3}, "time_scale": {"uniform": [0.8, 1.25]}}
R, S = np.array([0.3, -0.25]), np.array([1.0, -1.0])
CONTROL = {"sampling_time": 0.1, "designs": {"c": {"type": "given", "model": "hom", "R": R.tolist(), "S": S.tolist()}}}


def realisation(seed: int = 0):
    """A dense, non-normal realisation of NUM/DEN (a controllable form under a random similarity)."""
    A, B, C, _ = scipy.signal.tf2ss(NUM, DEN)
    T = np.random.default_rng(seed).standard_normal((3, 3)) + 3 * np.eye(3)
    return np.linalg.solve(T, A @ T), np.linalg.solve(T, B), C @ T


def state_space_problem(plant: dict, parameters: dict = UNCERTAINTY):
    return studio.parse_problem(
        {"name": "ss", "plant": {"state_space": plant}, "control": CONTROL, "uncertainty": {"parameters": parameters}}
    )


def resolvent(A, B, C, D, s):
    return np.array([(C @ np.linalg.solve(si * np.eye(A.shape[0]) - A, B)).item() + D for si in s])


@pytest.mark.parametrize("seed", range(6))
def test_the_enclosed_transfer_function_is_the_realisations_own(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 13))
    A = rng.standard_normal((n, n)) - 2.5 * np.eye(n)
    B, C = rng.standard_normal((n, 1)), rng.standard_normal((1, n))
    D = [0.0, 0.7][seed % 2]
    if seed >= 4:  # a chain: CB = CAB = 0 exactly, relative degree 3
        A = np.diag(-np.arange(1.0, n + 1)) + np.diag(np.ones(n - 1), -1)
        B, C, D = np.eye(n)[:, :1], np.eye(n)[-1:] * 2.0, 0.0
    num, den = enclosed_transfer_function(A, B, C, D)
    assert len(den) == n + 1 and den[0] == 1
    if seed >= 4:
        assert len(num) == n - (n - 1)  # only the constant: 2 / prod(s + k)
    s = np.array([0.3j, 1 + 2j, -0.4 + 5j, 20.0, 100j])
    direct = resolvent(A, B, C, D, s)
    mid = np.polyval([float(c.mid()) for c in num], s) / np.polyval([float(c.mid()) for c in den], s)
    np.testing.assert_allclose(mid, direct, rtol=1e-9, atol=1e-12 * np.abs(direct).max())
    assert all(c.rad() <= 1e-30 * max(1.0, abs(float(c.mid()))) for c in num + den)


def test_the_worst_case_of_a_state_space_family_brackets_its_grid():
    A, B, C = realisation()
    p = state_space_problem({"A": A.tolist(), "B": B.tolist(), "C": C.tolist()})
    family = plant_family(p)
    assert family.box.names == ("gain", "time_scale")
    loop = loop_of(family, family.box, R, S, 0, 0.1)
    m = minimise(loop, family.box, modulus_bounds, modulus_at, 0.05, 20_000, 60, (0.0, np.pi / 0.1))
    analyse = plant_margins(p, family, R, S)  # studio's own analysis of the perturbed state space
    grid = [analyse(np.array([g, k]))["modulus_margin"] for g in np.linspace(0.7, 1.3, 7) for k in (0.8, 1.0, 1.25)]
    assert m.reached
    assert m.lower <= min(grid) * (1 + 1e-9)
    assert m.attained == pytest.approx(analyse(m.parameters)["modulus_margin"], rel=1e-3)
    assert min(grid) <= m.attained * (1 + 0.05) + 1e-9


def test_perturbed_state_space_is_gain_times_g_of_k_s():
    A, B, C = realisation(1)
    p = state_space_problem({"A": A.tolist(), "B": B.tolist(), "C": C.tolist()})
    q = build_plant(perturbed_problem(p, {"gain": 1.7, "time_scale": 0.6}).plant).hom
    s = np.array([0.3j, 1 + 2j, 5.0])
    np.testing.assert_allclose(q(s), 1.7 * resolvent(A, B, C, 0.0, 0.6 * s), rtol=1e-10)


def test_a_sweep_of_a_state_space_file_equals_the_coefficients_sweep(tmp_path, monkeypatch):
    from dask.distributed import Client, LocalCluster

    from studio.workflows.sweep import run_campaign

    A, B, C = realisation(2)
    np.savez(tmp_path / "plant.npz", A=A, B=B, C=C)
    spec = {"samples": 12, "seed": 5, "parameters": UNCERTAINTY}
    base = {"control": CONTROL, "uncertainty": spec, "report": {"formats": []}}
    problem_file = tmp_path / "p.yaml"
    problem_file.write_text("")  # the model file is found next to the problem, not in the working folder
    ss = studio.parse_problem({"name": "ss", "plant": {"state_space": {"file": "plant.npz"}}, **base})
    tf = studio.parse_problem({"name": "tf", "plant": {"transfer_function": {"num": NUM, "den": DEN}}, **base})
    (tmp_path / "run").mkdir()
    monkeypatch.chdir(tmp_path / "run")
    margins = []
    with (
        LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster,
        Client(cluster) as client,
    ):
        for name, problem, source in (("ss", ss, str(problem_file)), ("tf", tf, "test")):
            run_campaign(problem, tmp_path / name, source=source, client=client, formats=())
            table = pq.read_table(tmp_path / name / "sweep" / "samples.parquet")
            margins.append(np.array(table.column("c.modulus_margin").to_pylist(), float))
    assert np.all(np.isfinite(margins[0]))
    np.testing.assert_allclose(margins[0], margins[1], rtol=1e-7)


def test_a_coefficient_parameter_is_refused_for_a_state_space_plant(tmp_path, capsys):
    A, B, C = realisation()
    np.savez(tmp_path / "m.npz", A=A, B=B, C=C)
    text = (
        "name: ss\nplant:\n  state_space: {file: m.npz}\ncontrol:\n  sampling_time: 0.1\n  designs:\n"
        "    c: {type: given, model: hom, R: [0.3, -0.25], S: [1.0, -1.0]}\n"
        "uncertainty: {parameters: {'num[0]': {relative: 0.1}}}\n"
    )
    (tmp_path / "p.yaml").write_text(text)
    code = main(["check", str(tmp_path / "p.yaml")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "uncertainty.parameters.num[0]: unknown parameter for this plant (known: gain, time_scale)" in err


def test_a_state_space_plant_above_the_enclosures_order_is_refused_by_the_worst_case():
    n = MAX_ORDER + 1
    A = np.diag(-np.linspace(1.0, 5.0, n))
    p = state_space_problem({"A": A.tolist(), "B": np.ones((n, 1)).tolist(), "C": np.ones((1, n)).tolist()})
    with pytest.raises(
        ProblemError, match=rf"worst_case: a state-space plant of order above {MAX_ORDER} .*got order {n}"
    ):
        plant_family(p)
