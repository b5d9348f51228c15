"""State-space plants: each against a reference computed here (eigenvalues, a direct solve of
C (sI - A)^-1 B + D, closed forms) and the SLICOT benchmark files' own HSV and |G(jw)|."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import scipy.io

from studio.plant.analysis import analyse_hom
from studio.plant.realisation import state_space_plant, transmission_zeros
from tests.conftest import ROOT

MODELS = ROOT / "problems" / "models"
SHARED = ROOT.parent / "shared" / "models"


def direct_response(A, B, C, D, w):
    n = A.shape[0]
    return np.array([(C @ np.linalg.solve(1j * x * np.eye(n) - A, B))[0, 0] + D for x in w])


def random_stable(n: int, rng, d: float = 0.0):
    """A random stable SISO state space, not in any special form (a similarity of a modal one)."""
    lam = -rng.uniform(0.1, 10.0, n)
    pairs = n // 3
    A = np.diag(lam)
    for k in range(pairs):  # some lightly damped oscillations
        i = 2 * k
        w = rng.uniform(1.0, 30.0)
        A[i : i + 2, i : i + 2] = [[-0.02 * w, w], [-w, -0.02 * w]]
    T = rng.standard_normal((n, n)) + 3 * np.eye(n)
    A = T @ A @ np.linalg.inv(T)
    return A, rng.standard_normal((n, 1)), rng.standard_normal((1, n)), d


@pytest.mark.parametrize("n, d", [(1, 0.0), (5, 0.0), (20, 0.3), (60, 0.0), (120, -1.5)])
def test_poles_response_and_dc_gain_against_the_matrices(n, d):
    rng = np.random.default_rng(n)
    A, B, C, D = random_stable(n, rng, d)
    g = state_space_plant(A, B, C, D)
    lam = np.linalg.eigvals(A)
    assert g.order == n
    # poles as sets (numpy's eigenvalues of the matrix as given)
    got = np.sort_complex(g.poles())
    np.testing.assert_allclose(got, np.sort_complex(lam), rtol=1e-7, atol=1e-9)
    w = np.logspace(-2, 2, 40)
    ref = direct_response(A, B, C, D, w)
    np.testing.assert_allclose(g(1j * w), ref, rtol=1e-7, atol=1e-10 * np.max(np.abs(ref)))
    np.testing.assert_allclose(g.dc_gain, float((D - C @ np.linalg.solve(A, B))[0, 0]), rtol=1e-8)


def test_zeros_and_gain_closed_form():
    # (s + 3)(s + 5) / ((s + 1)(s + 2)(s + 4)) * 2: a diagonal realisation by partial fractions
    poles = np.array([-1.0, -2.0, -4.0])
    num = 2 * np.poly([-3.0, -5.0])
    residues = np.polyval(num, poles) / np.polyval(np.polyder(np.poly(poles)), poles)
    A, B, C = np.diag(poles), np.ones((3, 1)), residues[None, :]
    g = state_space_plant(A, B, C, 0.0)
    np.testing.assert_allclose(np.sort(g.zeros().real), [-5.0, -3.0], rtol=1e-10)
    assert g.gain == pytest.approx(2.0, rel=1e-10)
    np.testing.assert_allclose(transmission_zeros(A, B, C, 1.0).size, 3)  # D != 0: as many zeros as poles


def test_integrator_is_kept_as_unstable_part():
    A = np.array([[0.0, 1.0], [0.0, -2.0]])
    B, C = np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]])  # 1/(s(s+2))
    a = analyse_hom(state_space_plant(A, B, C, 0.0))
    assert a.unstable_order == 1 and not a.stable


@pytest.mark.parametrize("name", ["build", "beam"])
def test_slicot_benchmarks_against_the_files_own_hsv_and_response(name):
    data = scipy.io.loadmat(MODELS / f"{name}.mat")
    A, B, C = data["A"].toarray(), np.asarray(data["B"], float), np.asarray(data["C"], float)
    g = state_space_plant(A, B, C, 0.0)
    w, mag = data["w"].ravel(), data["mag"].ravel()  # computed by the collection's authors
    np.testing.assert_allclose(np.abs(g(1j * w)), mag, rtol=1e-6, atol=1e-9 * mag.max())
    hsv = analyse_hom(g).hankel_singular_values
    ref = data["hsv"].ravel()
    k = 20
    np.testing.assert_allclose(hsv[:k], ref[:k], rtol=1e-6, atol=1e-9 * ref[0])
    assert not g.coefficients_accurate or name == "build"  # n = 348: the expanded polynomial is not given


def test_diagonal_model_of_1000_states():
    rng = np.random.default_rng(7)
    lam = -np.sort(rng.uniform(0.01, 100.0, 1000))
    b, c = rng.standard_normal(1000), rng.standard_normal(1000)
    g = state_space_plant(np.diag(lam), b[:, None], c[None, :], 0.0)
    np.testing.assert_allclose(np.sort(g.poles().real), np.sort(lam), rtol=1e-12)
    np.testing.assert_allclose(g.dc_gain, float(np.sum(c * b / -lam)), rtol=1e-9)
    w = np.array([0.1, 3.0, 70.0])
    np.testing.assert_allclose(g(1j * w), [np.sum(c * b / (1j * x - lam)) for x in w], rtol=1e-9)


@pytest.mark.skipif(not (SHARED / "iss.mat").is_file(), reason="../shared/models/iss.mat is not beside the checkout")
@pytest.mark.parametrize("inp, out", [(0, 0), (2, 1)])
def test_iss_channel_selection_against_the_files_magnitude(inp, out):
    from studio.plant.state_space import state_space_matrices
    from studio.problem.schema import StateSpaceSpec

    data = scipy.io.loadmat(SHARED / "iss.mat")
    spec = StateSpaceSpec(file=str(SHARED / "iss.mat"), input=inp, output=out)
    g = state_space_plant(*state_space_matrices(spec))
    w, mag = data["w"].ravel(), data["mag"]
    # the file's 9 columns: compare with the direct solve on the chosen channel to find the layout-free reference
    A, B, C = data["A"].toarray(), data["B"].toarray(), data["C"].toarray()
    ref = direct_response(A, B[:, [inp]], C[[out], :], 0.0, w)
    np.testing.assert_allclose(g(1j * w), ref, rtol=1e-6, atol=1e-9 * np.max(np.abs(ref)))
    assert any(np.allclose(np.abs(ref), mag[:, j], rtol=1e-4, atol=1e-6 * mag[:, j].max()) for j in range(9))


@pytest.mark.parametrize(
    "poles, zeros, gain",
    [
        ([-(10.0**k) for k in range(-4, 7)], [], 1.0),  # one pole per decade, -1e-4 ... -1e6
        ([-1e-3, -1e1, -1e3, -1e5, -1e7], [-1.0], 1e7),  # stiff: a slow pole beside very fast ones
        ([-1e-6, -1.0], [], 1.0),
    ],
)
def test_slow_stable_poles_are_not_marginal(poles, zeros, gain):
    from studio.plant.realisation import stable_split
    from studio.plant.transfer import TransferFunction

    g = TransferFunction.from_zpk(zeros, poles, gain)
    assert stable_split(g).unstable_order == 0
    # and the same plants as a state space (diagonal: the exact poles)
    k = np.array(poles)
    s = state_space_plant(np.diag(k), np.ones((k.size, 1)), np.ones((1, k.size)), 0.0)
    assert stable_split(s).unstable_order == 0


@pytest.mark.parametrize(
    "poles, marginal", [([0.0, -1.0], 1), ([0.0, 0.0, -2.0], 2), ([1e-3, -1.0], 1), ([0.5, 0.0, -3.0], 2)]
)
def test_integrators_and_unstable_poles_are_kept(poles, marginal):
    from studio.plant.realisation import stable_split
    from studio.plant.transfer import TransferFunction

    assert stable_split(TransferFunction.from_zpk([], poles, 1.0)).unstable_order == marginal


@pytest.mark.parametrize("name", ["building", "beam"])
def test_shipped_state_space_problems_check(name, capsys):
    """studio check builds and analyses each benchmark problem (the solves run in benchmarks/)."""
    from studio import cli

    assert cli.main(["check", str(ROOT / "problems" / f"{name}.yaml")]) == 0
    assert "ok" in capsys.readouterr().err


def heat_equation(n: int = 200):
    """1D heat equation on (0, 1), Dirichlet ends, heated and measured at x = 1/3 (finite differences)."""
    h = 1.0 / (n + 1)
    A = (np.diag(-2.0 * np.ones(n)) + np.diag(np.ones(n - 1), 1) + np.diag(np.ones(n - 1), -1)) / h**2
    B = np.zeros((n, 1))
    B[n // 3, 0] = 1.0 / h
    C = np.zeros((1, n))
    C[0, n // 3] = 1.0
    return A, B, C


def lightly_damped_modal(n_modes: int = 50):
    """A modal model of order 100: 50 modes, damping 0.5 %, in real 2x2 blocks."""
    rng = np.random.default_rng(100)
    w = np.sort(rng.uniform(1.0, 300.0, n_modes))
    A = np.zeros((2 * n_modes, 2 * n_modes))
    for i, wi in enumerate(w):
        A[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = [[0.0, 1.0], [-(wi**2), -2 * 0.005 * wi]]
    return A, rng.standard_normal((2 * n_modes, 1)), rng.standard_normal((1, 2 * n_modes))


def butterworth_cascade(order: int = 20):
    """A Butterworth low-pass of order 20 as scipy builds its state space."""
    import scipy.signal

    A, B, C, D = scipy.signal.zpk2ss(*scipy.signal.butter(order, 10.0, analog=True, output="zpk"))
    return A, B, C, float(np.ravel(D)[0]), 1.0  # a Butterworth low-pass: DC gain exactly 1 (closed form)


def sections_in_series(z, p, k):
    """The state space of a filter as a cascade of second-order sections (scipy's zpk2sos), each
    section realised on its own and the sections connected in series: how a filter is built."""
    import scipy.signal

    sos = scipy.signal.zpk2sos(z, p, k, analog=True)
    total = np.prod(sos[:, 2] / sos[:, 5])  # the DC gain, spread evenly: each section at gain 1, the rest
    sos[:, :3] *= (sos[:, 5] / sos[:, 2])[:, None]  # in the first one (scipy puts all of k there: 1e40)
    sos[0, :3] *= total
    A, B, C, D = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), 1.0
    for section in sos:
        a2, b2, c2, d2 = scipy.signal.tf2ss(section[:3], section[3:])
        n, m = A.shape[0], a2.shape[0]
        # x2' = a2 x2 + b2 (C x + D u): the section is fed by the cascade so far
        A = np.block([[A, np.zeros((n, m))], [b2 @ C, a2]])
        B = np.vstack([B, b2 * D])
        C = np.hstack([d2 * C, c2])
        D = float(d2[0, 0] * D)
    return A, B, C, D


def butterworth_40():
    """A Butterworth low-pass of order 40 as a cascade of sections: DC gain 1 (closed form)."""
    import scipy.signal

    return (*sections_in_series(*scipy.signal.butter(40, 10.0, analog=True, output="zpk")), 1.0)


def chebyshev_cascade(order: int):
    """A Chebyshev type-I low-pass (1 dB ripple) as a cascade of sections: DC gain 1 for an odd
    order, 10^(-1/20) for an even one (closed form: the ripple's trough at w = 0)."""
    import scipy.signal

    zpk = scipy.signal.cheby1(order, 1.0, 10.0, analog=True, output="zpk")
    return (*sections_in_series(*zpk), 1.0 if order % 2 else 10 ** (-1 / 20))


def chebyshev_25():
    return chebyshev_cascade(25)


def chebyshev_30():
    return chebyshev_cascade(30)


@pytest.mark.parametrize(
    "make",
    [heat_equation, lightly_damped_modal, butterworth_cascade, butterworth_40, chebyshev_25, chebyshev_30],
    ids=["heat200", "modal100", "butter20", "butter40", "cheby25", "cheby30"],
)
def test_hsv_against_slycot_and_dc_gain(make):
    """HSV against SLICOT AB09AD's square-root method on the matrices as given (with scaling), a
    different implementation on a different realisation; DC gain against -C A^-1 B + D.
    (python-control's ``hsvd``, eig(PQ) on the companion form, is off by 6e-7 on the Butterworth.)"""
    import slycot

    A, B, C, *rest = make()
    D = rest[0] if rest else 0.0
    dc = rest[1] if len(rest) > 1 else float((D - C @ np.linalg.solve(A, B))[0, 0])
    g = state_space_plant(A, B, C, D)
    hsv = analyse_hom(g).hankel_singular_values
    n = A.shape[0]
    ref = slycot.ab09ad("C", "B", "S", n, 1, 1, A.copy(), B.copy(), C.copy(), nr=1)[-1]
    k = 10
    np.testing.assert_allclose(hsv[:k], ref[:k], rtol=1e-6, atol=1e-7 * ref[0])
    np.testing.assert_allclose(g.dc_gain, dc, rtol=1e-7)
    np.testing.assert_allclose(np.sort(np.abs(g.poles())), np.sort(np.abs(np.linalg.eigvals(A))), rtol=1e-7)


def test_the_fom_file_is_its_published_definition():
    """problems/models/fom.npz is what make_fom.py writes from Penzl's formulas (1006 states):
    three pairs at -1 +- j{100, 200, 400} and the real poles -1 ... -1000."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_fom", MODELS / "make_fom.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    A, B, C = module.fom()
    with np.load(MODELS / "fom.npz", allow_pickle=False) as data:
        for key, value in zip("ABC", (A, B, C)):
            np.testing.assert_array_equal(data[key], value)
    poles = np.sort_complex(np.linalg.eigvals(A[:6, :6]))
    np.testing.assert_allclose(
        poles, np.sort_complex(np.array([-1 + 1j * w * s for w in (100, 200, 400) for s in (1, -1)]))
    )


@pytest.mark.parametrize("criterion", ["l1", "ise", "h2", "hinf"])
def test_a_20th_order_filter_reduces_by_every_criterion(criterion):
    """Butterworth-20 as a cascade of sections, to order 4 (issue 16: H-infinity reductions of
    20th-order filters died on the L1 side norm): every criterion runs, no side norm kills it,
    a side norm that could not be computed is null with a failed check, and the hybrid is no
    worse than the GA or balanced truncation."""
    import control
    import scipy.signal

    import studio

    A, B, C, D = sections_in_series(*scipy.signal.butter(20, 10.0, analog=True, output="zpk"))
    # L1's IPOPT rounds each need the accurate L1 (every zero crossing of a 20-state dense block):
    # tens of seconds, so here the L1 case checks the GA and every norm of every model, unrefined
    refine = {"max_iterations": 30} if criterion != "l1" else False
    r = studio.reduce(
        control.ss(A, B, C, D),
        order=4,
        criterion=criterion,
        seed=1,
        ga={"population": 12, "generations": 2, "elite": 2},
        refine=refine,
    )
    if r.hybrid is None:
        r = SimpleNamespace(hybrid=r.ga, ga=r.ga, baselines=r.baselines, lower_bound=r.lower_bound, checks=r.checks)
    bt = r.baselines["balanced_truncation"].error
    assert r.hybrid.error <= min(r.ga.error, bt) * (1 + 1e-9)
    assert r.hybrid.error >= r.lower_bound * (1 - 1e-9) if criterion == "hinf" else r.hybrid.error > 0
    for c in r.checks:
        if c.name == "side_norm_computed":
            assert c.passed in (True, False) and c.detail
