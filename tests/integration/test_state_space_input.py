"""Hostile state-space input: inline matrices and model files, each refused with one line and exit 2."""

from __future__ import annotations

import os

import numpy as np
import pytest

from studio import cli
from tests.conftest import write_problem

GOOD = {"A": np.array([[-1.0, 0.0], [0.0, -2.0]]), "B": np.array([[1.0], [1.0]]), "C": np.array([[1.0, 1.0]])}


def _run(argv, capsys):
    code = cli.main(argv)
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err


def problem(tmp_path, plant: str, extra: str = "") -> str:
    return str(write_problem(tmp_path, f"name: ss\nplant:\n  state_space:\n{plant}{extra}"))


@pytest.mark.parametrize(
    "plant, pattern",
    [
        (
            "    A: [[-1.0, 0.0]]\n    B: [[1.0]]\n    C: [[1.0]]\n",
            r"plant\.state_space: A must be square \(got 1 x 2\)",
        ),
        ("    A: [[-1.0]]\n    B: [[1.0], [2.0]]\n    C: [[1.0]]\n", r"B must have 1 rows, the order of A \(got 2\)"),
        ("    A: [[-1.0]]\n    B: [[1.0]]\n    C: [[1.0, 2.0]]\n", r"C must have 1 columns"),
        ("    A: [[-1.0]]\n    B: [[1.0]]\n", r"plant\.state_space: .*missing C"),
        ("    A: [[-1.0]]\n    B: [[1.0]]\n    C: [[1.0]]\n    file: m.npz\n", r"either file or the matrices inline"),
        ("    A: [[-1.0]]\n    B: [[1.0]]\n    C: [[.nan]]\n", r"plant\.state_space\.C"),
        (
            "    A: [[-1.0]]\n    B: [[1.0]]\n    C: [[1.0]]\n    input: 1\n",
            r"plant\.state_space\.input: the model has 1 input",
        ),
        ("    A: [[-1.0]]\n    B: [[0.0]]\n    C: [[1.0]]\n", r"B or C identically zero"),
        ("    A: [[-1.0]]\n    B: [[1.0]]\n    C: [[1.0]]\n    D: [[1.0, 2.0]]\n", r"D must be 1 x 1"),
    ],
)
def test_bad_inline_matrices(tmp_path, capsys, plant, pattern):
    code, err = _run(["check", problem(tmp_path, plant)], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and __import__("re").search(pattern, err), err


def _npz(path, **arrays):
    np.savez(path, **arrays)
    return path


@pytest.mark.parametrize(
    "make, pattern",
    [
        (
            lambda d: _npz(d / "m.npz", A=np.array([object(), 1], dtype=object), B=GOOD["B"], C=GOOD["C"]),
            r"object array, which is never unpickled",
        ),
        (lambda d: _npz(d / "m.npz", A=GOOD["A"], B=GOOD["B"]), r"C: required matrix is missing"),
        (
            lambda d: _npz(d / "m.npz", A=np.array([["a", "b"], ["c", "d"]]), B=GOOD["B"], C=GOOD["C"]),
            r"A: must be a real numeric matrix",
        ),
        (
            lambda d: _npz(d / "m.npz", A=GOOD["A"] * 1j, B=GOOD["B"], C=GOOD["C"]),
            r"A: must be a real numeric matrix \(got complex\)",
        ),
        (
            lambda d: _npz(d / "m.npz", A=np.zeros((2001, 2001)), B=np.ones((2001, 1)), C=np.ones((1, 2001))),
            r"order 2001 is above the supported 2000",
        ),
        (lambda d: (d / "m.npz").write_text("not a zip") and d / "m.npz", r"not a numpy \.npz archive"),
        (
            lambda d: (d / "m.mat").write_text("MATLAB 5.0 MAT-file, but then rubbish " * 10) and d / "m.mat",
            r"not a readable MATLAB file",
        ),
        (
            lambda d: (
                (d / "m.mat").write_bytes(b"MATLAB 7.3 MAT-file, Platform: GLNXA64" + b" " * 90 + b"\x00" * 400)
                and d / "m.mat"
            ),
            r"MATLAB v7\.3 \(HDF5\)",
        ),
        (lambda d: (d / "m.txt").write_text("A = 1") and d / "m.txt", r"must be a \.mat or \.npz file"),
        (lambda d: d / "absent.npz", r"no such file"),
        (lambda d: (d / "dir.npz").mkdir() or d / "dir.npz", r"is a folder, not a file"),
        (lambda d: os.mkfifo(d / "fifo.npz") or d / "fifo.npz", r"not a regular file"),
    ],
)
def test_bad_model_files(tmp_path, capsys, make, pattern):
    path = make(tmp_path)
    code, err = _run(["check", problem(tmp_path, f"    file: {path.name}\n")], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and __import__("re").search(pattern, err), err
    assert "plant.state_space.file" in err


def test_good_files_relative_to_the_problem_and_sparse_mat(tmp_path, capsys, monkeypatch):
    _npz(tmp_path / "m.npz", **GOOD)
    import scipy.sparse

    scipy.io.savemat(tmp_path / "m.mat", {"A": scipy.sparse.csc_matrix(GOOD["A"]), "B": GOOD["B"], "C": GOOD["C"]})
    for name in ("m.npz", "m.mat"):
        code, err = _run(["check", problem(tmp_path, f"    file: {name}\n")], capsys)
        assert code == 0, err
    elsewhere = tmp_path / "run"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # the file is found next to the problem, not in the working folder
    assert _run(["check", str(tmp_path / "p.yaml")], capsys)[0] == 0


def test_control_on_a_state_space_plant_is_checked_on_its_sampled_state_space(tmp_path):
    """A control section on a state-space plant: designed on the ROM, verified on the HOM's
    sampled state space; the closed-loop poles against the eigenvalues of the loop built here."""
    import scipy.linalg
    import scipy.signal

    import studio

    A = np.diag([-1.0, -3.0, -20.0])
    B, C = np.ones((3, 1)), np.array([[1.0, 0.5, 4.0]])
    _npz(tmp_path / "m.npz", A=A, B=B, C=C)
    extra = (
        "reduction: {order: 2, criterion: l1, ga: {population: 12, generations: 4, seed: 1}}\n"
        "control:\n  sampling_time: 0.1\n  designs:\n    pp: {type: pole_placement, model: rom, "
        "closed_loop: {continuous: [{natural_frequency: 1.0, damping: 0.8}]}}\n"
    )
    res = studio.solve(problem(tmp_path, "    file: m.npz\n", extra))
    hom = res.designs["pp"].margins["hom"]
    assert hom.closed_loop_poles_from == "eigenvalues of the closed-loop state matrix"
    # reference: the ZOH by one expm of the whole plant, the controller R/S by scipy, u = -K y
    ts, n = 0.1, 3
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n:] = A, B
    E = scipy.linalg.expm(M * ts)
    Phi, Gam = E[:n, :n], E[:n, n:]
    d = res.designs["pp"]
    R, S = np.asarray(d.R), np.asarray(d.S)
    m = max(R.size, S.size)
    Ak, Bk, Ck, Dk = scipy.signal.tf2ss(np.pad(R, (0, m - R.size)), np.pad(S, (0, m - S.size)))
    loop = np.block([[Phi - Gam @ (Dk * C), -Gam @ Ck], [Bk @ C, Ak]])
    reference = np.linalg.eigvals(loop)
    ours = np.asarray(hom.closed_loop_poles)
    assert ours.size == reference.size
    for p in reference:
        assert np.min(np.abs(ours - p)) < 1e-9
    assert hom.stable == bool(np.max(np.abs(reference)) < 1)
    assert res.discrete.hom.gain is not None and len(res.discrete.hom.zeros) == 2


def test_a_model_too_large_for_the_memory_is_refused_before_work(tmp_path, capsys, monkeypatch):
    """The dense factorisations of an order-n model need about 70 n^2 doubles: with less memory
    available the problem is refused with one line naming the key, before any work."""
    from studio.plant import state_space

    _npz(tmp_path / "m.npz", **GOOD)
    monkeypatch.setattr(state_space, "available_memory", lambda: 1000)  # bytes: less than 70 * 8 * 2^2
    code, err = _run(["check", problem(tmp_path, "    file: m.npz\n")], capsys)
    assert code == 2 and "plant.state_space.file 'm.npz': order 2 needs about" in err and "GB available" in err
    assert len(err.strip().splitlines()) == 1
    assert state_space.available_memory.__call__() == 1000
    monkeypatch.undo()
    have = state_space.available_memory()
    assert have is None or have > 0
