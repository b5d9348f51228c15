"""The reduction stage end to end, with small GA budgets."""

import numpy as np
import pytest
import scipy.optimize

from studio.plant import TransferFunction, analyse_hom
from studio.problem import load_problem
from studio.problem.schema import ReductionSpec
from studio.reduction import reduce_model
from studio.reduction.rom import RomParametrisation
from studio.reduction.target import error_norms
from studio.workflows.check import prepare_plant
from tests.conftest import PROBLEMS

SMALL_GA = {"population": 60, "generations": 80, "elite": 4, "stall_generations": 80}


def small(problem_name: str, **changes):
    problem = load_problem(PROBLEMS / f"{problem_name}.yaml")
    data = problem.reduction.model_dump()
    data["ga"] = {**data["ga"], **SMALL_GA}
    data.update(changes)
    plant, hom = prepare_plant(problem)
    return plant.hom, hom, ReductionSpec.model_validate(data)


@pytest.fixture(scope="module")
def antiroll():
    hom_tf, hom, spec = small("antiroll_bar")
    return hom_tf, reduce_model(hom_tf, hom.hankel_singular_values, spec)


def test_hybrid_is_no_worse_than_ga(antiroll):
    _, r = antiroll
    assert r.hybrid.error <= r.ga.error
    assert r.refinement.success, r.refinement.status


def test_hybrid_beats_the_paper_and_balanced_truncation(antiroll):
    _, r = antiroll
    assert r.hybrid.error < r.baselines["paper"].error
    assert r.hybrid.error < r.baselines["balanced_truncation"].error
    assert r.hybrid.error < 4.7147225  # even the paper's printed (trapezoid) figure


def test_hybrid_is_a_local_minimum_of_the_accurate_l1(antiroll):
    """An independent optimiser (Nelder-Mead on the accurate L1) cannot improve it by 1e-7."""
    hom_tf, r = antiroll
    param = RomParametrisation(2)
    f = lambda g: error_norms(hom_tf, param.transfer_function(g)).l1  # noqa: E731
    start = param.from_transfer_function(r.hybrid.tf)
    polished = scipy.optimize.minimize(
        f, start, method="Nelder-Mead", options={"xatol": 1e-9, "fatol": 1e-12, "maxfev": 600}
    )
    assert (r.hybrid.error - polished.fun) / r.hybrid.error < 1e-7


def test_error_is_the_accurate_value(antiroll):
    hom_tf, r = antiroll
    assert r.hybrid.error == pytest.approx(error_norms(hom_tf, r.hybrid.tf).l1, rel=1e-12)


def test_lower_bound_and_gap(antiroll):
    hom_tf, r = antiroll
    sigma3 = analyse_hom(hom_tf).hankel_singular_values[2]
    assert r.lower_bound == pytest.approx(sigma3)
    assert r.lower_bound <= r.norms["hybrid"].hinf <= r.hybrid.error
    assert r.gap == pytest.approx((r.hybrid.error - sigma3) / sigma3)


def test_roms_are_stable(antiroll):
    _, r = antiroll
    for model in (r.ga, r.hybrid, *r.baselines.values()):
        assert np.all(model.tf.poles().real < 0)


def test_same_seed_same_reduction():
    hom_tf, hom, spec = small("antiroll_bar")
    a = reduce_model(hom_tf, hom.hankel_singular_values, spec)
    b = reduce_model(hom_tf, hom.hankel_singular_values, spec)
    np.testing.assert_array_equal(a.ga.tf.num, b.ga.tf.num)
    np.testing.assert_array_equal(a.hybrid.tf.den, b.hybrid.tf.den)
    np.testing.assert_array_equal(a.ga_run.history_best, b.ga_run.history_best)


def test_match_dc_gain():
    hom_tf, hom, spec = small("antiroll_bar", match_dc_gain=True)
    r = reduce_model(hom_tf, hom.hankel_singular_values, spec)
    assert r.hybrid.tf.dc_gain == pytest.approx(hom_tf.dc_gain, rel=1e-10)
    assert r.ga.tf.dc_gain == pytest.approx(hom_tf.dc_gain, rel=1e-10)
    assert abs(r.norms["hybrid"].steady_state_error) < 1e-9


def test_refinement_disabled_uses_the_ga_rom():
    hom_tf, hom, spec = small("antiroll_bar", refine={"enabled": False})
    r = reduce_model(hom_tf, hom.hankel_singular_values, spec)
    assert r.hybrid is None and r.rom_name == "ga" and r.rom is r.ga.tf


def test_ipopt_failure_keeps_the_ga_result_and_says_so():
    hom_tf, hom, spec = small("hutton_friedland4", refine={"enabled": True, "max_iterations": 1})
    r = reduce_model(hom_tf, hom.hankel_singular_values, spec)
    assert not r.refinement.success
    assert r.hybrid.error <= r.ga.error
    assert any("IPOPT returned" in note for note in r.notes)


@pytest.mark.parametrize("name", ["shamash8", "hutton_friedland4", "routh_ks3", "nmp_resonant4"])
def test_literature_problems(name):
    hom_tf, hom, spec = small(name)
    r = reduce_model(hom_tf, hom.hankel_singular_values, spec)
    assert r.hybrid.error <= r.ga.error
    # no worse than balanced truncation or any published model, by the same accurate measure
    for baseline in r.baselines.values():
        assert r.hybrid.error <= baseline.error * (1 + 1e-9)
    for info in r.published.values():
        if info["error"] is not None and info["criterion"] == r.criterion:
            assert r.hybrid.error <= info["error"] * (1 + 1e-3)


def _moments(num, den, k):
    """Taylor coefficients of num/den about s = 0 (ascending), by long division."""
    a, b = np.asarray(den, float)[::-1], np.zeros(k)
    b[: len(num)] = np.asarray(num, float)[::-1][:k]
    c = np.zeros(k)
    for i in range(k):
        c[i] = (b[i] - sum(a[j] * c[i - j] for j in range(1, min(i, a.size - 1) + 1))) / a[0]
    return c


def test_published_pade_models_are_what_their_method_gives():
    """The literature ROMs carried in the problem files, recomputed by their methods."""
    sh = load_problem(PROBLEMS / "shamash8.yaml")
    c = _moments(sh.plant.transfer_function.num, sh.plant.transfer_function.den, 2)
    # Shamash: denominator (s+1)(s+2) kept, numerator from the first two moments
    np.testing.assert_allclose(sh.reduction.published["shamash_pade"].num, [2 * c[1] + 3 * c[0], 2 * c[0]], rtol=1e-4)
    hf = load_problem(PROBLEMS / "hutton_friedland4.yaml")
    pade = hf.reduction.published["pade"]
    ours = _moments(pade.num, pade.den, 4)
    theirs = _moments(hf.plant.transfer_function.num, hf.plant.transfer_function.den, 4)
    np.testing.assert_allclose(ours, theirs, rtol=1e-5)


def test_published_routh_model_keeps_the_steady_state():
    """Routh approximants preserve G(0) (Krishnamurthy & Seshadri 1976): a check on the carried
    coefficients, independent of studio: 1.143/2.857 against 2/5."""
    p = load_problem(PROBLEMS / "routh_ks3.yaml")
    routh = p.reduction.published["routh"]
    assert routh.num[-1] / routh.den[-1] == pytest.approx(
        p.plant.transfer_function.num[-1] / p.plant.transfer_function.den[-1], rel=1e-3
    )
    assert np.all(np.roots(routh.den).real < 0)


def test_repeated_hom_poles_reduce():
    # (s + 1)^-3 to first order: the hybrid's L1 against an independent scipy quad of
    # t^2 exp(-t)/2 - b exp(-a t)
    g = TransferFunction.from_coefficients([1.0], [1.0, 3.0, 3.0, 1.0])
    r = reduce_model(g, None, ReductionSpec(order=1, ga=SMALL_GA))
    b, a = r.hybrid.tf.num[-1], r.hybrid.tf.den[-1]
    import scipy.integrate

    reference = scipy.integrate.quad(
        lambda t: abs(t * t * np.exp(-t) / 2 - b * np.exp(-a * t)), 0, 200, limit=400, points=[0.5, 1, 2, 4, 8]
    )[0]
    assert r.hybrid.error == pytest.approx(reference, rel=1e-7)
    assert r.hybrid.error <= r.baselines["balanced_truncation"].error * (1 + 1e-9)
