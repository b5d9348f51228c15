"""Worst cases over a box against references computed here: the closed-form ZOH of a first-order
family on a dense grid, studio's own loop analysis (state-space ZOH, refined crossings) over a
family whose worst plant lies inside the box, closed-loop roots for the winding number, and the
samples of the shipped uncertain actuator."""

import gzip
import json

import numpy as np
import pytest

import studio
from studio.errors import ProblemError
from studio.robustness.branch import LoopFamily, minimise
from studio.robustness.enclosure import sampled_family
from studio.robustness.family import plant_family
from studio.robustness.objectives import Budget, loop_of, modulus_at, modulus_bounds
from studio.robustness.scale import closed_loop_radius
from studio.robustness.stability import winding_number
from studio.robustness.stage import delay_margin, worst_case
from studio.uncertainty.parameters import parameter_space
from studio.uncertainty.sampling import draw_samples
from studio.workflows.robustness import plant_margins
from tests.conftest import PROBLEMS, ROOT
from tests.robustness.delay_reference import least_crossover_delay

DATA = ROOT / "tests" / "data"

T = 0.1
PI = (np.array([0.3, -0.25]), np.array([1.0, -1.0]))


def problem(plant: dict, parameters: dict, sampling_time: float = T, delay: int = 0):
    return studio.parse_problem(
        {
            "name": "w",
            "plant": plant,
            "control": {
                "sampling_time": sampling_time,
                "delay": delay,
                "designs": {"c": {"type": "given", "model": "hom", "R": [1.0], "S": [1.0]}},
            },
            "uncertainty": {"parameters": parameters},
        }
    )


FIRST_ORDER_PLANT = (
    {"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}},
    {"num[0]": {"uniform": [0.8, 1.2]}, "den[1]": {"uniform": [0.5, 2.0]}},
)
FIRST_ORDER = problem(*FIRST_ORDER_PLANT)


def first_order_return_difference(k, a, w, R, S):
    """|1 + L| of k/(s + a) under a ZOH at T in closed form, on a grid (broadcast)."""
    z = np.exp(1j * w * T)
    gd = (k / a) * (1 - np.exp(-a * T)) / (z - np.exp(-a * T))
    q = 1 / z
    return np.abs(1 + gd * np.polyval(R[::-1], q) / np.polyval(S[::-1], q))


def test_first_order_family_brackets_the_dense_grid_minimum():
    family = plant_family(FIRST_ORDER)
    result = worst_case(family, *PI, 0, T, Budget(tolerance=0.02, max_seconds=20))
    k = np.linspace(0.8, 1.2, 81)[:, None, None]
    a = np.linspace(0.5, 2.0, 81)[None, :, None]
    w = np.linspace(1e-4, np.pi / T, 4001)[None, None, :]
    grid_min = float(np.min(first_order_return_difference(k, a, w, *PI)))
    m = result.modulus_margin
    assert result.stable_over_box and m.certified == "lower"
    assert m.lower <= grid_min  # the grid's minimum is attained, so at or above the true minimum
    assert m.upper >= m.lower and m.gap <= 0.02 + 1e-12
    assert m.upper <= grid_min * (1 + 1e-3)  # the attained value is as good as the grid's
    # the critical plant rebuilt from its parameters attains the upper bound
    c = m.critical
    rebuilt = first_order_return_difference(c.parameters["num[0]"], c.parameters["den[1]"], c.frequency, *PI)
    assert rebuilt == pytest.approx(m.upper, rel=1e-5)  # the upper end of its enclosure (the alias tail)
    assert rebuilt <= m.upper
    # |Sup| = |R|/|N| from the same closed form
    sup_db = result.sup_peak_db
    assert sup_db.certified == "upper" and sup_db.lower <= sup_db.upper


def first_order_delay_margin(k, a, R, S, delay=0):
    """The delay margin (least PM/ω over the gain crossovers) of k/(s + a) under a ZOH at T, in
    closed form, crossovers bracketed on a dense grid and found by root finding."""

    def loop(w):
        z = np.exp(1j * w * T)
        gd = (k / a) * (1 - np.exp(-a * T)) / (z - np.exp(-a * T))
        q = 1 / z
        return gd * q**delay * np.polyval(R[::-1], q) / np.polyval(S[::-1], q)

    return least_crossover_delay(loop, np.pi / T, 20001)


@pytest.mark.parametrize("delay", [0, 1])
def test_the_certified_delay_margin_brackets_the_closed_form_one(delay):
    family = plant_family(FIRST_ORDER)
    loop = loop_of(family, family.box, *PI, delay, T)
    p = problem(*FIRST_ORDER_PLANT, delay=delay)
    bound, m = delay_margin(loop, family.box, True, Budget(tolerance=0.01, max_seconds=30),
                             plant_margins(p, family, *PI), [family.box.nominal])  # fmt: skip
    grid = [
        first_order_delay_margin(k, a, *PI, delay) for k in np.linspace(0.8, 1.2, 21) for a in np.linspace(0.5, 2, 21)
    ]
    assert m.reached and bound.certified == "lower" and bound.gap <= 0.01 + 1e-12
    assert bound.lower <= min(grid)
    assert bound.upper <= min(grid) * (1 + 1e-6)  # the worst plant is a vertex, on the grid
    c = bound.critical
    rebuilt = first_order_delay_margin(c.parameters["num[0]"], c.parameters["den[1]"], *PI, delay)
    assert rebuilt == pytest.approx(bound.upper, rel=1e-6)


def test_a_loop_without_gain_crossover_has_no_finite_delay_margin():
    family = plant_family(FIRST_ORDER)
    R, S = np.array([0.1]), np.array([1.0])  # |L| <= 0.1 k/a <= 0.24 on the whole box
    loop = loop_of(family, family.box, R, S, 0, T)
    bound, m = delay_margin(loop, family.box, True, Budget(max_seconds=10), None, [])
    assert bound.lower is None and bound.upper is None and "no gain crossover" in bound.note
    assert m.reached and m.boxes < 200  # a few splits prove every cell free of crossovers


def resonant_family():
    """w_n^2/(s^2 + 2 zeta w_n s + w_n^2) slowed by k in [0.6, 1.0] under a controller with a
    resonant peak at 5 rad/s: the resonance w_n/k crosses the peak at k = 0.8, inside the box."""
    p = problem(
        {"transfer_function": {"num": [16.0], "den": [1.0, 2.4, 16.0]}},
        {"time_scale": {"uniform": [0.6, 1.0]}},
        sampling_time=0.05,
    )
    c = np.cos(5.0 * 0.05)
    S = np.convolve([1.0, -1.0], [1.0, -2 * 0.9 * c, 0.81])
    return p, np.array([0.02, -0.018]), S


def test_a_worst_case_inside_the_box_is_found_where_vertex_checks_miss_it():
    p, R, S = resonant_family()
    family = plant_family(p)
    loop = loop_of(family, family.box, R, S, 0, 0.05)
    m = minimise(loop, family.box, modulus_bounds, modulus_at, 0.1, 20_000, 40, (0.0, np.pi / 0.05))
    analyse = plant_margins(p, family, R, S)
    grid = np.linspace(0.6, 1.0, 81)
    reference = np.array([analyse(np.array([k]))["modulus_margin"] for k in grid])
    assert m.reached
    assert m.lower <= reference.min() * (1 + 1e-9)
    assert m.attained == pytest.approx(reference.min(), rel=0.01)
    assert 0.7 < m.parameters[0] < 0.9
    vertices = min(reference[0], reference[-1])
    assert vertices > m.attained * 1.1  # checking the vertices alone would be wrong


def test_the_winding_number_agrees_with_the_closed_loop_roots():
    family = plant_family(FIRST_ORDER)
    box_factors = family.factors(family.values({}, float))
    sampled = sampled_family(box_factors, T, 0.0, 1e-9)
    decided = 0
    for r0 in (0.1, 0.3, 1.0, 3.0, 8.0, 15.0, 25.0):
        R, S = np.array([r0, -0.8 * r0]), np.array([1.0, -1.0])
        loop = LoopFamily(family, sampled, R, S, 0)
        radius, _ = closed_loop_radius(family, family.box.nominal, R, S, 0, T)
        if abs(radius - 1) < 1e-6:
            continue
        w = winding_number(loop, family.box.nominal, np.pi / T)
        assert w is not None
        assert (w == 0) is (radius < 1)
        decided += 1
    assert decided >= 5


def test_an_unstable_nominal_loop_gets_no_margin():
    family = plant_family(FIRST_ORDER)
    result = worst_case(family, np.array([25.0, -20.0]), np.array([1.0, -1.0]), 0, T)
    assert not result.stable_over_box
    assert result.modulus_margin.lower is None and result.stability_margin.upper == 0.0
    assert "outside the unit circle" in result.notes[0]


def test_the_stability_margin_brackets_a_destabilising_gain():
    """A gain family whose loop goes unstable at a gain the roots give: the certified lower scale
    is below it, the destabilising plant found at or above it, and it is unstable."""
    p = problem({"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}}, {"gain": {"relative": 0.5}})
    family = plant_family(p)
    R, S = np.array([12.0, -10.8]), np.array([1.0, -1.0])
    gains = np.linspace(1.0, 1.999, 2000)
    radii = np.array([closed_loop_radius(family, np.array([g]), R, S, 0, T)[0] for g in gains])
    assert radii[0] < 1 < radii[-1]
    critical_gain = gains[np.argmax(radii > 1)]
    critical_scale = (critical_gain - 1.0) / 0.5  # gain = 1 + 0.5 k on the box's upper side
    result = worst_case(family, R, S, 0, T, Budget(tolerance=0.02, max_boxes=2000, max_seconds=2))
    margin = result.stability_margin
    assert margin.lower <= critical_scale * (1 + 1e-3)
    assert margin.upper is not None and margin.upper >= critical_scale * (1 - 1e-3)
    assert result.stable_over_box and margin.lower >= 1.0  # a box proved stable: its scale 1 is known
    assert closed_loop_radius(family, np.array([margin.critical.parameters["gain"]]), R, S, 0, T)[0] > 1


def test_the_shipped_actuator_bound_is_below_every_sample():
    """antiroll_bar_uncertain's robust design (R, S from the stored gate run): no sampled
    actuator goes below the certified modulus margin, and studio's own analysis of the critical
    actuator gives the attained value."""
    p = studio.load_problem(PROBLEMS / "antiroll_bar_uncertain.yaml")
    gate = json.loads(gzip.decompress((DATA / "gate" / "antiroll_bar_uncertain.json.gz").read_bytes()))
    design = gate["control"]["designs"]["robust"]
    R, S = np.asarray(design["R"]), np.asarray(design["S"])
    family = plant_family(p)
    loop = loop_of(family, family.box, R, S, 0, T)
    m = minimise(loop, family.box, modulus_bounds, modulus_at, 0.05, 20_000, 30, (0.0, np.pi / T))
    assert m.reached and 0 < m.lower <= m.attained
    analyse = plant_margins(p, family, R, S)
    _, values = draw_samples(p.uncertainty.model_copy(update={"samples": 30}), parameter_space(p))
    sampled = [analyse(v)["modulus_margin"] for v in values]
    assert all(s is not None and s >= m.lower for s in sampled)
    assert analyse(m.parameters)["modulus_margin"] == pytest.approx(m.attained, rel=2e-3)  # grid vs point


def test_worst_case_errors_are_one_line_problem_errors():
    no_uncertainty = studio.parse_problem(
        {"name": "w", "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}},
         "control": {"sampling_time": T, "designs": {"c": {"type": "given", "model": "hom", "R": [1.0], "S": [1.0]}}}}
    )  # fmt: skip
    with pytest.raises(ProblemError, match="needs an uncertainty section"):
        studio.worst_case(no_uncertainty, "c", controller=studio.Controller(*PI, np.ones(1), np.ones(1)))
    proper = problem({"transfer_function": {"num": [1.0, 0.0], "den": [1.0, 1.0]}}, {"gain": {"relative": 0.1}})
    with pytest.raises(ProblemError, match="strictly proper"):
        studio.worst_case(proper, "c", controller=studio.Controller(*PI, np.ones(1), np.ones(1)))
    with pytest.raises(ProblemError, match="no design 'missing'"):
        studio.worst_case(FIRST_ORDER, "missing", results=studio.solve(FIRST_ORDER))


def test_a_large_box_bounds_its_aliasing_tail_on_sub_boxes():
    """The actuator's box scaled 3 times: one enclosure over the whole box leaves the tail
    unbounded at the first aliases (a denominator ball reaching 0), sub-boxes bound it; the tail
    is then checked against the aliases of sampled plants summed here in floating point."""
    from flint import arb

    from studio.robustness.enclosure import alias_tail, ball
    from studio.robustness.family import PlantFamily

    p = studio.load_problem(PROBLEMS / "antiroll_bar_uncertain.yaml")
    family = plant_family(p)
    box = family.box.scaled(3.0)
    balls = {n: ball(float(lo), float(hi)) for n, lo, hi in zip(box.names, box.lower, box.upper)}
    whole = family.factors(family.values(balls, arb))
    assert not np.isfinite(alias_tail(whole, T, 2))
    loop = loop_of(PlantFamily(box, family.constants, family.factors, family.delay, family.reach), box, *PI, 0, T)
    assert np.isfinite(loop.sampled.tail)
    rng = np.random.default_rng(0)
    ws = 2 * np.pi / T
    for point in box.lower + rng.random((20, 3)) * (box.upper - box.lower):
        factors = family.plant_factors(point)
        for w in np.linspace(0.0, np.pi / T, 7):
            k = np.arange(loop.sampled.terms + 1, 20_000)
            nu = np.concatenate([w + k * ws, w - k * ws])
            g = np.ones(nu.size, complex)
            for num, den in factors:
                g *= np.polyval(num, 1j * nu) / np.polyval(den, 1j * nu)
            h = np.abs(np.sinc(nu * T / (2 * np.pi)))
            assert np.sum(np.abs(g) * h) <= loop.sampled.tail
