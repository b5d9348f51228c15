"""Design from goals (issue 17): a corpus of design problems, each synthesised design checked by
an independent computation (python-control's ZOH, closed-loop roots of P, margins on a dense
linear grid), the infeasible ones by the goal the certificate names, the scenario bound
against its closed form and the validation against an independent check of the same plants."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

import studio
from studio.control.synthesis.certificates import scenario_bound
from studio.errors import ProblemError
from studio.uncertainty.scenarios import SCENARIOS, VALIDATION, draw
from tests.control.independent import check, sampled

TS = 0.1
# a narrower search than the default (14 x 2 x 2 candidates and a refinement): the suite stays fast
SEARCH = {"natural_frequencies": [0.5, 1.0, 2.0, 4.0, 8.0], "dampings": [0.8, 1.0], "auxiliary": [0.3], "refine": False}
SMALL_GA = {"population": 30, "generations": 30, "elite": 3, "seed": 2}


def _problem(name, plant, design, *, reduction=None, control_delay=0, uncertainty=None):
    tuned = {"type": "synthesis", "model": "rom" if reduction else "hom", "search": SEARCH, **design}
    p = {
        "name": name,
        "plant": plant,
        "report": {"formats": []},
        "control": {"sampling_time": TS, "delay": control_delay, "designs": {"tuned": tuned}},
    }
    if reduction:
        p["reduction"] = {"order": reduction, "criterion": "l1", "ga": SMALL_GA}
    if uncertainty:
        p["uncertainty"] = uncertainty
    return studio.parse_problem(p)


def _tf(num, den, **extra):
    return {"transfer_function": {"num": num, "den": den}, **extra}


CORPUS = {
    "lag": (_tf([1.0], [1.0, 1.0]), {}, {}),
    "integrator_in_plant": (_tf([1.0], [1.0, 1.0, 0.0]), {}, {}),
    "open_loop_unstable": (_tf([1.0], [1.0, 1.0, -2.0]), {"goals": {"modulus_margin": 0.4}}, {}),
    "non_minimum_phase": (_tf([-1.0, 1.0], [1.0, 3.0, 2.0]), {}, {}),
    "light_mode_the_rom_lacks": (
        _tf([64.0], list(np.convolve([1, 1], [1, 0.32, 64]))),
        {"robust_over": ["rom", "hom"]},
        {"reduction": 1},
    ),
    "input_delay": (_tf([1.0], [1.0, 1.0], delay=0.2), {}, {}),
    "high_order_hom": (
        _tf([40320.0], list(np.poly(-np.arange(1.0, 9.0)))),
        {"robust_over": ["rom", "hom"]},
        {"reduction": 2},
    ),
    "control_delay": (_tf([2.0], [1.0, 3.0, 2.0]), {}, {"control_delay": 1}),
    "gain_uncertainty": (
        _tf([1.0], [1.0, 2.0, 1.0]),
        {"robust_over": ["hom", "uncertainty"], "scenarios": 30, "validation_samples": 60},
        {"uncertainty": {"samples": 10, "seed": 3, "parameters": {"gain": {"relative": 0.3}}}},
    ),
    "time_scale_uncertainty": (
        _tf([4.0], [1.0, 0.4, 4.0]),
        {
            "robust_over": ["hom", "uncertainty"],
            "scenarios": 20,
            "validation_samples": 20,
            "goals": {"modulus_margin": 0.4},
        },
        {
            "uncertainty": {
                "samples": 10,
                "seed": 4,
                "sampling": "monte_carlo",
                "parameters": {"time_scale": {"relative": 0.1}},
            }
        },
    ),
    "sup_peak_with_bound": (
        _tf([1.0], [1.0, 1.0]),
        {"objective": "sup_peak", "goals": {"modulus_margin": 0.5, "sup_max_db": 12.0}},
        {},
    ),
    "maximise_modulus_margin": (_tf([1.0], [1.0, 3.0, 2.0]), {"objective": "modulus_margin"}, {}),
    "bandwidth": (
        _tf([1.0], [1.0, 1.0]),
        {"objective": "bandwidth", "goals": {"modulus_margin": 0.6, "delay_margin": 0.2}},
        {},
    ),
}


# ------------------------------------------------------------------------------ the independent check


def _sampled(num, den, delay_s=0.0, control_delay=0):
    return sampled(num, den, TS, delay_s, control_delay)


def _check(A, B, R, S):
    return check(A, B, R, S, TS)


def _meets(A, B, d, goals, where):
    rho, dm, tau, sup = _check(A, B, d.R, d.S)
    assert rho < 1, f"{where}: closed loop unstable (max |root of P| {rho:.6f})"
    assert dm >= goals["modulus_margin"] * (1 - 2e-3), f"{where}: ΔM {dm:.5f} < {goals['modulus_margin']}"
    assert tau >= goals["delay_margin"] * (1 - 2e-3), f"{where}: Δτ {tau:.5f} s < {goals['delay_margin']}"
    if goals.get("sup_max_db") is not None:
        assert sup <= goals["sup_max_db"] + 0.05, f"{where}: |Sup| peak {sup:.3f} dB > {goals['sup_max_db']}"


def _scenario_plant(problem, values: dict):
    """A perturbed transfer function written here from the parameter's definition (gain k: k G(s);
    time scale k: G(k s))."""
    tf = problem.plant.transfer_function
    num, den = np.array(tf.num, float), np.array(tf.den, float)
    k = values.get("time_scale", 1.0)
    num = num * k ** np.arange(num.size - 1, -1, -1) * values.get("gain", 1.0)
    den = den * k ** np.arange(den.size - 1, -1, -1)
    return num, den


@pytest.fixture(scope="module")
def solved():
    cache = {}

    def get(name):
        if name not in cache:
            plant, design, extra = CORPUS[name]
            problem = _problem(name, plant, design, **extra)
            cache[name] = (problem, studio.solve(problem))
        return cache[name]

    return get


@pytest.mark.parametrize("name", list(CORPUS))
def test_the_synthesised_design_meets_its_goals_on_the_hom_by_an_independent_check(name, solved):
    problem, res = solved(name)
    d = res.designs["tuned"]
    goals = d.synthesis.goals
    tf = problem.plant.transfer_function
    A, B = _sampled(tf.num, tf.den, problem.plant.delay, problem.control.delay)
    _meets(A, B, d, goals, f"{name} on the HOM")
    assert all(v >= 1 - 1e-9 for v in d.scores["hom"].values()), d.scores
    # the scores agree with the independent margins
    _, dm, _, _ = _check(A, B, d.R, d.S)
    assert d.scores["hom"]["modulus_margin"] == pytest.approx(dm / goals["modulus_margin"], rel=2e-3)
    assert d.synthesis.search["feasible"] >= 1 and d.synthesis.fir_length in SEARCH.get("fir_lengths", [4, 8, 16])
    checks = {(c.model, c.name): c for c in res.checks if c.stage == "control"}
    assert checks[("tuned", "synthesis_goals")].passed is True
    assert checks[("tuned.hom", "disk_margin_bound")].passed is True


@pytest.mark.parametrize(
    "name", [n for n, (_, design, _) in CORPUS.items() if "uncertainty" in design.get("robust_over", [])]
)
def test_the_synthesised_design_meets_its_goals_on_every_scenario_plant(name, solved):
    problem, res = solved(name)
    d = res.designs["tuned"]
    _, names, values = draw(problem, d.synthesis.scenarios["count"], SCENARIOS)
    assert d.synthesis.scenarios["count"] == CORPUS[name][1]["scenarios"]
    for row in values:
        num, den = _scenario_plant(problem, dict(zip(names, row)))
        A, B = _sampled(num, den)
        _meets(A, B, d, d.synthesis.goals, f"{name} on scenario {dict(zip(names, row))}")
    assert d.synthesis.scenarios["meeting_all_goals"] == d.synthesis.scenarios["count"]
    assert min(d.scores["worst_scenario"].values()) >= 1 - 1e-9


def test_the_validation_agrees_with_an_independent_check_of_the_same_held_out_plants(solved):
    problem, res = solved("gain_uncertainty")
    d = res.designs["tuned"]
    v = d.synthesis.validation
    _, names, values = draw(problem, v["samples"], VALIDATION)
    stable = met = 0
    for row in values:
        num, den = _scenario_plant(problem, dict(zip(names, row)))
        A, B = _sampled(num, den)
        rho, dm, tau, _ = _check(A, B, d.R, d.S)
        stable += rho < 1
        met += rho < 1 and dm >= d.synthesis.goals["modulus_margin"] and tau >= d.synthesis.goals["delay_margin"]
    assert v["analysed"] == v["samples"] == 60
    assert v["stable"] == stable and v["all_goals"] == met
    z = 1.959963984540054  # the 95 % Wilson interval, written out
    n, p = v["analysed"], met / v["analysed"]
    centre, half = (
        (p + z * z / (2 * n)) / (1 + z * z / n),
        z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)),
    )
    assert v["p_all_goals_wilson95"] == pytest.approx([centre - half, min(1.0, centre + half)], abs=1e-12)
    # the held-out plants are not the scenarios
    _, _, scenario_values = draw(problem, 30, SCENARIOS)
    assert not np.allclose(values[:30], scenario_values)


def test_the_design_model_and_the_rom_scores_are_reported_for_a_reduced_plant(solved):
    _, res = solved("light_mode_the_rom_lacks")
    d = res.designs["tuned"]
    assert set(d.scores) == {"rom", "hom"}
    assert d.design_model == "rom"
    # the ROM lacks the 8 rad/s mode: the HOM's mismatch is what the search had to respect
    assert res.reduction.hybrid.den.size == 2


@pytest.mark.parametrize(
    "objective, better", [("sup_peak", "lower"), ("maximise_modulus_margin", "higher"), ("bandwidth", "higher")]
)
def test_the_chosen_candidate_is_the_best_feasible_one_of_the_search(objective, better, solved):
    _, res = solved({"sup_peak": "sup_peak_with_bound"}.get(objective, objective))
    s = res.designs["tuned"].synthesis
    values = [p["objective"] for p in s.search["trade_off"] if p["feasible"] and p["objective"] is not None]
    assert s.objective_value == (min(values) if better == "lower" else max(values))


def test_disturbance_rejection_is_the_hom_settling_time_of_the_chosen_loop(solved):
    problem, res = solved("lag")
    d = res.designs["tuned"]
    A, B = _sampled([1.0], [1.0, 1.0])
    import scipy.signal

    AS = np.convolve(A, d.S)
    P = np.pad(AS, (0, 10)) + np.pad(np.convolve(B, d.R), (0, AS.size + 10 - np.convolve(B, d.R).size))
    y = scipy.signal.lfilter(AS, np.trim_zeros(P, "b"), np.ones(400))
    outside = np.nonzero(np.abs(y) > 0.02)[0]
    assert d.synthesis.objective_value == pytest.approx((outside[-1] + 1) * TS)


@pytest.mark.parametrize("name", list(CORPUS))
def test_no_chosen_design_keeps_a_pole_slower_than_ten_times_its_settling(name, solved):
    """A design chosen for its disturbance rejection has no closed-loop pole (np.roots of P on the
    python-control ZOH of the HOM) whose time constant exceeds ten times the settling reported:
    a slow pole that the 2 % band hides is what the true-steady-state rule refuses."""
    problem, res = solved(name)
    d = res.designs["tuned"]
    if d.synthesis.objective != "disturbance_rejection":
        pytest.skip("another objective")
    tf = problem.plant.transfer_function
    A, B = _sampled(tf.num, tf.den, problem.plant.delay, problem.control.delay)
    n = max(np.convolve(A, d.S).size, np.convolve(B, d.R).size)
    P = np.pad(np.convolve(A, d.S), (0, n - np.convolve(A, d.S).size)) + np.pad(
        np.convolve(B, d.R), (0, n - np.convolve(B, d.R).size)
    )
    radius = np.max(np.abs(np.roots(np.trim_zeros(P, "b"))))
    tau = -TS / np.log(radius)
    assert tau <= 10 * d.synthesis.objective_value, (tau, d.synthesis.objective_value)
    # damping 1 places a double pole, which np.roots finds only to about sqrt(eps) (~1e-8 in z,
    # a few 1e-6 in the time constant); a simple pole's agrees to 1e-6
    assert d.margins["hom"].time_constant == pytest.approx(tau, rel=1e-5)


# ------------------------------------------------------------------------------ infeasible goals


@pytest.mark.parametrize(
    "plant, goals, named",
    [
        (_tf([1.0], [1.0, 1.0, -2.0]), {"modulus_margin": 0.5, "delay_margin": 3.0}, ("delay_margin",)),
        (
            _tf([1.0], [1.0, 1.0, -2.0]),
            {"modulus_margin": 0.5, "templates": [{"function": "Sup", "max_db": -40.0, "from": 1.0}]},
            ("templates[0].max_db",),
        ),
    ],
)
def test_goals_no_candidate_meets_are_not_found_naming_the_goal_and_where_it_binds(plant, goals, named):
    problem = _problem("infeasible", plant, {"goals": goals})
    with pytest.raises(ProblemError) as err:
        studio.solve(problem)
    message = str(err.value)
    assert "\n" not in message
    assert any(f"control.designs.tuned.goals.{g}: not found" in message for g in named), message
    assert "binds on" in message and "rad/s" in message and "certificate covers that candidate, not the goal" in message


def test_a_sup_bound_below_the_inverse_dc_gain_is_infeasible_with_integral_action():
    """1/((s + 2)(s - 1)) has DC gain -1/2, the ZOH keeps it: with S(1) = 0 every stabilising controller has
    Sup(1) = A(1)/B(1) = -2, |Sup| = 20 log10 2 = 6.021 dB at 0 rad/s (closed form)."""
    problem = _problem("infeasible", _tf([1.0], [1.0, 1.0, -2.0]), {"goals": {"sup_max_db": 6.0}})
    with pytest.raises(ProblemError) as err:
        studio.solve(problem)
    message = str(err.value)
    assert "control.designs.tuned.goals.sup_max_db: infeasible (got 6)" in message
    assert f"{20 * np.log10(2):.4g} dB at 0 rad/s" in message


def test_a_modulus_margin_the_bode_integral_rules_out_is_infeasible_for_every_controller():
    """1/((s + 2)(s - 1)): the ZOH maps the pole at s = 1 to z = e^{Ts}, so by the Bode sensitivity
    integral no stabilising controller has a modulus margin above e^{-Ts} = 0.9048 (closed form)."""
    problem = _problem("infeasible", _tf([1.0], [1.0, 1.0, -2.0]), {"goals": {"modulus_margin": 0.95}})
    with pytest.raises(ProblemError) as err:
        studio.solve(problem)
    message = str(err.value)
    assert "control.designs.tuned.goals.modulus_margin: infeasible (got 0.95)" in message
    assert f"above {math.exp(-TS):.4g}" in message and "\n" not in message


def test_uncertainty_in_robust_over_without_an_uncertainty_section_is_refused():
    problem = _problem("no_uncertainty", _tf([1.0], [1.0, 1.0]), {"robust_over": ["hom", "uncertainty"]})
    with pytest.raises(
        ProblemError, match=r"control.designs.tuned.robust_over: 'uncertainty' needs an uncertainty section"
    ):
        studio.solve(problem)


def test_an_unknown_model_in_robust_over_is_refused():
    problem = _problem("unknown", _tf([1.0], [1.0, 1.0]), {"robust_over": ["hom", "nope"]})
    with pytest.raises(ProblemError, match=r"robust_over: must name one of \['hom', 'uncertainty'\] \(got 'nope'\)"):
        studio.solve(problem)


@pytest.mark.parametrize(
    "design, message",
    [
        ({"objective": "fastest"}, "objective"),
        ({"goals": {"modulus_margin": 1.5}}, "modulus_margin"),
        ({"robust_over": ["hom", "hom"]}, "names a model twice"),
        ({"scenarios": 0}, "scenarios"),
        ({"search": {"fir_lengths": [0]}}, "fir_lengths"),
        ({"search": {"auxiliary": [1.2]}}, "auxiliary"),
    ],
)
def test_bad_synthesis_keys_are_refused_by_the_schema(design, message):
    with pytest.raises(ProblemError, match=message):
        _problem("bad", _tf([1.0], [1.0, 1.0]), design)


# ------------------------------------------------------------------------------ the scenario bound


def test_the_scenario_bound_against_its_closed_form():
    # one decision variable: beta = (1 - eps)^N
    for N, beta in ((100, 1e-3), (2000, 1e-6)):
        assert scenario_bound(N, 1, beta) == pytest.approx(1 - beta ** (1 / N), rel=1e-9)
    # d variables: sum_{i<d} C(N, i) eps^i (1 - eps)^(N - i) = beta / K, written out
    N, d, beta, K = 200, 9, 1e-6, 72
    eps = scenario_bound(N, d, beta, K)
    tail = sum(math.comb(N, i) * eps**i * (1 - eps) ** (N - i) for i in range(d))
    assert tail == pytest.approx(beta / K, rel=1e-7)
    # more scenarios, a smaller violation level; no bound with as many unknowns as scenarios
    assert scenario_bound(400, d, beta, K) < eps
    assert scenario_bound(9, 9, beta) is None


def test_the_bound_is_reported_with_the_design(solved):
    _, res = solved("gain_uncertainty")
    b = res.designs["tuned"].synthesis.scenario_bound
    assert b["scenarios"] == 30 and b["decision_variables"] == res.designs["tuned"].synthesis.fir_length
    assert b["epsilon"] == pytest.approx(scenario_bound(30, b["decision_variables"], 1e-6, b["candidates"]))


# ------------------------------------------------------------------------------ disk margins, API, engine


@pytest.mark.parametrize("name", ["lag", "non_minimum_phase", "integrator_in_plant"])
def test_disk_margins_agree_with_python_control_on_a_dense_grid(name, solved):
    _, res = solved(name)
    d = res.designs["tuned"]
    m = d.margins["hom"]
    w = np.linspace(1e-4, np.pi / TS, 20_001)
    alpha, gain_db, phase = control.disk_margins(d.loop("hom"), w, skew=0.0)
    assert m.disk_margin == pytest.approx(alpha, rel=1e-4)
    assert 20 * np.log10(m.disk_gain_margin[1]) == pytest.approx(gain_db, rel=1e-3)
    assert m.disk_phase_margin == pytest.approx(phase, rel=1e-3)
    assert m.disk_gain_margin[0] * m.disk_gain_margin[1] == pytest.approx(1.0)


def test_synthesise_takes_a_python_control_plant_and_returns_a_design_with_scores():
    d = studio.synthesise(
        control.tf([1.0], [1.0, 3.0, 2.0]),
        sampling_time=TS,
        goals={"modulus_margin": 0.5},
        search={"natural_frequencies": [1.0, 3.0], "dampings": [1.0], "auxiliary": [0.3]},
    )
    assert isinstance(d, studio.Design) and d.kind == "synthesis"
    assert set(d.scores) == {"hom"} and d.synthesis.all_goals_met
    A, B = _sampled([1.0], [1.0, 3.0, 2.0])
    _meets(A, B, d, d.synthesis.goals, "synthesise on a control.TransferFunction")
    with pytest.raises(ProblemError, match="sampling_time is needed"):
        studio.synthesise(control.tf([1.0], [1.0, 1.0]))
    bare = studio.parse_problem({"name": "bare", "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}}})
    with pytest.raises(ProblemError, match="no control section: give sampling_time"):
        studio.synthesise(bare)
    with pytest.raises(ProblemError, match="must be SISO|expected a control"):
        studio.synthesise("not a plant".split(), sampling_time=TS)


def test_the_search_on_a_dask_cluster_gives_the_same_design_as_in_process():
    plant, design, extra = CORPUS["gain_uncertainty"]
    problem = _problem("engine", plant, {**design, "validation_samples": 20}, **extra)
    here = studio.solve(problem).designs["tuned"]
    there = studio.solve(problem, workers=2).designs["tuned"]
    assert there.synthesis.validation["engine"] == "dask" and here.synthesis.validation["engine"] == "in-process"
    np.testing.assert_array_equal(here.R, there.R)
    np.testing.assert_array_equal(here.S, there.S)
    assert here.synthesis.validation["all_goals"] == there.synthesis.validation["all_goals"]


# ------------------------------------------------------------------------------ the command line


def _cli(tmp_path, capsys, design: dict, extra: str = ""):
    import yaml

    from studio import cli

    tuned = {"type": "synthesis", "model": "hom", "search": SEARCH, **design}
    data = {
        "name": "cli_synthesis",
        "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 1.0, -2.0]}},
        "control": {"sampling_time": TS, "designs": {"tuned": tuned}},
        "report": {"formats": []},
    }
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data) + extra)
    out = tmp_path / "out"
    code = cli.main(["solve", str(path), "--out", str(out), "--workers", "1"])
    return code, capsys.readouterr(), out


def test_the_cli_ends_infeasible_goals_with_exit_2_and_one_line_naming_the_goal(tmp_path, capsys):
    code, captured, out = _cli(tmp_path, capsys, {"goals": {"modulus_margin": 0.5, "delay_margin": 3.0}})
    assert code == 2
    lines = [
        ln for ln in captured.err.splitlines() if ln.strip() and not ln.startswith("  ")
    ]  # progress lines are indented
    assert len(lines) == 1 and "Traceback" not in captured.err, captured.err
    assert "p.yaml" in lines[0] and "control.designs.tuned.goals." in lines[0] and "not found" in lines[0]
    assert not out.exists()


def test_the_cli_refuses_uncertainty_in_robust_over_without_the_section_before_any_work(tmp_path, capsys):
    code, captured, out = _cli(tmp_path, capsys, {"robust_over": ["uncertainty"]})
    assert code == 2 and "control.designs.tuned.robust_over" in captured.err and "Traceback" not in captured.err
    assert not out.exists()


def test_the_cli_prints_the_synthesis_line(tmp_path, capsys):
    code, captured, out = _cli(tmp_path, capsys, {"goals": {"modulus_margin": 0.4}})
    assert code == 0, captured.err
    assert "tuned: synthesised: natural frequency" in captured.out + captured.err
    assert (out / "results.json").is_file()


def test_the_validation_matches_a_sweep_of_the_same_plants(solved, tmp_path):
    """``studio sweep`` of the synthesised controller (given as R, S, T) over an uncertainty
    section with the validation's seed and count draws the same plants: the same counts."""
    problem, res = solved("gain_uncertainty")
    d = res.designs["tuned"]
    v = d.synthesis.validation
    data = problem.model_dump(exclude_none=True)
    data["control"]["designs"] = {
        "tuned": {"type": "given", "model": "hom", "R": d.R.tolist(), "S": d.S.tolist(), "T": d.T.tolist()}
    }
    data["uncertainty"] = {**data["uncertainty"], "seed": v["seed"], "samples": v["samples"]}
    summary = studio.sweep(studio.parse_problem(data), tmp_path / "sweep", workers=1, formats=())
    e = summary["designs"]["tuned"]
    assert e["analysed"] == v["analysed"] and e["stable"] == v["stable"]
    assert e["p_stable_wilson95"] == v["p_stable_wilson95"]
    assert e["worst"]["modulus_margin"] == pytest.approx(v["worst_sample"]["modulus_margin"], rel=1e-9)


def test_a_state_space_hom_without_a_coefficient_list_is_measured_on_its_state_space(tmp_path):
    """A flexible structure of 15 modes (1..60 rad/s, damping 0.03) sampled at 0.01 s keeps no
    coefficient list: the objective's disturbance response runs on the closed-loop state matrix,
    and python-control's own ZOH and feedback of the 30 states give the same response and settling."""
    from studio.control.synthesis.inner import SynthesisData
    from studio.control.synthesis.objectives import measure_objective, rejection_system
    from studio.plant.build import build_plant
    from studio.plant.discretise import zoh

    ts = 0.01
    w = np.geomspace(1.0, 60.0, 15)
    import scipy.linalg

    A = scipy.linalg.block_diag(*[np.array([[0.0, 1.0], [-(wk**2), -0.06 * wk]]) for wk in w])
    B = np.tile([[0.0], [1.0]], (15, 1))
    C = np.zeros((1, 30))
    C[0, 0::2] = w**2 / np.arange(1, 16)
    np.savez(tmp_path / "flex.npz", A=A, B=B, C=C)
    plant = build_plant(
        studio.parse_problem({"name": "flex", "plant": {"state_space": {"file": str(tmp_path / "flex.npz")}}}).plant
    )
    hom = zoh(plant.hom, ts, 0.0)
    assert hom.num is None  # no coefficient list: the state-space path
    R, S = np.array([3e-4]), np.array([1.0, -1.0])  # slow integral action, stable on every mode
    data = SynthesisData(
        A=np.array([1.0, -0.5]),
        B=np.array([0.0, 1.0]),
        delay=0,
        sampling_time=ts,
        H_S=S,
        H_R=np.ones(1),
        w=np.array([1.0]),
        modulus_margin=0.5,
        delay_margin=ts,
        templates=(),
        objective="disturbance_rejection",
        labels=(),
        delta=np.zeros((0, 1), complex),
        hom_polynomials=None,
        hom_response=None,
        hom_system=hom.ss,
        horizon=2000,
    )
    y = rejection_system(data, R, S).response(8000)[0]
    G = control.c2d(control.ss(A, B, C, 0.0), ts, "zoh")
    loop = control.feedback(control.ss([], [], [], 1.0, ts), G * control.ss(control.tf([R[0], 0.0], [1.0, -1.0], ts)))
    reference = control.forced_response(loop, U=np.ones(8000)).outputs
    np.testing.assert_allclose(y, reference, atol=1e-9)
    outside = np.nonzero(np.abs(reference) > 0.02)[0]
    assert measure_objective(data, R, S, None) == pytest.approx((outside[-1] + 1) * ts)
    assert 10 < measure_objective(data, R, S, None) < 79
