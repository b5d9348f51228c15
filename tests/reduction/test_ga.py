"""The genetic algorithm: MATLAB semantics, determinism, convergence."""

import numpy as np
import pytest

from studio.problem.schema import GASettings
from studio.reduction.ga import _select, run_ga


def sphere(x):
    return np.sum((x - 0.3) ** 2, axis=1)


RANGE = (-np.ones(3), np.ones(3))


def test_same_seed_same_result():
    s = GASettings(population=40, generations=50, elite=2)
    a = run_ga(sphere, RANGE, s, np.random.default_rng(7))
    b = run_ga(sphere, RANGE, s, np.random.default_rng(7))
    np.testing.assert_array_equal(a.best, b.best)
    np.testing.assert_array_equal(a.history_best, b.history_best)
    c = run_ga(sphere, RANGE, s, np.random.default_rng(8))
    assert not np.array_equal(a.best, c.best)


@pytest.mark.parametrize("selection", ["roulette", "stochastic_uniform", "tournament"])
def test_converges_on_a_sphere(selection):
    s = GASettings(population=60, generations=150, elite=3, selection=selection)
    res = run_ga(sphere, RANGE, s, np.random.default_rng(1))
    assert res.best_fitness < 1e-4
    np.testing.assert_allclose(res.best, 0.3, atol=0.02)


def test_elitism_never_loses_the_best():
    res = run_ga(sphere, RANGE, GASettings(population=30, generations=80, elite=2), np.random.default_rng(2))
    assert np.all(np.diff(res.history_best) <= 0)
    assert np.all(res.history_mean >= res.history_best)


def test_evaluation_count_follows_matlab():
    s = GASettings(population=50, generations=20, elite=5, stall_generations=1000)
    res = run_ga(sphere, RANGE, s, np.random.default_rng(3))
    assert res.generations == 20
    assert res.evaluations == 50 + 20 * (50 - 5)  # elites are not re-evaluated
    assert res.history_best.size == 21


def test_stall_generations_stop_the_run():
    flat = lambda x: np.ones(x.shape[0])  # noqa: E731 - nothing ever improves
    res = run_ga(
        flat, RANGE, GASettings(population=20, generations=500, elite=2, stall_generations=10), np.random.default_rng(4)
    )
    assert res.stop_reason == "stall generations"
    assert res.generations == 10


def test_nan_fitness_never_wins():
    def nasty(x):
        f = sphere(x)
        f[x[:, 0] < -0.5] = np.nan
        return f

    res = run_ga(nasty, RANGE, GASettings(population=30, generations=40, elite=2), np.random.default_rng(5))
    assert np.isfinite(res.best_fitness)


def test_selection_follows_expectations():
    rng = np.random.default_rng(0)
    expectation = np.array([3.0, 1.0, 0.0, 0.0])
    s = GASettings(selection="stochastic_uniform")
    picks = _select(expectation, 4, s, rng)
    assert sorted(picks.tolist()) == [0, 0, 0, 1]  # stochastic uniform is exact for integer expectations
    roulette = _select(expectation, 40_000, GASettings(), rng)
    assert np.mean(roulette == 0) == pytest.approx(0.75, abs=0.01)
    assert not np.any(roulette >= 2)
