"""Worst cases over an identified discrete plant's own uncertainty: its coefficients' box or the
ellipsoid of their covariance, and a set of delays.

Every reference is computed here by another method: the loop's frequency response from the
coefficients by numpy's polynomial evaluation at e^{-jωT} on dense grids of plants and
frequencies (a sampled minimum of ΔM can only lie above the true one, a sampled peak of |Sup|
only below, so a certified bound on the wrong side of one is a failure), each plant's closed-loop
poles by numpy's roots, and the ellipsoid's coverage by Monte Carlo on the Gaussian estimate.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
import scipy.optimize
import scipy.stats

import studio
from studio.robustness.batch import exclude_zero
from studio.robustness.branch import Cell
from studio.robustness.family import plant_family
from studio.robustness.objectives import loop_of
from studio.uncertainty.coefficients import coefficient_set
from studio.uncertainty.parameters import parameter_space
from studio.uncertainty.sampling import draw_samples

# (A, B, discrete delay, Ts, standard deviations of A and B, dominant closed-loop poles)
FAMILIES = {
    "lightly damped 4th order": (
        [1.0, -1.74221, 1.54808, -0.532444, 0.0231762],
        [0.0, 0.0303806, 0.175493, 0.0876052, 0.00315127],
        0,
        0.3,
        [0.0, 0.003, 0.005, 0.0045, 0.0015],
        [0.0, 1e-5, 9e-5, 5e-4, 2.7e-4],
        [0.75, 0.75],
    ),
    "ARX with a delay": ([1.0, -0.7], [0.0, 0.5, 0.3], 2, 0.1, [0.0, 0.02], [0.0, 0.02, 0.02], [0.6, 0.6]),
    "integrating": ([1.0, -1.5, 0.5], [0.0, 0.1, 0.05], 0, 0.1, [0.0, 0.01, 0.01], [0.0, 0.004, 0.003], [0.7, 0.7]),
    "non-minimum-phase B": (
        [1.0, -1.2, 0.5],
        [0.0, 0.1, 0.25],
        0,
        0.1,
        [0.0, 0.01, 0.01],
        [0.0, 0.003, 0.006],
        [0.8, 0.8],
    ),  # fmt: skip
}


def problem_of(name: str, uncertainty: dict | None = None):
    A, B, delay, ts, sa, sb, _ = FAMILIES[name]
    section = uncertainty or {"coefficients": {"A": sa, "B": sb}, "scale": 2}
    return studio.parse_problem({
        "name": "f",
        "plant": {"discrete": {"sampling_time": ts, "A": A, "B": B, "delay": delay}},
        "control": {"sampling_time": ts, "designs": {"x": {"type": "given", "R": [1.0], "S": [1.0]}}},
        "uncertainty": {"samples": 100, **section},
    })  # fmt: skip


def controller_of(name: str):
    A, B, delay, ts, _, _, poles = FAMILIES[name]
    B = [0.0] * delay + B
    num, den = np.trim_zeros(np.asarray(B, float), "b"), np.asarray(A, float)
    n = max(num.size, den.size)
    plant = control.tf(np.pad(num, (0, n - num.size)), np.pad(den, (0, n - den.size)), ts)
    return studio.place_rst(plant, poles)


def on_circle(coefficients, w, ts):
    """Σ c_i e^{-j i ω T}: numpy's own evaluation, rows of coefficients against columns of ω."""
    q = np.exp(-1j * np.outer(np.arange(np.shape(coefficients)[-1]), w * ts))
    return np.asarray(coefficients) @ q


def loop_values(A, B, R, S, w, ts):
    """(|1 + L|, |Sup|) of each plant (rows of A and B, B with its delay) at each frequency."""
    a, b = on_circle(A, w, ts), on_circle(B, w, ts)
    s, r = on_circle(S, w, ts), on_circle(R, w, ts)
    P = a * s + b * r
    return np.abs(P) / np.abs(a * s), np.abs(a * r) / np.abs(P)


def paired_margin(A, B, R, S, w, ts):
    """|1 + L| of plant i (row i of A and B) at frequency w[i]."""
    value = lambda c: np.sum(np.atleast_2d(c) * np.exp(-1j * np.outer(w * ts, np.arange(np.shape(c)[-1]))), axis=1)  # noqa: E731
    a, b, s, r = value(A), value(B), value(S), value(R)
    return np.abs(a * s + b * r) / np.abs(a * s)


def plants(name: str, values: np.ndarray, names):
    """A and B rows (B with its leading delay) of the drawn plants."""
    A, B, delay, *_ = FAMILIES[name]
    As = np.tile(np.asarray(A, float), (len(values), 1))
    Bs = np.tile(np.asarray([0.0] * delay + B, float), (len(values), 1))
    for j, n in enumerate(names):
        kind, i = n[0], int(n[2:-1])
        (As if kind == "A" else Bs)[:, i + (0 if kind == "A" else delay)] = values[:, j]
    return As, Bs


@pytest.mark.parametrize("name", list(FAMILIES))
def test_enclosures_hold_every_sampled_plant_and_frequency(name):
    """Random sub-boxes × frequency cells: the flint enclosure of |1 + L| and the batched lower
    bound both hold every one of 300 plants and frequencies sampled inside each cell."""
    problem = problem_of(name)
    ctl = controller_of(name)
    family = plant_family(problem)
    box, ts = family.box, problem.control.sampling_time
    loop = loop_of(family, box, ctl.R, ctl.S, 0, ts)
    rng = np.random.default_rng(7)
    cells = []
    for _ in range(12):
        a, b = np.sort(rng.uniform(box.lower, box.upper, (2, box.lower.size)), axis=0)
        w0 = rng.uniform(0, math.pi / ts)
        cells.append(Cell(a, b, w0, min(w0 + rng.uniform(0.001, 0.3) / ts, math.pi / ts)))
    batched = exclude_zero(loop, np.array([c.lower for c in cells]), np.array([c.upper for c in cells]),
                           np.array([c.w_lower for c in cells]), np.array([c.w_upper for c in cells]), 0.0)  # fmt: skip
    for k, cell in enumerate(cells):
        low, high = loop.enclose(cell).modulus_margin()
        points = rng.uniform(cell.lower, cell.upper, (300, cell.lower.size))
        w = rng.uniform(cell.w_lower, cell.w_upper, 300)
        As, Bs = plants(name, points, box.names)
        margin = paired_margin(As, Bs, ctl.R, ctl.S, w, ts)
        assert np.all(margin >= low * (1 - 1e-12)) and np.all(margin <= high * (1 + 1e-12)), (name, k)
        assert np.all(margin >= batched.modulus_low[k] * (1 - 1e-12)), (name, k)


def sampled_extremes(name, problem, R, S, count=10_000):
    """The least ΔM and the greatest |Sup| of ``count`` plants drawn uniformly in the set, each
    on 2000 frequencies, and whether every drawn loop is stable (numpy's roots)."""
    spec = problem.uncertainty.model_copy(update={"samples": count, "sampling": "monte_carlo", "seed": 11})
    names, values = draw_samples(spec, parameter_space(problem), coefficient_set(problem))
    As, Bs = plants(name, values, names)
    ts = problem.control.sampling_time
    w = np.linspace(0.0, math.pi / ts, 2000)[1:]
    margin, sup = loop_values(As, Bs, R, S, w, ts)
    stable = all(pole_radius(a, b, R, S) < 1 for a, b in zip(As, Bs))
    return float(np.min(margin)), float(np.max(sup)), stable


def pole_radius(a, b, R, S) -> float:
    """The largest closed-loop pole modulus: the roots in z of P = A S + B R (ascending in q^-1,
    so its coefficients are z^n P(z^-1)'s in descending powers of z)."""
    AS, BR = np.convolve(a, S), np.convolve(b, R)
    n = max(AS.size, BR.size)
    P = np.pad(AS, (0, n - AS.size)) + np.pad(BR, (0, n - BR.size))
    return float(np.max(np.abs(np.roots(np.trim_zeros(P, "b")))))


def own_margin(name, parameters, R, S, ts):
    """ΔM of one plant from its coefficients: a dense grid, then bounded Brent about its minimum."""
    A, B, delay, *_ = FAMILIES[name]
    A, B = list(A), [0.0] * delay + list(B)
    for n, v in parameters.items():
        kind, i = n[0], int(n[2:-1])
        if kind == "A":
            A[i] = v
        else:
            B[i + delay] = v
    f = lambda w: float(loop_values(np.array([A]), np.array([B]), R, S, np.array([w]), ts)[0][0, 0])  # noqa: E731
    grid = np.linspace(1e-9, math.pi / ts, 20001)
    k = int(np.argmin([f(w) for w in grid]))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    return scipy.optimize.minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12}).fun


@pytest.mark.parametrize("name", ["ARX with a delay", "integrating", "non-minimum-phase B"])
def test_certified_bounds_hold_ten_thousand_drawn_plants(name):
    """No one of 10,000 plants drawn in the box goes below the certified ΔM or above the
    certified |Sup| peak; the critical plant's own ΔM (a grid and Brent, from its coefficients)
    is the attained bound."""
    problem = problem_of(name)
    ctl = controller_of(name)
    case = studio.worst_case(problem, "x", controller=ctl, tolerance=0.01, workers=1)
    assert case.stable_over_box
    least, peak, stable = sampled_extremes(name, problem, ctl.R, ctl.S)
    assert stable
    m = case.modulus_margin
    assert m.lower <= least + 1e-12 and m.gap <= 0.01 + 1e-9
    assert 20 * math.log10(peak) <= case.sup_peak_db.upper + 1e-9
    own = own_margin(name, m.critical.parameters, ctl.R, ctl.S, problem.control.sampling_time)
    assert own == pytest.approx(m.upper, rel=1e-6)
    assert case.stability_margin.lower >= 1.0


def test_a_destabilising_box_is_not_certified_and_its_unstable_plant_is_real():
    """A box wide enough to hold an unstable loop: no stability is certified, and the stability
    margin's critical plant (below the box's scale) has a closed-loop pole outside the circle."""
    name = "integrating"
    A, B, delay, ts, sa, sb, _ = FAMILIES[name]
    wide = {"A": [3 * x for x in sa], "B": [3 * x for x in sb]}
    problem = problem_of(name, {"coefficients": wide, "scale": 8})
    ctl = controller_of(name)
    case = studio.worst_case(problem, "x", controller=ctl, tolerance=0.02, max_boxes=4000, workers=1)
    assert not case.stable_over_box and case.modulus_margin.lower == 0.0
    k = case.stability_margin
    assert k.upper is not None and k.upper < 1
    p = k.critical.parameters
    a = [1.0, p.get("A[1]", A[1]), p.get("A[2]", A[2])]
    b = [0.0, p.get("B[1]", B[1]), p.get("B[2]", B[2])]
    assert pole_radius(a, b, ctl.R, ctl.S) > 1


def ellipsoid_problem():
    """The lightly damped model with a covariance of strongly correlated A coefficients."""
    rng = np.random.default_rng(5)
    M = rng.standard_normal((8, 8)) * np.array([3e-3, 5e-3, 4.5e-3, 1.5e-3, 1e-5, 9e-5, 5e-4, 2.7e-4])
    C = M.T @ M / 8
    return problem_of("lightly damped 4th order", {"covariance": C.tolist(), "confidence": 0.9}), C


def test_the_ellipsoid_holds_its_confidence_of_gaussian_estimates():
    """Gaussian draws N(θ0, Σ): the fraction inside the ellipsoid is its confidence, within 4
    binomial standard deviations (20,000 draws); the uniform draws of a sweep are all inside."""
    problem, C = ellipsoid_problem()
    cset = coefficient_set(problem)
    rng = np.random.default_rng(3)
    draws = rng.multivariate_normal(cset.nominal, C, 20_000)
    inside = cset.inside(draws, slack=0.0).mean()
    assert abs(inside - 0.9) <= 4 * math.sqrt(0.9 * 0.1 / 20_000)
    assert np.allclose(cset.factor @ cset.factor.T, scipy.stats.chi2.ppf(0.9, 8) * C, rtol=1e-10, atol=1e-18)
    spec = problem.uncertainty.model_copy(update={"samples": 2000})
    _, values = draw_samples(spec, parameter_space(problem), cset)
    assert cset.inside(values).all()


def test_the_ellipsoid_is_certified_on_its_ball_not_its_bounding_box():
    """Over the ellipsoid, the certified ΔM holds 10,000 plants drawn inside it, the critical plant
    is inside it, and the bound is above the bounding box's (which holds far more plants)."""
    problem, C = ellipsoid_problem()
    name = "lightly damped 4th order"
    ctl = controller_of(name)
    case = studio.worst_case(problem, "x", controller=ctl, tolerance=0.02, workers=1)
    least, _, stable = sampled_extremes(name, problem, ctl.R, ctl.S)
    assert stable and case.stable_over_box
    m = case.modulus_margin
    assert m.lower <= least + 1e-12
    cset = coefficient_set(problem)
    critical = np.array([m.critical.parameters[n] for n in cset.names])
    assert cset.inside(critical[None, :])[0]
    lower, upper = cset.bounds()
    sigma = (upper - lower) / 2
    boxed = problem_of(name, {"coefficients": {"A": [0.0, *sigma[:4]], "B": [0.0, *sigma[4:]]}, "scale": 1})
    box_case = studio.worst_case(boxed, "x", controller=ctl, tolerance=0.02, max_boxes=4000, workers=1)
    assert (box_case.modulus_margin.lower or 0.0) < m.lower


def test_each_delay_of_the_set_is_its_own_family():
    """``uncertainty.delay: [1, 2, 3]`` on the ARX model: the set's bounds are the worst of the
    three delays' own worst cases (each solved as a plant with that delay), and the critical
    plant names its delay."""
    name = "ARX with a delay"
    A, B, _, ts, sa, sb, _ = FAMILIES[name]
    ctl = controller_of(name)
    together = studio.worst_case(problem_of(name, {"coefficients": {"A": sa, "B": sb}, "delay": [2, 3]}), "x",
                                 controller=ctl, tolerance=0.01, workers=1)  # fmt: skip
    alone = {}
    for d in (2, 3):
        p = problem_of(name)
        p = p.model_copy(update={"plant": p.plant.model_copy(update={"discrete": p.plant.discrete.model_copy(
            update={"delay": d})})})  # fmt: skip
        alone[d] = studio.worst_case(p, "x", controller=ctl, tolerance=0.01, workers=1)
    worst = min(alone, key=lambda d: alone[d].modulus_margin.upper)
    assert together.modulus_margin.lower == min(c.modulus_margin.lower for c in alone.values())
    assert together.modulus_margin.upper == alone[worst].modulus_margin.upper
    assert together.modulus_margin.critical.parameters["delay"] == worst
    assert together.sup_peak_db.upper == max(c.sup_peak_db.upper for c in alone.values())


def test_a_synthesis_is_certified_over_an_identified_models_box():
    """``robust_over: [uncertainty]`` on a discrete plant (the ZOH of 1/(s + 1)², its B
    coefficients within ±40 %): designed on one scenario, certified over the box after its
    rounds; 10,000 plants drawn in the box (numpy's roots and a 2000-point grid) all meet the goals'
    ΔM and are stable."""
    import scipy.signal

    from tests.control.test_synthesis import SEARCH, TS

    num, den, _ = scipy.signal.cont2discrete(([1.0], [1.0, 2.0, 1.0]), TS, method="zoh")
    A = list(den / den[0])
    B = [0.0, *np.trim_zeros(np.ravel(num), "f") / den[0]]
    goals = {"modulus_margin": 0.6, "delay_margin": 0.2}
    problem = studio.parse_problem({
        "name": "certified",
        "plant": {"discrete": {"sampling_time": TS, "A": A, "B": B}},
        "report": {"formats": []},
        "control": {"sampling_time": TS, "designs": {"tuned": {
            "type": "synthesis", "model": "hom", "search": SEARCH, "robust_over": ["hom", "uncertainty"],
            "scenarios": 1, "validation_samples": 0, "goals": goals}}},
        "uncertainty": {"samples": 10, "seed": 3, "coefficients": {"A": [0.0] * len(A), "B": [0.0, *(0.2 * abs(b) for b in B[1:])]},
                        "scale": 2, "worst_case": {"max_boxes": 4000, "tolerance": 0.02}},
    })  # fmt: skip
    d = studio.solve(problem, workers=1).control.designs["tuned"]
    c = d.synthesis.certificate
    assert c["certified"] is True, c["statement"]
    w = d.worst_case
    assert w.stable_over_box and w.modulus_margin.lower >= goals["modulus_margin"]
    assert w.delay_margin.lower is None or w.delay_margin.lower >= goals["delay_margin"]
    FAMILIES["certified"] = (A, B[: len(B)], 0, TS, [0.0] * len(A), [0.0, *(0.2 * abs(b) for b in B[1:])], [])
    try:
        least, _, stable = sampled_extremes("certified", problem, np.asarray(d.R), np.asarray(d.S))
    finally:
        del FAMILIES["certified"]
    assert stable and least >= goals["modulus_margin"]
