"""Soundness on random families: every enclosure holds the values studio's own ZOH (matrix
exponentials, an independent algorithm) gives at points inside its cell, and no plant of a grid
over the box goes below a certified modulus or delay margin."""

import numpy as np
import pytest

import studio
from studio.control import polynomials as poly
from studio.plant.build import build_plant
from studio.plant.discretise import zoh
from studio.robustness.branch import Cell, minimise
from studio.robustness.family import plant_family
from studio.robustness.objectives import Budget, loop_of, modulus_at, modulus_bounds
from studio.robustness.stage import delay_margin
from studio.uncertainty.parameters import perturbed_problem
from tests.robustness.delay_reference import least_crossover_delay

T = 0.1


def random_family(rng: np.random.Generator):
    """A stable first- or second-order plant with two uncertain coefficients, and an RST loop
    (an integrator and a random R) that is stable at the nominal plant."""
    if rng.random() < 0.5:
        den = [1.0, float(rng.uniform(0.3, 3.0))]
        num = [float(rng.uniform(0.5, 2.0))]
        names = ["num[0]", "den[1]"]
    else:
        w, zeta = rng.uniform(0.5, 4.0), rng.uniform(0.1, 0.9)
        den = [1.0, float(2 * zeta * w), float(w * w)]
        num = [float(rng.uniform(0.5, 2.0) * w * w)]
        names = ["den[1]", "den[2]"]
    parameters = {n: {"relative": float(rng.uniform(0.05, 0.3))} for n in names}
    problem = studio.parse_problem(
        {"name": "r", "plant": {"transfer_function": {"num": num, "den": den}},
         "control": {"sampling_time": T, "designs": {"c": {"type": "given", "model": "hom", "R": [1.0], "S": [1.0]}}},
         "uncertainty": {"parameters": parameters}}
    )  # fmt: skip
    A, B = poly.plant_polynomials(zoh(build_plant(problem.plant).hom, T, 0.0, keep_coefficients=True))
    S = np.array([1.0, -1.0])
    while True:  # a random PI that stabilises the nominal plant (its closed-loop roots)
        gain = rng.uniform(0.05, 0.6) / (num[0] / den[-1])
        R = np.array([gain, -gain * rng.uniform(0.5, 0.95)])
        if np.max(np.abs(poly.roots_z(poly.add(poly.mul(A, S), poly.mul(B, R))))) < 0.999:
            return problem, R, S


def zoh_return_difference(problem, names, point, R, S, w):
    """(|N/S|, |R/N|) of the plant at ``point`` from studio's state-space ZOH, at frequencies ``w``."""
    plant = build_plant(perturbed_problem(problem, dict(zip(names, map(float, point)))).plant)
    gd = zoh(plant.hom, T, plant.delay)
    z = np.exp(1j * w * T)
    g = gd(z)
    s_value, r_value = np.polyval(S[::-1], 1 / z), np.polyval(R[::-1], 1 / z)
    n = s_value + g * r_value
    return np.abs(n / s_value), np.abs(r_value / n)


def family_loop(seed: int):
    """A random family, its box, its loop, and the rest of its random stream."""
    rng = np.random.default_rng(seed)
    problem, R, S = random_family(rng)
    family = plant_family(problem)
    return problem, R, S, family.box, loop_of(family, family.box, R, S, 0, T), rng


@pytest.mark.parametrize("seed", range(20))
def test_every_enclosure_holds_the_state_space_values_inside_its_cell(seed):
    problem, R, S, box, loop, rng = family_loop(1000 + seed)
    for _ in range(6):
        width = (box.upper - box.lower) * 10 ** rng.uniform(-3, 0, box.lower.size)
        lower = box.lower + rng.random(box.lower.size) * (box.upper - box.lower - width)
        w_width = 10 ** rng.uniform(-3, 0.5)
        w_lower = rng.uniform(0.0, np.pi / T - w_width)
        cell = Cell(lower, lower + width, w_lower, w_lower + w_width)
        enclosure = loop.enclose(cell)
        low, high = enclosure.modulus_margin()
        sup_low, sup_high = enclosure.sup()
        w = np.linspace(cell.w_lower, cell.w_upper, 7)
        for corner in range(4):
            point = lower + width * np.array([(corner >> i) & 1 for i in range(box.lower.size)]) * (1 - 1e-12)
            margin, sup = zoh_return_difference(problem, box.names, point, R, S, w)
            slack = 1e-8  # the state-space ZOH's own accuracy
            assert np.all(margin >= low * (1 - slack)) and np.all(margin <= high * (1 + slack))
            assert np.all(sup >= sup_low * (1 - slack)) and np.all(sup <= sup_high * (1 + slack))


def zoh_delay_margin(problem, names, point, R, S) -> float:
    """The least PM/ω over the gain crossovers of the plant at ``point``, from studio's
    state-space ZOH, crossovers bracketed on a dense grid and refined by root finding."""
    plant = build_plant(perturbed_problem(problem, dict(zip(names, map(float, point)))).plant)
    gd = zoh(plant.hom, T, plant.delay)

    def loop(w):
        z = np.exp(1j * np.asarray(w) * T)
        return gd(z) * np.polyval(R[::-1], 1 / z) / np.polyval(S[::-1], 1 / z)

    return least_crossover_delay(loop, np.pi / T, 3000)


@pytest.mark.parametrize("seed", range(2))  # 30 more families below, by another ZOH
def test_no_plant_of_a_grid_goes_below_the_certified_modulus_and_delay_margins(seed):
    problem, R, S, box, loop, _ = family_loop(2000 + seed)
    m = minimise(loop, box, modulus_bounds, modulus_at, 0.05, 4000, 5, (0.0, np.pi / T))
    delay, _ = delay_margin(loop, box, True, Budget(tolerance=0.05, max_boxes=4000, max_seconds=5), None, [])
    w = np.linspace(1e-4, np.pi / T, 1500)
    grid = np.stack(np.meshgrid(*[np.linspace(lo, hi, 12) for lo, hi in zip(box.lower, box.upper)]), -1).reshape(-1, 2)
    values = [np.min(zoh_return_difference(problem, box.names, point, R, S, w)[0]) for point in grid]
    assert min(values) >= m.lower * (1 - 1e-8)
    assert m.attained >= m.lower
    delays = [zoh_delay_margin(problem, box.names, point, R, S) for point in grid[::7]]
    assert min(delays) >= delay.lower * (1 - 1e-8)
    assert delay.upper >= delay.lower
    # the attained delay margin is a crossover of the critical plant: that plant's own margin is at most it
    assert zoh_delay_margin(problem, box.names, list(delay.critical.parameters.values()), R, S) <= delay.upper * (
        1 + 1e-6
    )


@pytest.mark.parametrize("tenth", range(3))  # ten families each: the three run side by side on the workers
def test_thirty_random_families_on_dense_grids_never_go_below_a_certified_bound(tenth):
    """benchmarks/soundness.py in a quick mode (its full run: 30 families, >= 10^5 plants, 10^4
    frequencies): a small budget (60 boxes a search: the boxes bind, not
    the clock) gives loose bounds, which must hold all the same."""
    from benchmarks.soundness import check, random_family, violations

    rng = np.random.default_rng(5)  # the 30 families of run(30, seed=5), ten of them here
    families = [random_family(rng) for _ in range(30)][10 * tenth : 10 * tenth + 10]
    results = [check(f, grid=10, frequencies=600, tolerance=0.1, max_seconds=60, max_boxes=60) for f in families]
    assert [violations(r) for r in results] == [[]] * 10
    proved = [r for r in results if r["stable_over_box"]]  # at this budget some boxes are left unproved (bound 0)
    assert len(proved) >= 6 and all(r["certified_modulus"] > 0 for r in proved)
    assert (
        sum(r["certified_delay"] is not None and r["certified_delay"] > 0 for r in proved) >= 3
    )  # delay needs more boxes


def second_order_seeds(count: int) -> list[int]:
    """The first ``count`` seeds from 4000 whose random family is second order (relative degree
    2: the batched enclosures cover its loop)."""
    seeds = []
    for seed in range(4000, 4100):
        if np.random.default_rng(seed).random() >= 0.5:  # random_family's first draw: a second-order plant
            seeds.append(seed)
        if len(seeds) == count:
            return seeds
    raise AssertionError("too few second-order families")


@pytest.mark.parametrize("seed", second_order_seeds(3))
def test_no_plant_of_a_grid_goes_below_the_batched_delay_margin(seed):
    """The batched Δτ search's certified bound against the state-space ZOH's delay margins
    (crossovers on a dense grid, refined by root finding) of 36 plants of the box and of its
    critical plant."""
    from studio.robustness.batch import batchable
    from studio.robustness.modulus import minimise_delay

    problem, R, S, box, loop, _ = family_loop(seed)
    assert batchable(loop)
    m = minimise_delay(loop, box, 0.05, 4000, 60, (0.0, np.pi / T))
    assert m.reached and 0 < m.lower <= m.attained < np.inf  # each of these loops has a crossover
    grid = np.stack(np.meshgrid(*[np.linspace(lo, hi, 6) for lo, hi in zip(box.lower, box.upper)]), -1).reshape(-1, 2)
    delays = [zoh_delay_margin(problem, box.names, point, R, S) for point in grid]
    assert min(delays) >= m.lower * (1 - 1e-8)
    assert zoh_delay_margin(problem, box.names, m.parameters, R, S) <= m.attained * (1 + 1e-6)
