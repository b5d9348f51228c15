"""Margins of python-control's tricky loops, sampled: every crossing, against references built here.

The loops are python-control's ``tsys_zmoresystems`` (control/tests/margin_test.py, from
Bavafi-Toosi, "A note on the gain and phase margin concepts", 2015): type 0 to 3 and
``example21`` with an unstable pole at 0.0005 rad/s. Each is sampled by ZOH at 1 ms and 10 ms
with one matrix exponential of the whole state space (independent of studio's block ZOH) and
closed with u = -y (the gain K inside the plant). The references: closed-loop eigenvalues of
Phi - Gamma C, and every crossing of L(e^{jwTs}) found on a dense log grid (200 000 points,
linear interpolation) from the sampled state space. At 1 ms the continuous values printed in
python-control's test must be met up to the ZOH's phase lag.
"""

from __future__ import annotations

from types import SimpleNamespace

import control
import numpy as np
import pytest
import scipy.linalg

import studio

s = control.tf("s")
EX21 = (
    0.002
    * (s + 0.02)
    * (s + 0.05)
    * (s + 5)
    * (s + 10)
    / ((s - 0.0005) * (s + 0.0001) * (s + 0.01) * (s + 0.2) * (s + 1) * (s + 100) ** 2)
)
# name: (L(s), K, python-control's continuous (gm, pm, wpc, wgc) with nan for none, and its atol)
LOOPS = {
    "typem1": (s / (s + 1), 2.0, (np.inf, -120.0007, np.nan, 0.5774), 1.5e-3),
    "type0 K=0.8": (1 / (s + 1) ** 3, 0.8, (10.0014, np.inf, 1.7322, np.nan), 1.5e-3),
    "type0 K=2": (1 / (s + 1) ** 3, 2.0, (4.000, 67.6058, 1.7322, 0.7663), 1e-2),
    "type1": ((s + 0.1) / s / (s + 1), 1.0, (np.inf, 144.9032, np.nan, 0.3162), 1e-4),
    "type2": ((s + 0.1) / s**2 / (s + 1), 1.0, (np.inf, 44.4594, np.nan, 0.7907), 1e-4),
    "type3": ((s + 0.1) * (s + 0.1) / s**3 / (s + 1), 1.0, (0.0626, 37.1748, 0.1119, 0.7951), 1.5e-3),
    "example21 K=1000": (EX21, 1000.0, (0.1793, 22.5215, 0.0243, 0.0630), 1e-2),
    "example21 K=5000": (EX21, 5000.0, (4.5596, 21.2101, 0.4385, 0.1868), 1.5e-3),
}


def sampled(loop, K: float, ts: float):
    """ZOH of K·loop by one expm of [[A, B], [0, 0]] Ts: (Phi, Gamma, C, D)."""
    g = control.ss(loop * K)
    A, B, C, D = (np.asarray(m, float) for m in (g.A, g.B, g.C, g.D))
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n:] = A, B
    E = scipy.linalg.expm(M * ts)
    return E[:n, :n], E[:n, n:], C, float(D[0, 0])


def reference(Phi, Gam, C, D, ts, integrator: bool):
    """Closed-loop eigenvalues and every crossing on a dense grid of the sampled state space."""
    n = Phi.shape[0]
    poles = np.linalg.eigvals(Phi - Gam @ C / (1 + D))
    w = np.geomspace(1e-5, np.pi / ts, 200_000)

    def response(w):
        z = np.exp(1j * np.asarray(w) * ts)
        rhs = np.broadcast_to(Gam.astype(complex), (z.size, n, 1))
        return np.linalg.solve(z[:, None, None] * np.eye(n)[None] - Phi[None], rhs)[..., 0] @ C[0] + D

    L = response(w)
    mag = np.abs(L)
    dm = float(np.min(np.abs(1 + L)))

    def at(i, f):
        t = f[i] / (f[i] - f[i + 1])  # linear interpolation of the sign change
        return w[i] + t * (w[i + 1] - w[i]), L[i] + t * (L[i + 1] - L[i])

    gms = []
    # at DC (no pole at z = 1) and at Nyquist L is real: a crossing of the negative real axis there
    if not integrator:
        dc = (C @ np.linalg.solve(np.eye(n) - Phi, Gam))[0, 0] + D
        if dc < 0 and abs(dc) > 1e-9 * np.max(mag):  # a zero of L at DC leaves only rounding there
            gms.append((1 / abs(dc), 0.0))
    for i in np.nonzero(np.signbit(L.imag[:-1]) != np.signbit(L.imag[1:]))[0]:
        wc, Lc = at(i, L.imag)
        if Lc.real < 0:
            gms.append((1 / abs(Lc), wc))
    nyquist = (C @ np.linalg.solve(-np.eye(n) - Phi, Gam))[0, 0] + D
    if nyquist < 0:
        gms.append((1 / abs(nyquist), np.pi / ts))
    pms = []
    for i in np.nonzero(np.signbit(mag[:-1] - 1) != np.signbit(mag[1:] - 1))[0]:
        wc, Lc = at(i, mag - 1)
        pms.append((np.degrees(np.angle(Lc)) % 360 - 180, wc))
    return poles, dm, gms, pms


def analyse(Phi, Gam, C, D, ts):
    plant = control.ss(Phi, Gam, C, D, ts)
    return studio.analyse_loop(plant, SimpleNamespace(R=[1.0], S=[1.0]))


@pytest.mark.parametrize("ts", [1e-3, 1e-2])
@pytest.mark.parametrize("name", list(LOOPS))
def test_every_crossing_against_the_sampled_state_space(name, ts):
    loop, K, _, _ = LOOPS[name]
    Phi, Gam, C, D = sampled(loop, K, ts)
    poles, dm, gms, pms = reference(Phi, Gam, C, D, ts, integrator=bool(np.any(loop.poles() == 0)))
    m = analyse(Phi, Gam, C, D, ts)
    assert m.stable == bool(np.max(np.abs(poles)) < 1)
    ours = np.sort_complex(np.asarray(m.closed_loop_poles))
    assert ours.size == poles.size and np.max(np.abs(ours - np.sort_complex(poles))) < 1e-7
    assert m.stable, "every loop of this table is stable in continuous time and sampled"
    # the modulus margin is a minimum: never above the dense grid's, and close to it
    assert m.modulus_margin <= dm * (1 + 1e-9) and m.modulus_margin == pytest.approx(dm, rel=1e-4)
    # every gain margin and phase margin of the reference, and no other
    assert len(m.gain_margins) == len(gms)
    for (gm, wc), ours_gm, ours_w in zip(
        sorted(gms, key=lambda x: x[1]), m.gain_margins, m.phase_crossover_frequencies
    ):
        assert ours_gm == pytest.approx(gm, rel=1e-4) and ours_w == pytest.approx(wc, rel=1e-4)
    assert len(m.phase_margins) == len(pms)
    for (pm, wc), ours_pm, ours_w in zip(
        sorted(pms, key=lambda x: x[1]), m.phase_margins, m.gain_crossover_frequencies
    ):
        assert ours_pm == pytest.approx(pm, abs=1e-3) and ours_w == pytest.approx(wc, rel=1e-4)
    # the reported gain margin is the one nearest 1 in dB (MATLAB's margin); the delay margin PM/w
    if gms:
        assert abs(np.log(m.gain_margin)) == pytest.approx(min(abs(np.log(g)) for g, _ in gms), rel=1e-4)
    if pms:
        delays = [np.radians(pm % 360) / wc for pm, wc in pms]
        assert m.delay_margin == pytest.approx(min(delays), rel=1e-4)


@pytest.mark.parametrize("name", list(LOOPS))
def test_continuous_values_of_python_control_at_one_millisecond(name):
    """Sampled at 1 ms the margins are python-control's continuous ones (their test's atol), up to
    the ZOH's lag of w·Ts/2 rad at crossover."""
    loop, K, (gm, pm, wpc, wgc), atol = LOOPS[name]
    m = analyse(*sampled(loop, K, 1e-3), 1e-3)
    if np.isfinite(gm):
        assert m.gain_margin == pytest.approx(gm, rel=2e-3) and m.gain_margin_frequency == pytest.approx(wpc, rel=2e-3)
    if np.isfinite(pm):
        lag = np.degrees(wgc * 1e-3 / 2)  # the ZOH's lag at crossover, about half a sample
        assert abs(m.phase_margin - pm) <= lag + atol and abs(m.phase_margin_frequency - wgc) <= atol
    else:
        assert len(m.phase_margins) == 0


def test_a_crossing_below_the_old_grid_is_found():
    """(s+0.1)^2/(s^3 (s+1)) at 1 ms: the loop is lost by reducing the gain to 0.0625 at 0.112
    rad/s (closed form: the continuous lower gain margin is 1/16 at w = sqrt(1/80))."""
    m = analyse(*sampled(LOOPS["type3"][0], 1.0, 1e-3), 1e-3)
    assert min(m.gain_margins) == m.gain_margin  # the lower gain margin is the one nearest 1 in dB
    assert m.gain_margin == pytest.approx(1 / 16, rel=1e-3) and m.gain_margin_frequency == pytest.approx(
        np.sqrt(1 / 80), rel=1e-3
    )


def test_a_minimum_of_one_plus_l_at_dc_is_found():
    """2s/(s+1) at 1 ms: Re L >= 0 at every frequency, so min |1 + L| = 1 at w = 0."""
    m = analyse(*sampled(2 * s / (s + 1), 1.0, 1e-3), 1e-3)
    assert m.modulus_margin == pytest.approx(1.0, abs=1e-9) and m.modulus_margin_frequency == 0.0


def test_poles_crowded_at_one_are_judged_from_eigenvalues():
    """example21, K = 1000 at 10 ms: a stable loop whose poles crowd near z = 1 (max |pole| 0.99986).
    As a state space the verdict is the eigenvalues'; the coefficient list of the same loop puts
    the roots of P where rounding sends them, so the transfer function gets only a warning in the
    docs, not this guarantee."""
    Phi, Gam, C, D = sampled(EX21, 1000.0, 1e-2)
    poles = np.linalg.eigvals(Phi - Gam @ C)
    m = analyse(Phi, Gam, C, D, 1e-2)
    assert m.stable and m.max_pole_modulus == pytest.approx(float(np.max(np.abs(poles))), abs=1e-9)
    assert m.max_pole_modulus == pytest.approx(0.99986, abs=1e-5)


def test_analyse_loop_refuses_a_continuous_state_space():
    from studio.errors import ProblemError

    with pytest.raises(ProblemError, match="must be discrete"):
        studio.analyse_loop(control.ss(EX21), SimpleNamespace(R=[1.0], S=[1.0]))
    with pytest.raises(ProblemError, match="TransferFunction or StateSpace"):
        studio.analyse_loop("plant", SimpleNamespace(R=[1.0], S=[1.0]))
