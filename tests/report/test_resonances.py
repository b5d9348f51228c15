"""The plotted curves reach the true peaks: a zoom into an interactive plot shows the resonance
as it is, not a grid's step over it."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize

import studio
from studio.plant.frequency import resonance_grid
from studio.plant.transfer import TransferFunction
from studio.report.figures import decimate
from studio.report.pool import draw
from studio.report.sections.hom import bode_grid


@pytest.mark.parametrize("zeta", [0.001, 0.01, 0.05, 0.3])
def test_bode_figure_reaches_a_second_order_peak(zeta):
    """|G| of wn^2 / (s^2 + 2 zeta wn s + wn^2) peaks at 1 / (2 zeta sqrt(1 - zeta^2)) (closed form)."""
    wn = 3.0
    tf = TransferFunction.from_coefficients([wn**2], [1.0, 2 * zeta * wn, wn**2])
    svg = draw("bode_overlay", ({"hom": tf}, bode_grid([tf])))
    magnitude = next(c for c in svg.curves if c["panel"] == 0)
    peak_db = 20 * np.log10(1 / (2 * zeta * np.sqrt(1 - zeta**2)))
    assert np.max(magnitude["y"]) == pytest.approx(peak_db, abs=0.02)


def test_bode_figure_reaches_each_peak_of_a_two_mode_plant():
    """Two light modes a decade apart; each local peak against a bounded scalar search of |G(jw)|."""
    poles = [-0.004 + 1.0j, -0.004 - 1.0j, -0.03 + 12.0j, -0.03 - 12.0j]
    tf = TransferFunction.from_zpk(np.array([-5.0]), np.array(poles), 10.0)
    curve = next(c for c in draw("bode_overlay", ({"hom": tf}, bode_grid([tf]))).curves if c["panel"] == 0)
    w, y = np.asarray(curve["x"]), np.asarray(curve["y"])
    for p in poles[::2]:
        lo, hi = p.imag - 5 * abs(p.real), p.imag + 5 * abs(p.real)
        best = scipy.optimize.minimize_scalar(
            lambda x: -abs(tf(1j * x)), bounds=(lo, hi), method="bounded", options={"xatol": 1e-10}
        )
        near = (w >= lo) & (w <= hi)
        assert np.max(y[near]) == pytest.approx(20 * np.log10(-best.fun), abs=0.02)


def test_decimation_keeps_every_curves_extremes():
    rng = np.random.default_rng(3)
    x = np.linspace(0, 1, 20_000)
    ys = [np.cumsum(rng.normal(size=x.size)) for _ in range(3)]
    ys[1][12_345] = 1e3  # a spike
    ys[2][777] = np.nan  # a gap
    out = decimate(x, *ys, points=300)
    assert out[0].size <= 300 and np.all(np.diff(out[0]) > 0)
    assert out[0][0] == x[0] and out[0][-1] == x[-1]
    for y, yd in zip(ys, out[1:]):
        assert np.nanmax(yd) == np.nanmax(y) and np.nanmin(yd) == np.nanmin(y)


def test_the_grid_packs_the_least_damped_modes_when_asked_for_fewer():
    poles = np.array([-0.1 + 1j, -0.001 + 5j, -1 + 10j])
    w = resonance_grid(np.concatenate([poles, poles.conj()]), 10, per_mode=7, modes=1)
    assert np.sum(np.abs(w - 5) <= 0.003 + 1e-12) == 7  # the lightest mode, packed
    assert np.sum(np.abs(w - 1) <= 0.3) < 7


@pytest.mark.parametrize(
    "den, natural_frequency, damping", [([1.0, 0.01, 4.0], 3.0, 0.2), ([1.0, 0.001, 1.0], 1.0, 0.05)]
)
def test_stored_sensitivity_curves_hold_their_peaks(den, natural_frequency, damping):
    """Lightly damped plants and loops: the maxima of the stored (decimated) |Syp|, |Sup|, |Typ|
    are the margins' refined peaks (1/modulus margin for |Syp|) to 3e-4 dB; an index-uniform
    subset of the dense grid missed |Typ|'s by up to 6e-3 dB."""
    problem = studio.parse_problem(
        {
            "name": "light",
            "plant": {"transfer_function": {"num": [1.0], "den": den}},
            "control": {
                "sampling_time": 0.2,
                "designs": {
                    "a": {
                        "type": "pole_placement",
                        "model": "hom",
                        "closed_loop": {"continuous": [{"natural_frequency": natural_frequency, "damping": damping}]},
                    }
                },
            },
            "report": {"formats": []},
        }
    )
    design = studio.solve(problem).to_dict()["control"]["designs"]["a"]
    margins, curve = design["margins"]["hom"], design["curves"]["hom"]
    assert margins["stable"]
    assert max(curve["syp_db"]) == pytest.approx(-20 * np.log10(margins["modulus_margin"]), abs=3e-4)
    assert max(curve["sup_db"]) == pytest.approx(margins["sup_max_db"], abs=3e-4)
    assert max(curve["typ_db"]) == pytest.approx(margins["typ_max_db"], abs=3e-4)
