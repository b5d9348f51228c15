"""The GA's internal L1 fitness (compiled recurrences) against a direct numpy evaluation."""

import numpy as np
import pytest

from studio.plant.realisation import block_realisation
from studio.plant.transfer import TransferFunction
from studio.reduction.fitness import BatchFitness
from studio.reduction.rom import RomParametrisation

HOMS = {
    "real poles": ([2.0, 8.0], [1.0, 7.0, 14.0, 8.0]),
    "resonant": ([1.0, 3.0], np.polymul([1.0, 0.2, 4.0], [1.0, 1.5, 0.5])),
    "triple pole": ([1.0], [1.0, 3.0, 3.0, 1.0]),
}


def direct_l1(f: BatchFitness, genes: np.ndarray) -> np.ndarray:
    """Trapezoid of |g_hom - sum_i r_i exp(p_i t)| on the same grid, plus the same tail bound."""
    with np.errstate(all="ignore"):
        poles, residues = f.rom.poles_residues(genes)
        g_rom = np.einsum("ni,nit->nt", residues, np.exp(poles[:, :, None] * f.t[None, None, :])).real
        body = np.trapezoid(np.abs(f.g_hom[None, :] - g_rom), f.t, axis=1)
        decay = -poles.real
        return body + np.sum(np.abs(residues) * np.exp(-decay * f.t[-1]) / decay, axis=1)


@pytest.mark.parametrize("compiled", [True, False], ids=["numba", "numpy"])
@pytest.mark.parametrize("hom", HOMS)
@pytest.mark.parametrize("order", [1, 2, 3, 4, 5])
def test_l1_fitness_equals_direct_evaluation(hom, order, compiled):
    num, den = HOMS[hom]
    bm = block_realisation(TransferFunction.from_coefficients(num, den))
    param = RomParametrisation(order)
    f = BatchFitness.build(bm, param, "l1", evaluations=None if compiled else 100)
    assert f.compiled is compiled
    rng = np.random.default_rng(order)
    genes = np.column_stack([rng.uniform(-2, 2, (64, order)), rng.normal(0, 2, (64, order))])
    got, want = f(genes), direct_l1(f, genes)
    ok = np.isfinite(want)
    assert ok.sum() > 40
    np.testing.assert_allclose(got[ok], want[ok], rtol=1e-9)
    assert np.all(np.isinf(got[~ok]))


def test_l1_fitness_repeated_rom_pole_scores_inf():
    """c1^2 = 4 c0: the partial-fraction residues are infinite; such an individual never wins."""
    bm = block_realisation(TransferFunction.from_coefficients([1.0], [1.0, 3.0, 2.0]))
    f = BatchFitness.build(bm, RomParametrisation(2), "l1")
    genes = np.array([[np.log(2.0), np.log(1.0), 0.0, 1.0], [np.log(3.0), np.log(2.0), 0.0, 1.0]])
    got = f(genes)
    assert np.isinf(got[0]) and got[1] < 1e-6


def test_the_two_l1_kernels_agree_to_rounding():
    """The numpy twin steps the compiled kernel's recurrences in the same order."""
    from dataclasses import replace

    bm = block_realisation(TransferFunction.from_coefficients(*HOMS["resonant"]))
    f = BatchFitness.build(bm, RomParametrisation(3), "l1")
    genes = np.column_stack([np.random.default_rng(5).uniform(-2, 2, (200, 3)), np.ones((200, 3))])
    a, b = f(genes), replace(f, compiled=False)(genes)
    ok = np.isfinite(a)
    np.testing.assert_allclose(b[ok], a[ok], rtol=1e-13)


def test_a_short_run_is_not_compiled():
    from studio.reduction.recurrences import COMPILE_BREAK_EVEN

    bm = block_realisation(TransferFunction.from_coefficients(*HOMS["real poles"]))
    assert not BatchFitness.build(bm, RomParametrisation(1), "l1", evaluations=COMPILE_BREAK_EVEN).compiled
    assert BatchFitness.build(bm, RomParametrisation(1), "l1", evaluations=COMPILE_BREAK_EVEN + 1).compiled
