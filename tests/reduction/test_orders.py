"""reduction.order: auto with a tolerance, and reduction.orders (issue 27): the order kept is the
smallest whose error meets the budget, checked by reducing at each order here; the table's HSV
bounds bracket every H∞ error (Glover: σ_{r+1} ≤ ‖G − G_r‖∞; Enns: BT's ≤ 2 Σ_{k>r} σ_k)."""

import json

import numpy as np
import pytest

import studio
from studio import cli
from tests.conftest import write_problem

GA = {"population": 30, "generations": 30, "elite": 2}
POLES = [-0.5, -2.0, -8.0, -30.0, -120.0]


def plant():
    """A fifth-order plant with poles spread over two decades (its HSV fall by a decade or so each)."""
    import control

    num = [float(np.prod(np.abs(POLES)))]
    return control.tf(num, list(np.poly(POLES)))


def test_the_order_kept_is_the_smallest_meeting_the_budget():
    auto = studio.reduce(plant(), order="auto", criterion="h2", tolerance=1e-3, ga=GA)
    assert auto.error <= 1e-3 and auto.tolerance == 1e-3 and auto.order > 1
    assert [t.order for t in auto.orders] == list(range(1, auto.order + 1))
    for k in range(1, auto.order):  # every smaller order, reduced again here, misses the budget
        assert studio.reduce(plant(), order=k, criterion="h2", ga=GA).error > 1e-3
    assert any(c.name == "order_budget" and c.passed for c in auto.checks)
    assert all(t.lower_bound is None and t.upper_bound is None for t in auto.orders)  # the HSV bound no H2 error


def test_the_bounds_bracket_every_hinf_error():
    red = studio.reduce(plant(), order=2, criterion="hinf", orders=[1], ga=GA)
    for t in red.orders:
        for error in (t.hybrid, t.ga, t.balanced_truncation):
            assert t.lower_bound <= error * (1 + 1e-6)
        assert t.hybrid <= t.balanced_truncation * (1 + 1e-9) <= t.upper_bound * (1 + 1e-6)
        assert t.seconds > 0


def control_ss():
    import control

    s = control.ss(plant())
    return s.A, s.B, s.C, s.D


def test_a_relative_budget_is_a_share_of_the_hom_norm():
    # the H2 norm of prod(p)/prod(s + p) from its Gramian, computed here: 1 % of it is the budget
    import scipy.linalg

    A, B, C, _ = (np.asarray(m, float) for m in control_ss())
    P = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
    h2 = float(np.sqrt((C @ P @ C.T)[0, 0]))
    red = studio.reduce(plant(), order="auto", criterion="h2", tolerance={"relative": 0.01}, ga=GA)
    assert red.tolerance == pytest.approx(0.01 * h2, rel=1e-6) and red.error <= red.tolerance


def test_orders_beside_a_fixed_order_keep_that_order():
    red = studio.reduce(plant(), order=2, criterion="h2", orders=[1, 3], ga=GA)
    assert red.order == 2 and [t.order for t in red.orders] == [1, 2, 3] and red.tolerance is None
    assert red.error == pytest.approx(red.orders[1].hybrid)


def test_a_budget_no_order_meets_keeps_the_last_and_says_so():
    red = studio.reduce(plant(), order="auto", criterion="h2", tolerance=1e-12, orders=[1, 2], ga=GA)
    assert red.order == 2 and red.error > 1e-12
    verdict = next(c for c in red.checks if c.name == "order_budget")
    assert verdict.passed is False and "no order up to 2" in verdict.detail


def problem_text(reduction: str) -> str:
    return (
        "name: o\nplant:\n  transfer_function: {num: [28800.0], den: [1.0, 160.5, 5196.0, 40958.0, 76800.0, 28800.0]}\n"
        f"reduction: {reduction}\nreport: {{formats: []}}\n"
    )


@pytest.mark.parametrize(
    "reduction, pattern",
    [
        ("{order: auto}", r"reduction: order: auto needs a tolerance"),
        ("{order: 2, tolerance: 0.1}", r"reduction: tolerance is the budget of order: auto"),
        ("{order: auto, tolerance: {relative: 1.5}}", r"reduction\.tolerance"),
        ("{order: auto, tolerance: -1}", r"reduction\.tolerance"),
        ("{order: 2, orders: [1, 1]}", r"reduction: orders: each order once"),
        ("{order: 2, orders: [1, 7]}", r"reduction\.orders: must be below the HOM order 5 \(got 7\)"),
        ("{order: two}", r"reduction\.order"),
    ],
)
def test_a_bad_order_setting_exits_2_with_one_line(tmp_path, capsys, reduction, pattern):
    import re

    code = cli.main(["solve", str(write_problem(tmp_path, problem_text(reduction))), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and re.search(pattern, err), err
    # one error line (after the progress line of a check that needs the analysed plant)
    assert [line for line in err.splitlines() if "error" in line] == [err.splitlines()[-1]]
    assert not (tmp_path / "out").exists()


def test_auto_in_a_problem_file_writes_the_table(tmp_path):
    text = problem_text("{order: auto, criterion: h2, tolerance: 0.1, ga: {population: 30, generations: 30, elite: 2}}")
    assert cli.main(["solve", str(write_problem(tmp_path, text)), "--out", str(tmp_path / "out")]) == 0
    red = json.loads((tmp_path / "out" / "results.json").read_text())["reduction"]
    assert red["order"] == red["orders"][-1]["order"] and red["tolerance"] == 0.1
    assert set(red["orders"][0]) == {"order", "hybrid", "ga", "balanced_truncation", "lower_bound", "upper_bound",
                                     "seconds"}  # fmt: skip


def test_no_order_is_worse_than_the_order_below():
    # a poor GA (2 generations): each order's hybrid also starts from the order below's ROM with a
    # cancelling pole-zero pair, the same model one order up, so the errors never increase
    red = studio.reduce(
        plant(), order=4, orders=[1, 2, 3], criterion="l1", ga={"population": 10, "generations": 2, "elite": 2}
    )
    errors = [t.hybrid for t in red.orders]
    assert all(b <= a * (1 + 1e-9) for a, b in zip(errors, errors[1:])), errors
