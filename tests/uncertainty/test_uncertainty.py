"""Uncertainty campaigns: the uncertainty block, sampling, perturbed plants, per-sample analysis
against a second method, the sweep engine (in-process clusters), resume, determinism, reports."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

import studio
from studio.cli import main
from studio.problem import load_problem
from studio.results import read_results
from studio.uncertainty.parameters import parameter_space, perturbed_problem
from studio.uncertainty.sampling import draw_samples, sample_stream
from studio.uncertainty.summary import wilson_interval

DATA = Path(__file__).parents[1] / "data"
SMALL = DATA / "sweep_small.yaml"
ROOT = Path(__file__).resolve().parents[2]


def _run(argv, capsys):
    code = main(argv)
    return code, capsys.readouterr().err


def _with_uncertainty(tmp_path, block: str, base: Path = SMALL) -> Path:
    text = base.read_text()
    text = text[: text.index("uncertainty:")] + block
    path = tmp_path / "p.yaml"
    path.write_text(text)
    return path


BAD_BLOCKS = {
    "unknown parameter": (
        "uncertainty:\n  parameters:\n    mass: {relative: 0.1}\n",
        "uncertainty.parameters.mass",
        "unknown parameter",
    ),
    "negative std": (
        "uncertainty:\n  parameters:\n    gain: {normal: {mean: 1.0, std: -0.1}}\n",
        "uncertainty.parameters.gain.normal.std",
        "greater than 0",
    ),
    "relative reaching zero": (
        "uncertainty:\n  parameters:\n    gain: {relative: 1.0}\n",
        "uncertainty.parameters.gain",
        "must be > 0",
    ),
    "uniform reaching zero": (
        "uncertainty:\n  parameters:\n    time_scale: {uniform: [-0.5, 2.0]}\n",
        "uncertainty.parameters.time_scale",
        "must be > 0",
    ),
    "normal reaching zero": (
        "uncertainty:\n  parameters:\n    den[3]: {normal: {mean: 10.0, std: 2.0}}\n",
        "uncertainty.parameters.den[3]",
        "must be > 0",
    ),
    "samples zero": (
        "uncertainty:\n  samples: 0\n  parameters:\n    gain: {relative: 0.1}\n",
        "uncertainty.samples",
        "greater than or equal to 1",
    ),
    "samples too many": (
        "uncertainty:\n  samples: 10000001\n  parameters:\n    gain: {relative: 0.1}\n",
        "uncertainty.samples",
        "less than or equal",
    ),
    "grid without points": (
        "uncertainty:\n  sampling: grid\n  parameters:\n    gain: {relative: 0.1}\n",
        "uncertainty",
        "needs points",
    ),
    "no distribution": (
        "uncertainty:\n  parameters:\n    gain: {wide: 0.1}\n",
        "uncertainty.parameters.gain",
        "give one of",
    ),
    "coefficient out of range": (
        "uncertainty:\n  parameters:\n    den[9]: {relative: 0.1}\n",
        "uncertainty.parameters.den[9]",
        "unknown parameter",
    ),
    "unknown sampling": (
        "uncertainty:\n  sampling: sobol\n  parameters:\n    gain: {relative: 0.1}\n",
        "uncertainty.sampling",
        "latin_hypercube",
    ),
}


@pytest.mark.parametrize("case", BAD_BLOCKS)
def test_bad_uncertainty_blocks_exit_2_naming_the_key(case, tmp_path, capsys):
    block, key, words = BAD_BLOCKS[case]
    path = _with_uncertainty(tmp_path, block)
    code, err = _run(["check", str(path)], capsys)
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert str(path) in err and key in err and words in err, err


def test_physical_parameter_limits_and_a_needed_design(tmp_path, capsys):
    text = (ROOT / "problems" / "antiroll_bar_uncertain.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("beta_e: {relative: 0.2}", "beta_e: {uniform: [0.0, 8.0e6]}"))
    code, err = _run(["check", str(bad)], capsys)
    assert code == 2 and "uncertainty.parameters.beta_e" in err and "must be > 0" in err
    no_control = tmp_path / "nc.yaml"
    small = SMALL.read_text()
    no_control.write_text(small[: small.index("control:")] + small[small.index("uncertainty:") :])
    code, err = _run(["check", str(no_control)], capsys)
    assert code == 2 and "needs control.designs" in err


def test_sweep_samples_option_is_checked(tmp_path, capsys):
    code, err = _run(["sweep", str(SMALL), "--samples", "0", "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "--samples" in err
    assert not (tmp_path / "o").exists()


# ------------------------------------------------------------------------------------ sampling


def _space(problem):
    return parameter_space(problem)


def test_latin_hypercube_puts_one_sample_in_every_stratum():
    p = load_problem(SMALL)
    spec = p.uncertainty.model_copy(
        update={
            "samples": 50,
            "parameters": {
                "gain": p.uncertainty.parameters["gain"],
                "time_scale": p.uncertainty.parameters["time_scale"],
            },
        }
    )
    names, values = draw_samples(spec, _space(p))
    gain = (values[:, 0] / 1.0 - 0.7) / 0.6  # relative 0.3 of 1: uniform on [0.7, 1.3]
    ts = (values[:, 1] - 0.8) / 0.45
    for u in (gain, ts):
        assert np.all((u >= 0) & (u < 1))
        assert sorted(np.floor(u * 50).astype(int)) == list(range(50))


def test_same_seed_same_samples_and_seed_matters():
    p = load_problem(SMALL)
    a = draw_samples(p.uncertainty, _space(p))[1]
    b = draw_samples(p.uncertainty, _space(p))[1]
    c = draw_samples(p.uncertainty.model_copy(update={"seed": 4}), _space(p))[1]
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_grid_and_normal_sampling():
    p = load_problem(SMALL)
    spec = p.uncertainty.model_copy(update={"sampling": "grid", "points": {"gain": 3, "time_scale": 2, "den[3]": 1}})
    names, values = draw_samples(spec, _space(p))
    assert values.shape == (6, 3)
    np.testing.assert_allclose(sorted(set(values[:, 0])), [0.8, 1.0, 1.2])  # midpoints of 3 strata of [0.7, 1.3]
    np.testing.assert_allclose(values[:, 2], 10.0)  # one point: the median of the normal
    mc = p.uncertainty.model_copy(update={"sampling": "monte_carlo", "samples": 20000})
    x = draw_samples(mc, _space(p))[1][:, 2]
    assert abs(x.mean() - 10.0) < 0.05 and abs(x.std() - 1.0) < 0.03


def test_sample_streams_are_the_spawned_children():
    children = np.random.SeedSequence(11).spawn(6)
    for i in (0, 5):
        np.testing.assert_array_equal(np.random.default_rng(children[i]).random(3), sample_stream(11, i).random(3))


def test_wilson_interval_closed_form():
    # z = 1.96: 0 of 10 gives [0, z^2/(n + z^2)] = [0, 0.2775]; 10 of 10 the mirror image
    lo, hi = wilson_interval(0, 10)
    assert lo == 0 and abs(hi - 1.959963984540054**2 / (10 + 1.959963984540054**2)) < 1e-12
    lo, hi = wilson_interval(10, 10)
    assert abs(lo - 10 / (10 + 1.959963984540054**2)) < 1e-12 and hi == pytest.approx(1.0, abs=1e-15)


# ----------------------------------------------------------------------------- perturbed plants


def test_gain_and_time_scale_give_g_of_k_s():
    p = load_problem(SMALL)
    from studio.plant.build import build_plant

    g = build_plant(p.plant).hom
    q = build_plant(perturbed_problem(p, {"gain": 1.7, "time_scale": 0.6}).plant).hom
    s = np.array([0.3j, 1 + 2j, 5.0])
    np.testing.assert_allclose(q(s), 1.7 * g(0.6 * s), rtol=1e-12)


def test_zpk_time_scale_moves_the_roots():
    p = studio.parse_problem(
        {"name": "z", "plant": {"zpk": {"zeros": [-3.0], "poles": [-1.0, [-2.0, 4.0]], "gain": 5.0}}}
    )
    from studio.plant.build import build_plant

    g = build_plant(p.plant).hom
    q = build_plant(perturbed_problem(p, {"time_scale": 2.0, "gain": 0.5}).plant).hom
    s = np.array([0.1j, 1 + 1j, 7.0])
    np.testing.assert_allclose(q(s), 0.5 * g(2.0 * s), rtol=1e-12)


def test_physical_parameter_is_the_built_actuator():
    from studio.plant.antiroll_bar import antiroll_bar_actuator
    from studio.plant.build import build_plant

    p = load_problem(ROOT / "problems" / "antiroll_bar_uncertain.yaml")
    q = build_plant(perturbed_problem(p, {"K_h": 1.2e7, "mgh": 8.0e4}).plant).hom
    direct = antiroll_bar_actuator(p.plant.physical.parameters.model_copy(update={"K_h": 1.2e7, "mgh": 8.0e4})).output
    s = np.array([0.5j, 10j, 400j])
    np.testing.assert_allclose(q(s), direct(s), rtol=1e-12)
    assert not np.allclose(q(s), build_plant(p.plant).hom(s))


# ---------------------------------------------------------------------- per-sample analysis


@pytest.fixture(scope="module")
def nominal():
    p = load_problem(SMALL)
    data = studio.solve(p).to_dict()
    return p, data


def test_sampled_metrics_equal_the_state_space_simulation(nominal):
    """The sweep's closed-loop transfer functions against studio's step-by-step simulation (a
    second method: state propagation with the held input) at the sampling instants."""
    from studio.control import polynomials as poly
    from studio.plant.build import build_plant
    from studio.plant.discretise import zoh
    from studio.simulate import simulate
    from studio.uncertainty.analysis import build_context, step_metrics
    from studio.workflows.sweep import controllers_of

    p, data = nominal
    ctl = controllers_of(read_results(data))["pp"]
    context = build_context(p, {"pp": ctl}, data["control"]["targets"])
    for values in ({"gain": 1.2, "time_scale": 0.9}, {"gain": 0.75, "den[3]": 11.0}):
        q = perturbed_problem(p, values)
        g = build_plant(q.plant).hom
        A, B = poly.plant_polynomials(zoh(g, 0.1))
        sim = simulate(ctl, g, 0.1, 6.0, 1.0, (3.0, 0.1), 0.0, None, 0)
        m = step_metrics(ctl, A, B, context)
        y = sim.y_samples
        clean = sim.t_samples < 3.0
        assert m["overshoot"] == pytest.approx(max(0.0, (y[clean].max() - 1.0) * 100), abs=1e-7)
        assert m["peak_u"] == pytest.approx(np.max(np.abs(sim.u_samples)), rel=1e-9)
    # measurement noise: the same realisation (the same stream) in both methods
    noisy = context.__class__(**{**context.__dict__, "noise_std": 0.02})
    A, B = poly.plant_polynomials(zoh(build_plant(p.plant).hom, 0.1))
    noise = np.random.default_rng(5).standard_normal(60) * 0.02
    sim = simulate(ctl, build_plant(p.plant).hom, 0.1, 6.0, 1.0, (3.0, 0.1), 0.02, np.random.default_rng(5), 0)
    m = step_metrics(ctl, A, B, noisy, noise)
    y_plus_d = np.interp(sim.t_samples, sim.t, sim.y)
    clean = sim.t_samples < 3.0
    assert m["peak_u"] == pytest.approx(np.max(np.abs(sim.u_samples)), rel=1e-9)
    assert m["overshoot"] == pytest.approx(max(0.0, (y_plus_d[clean].max() - 1.0) * 100), abs=1e-7)


def test_stability_and_poles_against_numpy_roots(nominal):
    from studio.control import polynomials as poly
    from studio.plant.build import build_plant
    from studio.plant.discretise import zoh
    from studio.uncertainty.analysis import analyse_sample, build_context
    from studio.workflows.sweep import controllers_of

    p, data = nominal
    ctl = controllers_of(read_results(data))["pp"]
    context = build_context(p, {"pp": ctl}, data["control"]["targets"])
    for values in ([1.0, 1.0, 10.0], [1.3, 0.8, 8.0], [2.9, 1.2, 10.0]):
        row, _ = analyse_sample(context, np.array(values))
        q = perturbed_problem(p, dict(zip(context.names, values)))
        A, B = poly.plant_polynomials(zoh(build_plant(q.plant).hom, 0.1))
        AS, BR = np.convolve(A, ctl.S), np.convolve(B, ctl.R)  # ascending powers of q^-1
        n = max(AS.size, BR.size)
        P = np.pad(AS, (0, n - AS.size)) + np.pad(BR, (0, n - BR.size))  # = descending powers of z
        rho = np.max(np.abs(np.roots(np.trim_zeros(P, "b"))))
        assert row["pp.max_pole_modulus"] == pytest.approx(rho, rel=1e-8)
        assert row["pp.stable"] == (rho < 1)
        if not row["pp.stable"]:
            assert row["pp.modulus_margin"] is None


# ------------------------------------------------------------------------------------- engine


@pytest.fixture(scope="module")
def in_process_client():
    from distributed import Client, LocalCluster

    with (
        LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster,
        Client(cluster) as client,
    ):
        yield client


def _campaign(problem, out, client):
    from studio.workflows.sweep import run_campaign

    return run_campaign(problem, out, source="test", client=client, formats=())[1]


def test_sweep_table_and_summary(tmp_path, in_process_client):
    p = load_problem(SMALL)
    summary = _campaign(p, tmp_path / "s", in_process_client)
    table = pq.read_table(tmp_path / "s" / "sweep" / "samples.parquet")
    assert table.num_rows == 24 and table.column("sample").to_pylist() == list(range(24))
    for col in (
        "gain",
        "time_scale",
        "den[3]",
        "pp.stable",
        "pp.modulus_margin",
        "pp.delay_margin",
        "pp.gain_margin",
        "pp.phase_margin",
        "pp.max_pole_modulus",
        "pp.overshoot",
        "pp.settling_time",
        "pp.peak_u",
        "pp.poles",
        "error",
    ):
        assert col in table.column_names
    _, values = draw_samples(p.uncertainty, _space(p))
    np.testing.assert_array_equal(table.column("gain").to_numpy(), values[:, 0])
    on_disk = json.loads((tmp_path / "s" / "sweep" / "sweep.json").read_text())
    assert on_disk["samples"] == 24 and on_disk["designs"]["pp"]["p_stable"] == summary["designs"]["pp"]["p_stable"]
    stable = np.array(table.column("pp.stable").to_pylist())
    assert summary["designs"]["pp"]["stable"] == int(stable.sum())
    # Spearman = Pearson of the ranks (a second computation)
    margin = np.where(stable, np.nan_to_num(np.array(table.column("pp.modulus_margin").to_pylist(), float)), 0.0)
    ranks = lambda x: np.argsort(np.argsort(x, kind="stable"), kind="stable").astype(float)  # noqa: E731 - no ties here
    expected = np.corrcoef(ranks(values[:, 0]), ranks(margin))[0, 1]
    if len(set(margin)) == margin.size:
        assert summary["designs"]["pp"]["spearman_modulus_margin"]["gain"] == pytest.approx(expected, abs=1e-12)
    assert not any(Path(tmp_path).glob(".s.sweep-parts"))  # removed once the folder is complete


def test_same_table_with_one_or_two_workers(tmp_path, in_process_client):
    from distributed import Client, LocalCluster

    p = load_problem(SMALL)
    _campaign(p, tmp_path / "two", in_process_client)
    with (
        LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster,
        Client(cluster) as one,
    ):
        _campaign(p, tmp_path / "one", one)
    a = pq.read_table(tmp_path / "two" / "sweep" / "samples.parquet")
    b = pq.read_table(tmp_path / "one" / "sweep" / "samples.parquet")
    assert a.equals(b)


def test_resume_computes_only_the_missing_chunks(tmp_path, in_process_client):
    from studio.uncertainty.analysis import build_context
    from studio.uncertainty.engine import (
        PartsFolder,
        chunk_bounds,
        design_columns,
        fingerprint,
        rows_to_table,
        run_chunk,
    )
    from studio.workflows.sweep import controllers_of

    p = load_problem(SMALL).model_copy()
    p = p.model_copy(update={"uncertainty": p.uncertainty.model_copy(update={"samples": 40})})
    full = tmp_path / "full"
    _campaign(p, full, in_process_client)
    # an interrupted run: some chunks finished, a half-written temporary left behind
    out = tmp_path / "resumed"
    data = studio.solve(p).to_dict()
    context = build_context(p, controllers_of(read_results(data)), data["control"]["targets"])
    names, values = draw_samples(p.uncertainty, _space(p))
    parts = PartsFolder(out, fingerprint(p.model_dump_json()), 40)
    bounds = chunk_bounds(40)
    for a, b in bounds[::2]:
        r = run_chunk(context, a, values[a:b], p.uncertainty.seed, None)
        parts.write(r, rows_to_table(r.rows, names, values[a:b], design_columns(["pp"], False)))
    (parts.path / "part-0000000008.parquet.tmp").write_bytes(b"PAR1 half")
    summary = _campaign(p, out, in_process_client)
    assert summary["computed_this_run"] == sum(b - a for a, b in bounds[1::2])
    assert pq.read_table(out / "sweep" / "samples.parquet").equals(pq.read_table(full / "sweep" / "samples.parquet"))


def test_a_changed_problem_does_not_resume_old_parts(tmp_path, in_process_client):
    from studio.uncertainty.engine import PartsFolder

    p = load_problem(SMALL)
    parts = PartsFolder(tmp_path / "x", "another problem", 24)
    (parts.path / "part-0000000000.parquet").write_bytes(b"stale")
    summary = _campaign(p, tmp_path / "x", in_process_client)
    assert summary["computed_this_run"] == 24


def test_failed_samples_are_recorded_not_fatal(tmp_path, in_process_client):
    text = SMALL.read_text().replace(
        "den[3]: {normal: {mean: 10.0, std: 1.0}}", "den[3]: {normal: {mean: 10.0, std: 1.6}}"
    )
    path = tmp_path / "f.yaml"
    path.write_text(text.replace("samples: 24", "samples: 300").replace("sampling: latin_hypercube\n", ""))
    p = load_problem(path)
    # an analysis failure on one sample (here forced: a parameter pushed to a non-physical value)
    from studio.uncertainty import engine

    original = engine.analyse_sample

    def flaky(context, values, *rest):
        if values[0] > 1.29:
            raise FloatingPointError("forced failure")
        return original(context, values, *rest)

    engine.analyse_sample = flaky
    try:
        summary = _campaign(p, tmp_path / "f", in_process_client)
    finally:
        engine.analyse_sample = original
    table = pq.read_table(tmp_path / "f" / "sweep" / "samples.parquet")
    errors = [e for e in table.column("error").to_pylist() if e]
    assert table.num_rows == 300 and summary["failed"] == len(errors) > 0
    assert all("forced failure" in e for e in errors)
    assert summary["designs"]["pp"]["analysed"] == 300 - len(errors)


def test_report_has_the_uncertainty_section_and_studio_report_keeps_the_sweep(tmp_path, in_process_client, capsys):
    from studio.problem.schema import ReportSpec
    from studio.workflows.sweep import run_campaign

    p = load_problem(SMALL)
    p = p.model_copy(update={"report": ReportSpec(formats=["html"])})
    out = tmp_path / "r"
    run_campaign(p, out, source="test", client=in_process_client, formats=("html",))
    html = (out / "report.html").read_text()
    assert '<section id="uncertainty">' in html and "Robustness over uncertainty" in html
    assert html.count('class="plot-spec"') >= 5  # its figures, interactive
    (out / "report.html").unlink()
    code, err = _run(["report", str(out)], capsys)
    assert code == 0, err
    assert '<section id="uncertainty">' in (out / "report.html").read_text()
    assert (out / "sweep" / "samples.parquet").is_file() and (out / "sweep" / "sweep.json").is_file()
    (out / "sweep" / "sweep.json").write_text("{not json")
    code, err = _run(["report", str(out)], capsys)
    assert code == 2 and "sweep" in err and len(err.strip().splitlines()) == 1


# -------------------------------------------------------------------------------------- batch


def test_batch_solves_each_file_and_returns_the_worst_code(tmp_path, capsys, monkeypatch, in_process_client):
    from studio.workflows import batch

    good = tmp_path / "good.yaml"
    good.write_text(SMALL.read_text().replace("name: sweep_small", "name: batch_good"))
    other = tmp_path / "other.yaml"
    other.write_text(SMALL.read_text().replace("name: sweep_small", "name: batch_other"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nplant: {transfer_function: {num: [1.0], den: [0.0, 1.0]}}\n")
    monkeypatch.chdir(tmp_path)
    outcomes = batch.run_batch([good, bad, other], client=in_process_client)
    assert [o.code for o in outcomes] == [0, 2, 0]
    assert (tmp_path / "reports" / "batch_good" / "results.json").is_file()
    assert (tmp_path / "reports" / "batch_other" / "results.json").is_file()
    assert "den[0]" in outcomes[1].summary


def test_python_api_sweep_equals_the_engine(tmp_path, in_process_client):
    summary = studio.sweep(SMALL, tmp_path / "api", samples=24, client=in_process_client, formats=())
    direct = _campaign(load_problem(SMALL), tmp_path / "direct", in_process_client)
    assert summary["designs"] == direct["designs"]
    with pytest.raises(studio.ProblemError, match="uncertainty.samples"):
        studio.sweep(SMALL, tmp_path / "bad", samples=0, client=in_process_client)


def test_cli_batch_prints_a_line_per_file_and_exits_with_the_worst(tmp_path, capsys, monkeypatch):
    good = tmp_path / "good.yaml"
    good.write_text(SMALL.read_text().replace("name: sweep_small", "name: cli_batch_good"))
    missing = tmp_path / "missing.yaml"
    monkeypatch.chdir(tmp_path)
    code, err = _run(["batch", str(good), str(missing), "--workers", "1"], capsys)
    assert code == 2
    lines = [line for line in err.splitlines() if "good.yaml" in line or "missing.yaml" in line]
    assert len(lines) == 2 and lines[0].startswith("ok") and "no such file" in lines[1]
    assert (tmp_path / "reports" / "cli_batch_good" / "results.json").is_file()


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:9", "not an address"])
def test_an_unreachable_scheduler_is_bad_input(address, tmp_path, capsys, monkeypatch):
    from studio.uncertainty import engine

    monkeypatch.setattr(engine, "CONNECT_TIMEOUT", "2s")
    code, err = _run(["sweep", str(SMALL), "--scheduler", address, "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "--scheduler" in err and len(err.strip().splitlines()) == 1, err  # before any work
    assert not (tmp_path / "o").exists()


def test_bad_worker_count_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["sweep", str(SMALL), "--workers", "0"])
    assert exit_.value.code == 2 and "--workers" in capsys.readouterr().err


def test_redesign_re_designs_on_each_perturbed_plant(tmp_path, in_process_client):
    """redesign: true re-runs the pipeline per sample: the pole-placement loop redesigned on the
    perturbed HOM has the margins the API's own place_rst + analyse_loop give on that plant."""
    p = load_problem(SMALL)
    p = p.model_copy(update={"uncertainty": p.uncertainty.model_copy(update={"samples": 6, "redesign": True})})
    _campaign(p, tmp_path / "r", in_process_client)
    table = pq.read_table(tmp_path / "r" / "sweep" / "samples.parquet")
    assert table.column("redesign.pp.stable").to_pylist() == [True] * 6
    row = table.slice(2, 1).to_pylist()[0]
    import control

    q = perturbed_problem(p, {"gain": row["gain"], "time_scale": row["time_scale"], "den[3]": row["den[3]"]})
    tf = q.plant.transfer_function
    plant_d = control.c2d(control.tf(tf.num, tf.den), 0.1)  # python-control's ZOH: a second discretisation
    s = -0.8 * 2.0 + 1j * 2.0 * np.sqrt(1 - 0.8**2)
    ctrl = studio.place_rst(plant_d, [complex(np.exp(s * 0.1))], integrator=True, auxiliary=[0.3, 0.3])
    expected = studio.analyse_loop(plant_d, ctrl).modulus_margin
    assert row["redesign.pp.modulus_margin"] == pytest.approx(expected, rel=1e-6)
    assert row["redesign.pp.modulus_margin"] != row["pp.modulus_margin"]  # the fixed design differs there


def test_sweep_needs_an_uncertainty_section_and_a_grid_takes_no_samples_option(tmp_path, capsys):
    plain = tmp_path / "plain.yaml"
    plain.write_text(SMALL.read_text()[: SMALL.read_text().index("uncertainty:")])
    code, err = _run(["sweep", str(plain), "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "no uncertainty section" in err and len(err.strip().splitlines()) == 1
    grid = _with_uncertainty(
        tmp_path, "uncertainty:\n  sampling: grid\n  points: 2\n  parameters:\n    gain: {relative: 0.1}\n"
    )
    code, err = _run(["sweep", str(grid), "--samples", "10", "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "--samples" in err and "grid" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_a_design_unstable_on_every_sample_gets_one_line_not_figures(tmp_path, in_process_client):
    """Issue 18: a report that respects attention. A proportional gain of 50 on the plant (DC gain 1,
    poles -1, -2, -5) is unstable on every perturbed plant; the section says so once."""
    from studio.problem.schema import ReportSpec
    from studio.workflows.sweep import run_campaign

    p = load_problem(SMALL)
    designs = {**p.control.designs, "wild": {"type": "given", "model": "hom", "R": [50.0], "S": [1.0]}}
    data = p.model_dump(exclude_none=True)
    data["control"]["designs"] = {
        k: (v if isinstance(v, dict) else v.model_dump(exclude_none=True)) for k, v in designs.items()
    }
    p = studio.parse_problem(data).model_copy(update={"report": ReportSpec(formats=["html"])})
    out = tmp_path / "r"
    _, summary = run_campaign(p, out, source="test", client=in_process_client, formats=("html",))
    assert summary["designs"]["wild"]["stable"] == 0 and summary["designs"]["pp"]["stable"] > 0
    html = (out / "report.html").read_text()
    assert "&#39;wild&#39; is unstable on every one of the 24 samples" in html
    assert "&#39;wild&#39;: the samples coloured by stability" not in html
    assert "&#39;pp&#39;: the samples coloured by stability" in html
