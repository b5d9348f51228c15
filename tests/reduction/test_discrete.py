"""Discrete-time plants and their reduction, on a corpus of the kinds of model identification gives.

Every reference here is computed independently of studio: ZOH by scipy's ``cont2discrete``,
Hankel singular values from the Gramians solved in 40-digit arithmetic (mpmath), impulse responses
by the filter recursion in exact rational arithmetic,
closed forms for first-order plants, and each ROM's errors re-evaluated on the impulse-response
sequence by ``scipy.signal.lfilter`` and on a dense grid of the unit circle.
"""

from __future__ import annotations

from fractions import Fraction

import flint
import mpmath
import numpy as np
import pytest
import scipy.linalg
import scipy.signal

import studio
from studio.plant.discrete import discrete_from_polynomials, discrete_from_state_space, discrete_split
from studio.plant.discrete_analysis import analyse_discrete
from studio.problem.schema import ReductionSpec
from studio.reduction.discrete_stage import reduce_discrete

EQ5 = (
    [1.135e4, 1.135e7, 1.897e9, 1.897e12],
    [1, 122.1, 2.175e5, 2.421e7, 8.836e8, 4.288e9, 1.046e11, 1.167e11, 3.271e10],
)
SMALL_GA = {"population": 40, "generations": 30, "elite": 2, "seed": 1}


def zoh_q(num, den, ts):
    """B(q^-1), A(q^-1) of the ZOH of num/den by scipy (descending z, padded: ascending q^-1)."""
    b, a, _ = scipy.signal.cont2discrete((num, den), ts, method="zoh")
    b = np.ravel(b)
    return list(np.pad(b, (len(a) - b.size, 0))), list(a)


def poly_of_roots(roots):
    return list(np.real(np.poly(roots)))


def _corpus():
    rng = np.random.default_rng(7)
    c = {}
    c["antiroll_zoh_0.1"] = (*zoh_q(*EQ5, 0.1), 0)
    c["antiroll_zoh_0.02"] = (*zoh_q(*EQ5, 0.02), 0)
    c["resonant4_zoh_0.05"] = (*zoh_q([4.0, 1.0], np.polymul([1, 0.1, 4], [1, 3, 2]), 0.05), 0)
    c["resonant4_zoh_0.5"] = (*zoh_q([4.0, 1.0], np.polymul([1, 0.1, 4], [1, 3, 2]), 0.5), 0)
    c["arx_delay2"] = ([0, 0, 0.2, 0.1, -0.05], poly_of_roots([0.9, 0.7, 0.5 + 0.3j, 0.5 - 0.3j]), 0)
    c["arx_delay_key3"] = ([0.0, 0.3, 0.2], poly_of_roots([0.85, -0.6, 0.4]), 3)
    c["light_near_one"] = ([0, 1e-4, 1e-4], poly_of_roots([0.999 * np.exp(0.02j), 0.999 * np.exp(-0.02j), 0.95]), 0)
    c["clustered"] = ([0, 0.1, 0.05, 0.01], poly_of_roots([0.9, 0.9, 0.9, 0.85]), 0)
    c["integrator"] = ([0, 0.1, 0.05], poly_of_roots([1.0, 0.7, 0.5]), 0)
    c["unstable"] = ([0, 0.5, 0.2, 0.1], poly_of_roots([1.2, 0.6, 0.3]), 0)
    c["fir"] = ([0, 1.0, 0.5, 0.25, 0.125], [1.0], 0)
    c["feedthrough"] = ([0.5, 0.2, 0.1], poly_of_roots([0.8, -0.5]), 0)
    c["negative_poles"] = ([0, 0.3, 0.1, 0.05], poly_of_roots([-0.8, 0.6, 0.3]), 0)
    c["non_monic"] = ([0, 0.4, 0.2], list(2 * np.array(poly_of_roots([0.9, 0.5]))), 0)
    c["random8"] = ([0, *rng.normal(size=5)], poly_of_roots(rng.uniform(0.3, 0.97, 8)), 0)
    return c


CORPUS = _corpus()


def plant_of(name):
    B, A, d = CORPUS[name]
    return discrete_from_polynomials(B, A, d, 0.1)


def independent_hsv(B, A, delay):
    """HSV of the rational part (the whole-sample delay in front of it is not a state: every ROM keeps
    it exactly, as MATLAB's hsvd leaves an input delay out), in 40-digit arithmetic (mpmath): the
    Gramians of the companion form by the Kronecker form of P = A P A' + B B', then sqrt(eig(P Q))."""
    b = np.asarray(B, float)
    lead = int(np.argmax(b != 0))
    if lead + delay:  # q^-(d + lead) B'/A = q^-(d + lead - 1) (q^-1 B'/A): the last factor is the rational part
        b = np.concatenate([[0.0], b[lead:]])
    with mpmath.workdps(40):
        a = [mpmath.mpf(x) / mpmath.mpf(A[0]) for x in A]
        bb = [mpmath.mpf(x) / mpmath.mpf(A[0]) for x in b]
        n = max(len(a), len(bb)) - 1
        a, bb = a + [0] * (n + 1 - len(a)), bb + [0] * (n + 1 - len(bb))
        Am = mpmath.zeros(n, n)  # controllable companion of (bb/a) - bb[0]
        for j in range(n):
            Am[0, j] = -a[j + 1]
        for i in range(1, n):
            Am[i, i - 1] = 1
        Bm = mpmath.zeros(n, 1)
        Bm[0] = 1
        Cm = mpmath.matrix([[bb[j + 1] - bb[0] * a[j + 1] for j in range(n)]])
        P = _kron_lyapunov(Am, Bm * Bm.T, n)
        Q = _kron_lyapunov(Am.T, Cm.T * Cm, n)
        ev = mpmath.eig(P * Q)[0]
        return np.sort([float(mpmath.sqrt(abs(mpmath.re(e)))) for e in ev])[::-1]


def _kron_lyapunov(A, M, n):
    """X = A X A' + M: (I - A (x) A) vec X = vec M, solved in python-flint's ball arithmetic in
    60 digits from the 40-digit entries (every entry of X checked to 1e-30 of the largest)."""
    previous = flint.ctx.dps
    flint.ctx.dps = 60
    try:
        a = [[flint.arb(mpmath.nstr(A[i, k], 45)) for k in range(n)] for i in range(n)]
        K = [[(1 if (i, j) == (k, m) else 0) - a[i][k] * a[j][m] for k in range(n) for m in range(n)]
             for i in range(n) for j in range(n)]  # fmt: skip
        rhs = [[flint.arb(mpmath.nstr(M[i, j], 45))] for i in range(n) for j in range(n)]
        x = flint.arb_mat(K).solve(flint.arb_mat(rhs))
        entries = [x[r, 0] for r in range(n * n)]
        scale = max(abs(float(e.mid())) for e in entries)
        assert all(float(e.rad()) <= 1e-30 * scale for e in entries)
        values = [mpmath.mpf(e.mid().str(45, radius=False)) for e in entries]
    finally:
        flint.ctx.dps = previous
    return mpmath.matrix([[values[i * n + j] for j in range(n)] for i in range(n)])


def sequence(num, den, n, delay=0):
    """h_0 ... h_{n-1} of (q^-delay) num/den, ascending powers of q^-1, by lfilter."""
    x = np.zeros(n)
    x[0] = 1.0
    h = scipy.signal.lfilter(num, den, x)
    return np.concatenate([np.zeros(delay), h])[:n]


def test_the_corpus_has_fifteen_plants():
    assert len(CORPUS) >= 15


def exact_sequence(B, A, n, delay=0):
    """h_0 ... h_{n-1} by the filter recursion in exact rational arithmetic on the given doubles."""
    b, a = [Fraction(x) for x in B], [Fraction(x) for x in A]
    y: list[Fraction] = []
    for k in range(n):
        acc = (b[k] if k < len(b) else 0) - sum(a[i] * y[k - i] for i in range(1, len(a)) if k - i >= 0)
        y.append(acc / a[0])
    return np.concatenate([np.zeros(delay), [float(v) for v in y]])[:n]


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_impulse_response_matches_the_exact_recursion(name):
    B, A, d = CORPUS[name]
    g = discrete_from_polynomials(B, A, d, 0.1)
    ref = exact_sequence(B, A, 60, d)
    # 1e-8 of the peak: a 8th-order polynomial of clustered roots costs lfilter itself 1e-9
    assert np.allclose(g.impulse(60), ref, rtol=0, atol=1e-8 * np.max(np.abs(ref)))


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_poles_dc_gain_and_stability(name):
    B, A, d = CORPUS[name]
    a = analyse_discrete(discrete_from_polynomials(B, A, d, 0.1))
    roots = np.roots(np.trim_zeros(np.asarray(A, float), "b")) if len(A) > 1 else np.empty(0)
    outside = int(np.sum(np.abs(roots) >= 1 - 1e-9))
    assert a.unstable_order == outside
    assert a.stable == (outside == 0)
    if a.stable:
        exact = float(sum(map(Fraction, B)) / sum(map(Fraction, A)))
        assert a.dc_gain == pytest.approx(exact, rel=1e-8)
    nonzero = roots[np.abs(roots) > 1e-9]
    for r in nonzero:
        assert np.min(np.abs(a.poles - r)) <= 1e-6 * max(1.0, abs(r))


@pytest.mark.parametrize(
    "name", [n for n in sorted(CORPUS) if n not in ("integrator", "unstable", "antiroll_zoh_0.02")]
)
def test_hsv_against_an_independent_discrete_lyapunov(name):
    B, A, d = CORPUS[name]
    a = analyse_discrete(discrete_from_polynomials(B, A, d, 0.1))
    ref = independent_hsv(B, A, d)
    got = a.hankel_singular_values
    # within studio's own two-method agreement (its accuracy estimate), at least 1e-9 of the largest
    agreement = a.checks[0].value
    assert np.allclose(got, ref[: got.size], rtol=0, atol=max(1e-9, 10 * agreement) * ref[0])
    assert [c.passed for c in a.checks] == [True]


def test_first_order_hsv_is_the_closed_form():
    # b/(z - a): P = 1/(1 - a^2), Q = b^2/(1 - a^2), sigma = |b|/(1 - a^2)
    a = analyse_discrete(discrete_from_polynomials([0.0, 0.3], [1.0, -0.8], 0, 1.0))
    assert a.hankel_singular_values[0] == pytest.approx(0.3 / (1 - 0.64), rel=1e-12)


def test_the_stable_split_keeps_an_integrator_and_an_unstable_pole():
    g = plant_of("integrator")
    s = discrete_split(g.rational)
    assert s.unstable_order == 1 and abs(s.unstable.eigenvalues[0] - 1.0) < 1e-12
    assert discrete_split(plant_of("unstable").rational).unstable_order == 1


def test_a_state_space_plant_is_the_same_plant():
    A = np.array([[0.5, 0.2], [0.0, 0.3]])
    g = discrete_from_state_space(A, np.array([[1.0], [1.0]]), np.array([[1.0, 0.0]]), 0.0, 0.1)
    ref = scipy.signal.dimpulse((A, np.array([[1.0], [1.0]]), np.array([[1.0, 0.0]]), np.zeros((1, 1)), 0.1), n=10)
    assert np.allclose(g.impulse(10), np.ravel(ref[1][0]), atol=1e-14)


def reduced(name, order, criterion="l1"):
    g = plant_of(name)
    a = analyse_discrete(g)
    spec = ReductionSpec(order=order, criterion=criterion, ga=SMALL_GA)
    return g, reduce_discrete(g, a.hankel_singular_values, spec)


REDUCED = [
    ("antiroll_zoh_0.1", 2, "l1"),
    ("antiroll_zoh_0.1", 3, "h2"),
    ("antiroll_zoh_0.1", 2, "hinf"),
    ("resonant4_zoh_0.05", 2, "l1"),
    ("arx_delay2", 2, "l1"),
    ("arx_delay_key3", 1, "h2"),
    ("light_near_one", 2, "hinf"),
    ("clustered", 2, "l1"),
    ("integrator", 2, "l1"),
    ("unstable", 2, "h2"),
    ("feedthrough", 1, "l1"),
    ("negative_poles", 2, "ise"),
    ("random8", 3, "l1"),
]


@pytest.mark.parametrize(("name", "order", "criterion"), REDUCED, ids=lambda x: str(x))
def test_every_rom_error_re_evaluated_independently(name, order, criterion):
    g, r = reduced(name, order, criterion)
    B, A, d = CORPUS[name]
    split = discrete_split(g.rational)
    for key, model in [("ga", r.ga), ("hybrid", r.hybrid), ("balanced_truncation", r.baselines["balanced_truncation"])]:
        rom = model.tf
        assert rom.delay == g.delay and rom.order == order
        num, den = rom.num, rom.den
        assert np.all(num[: g.delay] == 0)  # the delay kept
        if split.unstable_order:  # the unstable part kept exactly: its poles are the ROM's
            for p in split.unstable.eigenvalues:
                assert np.min(np.abs(np.roots(den) - p)) < 1e-8
        norms = r.norms[key]
        if split.unstable_order == 0:  # over studio's horizon, studio's tail bound beyond it
            n = int(round(norms.horizon / 0.1)) + 1 + d
            e = sequence(B, A, n, d) - sequence(num, den, n)
            # 1e-7: two recursions over 10^4 samples of a pole at 0.9975 (modes against the filter)
            assert abs(norms.l1 - np.sum(np.abs(e))) <= 1e-7 * norms.l1 + norms.l1_tail_bound + 1e-12
            assert norms.h2 == pytest.approx(np.sqrt(np.sum(e**2)), rel=1e-6, abs=1e-12)
        # with a pole on the unit circle both responses blow up at it; the parts kept cancel elsewhere
        theta = np.linspace(0.05 if split.unstable_order else 0.0, np.pi, 20001)
        z = np.exp(1j * theta)
        q = 1 / z
        hom_values = np.polyval(np.asarray(B, float)[::-1], q) / np.polyval(np.asarray(A, float)[::-1], q) * q**d
        rom_values = np.polyval(num[::-1], q) / np.polyval(den[::-1], q)
        grid_peak = float(np.max(np.abs(hom_values - rom_values)))
        assert norms.hinf >= grid_peak * (1 - 1e-9)
        if split.unstable_order == 0:
            assert norms.hinf <= grid_peak * 1.01 + 1e-12
    assert r.hybrid.error <= r.ga.error * (1 + 1e-9)
    assert r.hybrid.error <= r.baselines["balanced_truncation"].error * (1 + 1e-9)
    assert not [c for c in r.checks if c.passed is False]


def test_the_lower_bound_is_below_every_error():
    g, r = reduced("antiroll_zoh_0.1", 2, "hinf")
    assert r.lower_bound <= r.hybrid.error <= r.ga.error * (1 + 1e-9)
    a = analyse_discrete(g)
    enns = 2 * np.sum(a.hankel_singular_values[2:])
    assert r.lower_bound <= r.baselines["balanced_truncation"].error <= enns


def test_the_api_reduces_a_discrete_python_control_plant():
    import control

    gd = control.c2d(control.tf(*EQ5), 0.1)
    red = studio.reduce(gd, order=2, ga=SMALL_GA)
    assert red.rom.dt == 0.1
    assert red.error <= red.baselines["balanced_truncation"].error * (1 + 1e-9)
    # the ROM's own impulse response, by python-control (a unit-area pulse: h_k / dt), against the HOM's
    t = np.arange(3000) * 0.1
    _, h = control.impulse_response(gd, t)
    _, hr = control.impulse_response(red.rom, t)
    assert red.error == pytest.approx(0.1 * np.sum(np.abs(h - hr)), rel=1e-6)


def test_the_api_refuses_a_discrete_plant_without_a_sampling_time():
    import control

    with pytest.raises(studio.ProblemError, match="numeric sampling time"):
        studio.reduce(control.tf([1.0], [1.0, -0.5], True), order=1)


def test_a_discrete_state_space_through_the_api():
    import control

    sys = control.ss(np.diag([0.9, 0.5, -0.3]), [[1.0], [1.0], [1.0]], [[1.0, 0.5, 0.2]], [[0.0]], 0.1)
    red = studio.reduce(sys, order=2, ga=SMALL_GA)
    assert red.rom.dt == 0.1 and red.order == 2


def order40():
    """A 40-state discrete model (20 lightly to well damped pairs, |z| <= 0.8) in a random basis."""
    rng = np.random.default_rng(40)
    A = np.zeros((40, 40))
    for i in range(20):
        r, phi = rng.uniform(0.2, 0.8), rng.uniform(0.05, np.pi - 0.05)
        A[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = r * np.array(
            [[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]]
        )
    Q, _ = np.linalg.qr(rng.normal(size=(40, 40)))
    return Q @ A @ Q.T, rng.normal(size=(40, 1)), rng.normal(size=(1, 40))


def test_an_order_40_model_against_its_hankel_matrix():
    A, B, C = order40()
    g = discrete_from_state_space(A, B, C, 0.0, 0.1)
    n = 400  # 0.8^400 = 1e-39: the Hankel matrix of the first 400 samples is the operator's to rounding
    h = np.zeros(2 * n)
    x = B[:, 0]
    for k in range(1, 2 * n):
        h[k] = float(C[0] @ x)
        x = A @ x
    assert np.allclose(g.impulse(2 * n), h, atol=1e-12 * np.max(np.abs(h)))
    hankel = scipy.linalg.hankel(h[1 : n + 1], h[n : 2 * n])
    ref = np.linalg.svd(hankel, compute_uv=False)[:40]
    a = analyse_discrete(g)
    assert np.allclose(a.hankel_singular_values, ref, rtol=0, atol=1e-10 * ref[0])
    spec = ReductionSpec(order=6, criterion="l1", ga=SMALL_GA)
    r = reduce_discrete(g, a.hankel_singular_values, spec)
    rom = r.hybrid.tf
    e = h[: n + 1] - sequence(rom.num, rom.den, n + 1)
    assert r.hybrid.error == pytest.approx(np.sum(np.abs(e)), rel=1e-7)
    assert ref[6] <= r.norms["hybrid"].hinf <= r.hybrid.error
    assert r.hybrid.error <= r.baselines["balanced_truncation"].error * (1 + 1e-9)


def test_the_order_table_bounds_bracket_every_hinf_error():
    import control

    A, B, C = order40()
    sys = control.ss(A, B, C, [[0.0]], 0.1)
    red = studio.reduce(sys, order=3, orders=[1, 2, 3], criterion="hinf", ga=SMALL_GA)
    for row in red.orders:
        assert row.lower_bound <= row.hybrid * (1 + 1e-9)
        assert row.lower_bound <= row.balanced_truncation <= row.upper_bound * (1 + 1e-9)
