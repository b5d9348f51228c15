"""The CLI end to end: argv in, files and exit codes out."""

import json
import subprocess
import sys

import numpy as np
import pytest

from studio import cli
from studio.errors import NumericalError
from tests.conftest import MINIMAL, PROBLEMS, fast_copy, strip_timings, write_problem


def _run(argv, capsys):
    code = cli.main(argv)
    return code, capsys.readouterr().err


def test_solve_antiroll_bar_writes_results(tmp_path, capsys):
    code, _ = _run(["solve", str(fast_copy(tmp_path)), "--out", str(tmp_path / "out")], capsys)
    assert code == 0
    results = json.loads((tmp_path / "out" / "results.json").read_text())
    for key in ("problem", "hom", "discrete"):
        assert key in results
    hom = results["hom"]
    for key in ("num", "den", "poles", "zeros", "dc_gain", "hankel_singular_values"):
        assert key in hom
    assert results["discrete"]["sampling_time"] == 0.1
    assert set(results["discrete"]["hom"]) >= {"num", "den"}
    # complex numbers are [re, im]
    assert all(isinstance(p, list) and len(p) == 2 for p in hom["poles"])
    assert hom["dc_gain"] == pytest.approx(1.897e12 / 3.271e10)
    assert results["problem"]["name"] == "antiroll_bar"
    reduction = results["reduction"]
    for key in ("criterion", "order", "ga", "hybrid", "baselines", "lower_bound", "norms"):
        assert key in reduction
    assert set(reduction["ga"]) >= {"num", "den", "error", "seconds", "evaluations", "generations", "history"}
    assert set(reduction["hybrid"]) >= {"num", "den", "error", "seconds", "ipopt"}
    assert set(reduction["hybrid"]["ipopt"]) >= {"status", "iterations"}
    assert set(reduction["baselines"]) == {"balanced_truncation", "paper"}
    assert reduction["baselines"]["paper"]["published_error"] == 4.7147225
    assert set(reduction["norms"]["hybrid"]) >= {"l1", "ise", "h2", "hinf", "steady_state_error"}
    assert reduction["hybrid"]["error"] <= reduction["ga"]["error"]
    assert results["discrete"]["rom"]["model"] == "hybrid"
    control = results["control"]
    assert control["sampling_time"] == 0.1
    assert {"paper", "printed", "robust"} <= set(control["designs"])
    for design in control["designs"].values():
        assert {"R", "S", "T", "P", "margins", "simulation"} <= set(design)
        for model in ("rom", "hom"):
            assert {
                "stable",
                "max_pole_modulus",
                "modulus_margin",
                "delay_margin",
                "gain_margin",
                "phase_margin",
            } <= set(design["margins"][model])
    robust = control["designs"]["robust"]["margins"]
    for model in ("rom", "hom"):
        assert (
            robust[model]["stable"] and robust[model]["modulus_margin"] >= 0.5 and robust[model]["delay_margin"] >= 0.1
        )
    assert control["designs"]["paper"]["bezout_residual"] < 1e-10
    assert any(row["quantity"].startswith("Bezout residual of the printed") for row in results["paper_comparison"])


def test_default_output_folder_is_reports_name(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = write_problem(tmp_path, MINIMAL)
    code, _ = _run(["solve", str(path)], capsys)
    assert code == 0 and (tmp_path / "reports" / "tiny" / "results.json").is_file()


def test_physical_problem_records_intermediate_signals(tmp_path, capsys):
    code, _ = _run(["solve", str(fast_copy(tmp_path, "antiroll_bar_physical")), "--out", str(tmp_path / "out")], capsys)
    assert code == 0
    physical = json.loads((tmp_path / "out" / "results.json").read_text())["physical"]
    assert set(physical) == {"spool_displacement", "actuator_extension", "output"}


def test_check_validates_without_writing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, err = _run(["check", str(PROBLEMS / "antiroll_bar.yaml")], capsys)
    assert code == 0 and "ok" in err
    assert not (tmp_path / "reports").exists()


UNSTABLE = """
name: unstable
plant:
  transfer_function: {num: [1.0], den: [1.0, 1.0, -2.0]}
reduction: {order: 1, criterion: CRIT}
"""


@pytest.mark.parametrize(
    "text, pattern",
    [
        (MINIMAL + "bogus: 1\n", r"p\.yaml: bogus: unknown key"),
        ("a: [\n", r"p\.yaml: not valid YAML"),
        (MINIMAL + "reduction: {order: 2}\n", r"reduction\.order: must be below the HOM order 2 \(got 2\)"),
        # an unstable pole is kept exactly by every ROM, so order 1 leaves nothing to reduce
        (
            UNSTABLE.replace("CRIT", "l1"),
            r"reduction\.order: must exceed the 1 unstable or marginal pole\(s\).*\(got 1\)",
        ),
        (
            MINIMAL.replace("num: [1.0]", "num: [1.0, 0.0]") + "reduction: {order: 1, match_dc_gain: true}\n",
            r"reduction\.match_dc_gain: the HOM has a zero at the origin",
        ),
        (MINIMAL + "control: {sampling_time: -1}\n", r"control\.sampling_time"),
        (
            MINIMAL
            + "control:\n  sampling_time: 0.1\n  designs:\n    a: {type: pole_placement, model: paper, closed_loop: {}}\n",
            r"control\.designs\.a\.model: must be one of \['hom'\] \(got 'paper'\)",
        ),
        *[
            (
                MINIMAL + "control:\n  sampling_time: 0.1\n  designs:\n    a: {type: synthesis, model: hom, "
                f"certify_rounds: {value}}}\n",
                rf"control\.designs\.a\.synthesis\.certify_rounds: .*\(got '?{value}'?\)",  # with the union's tag
            )
            for value in ("-1", "11", "many")
        ],
    ],
)
@pytest.mark.parametrize("command", ["solve", "check"])
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, text, pattern, command):
    import re

    path = write_problem(tmp_path, text)
    code, err = _run([command, str(path), *(["--out", str(tmp_path / "out")] if command == "solve" else [])], capsys)
    assert code == 2
    assert re.search(pattern, " ".join(err.split())), err
    assert "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_bad_design_exits_2_on_solve(tmp_path, capsys):
    text = (
        MINIMAL + "control:\n  sampling_time: 0.1\n  designs:\n    a:\n      type: pole_placement\n      model: hom\n"
        "      closed_loop: {auxiliary: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]}\n"
    )
    code, err = _run(["solve", str(write_problem(tmp_path, text)), "--out", str(tmp_path / "out")], capsys)
    assert code == 2 and "Traceback" not in err
    assert "control.designs.a: unreachable pole placement: P has degree 6, at most 4" in " ".join(err.split())
    assert not (tmp_path / "out").exists()


def test_missing_file_exits_2(tmp_path, capsys):
    code, err = _run(["solve", str(tmp_path / "absent.yaml")], capsys)
    assert code == 2 and "absent.yaml: no such file" in err


def test_numerical_failure_exits_1_and_writes_nothing(tmp_path, capsys, monkeypatch):
    def fail(*args, **kwargs):
        raise NumericalError("IPOPT said no", status="Infeasible_Problem_Detected")

    monkeypatch.setattr(__import__("studio.api").api, "solve", fail)
    code, err = _run(["solve", str(PROBLEMS / "antiroll_bar.yaml"), "--out", str(tmp_path / "out")], capsys)
    assert code == 1 and "IPOPT said no" in err
    assert not (tmp_path / "out").exists()


def test_failed_write_leaves_old_results_whole(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    problem = fast_copy(tmp_path)
    assert cli.main(["solve", str(problem), "--out", str(out)]) == 0
    before = (out / "results.json").read_text()

    def broken_dump(results):
        raise NumericalError("serialisation failed")

    monkeypatch.setattr(__import__("studio.workflows.write").workflows.write, "dump_results", broken_dump)
    assert cli.main(["solve", str(problem), "--out", str(out)]) == 1
    assert (out / "results.json").read_text() == before
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]  # no temporary left behind


def test_atomic_write_cleans_up_on_failure(tmp_path, monkeypatch):
    import os

    from studio.infra import atomic

    def boom(*a):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        atomic.write_atomic(tmp_path / "x.json", "{}")
    assert list(tmp_path.iterdir()) == []


def test_results_json_is_strict_json():
    from studio.model.codec import plain
    from studio.results import dump_results

    text = dump_results(plain({"a": np.array([1 + 2j, np.nan]), "b": float("inf"), "c": np.float64(1.5)}))
    assert json.loads(text) == {"a": [[1.0, 2.0], [None, 0.0]], "b": None, "c": 1.5}


def test_python_dash_m_studio(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "studio", "check", str(PROBLEMS / "antiroll_bar.yaml")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr


def test_solve_is_deterministic(tmp_path, capsys):
    problem = fast_copy(tmp_path)
    for name in ("a", "b"):
        assert cli.main(["solve", str(problem), "--out", str(tmp_path / name)]) == 0
    a = json.loads((tmp_path / "a" / "results.json").read_text())
    b = json.loads((tmp_path / "b" / "results.json").read_text())
    assert strip_timings(a) == strip_timings(b)


# 348- and 1006-state H-infinity reductions (30 s and 2 min at their budgets): benchmarks/state_space.py runs them
BENCHMARK_ONLY = {"beam", "fom"}


@pytest.mark.parametrize("path", sorted(PROBLEMS.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_shipped_problem_solves(tmp_path, capsys, path):
    if path.stem in BENCHMARK_ONLY:
        pytest.skip("run by benchmarks/state_space.py (minutes at its budget); checked here by studio check")
    # in this process (--workers 1): the embedded Dask cluster, 4-5 s to start, is tested by
    # test_solve_worst_case.py and test_synthesis.py; this test shows that each shipped file solves
    argv = ["solve", str(fast_copy(tmp_path, path.stem)), "--out", str(tmp_path / "out"), "--workers", "1"]
    code, err = _run(argv, capsys)
    assert code == 0, err
    results = json.loads((tmp_path / "out" / "results.json").read_text())
    if "reduction" in results:
        red = results["reduction"]
        assert red["hybrid"]["error"] <= red["ga"]["error"]
        assert red["hybrid"]["error"] <= red["baselines"]["balanced_truncation"]["error"] * (1 + 1e-9)


@pytest.mark.parametrize(("given", "expected"), [(None, "1"), ("3", "3")])
def test_the_executable_runs_blas_on_one_thread_unless_told(monkeypatch, given, expected):
    """studio.cli.run sets OPENBLAS_NUM_THREADS before any stage loads numpy; a user's value stays."""
    if given is None:
        monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    else:
        monkeypatch.setenv("OPENBLAS_NUM_THREADS", given)
    seen = {}

    def main():
        seen["threads"] = cli.os.environ.get("OPENBLAS_NUM_THREADS")
        return 0

    monkeypatch.setattr(cli, "main", main)
    monkeypatch.setattr(cli.gc, "freeze", lambda: None)  # run's exit step, not for a test process
    assert cli.run() == 0 and seen["threads"] == expected


def test_no_numpy_is_loaded_before_the_executable_sets_the_blas_threads():
    out = subprocess.run([sys.executable, "-c", "import sys, studio.cli; print('numpy' in sys.modules)"],
                         capture_output=True, text=True, check=True)  # fmt: skip
    assert out.stdout.strip() == "False"
