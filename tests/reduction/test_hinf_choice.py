"""The H-infinity norm reported is the largest value attained, and the two methods behind it
(SLICOT AB13DD and a refined frequency sweep) are resolved by evaluating |E| at each one's own
frequency: the check fails only where a method's value is not reproduced there.

References: the resonance peak of w0²/(s² + 2ζ w0 s + w0²), 1/(2ζ sqrt(1 - ζ²)) at
w0 sqrt(1 - 2ζ²) (closed form); for the corpus, each model's frequency response evaluated in the
test from its own closed form or by a dense linear solve, on a dense grid through every
resonance and refined by bounded Brent (scipy), not by studio's nested grids.
"""

import math

import numpy as np
import pytest

from studio.model.peaks import PeakResolution
from studio.plant.blocks import block_modal
from studio.plant.realisation import block_realisation
from studio.plant.transfer import TransferFunction
from studio.reduction import discrete_norms, hinf, norms
from studio.reduction.checks import reduction_checks
from tests import peak_reference as reference

W0, ZETA = 278.0, 0.01


def resonance():
    return block_realisation(TransferFunction.from_coefficients([W0**2], [1.0, 2 * ZETA * W0, W0**2]))


def zero():
    return block_realisation(TransferFunction.from_coefficients([0.0], [1.0, 1.0]))


PEAK = 1 / (2 * ZETA * math.sqrt(1 - ZETA**2))
WHERE = W0 * math.sqrt(1 - 2 * ZETA**2)


def two_methods(n):
    return next(c for c in reduction_checks({"m": n}, None, {}) if c.name == "hinf_two_methods")


def test_the_refined_sweep_peak_is_the_closed_form_resonance():
    value, w = hinf.hinf_sweep(resonance(), points=200)  # a coarse grid: the refinement finds the peak
    assert value == pytest.approx(PEAK, rel=1e-9) and w == pytest.approx(WHERE, rel=1e-6)


@pytest.mark.parametrize("zeta", [0.3, 1e-3, 1e-6])
def test_the_nested_grids_find_a_peak_of_any_sharpness(zeta):
    """A resonance 1e6 times narrower than the grid's spacing is still found to 1e-9."""
    g = block_realisation(TransferFunction.from_coefficients([W0**2], [1.0, 2 * zeta * W0, W0**2]))
    value, w = hinf.hinf_sweep(g, points=50)
    assert value == pytest.approx(1 / (2 * zeta * math.sqrt(1 - zeta**2)), rel=1e-9)
    assert w == pytest.approx(W0 * math.sqrt(1 - 2 * zeta**2), rel=1e-6)


def test_ab13dd_agrees_and_is_kept():
    n = norms.error_norms_between(resonance(), zero())
    assert n.hinf == pytest.approx(PEAK, rel=1e-9) and n.hinf_ab13dd is None
    check = two_methods(n)
    assert check.passed and "agree" in check.detail and "missed" not in check.detail
    from studio.model.codec import to_json

    assert "hinf_ab13dd" not in to_json(n)  # written only where AB13DD missed the peak attained


def test_a_method_that_missed_the_top_is_named_and_the_check_passes(monkeypatch):
    """AB13DD stopping short of a sharp peak (as a loose tolerance does): it reports |E| at a
    frequency beside the top. Its value is reproduced there, so the check passes, names it, and
    the peak attained is reported."""
    beside = WHERE * (1 + 2 * ZETA)
    short = abs(W0**2 / (W0**2 - beside**2 + 2j * ZETA * W0 * beside))  # closed form at that frequency
    monkeypatch.setattr(norms, "hinf_norm", lambda system, tolerance=hinf.HINF_TOLERANCE: (short, beside))
    n = norms.error_norms_between(resonance(), zero())
    assert short < PEAK * (1 - 1e-3)
    assert n.hinf == pytest.approx(PEAK, rel=1e-9) and n.hinf_frequency == pytest.approx(WHERE, rel=1e-6)
    assert n.hinf_ab13dd == short
    check = two_methods(n)
    assert check.passed is True and "AB13DD missed the peak" in check.detail, check.detail
    assert check.value <= check.limit == pytest.approx(1e-9)


@pytest.mark.parametrize("factor", [1 + 1e-4, 1 - 1e-4])
def test_a_value_not_reproduced_at_its_own_frequency_fails_visibly(monkeypatch, factor):
    """A second value perturbed on purpose (1e-4 off |E| at the frequency it names)."""
    wrong = PEAK * factor
    monkeypatch.setattr(norms, "hinf_norm", lambda system, tolerance=hinf.HINF_TOLERANCE: (wrong, WHERE))
    n = norms.error_norms_between(resonance(), zero())
    check = two_methods(n)
    assert check.passed is False and "not reproduced at its frequency" in check.detail, check.detail
    assert check.value == pytest.approx(1e-4, rel=1e-2)


def test_the_resolution_survives_the_results_round_trip(monkeypatch):
    from studio.model.codec import from_json, to_json
    from studio.model.reduction import Norms

    beside = WHERE * 1.01
    short = abs(W0**2 / (W0**2 - beside**2 + 2j * ZETA * W0 * beside))
    monkeypatch.setattr(norms, "hinf_norm", lambda system, tolerance=hinf.HINF_TOLERANCE: (short, beside))
    n = norms.error_norms_between(resonance(), zero())
    back = from_json(Norms, to_json(n))
    assert back.hinf == n.hinf and back.hinf_ab13dd == n.hinf_ab13dd
    assert isinstance(back.hinf_resolution, PeakResolution) and back.hinf_resolution == n.hinf_resolution
    assert two_methods(back).detail == two_methods(n).detail


def test_ab13dd_is_retried_at_a_looser_tolerance_where_it_does_not_converge(monkeypatch):
    import slycot

    calls = []
    real = slycot.ab13dd

    def flaky(*args):
        calls.append(args[-1])
        if args[-1] < 1e-8:
            raise ArithmeticError("The tolerance is too small and the algorithm did not converge")
        return real(*args)

    monkeypatch.setattr(slycot, "ab13dd", flaky)
    value, w = hinf.hinf_norm(resonance())
    assert calls == [1e-10, 1e-8] and value == pytest.approx(PEAK, rel=1e-7)


# ----------------------------------------------------------------------------- the corpus


def brent_peak(gain, centres, width):
    """The largest gain near each centre (:func:`tests.peak_reference.brent_peak` on each)."""
    grids = [np.linspace(max(c * (1 - width), 1e-9), c * (1 + width), 4001) for c in centres]
    return max(reference.brent_peak(gain, grid) for grid in grids)


def modal(ws, zetas, gains):
    """sum g w²/(s² + 2ζ w s + w²) as 2x2 real blocks (a well-conditioned realisation)."""
    n = 2 * len(ws)
    A, B, C = np.zeros((n, n)), np.zeros((n, 1)), np.zeros((1, n))
    for k, (w, z, g) in enumerate(zip(ws, zetas, gains)):
        i = 2 * k
        A[i : i + 2, i : i + 2] = [[0.0, w], [-w, -2 * z * w]]
        B[i + 1, 0], C[0, i] = w, g
    closed = lambda s: sum(g * w**2 / (s**2 + 2 * z * w * s + w**2) for w, z, g in zip(ws, zetas, gains))
    return A, B, C, closed


def cascade(ws, zetas):
    """prod w²/(s² + 2ζ w s + w²) in series: a block-triangular realisation of order 2 len(ws)."""
    n = 2 * len(ws)
    A, B, C = np.zeros((n, n)), np.zeros((n, 1)), np.zeros((1, n))
    for k, (w, z) in enumerate(zip(ws, zetas)):
        i = 2 * k
        A[i : i + 2, i : i + 2] = [[0.0, w], [-w, -2 * z * w]]
        if k:
            A[i + 1, i - 2] = w  # the previous section's output drives this one
    B[1, 0], C[0, n - 2] = ws[0], 1.0
    closed = lambda s: np.prod([w**2 / (s**2 + 2 * z * w * s + w**2) for w, z in zip(ws, zetas)], axis=0)
    return A, B, C, closed


def convection_diffusion(n=80, nu=0.01, c=1.0):
    """u_t = nu u_xx - c u_x on (0, 1), central differences: input near the inlet, output downstream."""
    h = 1 / (n + 1)
    A = np.diag(np.full(n, -2 * nu / h**2)) + np.diag(np.full(n - 1, nu / h**2 + c / (2 * h)), -1)
    A += np.diag(np.full(n - 1, nu / h**2 - c / (2 * h)), 1)
    B, C = np.zeros((n, 1)), np.zeros((1, n))
    B[n // 8, 0], C[0, 3 * n // 4] = 1 / h, h
    return A, B, C


def by_solve(A, B, C):
    return lambda w: np.array([abs((C @ np.linalg.solve(1j * x * np.eye(A.shape[0]) - A, B))[0, 0]) for x in w])


def _corpus():
    rng = np.random.default_rng(44)
    cases = []
    for zeta in (1e-3, 1e-4, 1e-5):
        ws = np.sort(rng.uniform(1.0, 300.0, 5))
        A, B, C, closed = modal(ws, np.full(5, zeta), rng.uniform(0.5, 2.0, 5))
        cases.append((f"modes zeta {zeta:g}", A, B, C, lambda w, f=closed: np.abs(f(1j * w)), ws, 50 * zeta))
    ws = np.array([3.0, 7.0, 11.0, 19.0, 23.0, 31.0])
    A, B, C, closed = cascade(ws, np.array([1e-3, 2e-3, 1e-4, 5e-4, 1e-3, 3e-3]))
    cases.append(("cascade of 6", A, B, C, lambda w, f=closed: np.abs(f(1j * w)), ws, 0.05))
    return cases


@pytest.mark.parametrize("case", _corpus(), ids=lambda c: c[0])
def test_sharp_peaks_are_reported_to_1e7_and_the_check_passes(case):
    name, A, B, C, gain, centres, width = case
    n = norms.error_norms_between(block_modal(A, B, C, 0.0), zero())
    reference = brent_peak(gain, centres, width)[0]
    assert n.hinf == pytest.approx(reference, rel=1e-7), name
    check = two_methods(n)
    assert check.passed, check.detail


def test_a_convection_diffusion_error_against_its_balanced_truncation():
    """n = 80; the order-4 balanced truncation's error, evaluated by dense solves of both models."""
    import control

    A, B, C = convection_diffusion()
    rom = control.balred(control.ss(A, B, C, 0.0), 4)
    Ar, Br, Cr = (np.asarray(x) for x in (rom.A, rom.B, rom.C))
    full, small = by_solve(A, B, C), by_solve(Ar, Br, Cr)
    err = lambda w: np.array([
        abs((C @ np.linalg.solve(1j * x * np.eye(80) - A, B) - Cr @ np.linalg.solve(1j * x * np.eye(4) - Ar, Br))[0, 0])
        for x in w
    ])  # fmt: skip
    assert full(np.array([1.0]))[0] > 0 and small(np.array([1.0]))[0] > 0
    n = norms.error_norms_between(block_modal(A, B, C, 0.0), block_modal(Ar, Br, Cr, float(rom.D[0, 0])))
    grid = np.logspace(-3, 4, 3000)
    e = err(grid)
    reference = brent_peak(err, [grid[int(np.argmax(e))]], 0.01)[0]
    assert n.hinf == pytest.approx(reference, rel=1e-7)
    assert two_methods(n).passed, two_methods(n).detail


def test_a_discrete_sharp_peak_by_both_methods():
    """Lightly damped discrete modes (z-plane poles at radius 1 - 1e-4) against zero: the unit
    circle's peak, reference from the closed form in z, and AB13DD's second value resolved."""
    ts = 0.01
    poles = [0.9999 * np.exp(1j * 0.3), 0.9998 * np.exp(1j * 1.1)]
    A = np.zeros((4, 4))
    for k, p in enumerate(poles):
        A[2 * k : 2 * k + 2, 2 * k : 2 * k + 2] = [[p.real, p.imag], [-p.imag, p.real]]
    B, C = np.array([[1.0], [0.0], [1.0], [0.0]]), np.array([[0.0, 1.0, 0.0, 0.5]])
    g = block_modal(A, B, C, 0.0)
    z0 = block_modal(np.array([[0.5]]), np.array([[0.0]]), np.array([[0.0]]), 0.0)
    n = discrete_norms.discrete_error_norms(g, z0, ts)
    gain = lambda w: np.array([abs((C @ np.linalg.solve(np.exp(1j * x * ts) * np.eye(4) - A, B))[0, 0]) for x in w])
    reference = brent_peak(gain, [0.3 / ts, 1.1 / ts], 0.002)[0]
    assert n.hinf == pytest.approx(reference, rel=1e-7)
    assert n.hinf_resolution is not None and {e.method for e in n.hinf_resolution.estimates} == {
        "AB13DD",
        "refined sweep",
    }
    assert two_methods(n).passed, two_methods(n).detail
