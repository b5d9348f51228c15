"""A reduced controller keeps its time domain: the disturbance rejection within 10 % of the full
design's on every model of ``robust_over`` (by default), and its integral action.

Reference: each loop's unit output-disturbance step computed in the test by scipy.signal.lfilter
of A S / P, with (A, B) from python-control's ZOH of the plant (tests.control.independent) and
the ROM's continuous model, run to 20 time constants of P's slowest root (numpy.roots), the
last exit from ±2 % of the step read off that long response.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

import studio
from tests.control.independent import sampled
from tests.control.test_controller_reduction import ANTIROLL, SMALL_GA, TS

FULL = {
    "central": {"type": "pole_placement", "model": "rom", "closed_loop": {"plant_poles": True, "auxiliary": [0.5]}},
    "full": {"type": "robust", "central": "central", "fir_length": 6, "modulus_margin": 0.5, "delay_margin": 0.1,
             "tracking": {"notch_frequencies": [11.08], "reference_model": {"poles": [0.8187, 0.5]}}},
}  # fmt: skip
KEEP = {"modulus_margin": 0.5, "delay_margin": 0.1}  # rejection within 10 % and the integral gain: the defaults


def _reduced(order, criterion):
    return {"type": "reduced", "from": "full", "order": order, "criterion": criterion, "keep": KEEP,
            "robust_over": ["rom", "hom"], "ga": SMALL_GA}  # fmt: skip


@pytest.fixture(scope="module")
def solved():
    designs = {**FULL, "in3": _reduced(3, "input_matching"), "out2": _reduced(2, "output_matching"),
               "out3": _reduced(3, "output_matching"), "auto": _reduced("auto", "output_matching")}  # fmt: skip
    problem = studio.parse_problem(
        {
            "name": "time_domain",
            "plant": ANTIROLL,
            "report": {"formats": []},
            "reduction": {
                "order": 2,
                "criterion": "l1",
                "ga": {"population": 60, "generations": 150, "elite": 5, "seed": 1},
            },
            "control": {"sampling_time": TS, "designs": designs},
        }
    )
    res = studio.solve(problem)
    rom = res.reduction.hybrid
    models = {"hom": sampled(ANTIROLL["transfer_function"]["num"], ANTIROLL["transfer_function"]["den"], TS),
              "rom": sampled(rom.num, rom.den, TS)}  # fmt: skip
    return res, models


def rejection_time(A, B, R, S) -> float:
    """The last exit of the unit disturbance step's response from ±0.02, run to 20 time constants."""
    n = max(np.convolve(A, S).size, np.convolve(B, R).size)
    pad = lambda x: np.pad(x, (0, n - x.size))  # noqa: E731
    AS, P = pad(np.convolve(A, S)), pad(np.convolve(A, S)) + pad(np.convolve(B, R))
    tau = -TS / np.log(np.max(np.abs(np.roots(np.trim_zeros(P, "b")))))
    y = scipy.signal.lfilter(AS, P, np.ones(int(20 * tau / TS) + 200))
    outside = np.nonzero(np.abs(y) > 0.02)[0]
    return (outside[-1] + 1) * TS if outside.size else 0.0


def tracking_time(A, B, R, S, T, Am, Bm) -> float:
    """The last exit of the unit reference step's response (through Bm/Am, then q^-d B T/P) from
    ±0.02 about its final value B(1)T(1)/P(1) Bm(1)/Am(1), run to 20 time constants."""
    n = max(np.convolve(A, S).size, np.convolve(B, R).size)
    pad = lambda x: np.pad(x, (0, n - x.size))  # noqa: E731
    P = pad(np.convolve(A, S)) + pad(np.convolve(B, R))
    tau = -TS / np.log(
        max(np.max(np.abs(np.roots(np.trim_zeros(P, "b")))), np.max(np.abs(np.roots(Am))) if Am.size > 1 else 0)
    )
    steps = int(20 * tau / TS) + 200
    y = scipy.signal.lfilter(np.convolve(B, T), P, scipy.signal.lfilter(Bm, Am, np.ones(steps)))
    final = np.sum(B) * np.sum(T) / np.sum(P) * np.sum(Bm) / np.sum(Am)
    outside = np.nonzero(np.abs(y - final) > 0.02)[0]
    return (outside[-1] + 1) * TS if outside.size else 0.0


@pytest.mark.parametrize("design", ["in3", "out3", "auto"])
def test_the_tracking_time_is_re_measured_and_kept_within_ten_percent(design, solved):
    res, models = solved
    full, d = res.designs["full"], res.designs[design]
    r = d.reduction
    Am, Bm = np.asarray(full.Am), np.asarray(full.Bm)
    for model, (A, B) in models.items():
        reference = tracking_time(A, B, np.asarray(d.R), np.asarray(d.S), np.asarray(d.T), Am, Bm)
        assert r.margins[model]["tracking_time"] == pytest.approx(reference, abs=1e-9), (design, model)
        limit = 1.1 * tracking_time(A, B, np.asarray(full.R), np.asarray(full.S), np.asarray(full.T), Am, Bm)
        assert r.keep["tracking"][model] == pytest.approx(limit, abs=1e-9)
        if r.meets_keep:
            assert reference <= limit + 1e-9


@pytest.mark.parametrize("design", ["in3", "out2", "out3", "auto"])
def test_the_rejection_time_is_re_measured_to_the_true_steady_state_and_keep_says_whether_it_holds(design, solved):
    res, models = solved
    full, d = res.designs["full"], res.designs[design]
    r = d.reduction
    within = True
    for model, (A, B) in models.items():
        reference = rejection_time(A, B, np.asarray(d.R), np.asarray(d.S))
        assert r.margins[model]["rejection_time"] == pytest.approx(reference, abs=1e-9), (design, model)
        limit = 1.1 * rejection_time(A, B, np.asarray(full.R), np.asarray(full.S))
        assert r.keep["rejection_time"][model] == pytest.approx(limit, abs=1e-9)
        within = within and reference <= limit + 1e-9
    gain_kept = abs(r.integral_gain / r.keep["integral_gain"] - 1) <= 0.1
    within = within and all(r.margins[m]["tracking_time"] <= r.keep["tracking"][m] + 1e-9 for m in models)
    assert r.meets_keep == (within and gain_kept and all(m["stable"] for m in r.margins.values())
                            and all(m["modulus_margin"] >= 0.5 and m["delay_margin"] >= 0.1 for m in r.margins.values()))  # fmt: skip
    if not r.meets_keep:
        check = next(c for c in res.checks if c.name == "reduction_keep" and c.model == design)
        assert check.passed is False


def test_order_auto_keeps_the_rejection_within_ten_percent_on_every_model(solved):
    res, models = solved
    full, d = res.designs["full"], res.designs["auto"]
    assert d.reduction.meets_keep and d.reduction.order < d.reduction.full_order
    for A, B in models.values():
        assert (
            rejection_time(A, B, np.asarray(d.R), np.asarray(d.S))
            <= 1.1 * rejection_time(A, B, np.asarray(full.R), np.asarray(full.S)) + 1e-9
        )


def test_the_integral_gain_is_the_full_designs_within_its_tolerance(solved):
    """R(1)/(S/(1 - q^-1))(1) from the returned polynomials (S/(1 - q^-1) by polynomial division)."""
    res, _ = solved
    full, d = res.designs["full"], res.designs["auto"]

    def gain(R, S):
        quotient, remainder = np.polydiv(np.asarray(S, float)[::-1], [-1.0, 1.0])  # S(x) / (1 - x), x = q^-1
        assert np.max(np.abs(remainder)) < 1e-9
        return np.sum(R) / np.polyval(quotient, 1.0)

    assert gain(d.R, d.S) == pytest.approx(gain(full.R, full.S), rel=0.1 + 1e-9)
    assert d.reduction.integral_gain == pytest.approx(gain(d.R, d.S), rel=1e-9)
