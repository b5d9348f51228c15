"""Controller order reduction (issue 26): a corpus of reduction problems, each reduced controller
checked by an independent computation (python-control's ZOH of the plant, the closed-loop roots
of P = A S + q^-d B R, the margins of L on a dense linear grid), its criterion re-evaluated on a
grid of its own, its fixed parts kept exactly, and never worse than a baseline that keeps the margins."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate

import studio
from studio.errors import ProblemError
from studio.uncertainty.scenarios import SCENARIOS, draw
from tests.control.independent import at, check, sampled

TS = 0.1
SMALL_GA = {"population": 40, "generations": 60, "elite": 3, "seed": 1}
# the margins corpus bounds the rejection and tracking times and the integral gain loosely (30 s, 100 %):
# the time-domain keep is tested on its own (tests/control/test_reduction_time_domain.py)
KEEP = {"modulus_margin": 0.5, "delay_margin": 0.1, "rejection_time": 30.0, "tracking": 30.0, "integral_gain": 1.0}


def _tf(num, den, **extra):
    return {"transfer_function": {"num": num, "den": den}, **extra}


def _robust(central: dict, fir: int, modulus_margin: float = 0.5) -> dict:
    return {
        "central": {"type": "pole_placement", **central},
        "full": {"type": "robust", "central": "central", "fir_length": fir, "modulus_margin": modulus_margin,
                 "delay_margin": 0.1, "hom_robustness": False},
    }  # fmt: skip


def _reduced(order, **extra) -> dict:
    return {"type": "reduced", "from": "full", "order": order, "keep": KEEP, **extra}


ANTIROLL = _tf(
    [1.135e4, 1.135e7, 1.897e9, 1.897e12],
    [1, 122.1, 2.175e5, 2.421e7, 8.836e8, 4.288e9, 1.046e11, 1.167e11, 3.271e10],
)
ANTIROLL_CENTRAL = {"model": "rom", "closed_loop": {"plant_poles": True, "auxiliary": [0.5]}}
PI = {"model": "hom", "closed_loop": {"poles": [0.7, 0.6]}}

# name -> (plant, designs, extra problem keys); every design named r_* is a reduction of "full"
CORPUS = {
    # the actuator's robust (Youla) design of degree 8 (FIR 6) to degree 3 (output and input matching),
    # 4 (H-infinity) and auto
    "antiroll_robust": (
        ANTIROLL,
        {
            **_robust(ANTIROLL_CENTRAL, 6),
            "full": {
                "type": "robust",
                "central": "central",
                "fir_length": 6,
                "modulus_margin": 0.5,
                "delay_margin": 0.1,
                "tracking": {"notch_frequencies": [11.08], "reference_model": {"poles": [0.8187, 0.5]}},
            },
            "r_out3": _reduced(3, criterion="output_matching", robust_over=["rom", "hom"]),
            "r_in3": _reduced(3, criterion="input_matching", robust_over=["rom", "hom"]),
            "r_hinf4": _reduced(4, criterion="output_matching", norm="hinf", robust_over=["rom", "hom"]),
            "r_auto": _reduced("auto", criterion="output_matching", robust_over=["rom", "hom"]),
        },
        {
            "reduction": {
                "order": 2,
                "criterion": "l1",
                "ga": {"population": 60, "generations": 150, "elite": 5, "seed": 1},
            }
        },  # fmt: skip
    ),
    # the actuator's design from goals (H_R = 1 + q^-1, FIR Q chosen by the search), to degrees 3 and 2
    "antiroll_synthesised": (
        ANTIROLL,
        {
            "full": {
                "type": "synthesis",
                "model": "rom",
                "open_at_nyquist": True,
                "robust_over": ["rom", "hom"],
                "goals": {"modulus_margin": 0.5, "delay_margin": 0.1, "sup_max_db": 20},
                "tracking": {"reference_model": {"poles": [0.8187, 0.5]}, "notch_frequencies": [11.08]},
                "search": {
                    "natural_frequencies": [0.4, 0.6, 0.9],
                    "dampings": [1.0],
                    "auxiliary": [0.2],
                    "refine": False,
                    # the small-gain envelope leaves the HOM's goals slack a degree-3 controller keeps;
                    # the exact conditions put the full design on them
                    "conditions": "envelope",
                },
            },
            # the criterion on the HOM: the ROM lacks the 11 rad/s mode the HOM's margins hang on
            "r_3": _reduced(3, model="hom", robust_over=["rom", "hom"]),
            "r_auto": _reduced("auto", model="hom", robust_over=["rom", "hom"]),
        },
        {
            "reduction": {
                "order": 2,
                "criterion": "l1",
                "ga": {"population": 60, "generations": 150, "elite": 5, "seed": 1},
            }
        },  # fmt: skip
    ),  # fmt: skip
    # an integrator and a notch of R at 12 rad/s (H_R = 1 - 2 cos(12 Ts) q^-1 + q^-2), kept exactly
    "integrator_and_notch": (
        _tf([2.0], [1.0, 3.0, 2.0]),
        {
            **_robust({"model": "hom", "closed_loop": {"poles": [0.85]}, "notch_frequencies": [12.0]}, 4),
            "r_4": _reduced(4, robust_over=["hom"]),
            "r_in4": _reduced(4, criterion="input_matching", robust_over=["hom"]),
        },
        {},
    ),  # fmt: skip
    "unstable_pole": (
        _tf([4.0], [1.0, 3.0, -4.0]),  # a pole at s = 1
        {
            **_robust({"model": "hom", "closed_loop": {"poles": [0.75, 0.7]}}, 4),
            "r_3": _reduced(3, robust_over=["hom"], keep={"modulus_margin": 0.4, "delay_margin": 0.1}),
        },
        {},
    ),  # fmt: skip
    "non_minimum_phase_zero": (
        _tf([-1.0, 2.0], [1.0, 3.0, 2.0]),  # a zero at s = 2
        {
            **_robust({"model": "hom", "closed_loop": {"poles": [0.93, 0.9]}}, 4, modulus_margin=0.4),
            "r_2": _reduced(2, robust_over=["hom"], keep={"modulus_margin": 0.4, "delay_margin": 0.1}),
        },
        {},
    ),  # fmt: skip
    "input_delay": (
        _tf([1.0], [1.0, 1.0], delay=0.2),
        {**_robust({"model": "hom", "closed_loop": {"poles": [0.85]}}, 5), "r_3": _reduced(3, robust_over=["hom"])},
        {},
    ),
    # a design from goals (its FIR Q chosen by the synthesis), reduced
    "synthesised": (
        _tf([1.0], [1.0, 2.0, 1.0]),
        {
            "full": {
                "type": "synthesis",
                "model": "hom",
                "search": {
                    "natural_frequencies": [1.0, 2.0, 4.0],
                    "dampings": [0.8, 1.0],
                    "auxiliary": [0.3],
                    "refine": False,
                },
            },
            "r_2": _reduced(2, robust_over=["hom"]),
        },
        {},
    ),  # fmt: skip
    # keep on the uncertainty section's plants too (the gain within +-30 %)
    "gain_uncertainty": (
        _tf([2.0], [1.0, 3.0, 2.0]),
        {**_robust(PI, 4), "r_3": _reduced(3, robust_over=["hom", "uncertainty"], scenarios=8)},
        {"uncertainty": {"samples": 10, "seed": 3, "parameters": {"gain": {"relative": 0.3}}}},
    ),
    "control_delay_output_matching": (
        _tf([2.0], [1.0, 3.0, 2.0]),
        {**_robust(PI, 6), "r_3": _reduced(3, criterion="output_matching", robust_over=["hom"])},
        {"control_delay": 1},
    ),
}


def _problem(name):
    plant, designs, extra = CORPUS[name]
    p = {
        "name": name,
        "plant": plant,
        "report": {"formats": []},
        "control": {"sampling_time": TS, "delay": extra.get("control_delay", 0), "designs": designs},
    }
    for key in ("reduction", "uncertainty"):
        if key in extra:
            p[key] = extra[key]
    for d in designs.values():
        if d["type"] == "reduced":
            d.setdefault("ga", SMALL_GA)
    return studio.parse_problem(p)


@pytest.fixture(scope="module")
def solved():
    cache = {}

    def get(name):
        if name not in cache:
            problem = _problem(name)
            cache[name] = (problem, studio.solve(problem))
        return cache[name]

    return get


def _models(problem, res) -> dict:
    """Each model the reductions keep to, sampled by python-control: the HOM from the problem's
    coefficients, the ROM from the reduction's continuous hybrid."""
    tf = problem.plant.transfer_function
    out = {"hom": sampled(tf.num, tf.den, TS, problem.plant.delay, problem.control.delay)}
    if res.reduction is not None:
        rom = res.reduction.hybrid
        out["rom"] = sampled(rom.num, rom.den, TS, 0.0, problem.control.delay)
    if problem.uncertainty is not None:  # the scenario plants, rebuilt from the gain's definition: k G(s)
        _, names, values = draw(problem, max(d.scenarios for d in problem.control.designs.values()
                                             if getattr(d, "scenarios", None)), SCENARIOS)  # fmt: skip
        for i, row in enumerate(values):
            k = dict(zip(names, row))["gain"]
            out[f"scenario {i}"] = sampled(
                np.asarray(tf.num) * k, tf.den, TS, problem.plant.delay, problem.control.delay
            )
    return out


def _reductions(name: str) -> list[tuple[str, str]]:
    return [(name, d) for d, spec in CORPUS[name][1].items() if spec["type"] == "reduced"]


CASES = [case for name in CORPUS for case in _reductions(name)]


@pytest.mark.parametrize(("name", "design"), CASES)
def test_the_reduced_controller_keeps_its_margins_by_an_independent_check(name, design, solved):
    problem, res = solved(name)
    d = res.designs[design]
    r = d.reduction
    models = _models(problem, res)
    assert r.meets_keep, r.notes
    assert r.robust_over, r
    spec = CORPUS[name][1][design]
    if "uncertainty" in spec.get("robust_over", []):
        assert sum(m.startswith("scenario ") for m in r.robust_over) == spec["scenarios"]
    for model in r.robust_over:
        A, B = models[model]
        rho, dm, tau, _ = check(A, B, d.R, d.S, TS)
        assert rho < 1, f"{name}.{design} on the {model}: unstable (max |root of P| {rho:.6f})"
        keep = r.keep
        assert dm >= keep["modulus_margin"] * (1 - 2e-3), f"{name}.{design} on the {model}: ΔM {dm:.5f}"
        assert tau >= keep["delay_margin"] * (1 - 2e-3), f"{name}.{design} on the {model}: Δτ {tau:.5f}"
        # studio's own margins of the design agree with the dense grid's
        if model in d.margins:
            assert d.margins[model].modulus_margin == pytest.approx(dm, rel=2e-3)
        assert r.margins[model]["modulus_margin"] == pytest.approx(dm, rel=2e-3)


@pytest.mark.parametrize(("name", "design"), CASES)
def test_the_reduced_controller_has_its_order_and_keeps_the_fixed_parts_exactly(name, design, solved):
    problem, res = solved(name)
    d, full = res.designs[design], res.designs["full"]
    r = d.reduction
    assert d.R.size - 1 <= r.order and d.S.size - 1 <= r.order and r.order < r.full_order
    assert r.full_order == max(full.R.size, full.S.size) - 1
    if CORPUS[name][1][design]["order"] != "auto":
        assert r.order == CORPUS[name][1][design]["order"]
    fixed = CORPUS[name][1].get("central", CORPUS[name][1]["full"])
    if fixed.get("integrator", True):
        assert abs(np.sum(d.S)) <= 1e-12 * np.sum(np.abs(d.S))  # S(1) = 0: the integrator
    for w0 in fixed.get("notch_frequencies", []) + ([np.pi / TS] if fixed.get("open_at_nyquist") else []):
        assert abs(at(d.R, np.array([w0]), TS)[0]) <= 1e-12 * np.sum(np.abs(d.R))  # R(e^{j w0 Ts}) = 0
    # T = P/B(1) on the criterion model: the tracking y/y* = q^-d B T/P = q^-d B/B(1) keeps the reference model
    A, B = _models(problem, res)[r.model]
    n = max(A.size + d.S.size, B.size + d.R.size) - 1
    P = np.pad(np.convolve(A, d.S), (0, n - A.size - d.S.size + 1)) + np.pad(
        np.convolve(B, d.R), (0, n - B.size - d.R.size + 1)
    )
    assert np.allclose(
        np.trim_zeros(d.T, "b"), np.trim_zeros(P / np.sum(B), "b"), rtol=1e-6, atol=1e-9 * np.max(np.abs(P))
    )
    assert np.allclose(d.Am, full.Am) and np.allclose(d.Bm, full.Bm)


@pytest.mark.parametrize(("name", "design"), CASES)
def test_the_criterion_re_evaluated_on_an_independent_grid_agrees(name, design, solved):
    """The relative H2 over log omega by adaptive quadrature (or the peak on a dense grid), with
    python-control's ZOH of the criterion model; the search's own grid is not used."""
    problem, res = solved(name)
    d, full = res.designs[design], res.designs["full"]
    r = d.reduction
    A, B = _models(problem, res)[r.model]
    lo, hi = r.search["frequency_range"]

    def function(R, S, w):
        G, Rw, Sw = at(B, w, TS) / at(A, w, TS), at(R, w, TS), at(S, w, TS)
        return -Rw / (Sw + G * Rw) if r.criterion == "input_matching" else Sw / (Sw + G * Rw)

    def diff(w):
        return function(d.R, d.S, w) - function(full.R, full.S, w)

    if r.norm == "h2":

        def integral(f):
            value, _ = scipy.integrate.quad(lambda x: abs(f(np.array([np.exp(x)]))[0]) ** 2,
                                            np.log(lo), np.log(hi), limit=500, epsabs=0.0, epsrel=1e-6)  # fmt: skip
            return value

        value = np.sqrt(integral(diff) / integral(lambda w: function(full.R, full.S, w)))
        assert r.criterion_value == pytest.approx(value, rel=2e-2)
    else:
        w = np.geomspace(lo, hi, 200_001)
        value = np.max(np.abs(diff(w))) / np.max(np.abs(function(full.R, full.S, w)))
        assert r.criterion_value <= value * (1 + 1e-6) and r.criterion_value == pytest.approx(value, rel=2e-2)


@pytest.mark.parametrize(("name", "design"), CASES)
def test_no_baseline_that_keeps_the_margins_is_closer(name, design, solved):
    _, res = solved(name)
    r = res.designs[design].reduction
    assert set(r.baselines) == {"truncation", "balanced_truncation", "weighted_balanced_truncation"}
    for label, b in r.baselines.items():
        if b["available"] and b["meets_keep"]:
            assert r.criterion_value <= b["criterion_value"] * (1 + 1e-9), label
    checks = {(c.model, c.name): c for c in res.checks if c.stage == "control"}
    assert checks[(design, "reduction_keep")].passed is True


def test_the_baselines_are_what_they_say(solved):
    """Truncation keeps the full controller's first coefficients; balanced truncation of the
    stable K' = R'/S' (S' = S/(1 - q^-1)) lies between the Hankel singular value bounds
    sigma_{k+1} <= ||K' - K'_k||_inf <= 2 sum_{i>k} sigma_i, the HSV from python-control's
    realisation and scipy's discrete Lyapunov solver."""
    import control
    import scipy.linalg

    _, res = solved("antiroll_robust")
    full, r = res.designs["full"], res.designs["r_out3"].reduction
    t = r.baselines["truncation"]
    assert np.allclose(t["R"], full.R[: len(t["R"])], rtol=0, atol=1e-15)
    unintegrate = lambda p: np.polydiv(np.asarray(p)[::-1], [-1.0, 1.0])[0][::-1]  # noqa: E731 - p / (1 - q^-1)
    S1 = unintegrate(full.S)
    assert np.allclose(unintegrate(t["S"]), S1[: len(t["S"]) - 1], atol=1e-12)
    n = max(len(full.R), S1.size)
    K = control.ss(control.tf(np.pad(full.R, (0, n - len(full.R))), np.pad(S1, (0, n - S1.size)), TS))
    P = scipy.linalg.solve_discrete_lyapunov(K.A, K.B @ K.B.T)
    Q = scipy.linalg.solve_discrete_lyapunov(K.A.T, K.C.T @ K.C)
    hsv = np.sort(np.sqrt(np.abs(np.linalg.eigvals(P @ Q))))[::-1]
    b = r.baselines["balanced_truncation"]
    k = len(b["S"]) - 2  # the states of K'_k: deg S' = order - 1
    w = np.linspace(1e-4, np.pi / TS, 20_001)
    error = np.max(np.abs(at(full.R, w, TS) / at(S1, w, TS) - at(b["R"], w, TS) / at(unintegrate(b["S"]), w, TS)))
    assert hsv[k] * (1 - 1e-3) <= error <= 2 * np.sum(hsv[k:]) * (1 + 1e-6)


@pytest.mark.parametrize("name", ["antiroll_robust", "antiroll_synthesised"])
def test_auto_keeps_the_least_order_that_meets_keep_and_says_why_not_lower(name, solved):
    """The descent goes down to the fixed parts' degree; every order from the one kept up meets
    keep (an order above it that missed is searched again from it), the order below misses it
    (here by losing the loop's stability or a margin, on the models it names), and a note says so."""
    problem, res = solved(name)
    r = res.designs["r_auto"].reduction
    orders = [o["order"] for o in r.orders]
    assert orders == list(range(r.full_order - 1, 0, -1))  # one degree at a time, down to 1 (H_S = 1 - q^-1)
    assert r.meets_keep and all(o["meets_keep"] for o in r.orders if o["order"] >= r.order)
    below = [o for o in r.orders if o["order"] == r.order - 1]
    if below:
        b = below[0]
        assert not b["meets_keep"]
        assert any(f"order {b['order']}" in n and f"{r.order} is the least order kept" in n for n in r.notes), r.notes
        failing = [m for m, v in b["margins"].items() if not v["stable"]
                   or v["modulus_margin"] < r.keep["modulus_margin"] or v["delay_margin"] < r.keep["delay_margin"]]  # fmt: skip
        assert failing and set(failing) <= set(_models(problem, res))
        if not b["hom_stable"]:  # the order below loses the HOM's stability: an independent check agrees
            A, B = _models(problem, res)["hom"]
            assert check(A, B, np.asarray(b["R"]), np.asarray(b["S"]), TS)[0] >= 1


def test_a_common_factor_is_reduced_away_exactly():
    """R = R1 F and S = S1 F with F = (1 - 0.3 q^-1)(1 - 0.2 q^-1): degree 1 gives R1, S1 back."""
    A, B = sampled([1.0], [1.0, 1.0], TS)
    pi = studio.place_rst(studio_tf(A, B), [0.8])
    F = np.convolve([1.0, -0.3], [1.0, -0.2])
    p = studio.parse_problem({
        "name": "common_factor",
        "plant": _tf([1.0], [1.0, 1.0]),
        "report": {"formats": []},
        "control": {"sampling_time": TS, "designs": {
            "full": {"type": "given", "model": "hom", "R": np.convolve(pi.R, F).tolist(),
                     "S": np.convolve(pi.S, F).tolist()},
            "small": {"type": "reduced", "from": "full", "order": 1, "keep": {"modulus_margin": 0.45,
                                                                             "delay_margin": 0.05}},
        }},
    })  # fmt: skip
    res = studio.solve(p)
    d = res.designs["small"]
    assert d.reduction.criterion_value < 1e-8
    assert np.allclose(d.R, pi.R, rtol=1e-7) and np.allclose(d.S, pi.S, atol=1e-9)


def studio_tf(A, B):
    import control

    n = max(A.size, B.size)
    return control.tf(np.pad(B, (0, n - B.size)), np.pad(A, (0, n - A.size)), TS)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"from": "nowhere"}, "designs.r.from must name another design of the file that is not itself reduced"),
        ({"order": 0}, "order must be between 1 and 60 or 'auto'"),
        ({"order": 60}, "control.designs.r.order: 60 is not below the degree of 'full'"),
        ({"robust_over": ["hom", "moon"]}, "control.designs.r.robust_over: must name one of ['hom', 'uncertainty']"),
        ({"robust_over": ["hom", "uncertainty"]}, "'uncertainty' needs an uncertainty section"),
        ({"model": "rom"}, "control.designs.r.model: needs a reduction section (got 'rom')"),
        ({"criterion": "matching"}, "criterion"),
        ({"robust_over": ["hom", "hom"]}, "robust_over names a model twice"),
        ({"keep": {"rejection_time": -1.0}}, "keep.rejection_time: Input should be greater than 0 (got -1.0)"),
        ({"keep": {"tracking": 0.0}}, "keep.tracking: Input should be greater than 0 (got 0.0)"),
        ({"keep": {"integral_gain": 2.0}}, "keep.integral_gain: Input should be less than or equal to 1 (got 2.0)"),
    ],
)
def test_a_bad_reduced_design_is_refused_in_one_line(change, message):
    designs = {
        **_robust(PI, 4),
        "r": {"type": "reduced", "from": "full", "order": 2, "robust_over": ["hom"], "ga": SMALL_GA, **change},
    }
    data = {"name": "bad", "plant": _tf([2.0], [1.0, 3.0, 2.0]), "report": {"formats": []},
            "control": {"sampling_time": TS, "designs": designs}}  # fmt: skip
    with pytest.raises(ProblemError) as info:
        studio.solve(studio.parse_problem(data))
    assert message in str(info.value) and "\n" not in str(info.value)


def test_reducing_a_reduced_design_is_refused():
    designs = {**_robust(PI, 4), "r": _reduced(2, robust_over=["hom"]), "rr": {**_reduced(1), "from": "r"}}
    data = {"name": "bad", "plant": _tf([2.0], [1.0, 3.0, 2.0]), "control": {"sampling_time": TS, "designs": designs}}
    with pytest.raises(ProblemError, match="designs.rr.from must name another design of the file that is not itself"):
        studio.parse_problem(data)


def test_the_stage_refuses_a_criterion_model_without_coefficients_and_an_unknown_model():
    """What the problem check cannot see (the HOM's coefficient list not accurate, a model missing
    from the stage): one line each, naming the key."""
    from studio.control.design.rst import RST
    from studio.control.reduction.reduced import reduced_design
    from studio.problem.schema import ReducedDesign

    A, B = sampled([1.0], [1.0, 1.0], TS)
    full = RST(np.array([0.5, -0.3, 0.1]), np.array([1.0, -1.1, 0.1]), *[np.ones(1)] * 4, np.array([1.0, -1.0]),
               np.ones(1), "hom")  # fmt: skip
    spec = ReducedDesign.model_validate({"type": "reduced", "from": "full", "order": 1, "robust_over": ["hom"]})
    with pytest.raises(ProblemError, match=r"control.designs.r.model: the criterion needs a model with coefficients"):
        reduced_design("r", spec, full, {}, None, (), 0, TS)  # type: ignore[arg-type]
    spec = spec.model_copy(update={"robust_over": ["moon"]})
    with pytest.raises(ProblemError, match=r"control.designs.r.robust_over: no model 'moon' here"):
        reduced_design("r", spec, full, {"hom": (A, B)}, None, (), 0, TS)  # type: ignore[arg-type]
    spec = spec.model_copy(update={"robust_over": ["uncertainty"]})
    with pytest.raises(ProblemError, match=r"'uncertainty' needs an uncertainty section"):
        reduced_design("r", spec, full, {"hom": (A, B)}, None, (), 0, TS)  # type: ignore[arg-type]
    spec = spec.model_copy(update={"robust_over": ["hom"], "order": 2})
    with pytest.raises(ProblemError, match=r"control.designs.r.order: 2 is not below the degree of 'full' \(2\)"):
        reduced_design("r", spec, full, {"hom": (A, B)}, None, (), 0, TS)  # type: ignore[arg-type]


def test_an_order_below_the_fixed_parts_is_refused():
    from studio.control.design.rst import RST
    from studio.control.reduction.reduced import reduced_design
    from studio.problem.schema import ReducedDesign

    A, B = sampled([1.0], [1.0, 1.0], TS)
    H_R = np.array([1.0, -2 * np.cos(12 * TS), 1.0])
    full = RST(np.convolve(H_R, [0.5, -0.2]), np.convolve([1.0, -1.0], [1.0, 0.2, 0.1]), *[np.ones(1)] * 4,
               np.array([1.0, -1.0]), H_R, "hom")  # fmt: skip
    spec = ReducedDesign.model_validate({"type": "reduced", "from": "full", "order": 1, "robust_over": ["hom"]})
    with pytest.raises(ProblemError, match=r"control.designs.r.order: order 1 is below the fixed parts' degree 2"):
        reduced_design("r", spec, full, {"hom": (A, B)}, None, (), 0, TS)  # type: ignore[arg-type]
