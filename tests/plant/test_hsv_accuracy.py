"""Hankel singular values to their accuracy (issue 27's wrong numbers and false alarms), against
Gramians of the modal realisation in 50-digit arithmetic (mpmath): P_ij = -b_i b_j^*/(λ_i + λ_j^*),
Q_ij = -c_i^* c_j/(λ_i^* + λ_j), σ_i² = eig(PQ), the poles the exact roots of the plant as given."""

import mpmath as mp
import numpy as np
import pytest
import scipy.signal

from studio import cli
from studio.plant.analysis import analyse_hom
from studio.plant.transfer import TransferFunction
from tests.conftest import write_problem


def reference_hsv(poles, residues, dps=50) -> np.ndarray:
    mp.mp.dps = dps
    lam, c = [mp.mpc(p) for p in poles], [mp.mpc(r) for r in residues]
    n = len(lam)
    P, Q = mp.matrix(n, n), mp.matrix(n, n)
    for i in range(n):
        for j in range(n):
            P[i, j] = -1 / (lam[i] + mp.conj(lam[j]))
            Q[i, j] = -mp.conj(c[i]) * c[j] / (mp.conj(lam[i]) + lam[j])
    values = mp.eig(P * Q)[0]
    return np.array(sorted((float(mp.sqrt(abs(v))) for v in values), reverse=True))


def zpk_reference(zeros, poles, gain):
    """Residues of gain·prod(s - z)/prod(s - p) at its (distinct) poles, in high precision."""
    mp.mp.dps = 50
    residues = []
    for i, p in enumerate(poles):
        value = mp.mpf(gain)
        for z in zeros:
            value *= mp.mpc(p) - mp.mpc(z)
        for j, q in enumerate(poles):
            if j != i:
                value /= mp.mpc(p) - mp.mpc(q)
        residues.append(value)
    return reference_hsv(poles, residues)


def horner(coefficients, x):
    """A polynomial (descending powers) at x, in mpmath."""
    value = mp.mpf(0)
    for c in coefficients:
        value = value * x + c
    return value


def coefficients_reference(num, den):
    """The same for a plant given by its coefficients: the roots of the float polynomial itself."""
    mp.mp.dps = 50
    d = [mp.mpf(float(x)) for x in den]
    roots = _roots(d)
    derivative = [x * (len(d) - 1 - i) for i, x in enumerate(d[:-1])]
    residues = [horner([mp.mpf(float(x)) for x in num], r) / horner(derivative, r) for r in roots]
    return reference_hsv(roots, residues)


def _roots(d):
    """The roots of a polynomial (descending, mpmath numbers): eigenvalues of its companion matrix
    at 50 digits, each polished by Newton's method on the polynomial itself."""
    n = len(d) - 1
    companion = mp.matrix(n, n)
    for j in range(n):
        companion[0, j] = -d[j + 1] / d[0]
    for i in range(1, n):
        companion[i, i - 1] = 1
    derivative = [x * (n - i) for i, x in enumerate(d[:-1])]
    roots = []
    for r in mp.eig(companion)[0]:
        for _ in range(20):
            r = r - horner(d, r) / horner(derivative, r)
        roots.append(r)
    return roots


def assert_accurate(hsv, reference, floor=1e-14):
    """Each HSV to 1e-6 of itself, down to ``floor`` of the largest (below it, eps decides)."""
    assert hsv.size == reference.size
    for value, exact in zip(hsv, reference):
        if exact > floor * reference[0]:
            assert value == pytest.approx(exact, rel=1e-6)


DECADES = [-(10.0**k) for k in range(-4, 7)]


def test_a_pole_per_decade_given_by_coefficients():
    num, den = [float(np.prod(np.abs(DECADES)))], np.poly(DECADES)
    a = analyse_hom(TransferFunction.from_coefficients(num, den))
    assert a.unstable_order == 0 and a.stable
    assert_accurate(a.hankel_singular_values, coefficients_reference(num, den))
    assert all(c.passed for c in a.checks if c.name == "hsv_two_methods")


@pytest.mark.parametrize("given", ["zpk", "coefficients"])
def test_a_near_cancellation_keeps_its_small_hsv(given):
    # a zero at -1.0000001 against the pole at -1: sigma_4 is about 2e-9 of the largest, not rounding
    zeros, poles, gain = [-1.0000001], [-1.0, -2.0, -3.0, -4.0], 24.0
    if given == "zpk":
        g = TransferFunction.from_zpk(zeros, poles, gain)
        reference = zpk_reference(zeros, poles, gain)
    else:
        num, den = gain * np.poly(zeros), np.poly(poles)
        g = TransferFunction.from_coefficients(num, den)
        reference = coefficients_reference(num, den)
    hsv = analyse_hom(g).hankel_singular_values
    assert reference[3] > 1e-9 * reference[0]
    assert_accurate(hsv, reference)


def test_a_20th_order_chebyshev_cascade_passes_its_own_check():
    z, p, k = scipy.signal.cheb1ap(20, 1.0)
    a = analyse_hom(TransferFunction.from_zpk(z, p, float(k)))
    assert_accurate(a.hankel_singular_values, zpk_reference(list(z), list(p), float(k)))
    check = next(c for c in a.checks if c.name == "hsv_two_methods")
    assert check.passed and check.value < 1e-9


def test_a_subnormal_coefficient_is_refused_with_its_key(tmp_path, capsys):
    text = "name: t\nplant:\n  transfer_function: {num: [1.0], den: [1.0, 5.0e-324]}\nreduction: {order: 1}\n"
    assert cli.main(["solve", str(write_problem(tmp_path, text)), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert "plant.transfer_function.den[1]" in err and "subnormal" in err and "5e-324" in err
    assert len(err.splitlines()) == 1 and not (tmp_path / "o").exists()
