"""Zero exclusion on many cells at once (studio.robustness.batch) against floating-point values of
N and S at points of each cell (studio's loop at one plant, a second evaluation), and against
the python-flint enclosure of the same cells.

Plants: the anti-roll-bar actuator from its physics (3 parameters, 8th order, a lightly damped
hydraulic mode), a lightly damped second-order transfer function with uncertain gain and time
scale, and a zpk plant with uncertain gain and time scale.
"""

import gzip
import json
import math
from pathlib import Path

import numpy as np
import pytest

import studio
from studio.robustness.batch import batchable, batchable_family, exclude_zero
from studio.robustness.branch import Cell
from studio.robustness.family import plant_family
from studio.robustness.objectives import loop_of, modulus_bounds
from tests.robustness.test_worst_case import T, problem

ROOT = Path(__file__).resolve().parents[2]
# a robust design of the actuator (R, S from studio's Youla refinement; any fixed controller serves)
R_ACT = [1.4, -2.1, 0.9]
S_ACT = [1.0, -1.2, 0.2]


def families():
    actuator = plant_family(studio.load_problem(ROOT / "problems" / "antiroll_bar_uncertain.yaml"))
    resonant = plant_family(
        problem(
            {"transfer_function": {"num": [4.0], "den": [1.0, 0.2, 4.0]}},
            {"gain": {"relative": 0.3}, "time_scale": {"relative": 0.2}},
        )
    )
    pole = plant_family(
        problem(
            {"zpk": {"zeros": [], "poles": [-1.0, -3.0], "gain": 3.0}},
            {"time_scale": {"relative": 0.4}, "gain": {"relative": 0.2}},
        )
    )
    return {"actuator": (actuator, R_ACT, S_ACT), "resonant": (resonant, [0.6, -0.3], [1.0, -1.0]),
            "pole": (pole, [1.2, -0.8], [1.0, -1.0])}  # fmt: skip


def random_cells(box, rng, count, nyquist):
    half = box.upper - box.nominal
    centre = box.nominal + rng.uniform(-2, 2, (count, box.nominal.size)) * half
    radius = rng.choice([0.003, 0.03, 0.3], (count, 1)) * half
    w_lower = np.where(rng.uniform(size=count) < 0.3, rng.uniform(0, 0.05, count) * nyquist, rng.uniform(0, 0.95, count) * nyquist)  # fmt: skip
    w_lower[:5] = 0.0
    w_upper = np.minimum(w_lower + rng.choice([0.001, 0.01, 0.05], count) * nyquist, nyquist)
    return centre - radius, centre + radius, w_lower, w_upper


@pytest.mark.parametrize(("name", "delay"), [("actuator", 0), ("resonant", 0), ("resonant", 2), ("pole", 1)])
def test_the_bounds_hold_at_points_of_every_cell(name, delay):
    """``delay``: samples of delay in the loop (q^-d G R)."""
    family, R, S = families()[name]
    box = family.box.scaled(2.0)
    loop = loop_of(family, box, R, S, delay, T if name != "actuator" else 0.1)
    assert batchable(loop) and batchable_family(family)
    nyquist = math.pi / loop.sampled.sampling_time
    rng = np.random.default_rng(5)
    lower, upper, w_lower, w_upper = random_cells(box, rng, 300, nyquist)
    e = exclude_zero(loop, lower, upper, w_lower, w_upper, 1e-6)
    assert e.proved.mean() > 0.5  # not vacuous
    for i in range(300):
        for _ in range(6):
            theta, w = rng.uniform(lower[i], upper[i]), rng.uniform(w_lower[i], w_upper[i])
            N, s_value, _ = loop.at(theta, w)
            assert abs(N) >= e.n_low[i] * (1 - 1e-9) - 1e-12, (i, abs(N), e.n_low[i])
            assert abs(s_value) <= e.s_high[i] * (1 + 1e-9) + 1e-12
        assert np.all(e.shares[i] >= 0) or np.isnan(e.shares[i]).any()


@pytest.mark.parametrize(("name", "delay"), [("actuator", 0), ("resonant", 0), ("resonant", 2), ("pole", 1)])
def test_the_delay_bound_holds_at_every_crossover_inside_its_cell(name, delay):
    """The batched delay bound against crossovers found in floating point: on 150 random cells,
    |L| - 1 along 30 frequencies at each of 3 plants of the cell, its sign changes refined by
    root finding; each crossover's PM/ω is at or above the cell's bound, and a cell whose bound
    is +∞ (|L| enclosed away from 1) has none."""
    from scipy.optimize import brentq

    from studio.robustness.delay import batched_delay_lower

    family, R, S = families()[name]
    box = family.box.scaled(2.0)
    loop = loop_of(family, box, R, S, delay, T if name != "actuator" else 0.1)
    rng = np.random.default_rng(11)
    lower, upper, w_lower, w_upper = random_cells(box, rng, 150, math.pi / loop.sampled.sampling_time)
    bounds = batched_delay_lower(exclude_zero(loop, lower, upper, w_lower, w_upper, 0.0), w_lower, w_upper)
    crossings = 0
    for i in range(150):
        for theta in rng.uniform(lower[i], upper[i], (3, lower.shape[1])):

            def gain(w, theta=theta):
                N, s_value, _ = loop.at(theta, w)
                return abs((N - s_value) / s_value) - 1

            w = np.linspace(max(w_lower[i], 1e-9), w_upper[i], 30)
            g = np.array([gain(x) for x in w])
            for k in np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:])):
                wc = brentq(gain, w[k], w[k + 1], xtol=1e-15)
                N, s_value, _ = loop.at(theta, wc)
                pm = np.angle((N - s_value) / s_value) + np.pi
                assert pm / wc >= bounds[i] * (1 - 1e-9) - 1e-12, (i, pm / wc, bounds[i])
                crossings += 1
    assert crossings >= 10 and np.isinf(bounds).mean() > 0.5  # crossovers met, and most cells have none
    # small cells about crossovers: a bound that is positive, below the crossover's PM/ω and within 10 % of it
    tight = 0
    for theta in rng.uniform(box.lower, box.upper, (6, box.lower.size)):
        w = np.linspace(1e-3, math.pi / loop.sampled.sampling_time, 200)

        def gain(x, theta=theta):
            N, s_value, _ = loop.at(theta, x)
            return abs((N - s_value) / s_value) - 1

        g = np.array([gain(x) for x in w])
        for k in np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:])):
            wc = brentq(gain, w[k], w[k + 1], xtol=1e-15)
            N, s_value, _ = loop.at(theta, wc)
            value = (np.angle((N - s_value) / s_value) + np.pi) / wc
            r = 1e-5 * (box.upper - box.lower)
            e = exclude_zero(loop, (theta - r)[None], (theta + r)[None], np.array([wc * (1 - 1e-5)]),
                             np.array([wc * (1 + 1e-5)]), 0.0)  # fmt: skip
            bound = batched_delay_lower(e, np.array([wc * (1 - 1e-5)]), np.array([wc * (1 + 1e-5)]))[0]
            assert bound <= value * (1 + 1e-9)
            tight += bool(0.9 * value <= bound)
    assert tight >= 4, tight


def test_it_proves_what_the_ball_enclosure_proves_on_the_actuator():
    family, R, S = families()["actuator"]
    box = family.box.scaled(3.0)
    loop = loop_of(family, box, R, S, 0, 0.1)
    lower, upper, w_lower, w_upper = random_cells(box, np.random.default_rng(9), 150, math.pi / 0.1)
    e = exclude_zero(loop, lower, upper, w_lower, w_upper, 1e-6)
    ball = np.array([modulus_bounds(loop.enclose(Cell(lower[i], upper[i], w_lower[i], w_upper[i])))[0] > 1e-6 for i in range(150)])  # fmt: skip
    assert np.sum(ball & ~e.proved) <= 0.02 * ball.sum()  # both sound; the arrays' forms as tight or tighter
    assert e.proved.sum() >= ball.sum() * 0.98


def test_a_delayed_plant_is_left_to_the_ball_enclosure():
    family = plant_family(
        problem({"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}, "delay": 0.05}, {"gain": {"relative": 0.2}})
    )
    loop = loop_of(family, family.box, [1.0], [1.0, -1.0], 0, T)
    assert not batchable(loop) and not batchable_family(family)


def second_order_gain_family():
    return plant_family(
        problem({"transfer_function": {"num": [1.0], "den": [0.5, 1.5, 1.0]}}, {"gain": {"relative": 0.1}})
    )


R2, S2 = np.array([6.0, -4.8]), np.array([1.0, -1.0])


def critical_scale_by_roots(family) -> float:
    """The scale of the gain's box at which a closed-loop root of the ZOH model leaves the unit
    circle, by bisection on the roots (floating point: a second method)."""
    from studio.robustness.scale import closed_loop_radius

    box = family.box
    radius = lambda k: closed_loop_radius(family, box.nominal + k * (box.upper - box.nominal), R2, S2, 0, T)[0]  # noqa: E731
    lo, hi = 0.0, 1.0
    while radius(hi) < 1:
        lo, hi = hi, 2 * hi
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if radius(mid) < 1 else (lo, mid)
    return lo


def test_a_batched_search_certifies_a_second_order_family_within_the_tolerance_below_its_critical_scale():
    """g/((s + 1)(0.5 s + 1)), g = 1 ± 0.1, under R = 6 - 4.8 q^-1, S = 1 - q^-1 (relative degree 2:
    the batched path): searched up to the roots' critical scale k* (inside the physical limit
    g > 0, 10 times the box), the certified scale lands in [0.99 k*, k*]; searched beyond it,
    never above k*."""
    from studio.robustness.objectives import Budget
    from studio.robustness.scale import certified_scale

    family = second_order_gain_family()
    assert batchable_family(family)
    critical = critical_scale_by_roots(family)
    assert 1.0 < critical < 10.0
    lower, boxes = certified_scale(family, R2, S2, 0, T, critical, Budget(0.01, 50_000, 600))
    assert critical * 0.99 * (1 - 1e-6) <= lower <= critical and boxes < 50_000
    beyond, boxes = certified_scale(family, R2, S2, 0, T, critical * 1.2, Budget(0.01, 3_000, 600))
    assert 0 < beyond <= critical and boxes >= 3_000


def test_the_actuators_certified_scale_holds_on_the_faces_of_its_box():
    """The robust design of antiroll_bar_uncertain (R, S from the stored gate run), searched up to
    twice the box (its destabilising plant lies 4.57 times out): the search reaches the tolerance,
    and every plant sampled on the faces of the certified box is stable by its closed-loop roots
    (floating point, a second method)."""
    from studio.robustness.objectives import Budget
    from studio.robustness.scale import certified_scale, closed_loop_radius

    p = studio.load_problem(ROOT / "problems" / "antiroll_bar_uncertain.yaml")
    gate = json.loads(
        gzip.decompress((ROOT / "tests" / "data" / "gate" / "antiroll_bar_uncertain.json.gz").read_bytes())
    )
    design = gate["control"]["designs"]["robust"]
    R, S = np.asarray(design["R"]), np.asarray(design["S"])
    family = plant_family(p)
    lower, boxes = certified_scale(family, R, S, 0, 0.1, 2.0, Budget(0.01, 20_000, 600))
    assert 2.0 * 0.99 * (1 - 1e-6) <= lower <= 2.0 and boxes < 20_000
    rng = np.random.default_rng(3)
    certified = family.box.scaled(lower)
    for _ in range(300):
        point = certified.lower + rng.random(3) * (certified.upper - certified.lower)
        face = rng.integers(3)
        point[face] = certified.lower[face] if rng.random() < 0.5 else certified.upper[face]
        assert closed_loop_radius(family, point, R, S, 0, 0.1)[0] < 1


@pytest.mark.parametrize("name", ["actuator", "resonant"])
def test_the_batched_modulus_search_brackets_the_same_minimum_as_the_ball_search(name):
    """min |1 + L| over the box: the batched search (studio.robustness.modulus) and the ball one
    (studio.robustness.branch.minimise, stopped at 1,000 boxes: its bounds hold all the same)
    each certify a lower bound below the other's attained value; the batched one reaches the
    tolerance."""
    from studio.robustness.branch import minimise
    from studio.robustness.modulus import minimise_modulus
    from studio.robustness.objectives import modulus_at

    family, R, S = families()[name]
    ts = 0.1 if name == "actuator" else T
    loop = loop_of(family, family.box, R, S, 0, ts)
    band = (0.0, math.pi / ts)
    batched = minimise_modulus(loop, family.box, 0.01, 40_000, 600, band)
    ball = minimise(loop, family.box, modulus_bounds, modulus_at, 0.05, 1_000, 600, band)  # its bounds hold unfinished
    assert batched.reached
    assert batched.lower <= ball.attained and ball.lower <= batched.attained
    # within the tolerance, the attained value then raised to its enclosure's upper end at its point
    assert batched.attained - batched.lower <= 0.011 * batched.attained
    theta, w = batched.parameters, batched.frequency
    N, s_value, _ = loop.at(theta, w)
    # attained at its plant: the upper end of its enclosure there (the aliasing tail's radius included)
    assert abs(N) / abs(s_value) == pytest.approx(batched.attained, rel=1e-3)


# the tuned synthesis design of antiroll_bar_synthesis.yaml (a studio solve, stop 37): an input here
TUNED_R = [1.304176301954254, -2.6816723527181026, 2.0970473622264514, -0.14882704199226082, -1.6849396416385978,
           1.7468400308924852, -1.1964625091149985, 0.8852736180284311, -0.4356828499487318, 0.1650581790357615,
           -0.07928806221136278, 0.03817816802069975]  # fmt: skip
TUNED_S = [1.0, -0.5714509384179793, -0.14874312778760285, 0.049113349586601684, -0.08405002868523317,
           -0.2115120096909139, 0.05303660331050748, -0.09117527529356281, 0.0419020603802059,
           -0.028801329259872024, 0.00043579020062417697, -0.008755094342775199]  # fmt: skip


@pytest.mark.parametrize("design", ["robust", "tuned"])
def test_the_batched_searches_on_the_shipped_actuator_reach_their_tolerance_below_every_sample(design):
    """antiroll_bar_uncertain's robust design (R, S from the stored gate run) and the synthesis's
    tuned design: S holds the integrator, so S's enclosure holds 0 near ω = 0 and N/S's form is
    unbounded there (the split must then follow N's). The ΔM and Δτ searches reach 1 % and no
    sampled actuator (studio's own loop analysis) goes below either."""
    from studio.robustness.modulus import minimise_delay, minimise_modulus
    from studio.uncertainty.parameters import parameter_space
    from studio.uncertainty.sampling import draw_samples
    from studio.workflows.robustness import plant_margins

    p = studio.load_problem(ROOT / "problems" / "antiroll_bar_uncertain.yaml")
    if design == "robust":
        gate = json.loads(
            gzip.decompress((ROOT / "tests" / "data" / "gate" / "antiroll_bar_uncertain.json.gz").read_bytes())
        )
        R, S = (
            np.asarray(gate["control"]["designs"]["robust"]["R"]),
            np.asarray(gate["control"]["designs"]["robust"]["S"]),
        )
    else:
        R, S = np.asarray(TUNED_R), np.asarray(TUNED_S)
    assert abs(sum(S)) < 1e-9  # the integrator: S(1) = 0
    family = plant_family(p)
    loop = loop_of(family, family.box, R, S, 0, 0.1)
    m = minimise_modulus(loop, family.box, 0.01, 40_000, 600, (0.0, math.pi / 0.1))
    assert m.reached and 0 < m.lower <= m.attained <= m.lower * 1.011
    delay = minimise_delay(loop, family.box, 0.01, 40_000, 600, (0.0, math.pi / 0.1))
    assert delay.reached and 0 < delay.lower <= delay.attained <= delay.lower * 1.011
    analyse = plant_margins(p, family, R, S)
    _, values = draw_samples(p.uncertainty.model_copy(update={"samples": 30}), parameter_space(p))
    margins = [analyse(v) for v in values]
    assert all(a["modulus_margin"] >= m.lower for a in margins)
    assert all(a["delay_margin"] >= delay.lower for a in margins)


def test_the_phase_margin_bound_holds_at_points_of_every_rectangle():
    """PM = π + arg z over a rectangle: at or below π + atan2 at 2,000 points of each of 400
    random rectangles (math.atan2, a second method), and 0 where the rectangle holds 0 or meets
    the negative real axis from below, where PM takes values near 0 and near 2π."""
    from studio.robustness.delay import _phase_margin_lower

    rng = np.random.default_rng(3)
    for _ in range(400):
        centre = rng.uniform(-2, 2, 2)
        half = rng.uniform(1e-6, 1.0, 2) * rng.choice([1e-3, 1.0], 2)
        rl, rh, il, ih = centre[0] - half[0], centre[0] + half[0], centre[1] - half[1], centre[1] + half[1]
        bound = _phase_margin_lower(rl, rh, il, ih)
        x, y = rng.uniform(rl, rh, 2000), rng.uniform(il, ih, 2000)
        assert np.all(np.pi + np.arctan2(y, x) >= bound)
        if (rl <= 0 <= rh and il <= 0 <= ih) or (rl < 0 and il < 0 <= ih):
            assert bound == 0.0
    # the corners decide: below the negative real axis the least PM is at the corner nearest the axis's far end
    assert _phase_margin_lower(-1.0, -0.5, -0.2, -0.1) == pytest.approx(np.pi + math.atan2(-0.1, -1.0), abs=1e-15)
    assert _phase_margin_lower(-1.0, -0.5, -0.2, 0.0) == 0.0 and _phase_margin_lower(-1.0, 1.0, -1.0, 1.0) == 0.0
    assert _phase_margin_lower(math.nan, 1.0, 0.0, 1.0) == 0.0


@pytest.mark.parametrize("name", ["actuator", "resonant"])
def test_the_batched_delay_search_brackets_the_same_minimum_as_the_ball_search(name):
    """The least PM/ω over every plant's gain crossovers: the batched search
    (studio.robustness.modulus.minimise_delay) and the ball one (stopped at 1,000 boxes: its
    bounds hold all the same) each certify a lower bound below the other's attained value; the
    batched one reaches the tolerance, and its attained value is a crossover of its plant."""
    from studio.robustness.modulus import minimise_delay
    from studio.robustness.objectives import Budget
    from studio.robustness.stage import delay_search

    family, R, S = families()[name]
    ts = 0.1 if name == "actuator" else T
    loop = loop_of(family, family.box, R, S, 0, ts)
    batched = minimise_delay(loop, family.box, 0.01, 40_000, 600, (0.0, math.pi / ts))
    ball = delay_search(loop, family.box, Budget(0.05, 1_000, 600))
    assert batched.reached and math.isfinite(batched.attained)
    assert batched.lower <= ball.attained and ball.lower <= batched.attained
    assert batched.attained - batched.lower <= 0.011 * batched.attained
    N, s_value, _ = loop.at(batched.parameters, batched.frequency)
    L = (N - s_value) / s_value
    assert abs(L) == pytest.approx(1.0, abs=1e-9)
    assert (np.angle(L) + np.pi) / batched.frequency == pytest.approx(batched.attained, rel=1e-9)


def test_a_box_without_a_gain_crossover_has_no_delay_margin_to_certify():
    """A loop whose gain stays below 1 on every plant of the box (|L| <= 0.4 by its closed form)
    has no crossover: no delay destabilises it, and the search says so (+∞) without a plant."""
    from studio.robustness.modulus import minimise_delay

    family, _, _ = families()["pole"]  # 3 / ((s + 1)(s + 3)), gain ±20 %: |G| <= 1.2
    loop = loop_of(family, family.box, [0.3], [1.0], 0, T)  # L = 0.3 G: |L| <= 0.36
    m = minimise_delay(loop, family.box, 0.01, 40_000, 600, (0.0, math.pi / T))
    assert m.reached and m.lower == math.inf and m.attained == math.inf
