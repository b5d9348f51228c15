"""The public Python API against the CLI and against python-control."""

import dataclasses
import json
import runpy
import shutil
import subprocess

import control
import numpy as np
import pytest
import yaml

import studio
from studio import cli
from tests.conftest import EQ5_DEN, EQ5_NUM, MINIMAL, ROOT, fast_copy, strip_timings


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("api")
    path = fast_copy(tmp)
    assert cli.main(["solve", str(path), "--out", str(tmp / "out")]) == 0
    return path, json.loads((tmp / "out" / "results.json").read_text()), studio.solve(path)


def test_public_names_are_listed_and_documented():
    for name in studio.__all__:
        obj = getattr(studio, name)
        if callable(obj) and not isinstance(obj, type) and name != "__version__":
            doc = obj.__doc__ or ""
            assert all(part in doc for part in ("Parameters", "Returns", "Examples")), name


def test_solve_matches_the_cli_number_for_number(solved):
    _, cli_results, res = solved
    assert strip_timings(res.to_dict()) == strip_timings(cli_results)


def test_results_speak_python_control(solved):
    _, _, res = solved
    assert isinstance(res.hom, control.TransferFunction) and res.hom.dt == 0
    rom = res.reduction.hybrid.rom
    assert isinstance(rom, control.TransferFunction)
    np.testing.assert_allclose(res.hom(1j), control.tf(EQ5_NUM, EQ5_DEN)(1j), rtol=1e-12)
    d = res.designs["robust"]
    assert d.R[0] == pytest.approx(res.to_dict()["control"]["designs"]["robust"]["R"][0])
    L = d.loop("hom")
    assert isinstance(L, control.TransferFunction) and L.dt == pytest.approx(0.1)
    assert (
        d.margins["hom"].modulus_margin
        == res.to_dict()["control"]["designs"]["robust"]["margins"]["hom"]["modulus_margin"]
    )


def test_results_are_frozen_and_to_dict_is_a_copy(solved):
    _, _, res = solved
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.problem = None
    res.to_dict()["hom"]["order"] = 99
    assert res.to_dict()["hom"]["order"] == 8


def test_c2d_of_the_rom_agrees_with_studios_zoh(solved):
    _, _, res = solved
    ours = res.to_dict()["discrete"]["rom"]
    theirs = control.c2d(res.reduction.hybrid.rom, 0.1)
    z = np.exp(1j * np.linspace(0.1, 3.0, 7))
    np.testing.assert_allclose(theirs(z), np.polyval(ours["num"], z) / np.polyval(ours["den"], z), rtol=1e-10)


def test_reduce_gives_the_cli_error_on_the_same_plant(solved, tmp_path):
    path, cli_results, _ = solved
    spec = yaml.safe_load(path.read_text())["reduction"]
    red = studio.reduce(
        control.tf(EQ5_NUM, EQ5_DEN),
        order=spec["order"],
        criterion=spec.get("criterion", "l1"),
        seed=spec["ga"].get("seed", 0),
        ga={k: v for k, v in spec["ga"].items() if k != "seed"},
    )
    assert red.error == pytest.approx(cli_results["reduction"]["hybrid"]["error"], rel=1e-12)
    assert red.lower_bound == pytest.approx(cli_results["reduction"]["lower_bound"], rel=1e-12)


def test_reduce_accepts_state_space_and_pairs():
    g = control.tf([2.0, 8.0], [1.0, 7.0, 14.0, 8.0])
    small = {"population": 20, "generations": 20, "elite": 2}
    a = studio.reduce(control.ss(g), order=1, ga=small)
    b = studio.reduce(([2.0, 8.0], [1.0, 7.0, 14.0, 8.0]), order=1, ga=small, refine=False)
    assert a.error <= b.error * (1 + 1e-9) and b.hybrid is None


@pytest.mark.parametrize(
    "plant, pattern",
    [
        (control.tf([[[1.0], [1.0]]], [[[1.0, 1.0], [1.0, 2.0]]]), r"must be SISO"),
        (control.tf([1.0], [1.0, -0.5], True), r"numeric sampling time"),
        (([float("nan")], [1.0, 1.0]), r"plant\.transfer_function\.num\[0\]"),
        ("1/(s+1)", r"expected a control\.TransferFunction"),
    ],
)
def test_reduce_refuses_bad_plants_with_the_cli_message(plant, pattern):
    with pytest.raises(studio.ProblemError, match=pattern):
        studio.reduce(plant, order=1)


def test_analyse_loop_agrees_with_python_control_margins():
    gd = control.c2d(control.tf([1.0], [1.0, 1.0, 0.0]), 0.1)  # an integrating servo
    ctrl = studio.place_rst(gd, [0.85 + 0.1j, 0.7], integrator=False)
    info = studio.analyse_loop(gd, ctrl)
    # L = B R / (A S) built here by numpy products in ascending q^-1, read as descending z at equal lengths
    A = np.ravel(gd.den[0][0])
    B = np.pad(np.ravel(gd.num[0][0]), (A.size - np.ravel(gd.num[0][0]).size, 0))
    num, den = np.convolve(B, ctrl.R), np.convolve(A, ctrl.S)
    n = max(num.size, den.size)
    L = control.tf(np.pad(num, (0, n - num.size)), np.pad(den, (0, n - den.size)), 0.1)
    gm, pm, _, _, _, _ = control.stability_margins(L)
    assert info.stable
    assert info.gain_margin == pytest.approx(gm, rel=1e-6)
    assert info.phase_margin == pytest.approx(pm, rel=1e-6)
    # the closed-loop poles are the ones asked for (plus auxiliary ones at 0)
    big = np.sort_complex(info.closed_loop_poles[np.abs(info.closed_loop_poles) > 1e-6])
    np.testing.assert_allclose(big, np.sort_complex([0.7, 0.85 - 0.1j, 0.85 + 0.1j]), atol=1e-8)


def test_place_rst_refuses_poles_outside_and_continuous_plants():
    gd = control.c2d(control.tf([1.0], [1.0, 1.0]), 0.1)
    with pytest.raises(studio.ProblemError, match="unit circle"):
        studio.place_rst(gd, [1.2])
    with pytest.raises(studio.ProblemError, match="must be discrete"):
        studio.place_rst(control.tf([1.0], [1.0, 1.0]), [0.5])


def test_repr_html_is_small_escaped_and_has_the_summary(tmp_path):
    text = MINIMAL.replace("name: tiny", "name: 'a<b>&c'\ndescription: '<script>alert(1)</script>'")
    res = studio.solve(studio.parse_problem(text))
    page = res._repr_html_()
    assert len(page.encode()) < 50_000 and "<script>" not in page and "&lt;script&gt;" in page
    assert "a&lt;b&gt;&amp;c" in page
    assert "Self-checks" in page and "<svg" not in page
    chromium = shutil.which("chromium")
    if chromium:
        (tmp_path / "s.html").write_text(page)
        out = subprocess.run(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--dump-dom", str(tmp_path / "s.html")],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert "Self-checks" in out.stdout


def test_progress_false_is_silent_and_true_speaks(capsys):
    p = studio.parse_problem(MINIMAL)
    studio.solve(p, progress=False)
    assert capsys.readouterr().err == ""
    lines = []
    studio.solve(p, progress=lines.append)
    assert any("high-order model" in line for line in lines)


def test_write_is_the_cli_output(tmp_path, solved):
    _, cli_results, res = solved
    res.write(tmp_path / "w", formats=())
    assert strip_timings(json.loads((tmp_path / "w" / "results.json").read_text())) == strip_timings(cli_results)
    with pytest.raises(studio.ProblemError, match="formats"):
        res.write(tmp_path / "x", formats=("exe",))


def test_the_python_control_example_runs(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    runpy.run_path(str(ROOT / "examples" / "plot_python_control.py"), run_name="__main__")
    out = capsys.readouterr().out
    assert "robust design on the HOM: stable True" in out


def test_repr_of_a_reduction_is_one_line_per_model():
    """print(studio.reduce(...)) shows each model's error and the checks counted, not every check."""
    import control

    import studio

    red = studio.reduce(
        control.tf([1.0], [1.0, 3.0, 2.0]), order=1, ga={"population": 20, "generations": 10, "elite": 2}
    )
    text = repr(red)
    lines = text.splitlines()
    models = (["hybrid"] if red.hybrid is not None else []) + ["ga", *red.baselines]
    assert len(lines) == 2 + len(models)
    for name, line in zip(models, lines[1:]):
        assert line.split()[0] == name and "error" in line
    passed = sum(c.passed is True for c in red.checks)
    failed = sum(c.passed is False for c in red.checks)
    assert f"checks: {passed} passed, {failed} failed" in lines[-1]
    assert "detail" not in text and len(text) < 600


def test_repr_of_results_is_one_line_with_the_checks_counted():
    import studio
    from tests.conftest import MINIMAL

    res = studio.solve(studio.parse_problem(MINIMAL))
    text = repr(res)
    passed = sum(c.passed is True for c in res.checks)
    failed = sum(c.passed is False for c in res.checks)
    assert "\n" not in text and text.endswith(f"checks {passed} passed, {failed} failed>")
