"""The worst case's views (the critical plant's Nyquist curve, the ΔM map) against a closed-form
ZOH: G = k/(s + a) sampled with a zero-order hold is (k/a)(1 − e^{−aT}) q^-1 / (1 − e^{−aT} q^-1)."""

import json
import math

import numpy as np
import pytest

import studio
from studio.model.codec import to_json
from studio.report import plots
from studio.report.sections.worst_case import worst_case_section
from studio.results.record import read_results

T = 0.1
R, S = np.array([0.3, -0.25]), np.array([1.0, -1.0])


def problem(parameters: dict, num=1.0, den=1.0):
    return studio.parse_problem(
        {"name": "v", "plant": {"transfer_function": {"num": [num], "den": [1.0, den]}},
         "control": {"sampling_time": T, "designs": {"pi": {"type": "given", "model": "hom", "R": list(R),
                                                              "S": list(S)}}},
         "uncertainty": {"parameters": parameters}}
    )  # fmt: skip


def closed_form_loop(k: float, a: float, w: np.ndarray, R=R, S=S) -> tuple[np.ndarray, bool]:
    """L(e^{jωT}) of the PI loop on k/(s + a), and whether its closed loop is stable."""
    p = math.exp(-a * T)
    b = k / a * (1 - p)
    q = np.exp(-1j * w * T)
    L = (b * q / (1 - p * q)) * np.polyval(R[::-1], q) / np.polyval(S[::-1], q)
    # characteristic polynomial (1 − p q^-1) S + b q^-1 R, in descending powers of z
    char = np.polyadd(np.polymul([1.0, -p], S), np.polymul([0.0, b], R))
    return L, bool(np.all(np.abs(np.roots(char)) < 1))


def worst(p):
    controller = studio.Controller(R, S, np.ones(1), np.ones(1))
    return studio.worst_case(p, "pi", controller=controller, tolerance=0.02, max_seconds=5)


@pytest.fixture(scope="module")
def two_parameters():
    p = problem({"num[0]": {"relative": 0.3}, "den[1]": {"relative": 0.2}})
    return p, worst(p)


def test_the_nyquist_curves_are_the_closed_form_loops(two_parameters):
    _, w = two_parameters
    n = w.nyquist
    assert n.frequency[-1] == pytest.approx(math.pi / T) and np.all(np.diff(n.frequency) > 0)
    assert w.modulus_margin.critical.frequency in n.frequency  # the critical frequency is on the grid
    nominal, _ = closed_form_loop(1.0, 1.0, n.frequency)
    c = w.modulus_margin.critical.parameters
    critical, _ = closed_form_loop(c["num[0]"], c["den[1]"], n.frequency)
    np.testing.assert_allclose(n.nominal, nominal, rtol=1e-9)
    np.testing.assert_allclose(n.critical, critical, rtol=1e-9)
    # the critical plant attains the attained bound at its frequency (and perhaps less nearby)
    at = int(np.flatnonzero(n.frequency == w.modulus_margin.critical.frequency)[0])
    # to the aliasing tail the branch and bound's point values truncate (robustness.objectives.TAIL_TOLERANCE)
    assert abs(1 + critical[at]) == pytest.approx(w.modulus_margin.upper, rel=1e-5)
    assert w.modulus_margin.lower <= np.min(np.abs(1 + critical)) <= w.modulus_margin.upper


def test_the_margin_map_is_the_closed_form_margin_on_its_grid(two_parameters):
    _, w = two_parameters
    g = w.margin_map
    assert set(g.parameters) == {"num[0]", "den[1]"} and g.fixed == {}
    assert g.modulus_margin.shape == (g.y.size, g.x.size)
    frequency = w.nyquist.frequency
    names = list(g.parameters)
    for j in (0, 7, g.y.size - 1):
        for i in (0, 5, g.x.size - 1):
            values = {names[0]: g.x[i], names[1]: g.y[j]}
            L, stable = closed_form_loop(values["num[0]"], values["den[1]"], frequency)
            assert g.modulus_margin[j, i] == pytest.approx(np.min(np.abs(1 + L)) if stable else 0.0, rel=1e-9)
    assert g.x[0] == pytest.approx(0.7) and g.x[-1] == pytest.approx(1.3) if names[0] == "num[0]" else True
    assert np.min(g.modulus_margin) >= w.modulus_margin.lower  # sampled plants never go below the certified bound
    assert not any("CHECK FAILED" in note for note in w.notes)


def test_the_parameters_are_ranked_by_the_spread_of_the_margin_along_them(two_parameters):
    _, w = two_parameters
    c = w.modulus_margin.critical.parameters
    frequency = w.nyquist.frequency
    spreads = {}
    for name, (lo, hi) in {"num[0]": (0.7, 1.3), "den[1]": (0.8, 1.2)}.items():
        margins = []
        for v in np.linspace(lo, hi, 9):
            point = {**c, name: v}
            L, stable = closed_form_loop(point["num[0]"], point["den[1]"], frequency)
            margins.append(np.min(np.abs(1 + L)) if stable else 0.0)
        spreads[name] = max(margins) - min(margins)
    assert w.margin_map.influence == pytest.approx(spreads, rel=1e-9)
    assert w.margin_map.parameters[0] == max(spreads, key=spreads.get)


def test_a_one_parameter_box_gets_a_margin_curve():
    w = worst(problem({"gain": {"relative": 0.4}}))
    g = w.margin_map
    assert g.parameters == ("gain",) and g.y.size == 0 and g.modulus_margin.shape == g.x.shape
    np.testing.assert_allclose(g.x[[0, -1]], [0.6, 1.4])
    for i in (0, 20, g.x.size - 1):
        L, stable = closed_form_loop(g.x[i], 1.0, w.nyquist.frequency)
        assert g.modulus_margin[i] == pytest.approx(np.min(np.abs(1 + L)) if stable else 0.0, rel=1e-9)


def test_an_unstable_nominal_loop_has_no_views():
    # a negative plant gain turns the PI loop's feedback positive: no critical plant, no views
    w = worst(problem({"gain": {"relative": 0.1}}, num=-1.0))
    assert w.modulus_margin.critical is None and w.nyquist is None and w.margin_map is None


def test_the_views_round_trip_through_results_json_and_draw(two_parameters):
    _, w = two_parameters
    back = json.loads(json.dumps(to_json(w)))
    assert back["margin_map"]["modulus_margin"][0] == list(w.margin_map.modulus_margin[0])
    from studio.model.codec import from_json
    from studio.model.worst_case import WorstCase

    again = from_json(WorstCase, back)
    np.testing.assert_array_equal(again.margin_map.modulus_margin, w.margin_map.modulus_margin)
    np.testing.assert_array_equal(again.nyquist.critical, w.nyquist.critical)
    for f in figures_of(w):
        assert getattr(plots, f.plot)(*f.args).startswith("<svg")


def figures_of(w):
    class Design:
        worst_case = w

    class Control:
        designs = {"pi": Design()}

    class Results:
        control = Control()

    return worst_case_section(Results()).figures


def test_a_ragged_matrix_in_results_json_is_refused_with_its_key(two_parameters):
    from studio.errors import ProblemError
    from studio.model.codec import from_json
    from studio.model.worst_case import WorstCase

    back = json.loads(json.dumps(to_json(two_parameters[1])))
    back["margin_map"]["modulus_margin"][1] = back["margin_map"]["modulus_margin"][1][:-1]
    with pytest.raises(ProblemError, match=r"margin_map\.modulus_margin: must be a list of rows of one length"):
        from_json(WorstCase, back)
    _ = read_results  # the same codec reads results.json


def test_two_dask_workers_give_the_same_worst_case_as_one_process(two_parameters):
    p = two_parameters[0]
    controller = studio.Controller(R, S, np.ones(1), np.ones(1))
    # the boxes bind, not the clock (which two searches sharing a machine would slow)
    options = {"controller": controller, "tolerance": 0.02, "max_boxes": 400, "max_seconds": 600}
    here = studio.worst_case(p, "pi", **options)
    spread = studio.worst_case(p, "pi", workers=2, **options)
    for key in ("modulus_margin", "stability_margin", "delay_margin", "sup_peak_db"):
        a, b = getattr(here, key), getattr(spread, key)
        assert (a.lower, a.upper, a.critical) == (b.lower, b.upper, b.critical), key
    assert spread.boxes == here.boxes and spread.margin_map.influence == here.margin_map.influence


@pytest.mark.parametrize("workers", [0, -1, 1.5, "2", True])
def test_a_bad_worker_count_is_refused_with_its_name(two_parameters, workers):
    from studio.errors import ProblemError

    controller = studio.Controller(R, S, np.ones(1), np.ones(1))
    with pytest.raises(ProblemError, match=r"^workers: must be a whole number >= 1 or None \(got "):
        studio.worst_case(two_parameters[0], "pi", controller=controller, max_seconds=1, workers=workers)
