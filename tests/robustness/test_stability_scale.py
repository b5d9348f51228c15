"""The stability margin's certified side (studio.robustness.scale.certified_scale): one branch and
bound over the widest scaled box, whose least unproved cell sets the certified scale.

Reference (closed form): g/(s + 1) sampled by a ZOH at T is g(1 - a)/(z - a), a = e^-T; with
S = 1 - q^-1 and R = 12 - 10.8 q^-1 the closed loop's polynomial is z^2 + p z + q,
p = 12c - 1 - a, q = a - 10.8c, c = g(1 - a), which is Schur stable iff |q| < 1 and |p| < 1 + q:
for c > 0 the loop goes unstable at c* = (2 + 2a)/22.8 (a root at z = -1).
"""

import math

import numpy as np
import pytest

from studio.robustness.batch import split_dimension
from studio.robustness.branch import Cell
from studio.robustness.family import ParameterBox, plant_family
from studio.robustness.objectives import Budget, loop_of
from studio.robustness.scale import (
    RADIAL,
    certified_scale,
    closed_loop_radius,
    radial_split,
    scale_reached,
)
from studio.robustness.stage import worst_case
from tests.robustness.test_worst_case import T, problem

R, S = np.array([12.0, -10.8]), np.array([1.0, -1.0])
A = math.exp(-T)
CRITICAL_GAIN = (2 + 2 * A) / 22.8 / (1 - A)
CRITICAL_SCALE = (CRITICAL_GAIN - 1.0) / 0.5  # gain = 1 + 0.5 k on the box's upper side


def gain_family(relative: float = 0.5):
    return plant_family(
        problem({"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}}, {"gain": {"relative": relative}})
    )


def test_the_closed_form_critical_gain_is_where_a_root_leaves_the_circle():
    family = gain_family()
    below, above = (closed_loop_radius(family, np.array([g]), R, S, 0, T)[0] for g in CRITICAL_GAIN * (1 + np.array([-1e-6, 1e-6])))  # fmt: skip
    assert below < 1 < above


@pytest.mark.parametrize("tolerance", [0.05, 0.01, 0.002])
def test_the_certified_scale_is_below_the_critical_scale_and_within_the_tolerance(tolerance):
    family = gain_family()
    lower, boxes = certified_scale(family, R, S, 0, T, CRITICAL_SCALE, Budget(tolerance, 20_000, 600))
    assert CRITICAL_SCALE * (1 - tolerance) <= lower <= CRITICAL_SCALE
    assert boxes < 20_000  # the tolerance, not the budget, ended the search


def test_a_critical_scale_many_shells_out_is_certified_within_the_tolerance():
    """Gain 1 ± 0.1: the critical scale (1.76 - 1)/0.1 = 7.6 lies four radial cuts out (1.6, 2.56,
    4.1, 6.55), each shell proved before the next is looked at."""
    family = gain_family(0.1)
    critical = (CRITICAL_GAIN - 1.0) / 0.1
    assert critical > RADIAL**4
    lower, boxes = certified_scale(family, R, S, 0, T, critical, Budget(0.01, 20_000, 600))
    assert critical * 0.99 <= lower <= critical
    assert boxes < 20_000


def test_a_cell_reaching_far_beyond_its_own_scale_is_cut_at_the_radial_edge():
    box = ParameterBox(
        ("x", "y"), np.array([1.0, 0.0]), np.array([0.5, -2.0]), np.array([2.0, 1.0]), ((None, None),) * 2
    )
    cell = lambda lo, hi: Cell(np.array(lo), np.array(hi), 0.0, 1.0)  # noqa: E731
    # holds the nominal point (scale 0): x reaches (5 - 1)/(2 - 1) = 4 above, cut at RADIAL x 1
    inner, outer = radial_split(cell([0.8, -1.0], [5.0, 0.5]), box, 0.0)
    assert inner.upper[0] == pytest.approx(1.0 + RADIAL) and outer.lower[0] == inner.upper[0]
    assert inner.lower[0] == 0.8 and outer.upper[0] == 5.0 and np.all(inner.lower[1:] == outer.lower[1:])
    assert scale_reached(outer, box) == pytest.approx(RADIAL)
    # y reaches (0 + 8)/2 = 4 below at scale 2: cut at y = -2 RADIAL x 2, the inner part above
    lo_part, hi_part = radial_split(cell([1.0, -8.0], [1.5, -4.0]), box, 2.0)
    assert hi_part.lower[1] == pytest.approx(-4 * RADIAL) and lo_part.upper[1] == hi_part.lower[1]
    assert scale_reached(hi_part, box) == pytest.approx(2.0)
    assert scale_reached(lo_part, box) == pytest.approx(2 * RADIAL)
    assert radial_split(cell([1.0, -1.0], [1.5, 0.5]), box, 0.0) is None  # within RADIAL x the box


def test_beyond_the_critical_scale_the_search_stops_at_its_budget_below_it():
    """Asked to certify a box reaching past the critical gain, the search cannot prove the cells
    holding the unstable plants: it spends its budget and certifies no more than the critical scale."""
    family = gain_family()
    lower, boxes = certified_scale(family, R, S, 0, T, 1.2 * CRITICAL_SCALE, Budget(0.001, 600, 600))
    assert boxes >= 600 and 0 < lower <= CRITICAL_SCALE


def test_the_scale_at_which_a_box_meets_a_cell():
    box = ParameterBox(
        ("x", "y"), np.array([1.0, 0.0]), np.array([0.5, -2.0]), np.array([2.0, 1.0]), ((None, None),) * 2
    )
    cell = lambda lo, hi: Cell(np.array(lo), np.array(hi), 0.0, 1.0)  # noqa: E731
    assert scale_reached(cell([0.0, -1.0], [3.0, 0.5]), box) == 0.0  # holds the nominal point
    assert scale_reached(cell([3.0, -1.0], [4.0, 0.5]), box) == pytest.approx(2.0)  # x: (3 - 1)/(2 - 1)
    assert scale_reached(cell([0.9, -7.0], [1.1, -5.0]), box) == pytest.approx(2.5)  # y: (0 + 5)/2
    assert scale_reached(cell([0.0, 2.0], [0.25, 3.0]), box) == pytest.approx(2.0)  # max(1.5, 2)


def test_the_destabilising_plant_is_proved_just_past_the_critical_scale():
    """The upper side: a plant proved unstable (its winding number, the aliasing tail bounded at
    that plant alone) within 1e-4 of the closed-form critical scale, and the certified side below it."""
    family = gain_family()
    result = worst_case(family, R, S, 0, T, Budget(tolerance=0.01, max_boxes=2000, max_seconds=600))
    margin = result.stability_margin
    assert CRITICAL_SCALE <= margin.upper <= CRITICAL_SCALE * (1 + 1e-4)
    assert 1.0 <= margin.lower <= CRITICAL_SCALE and margin.gap <= 0.01 + 1e-9
    gain = margin.critical.parameters["gain"]
    assert gain > CRITICAL_GAIN and closed_loop_radius(family, np.array([gain]), R, S, 0, T)[0] > 1


def test_an_enclosures_shares_bound_each_dimensions_first_order_change_of_n():
    """LoopEnclosure.shares (|∂N|·r over the cell, which picks the dimension to split) follow the
    derivative at the centre (central differences of N at one plant, in floating point): the
    shares differentiate the near aliases only (the far ones are a plain ball), hence the 5 %."""
    family = gain_family()
    box = family.box
    loop = loop_of(family, box, R, S, 0, T)
    theta, w, r_theta, r_w = np.array([1.1]), 5.0, 1e-3, 1e-3
    shares = loop.enclose(Cell(theta - r_theta, theta + r_theta, w - r_w, w + r_w)).shares
    h = 1e-6
    d_theta = abs(loop.at(theta + h, w)[0] - loop.at(theta - h, w)[0]) / (2 * h)
    d_w = abs(loop.at(theta, w + h)[0] - loop.at(theta, w - h)[0]) / (2 * h)
    for share, slope, radius in zip(shares, (d_theta, d_w), (r_theta, r_w)):
        assert 0.95 * slope * radius <= share <= 1.5 * slope * radius


def test_a_cell_reaching_the_searched_scale_is_cut_halfway_to_it():
    """Where RADIAL x the cell's scale lies beyond the searched box (whose outer face may hold a
    destabilising plant), the cut falls halfway between the cell's scale and that box's."""
    box = ParameterBox(("x",), np.array([1.0]), np.array([0.5]), np.array([2.0]), ((None, None),))
    cell = Cell(np.array([4.0]), np.array([5.0]), 0.0, 1.0)  # scales 3 to 4 above the nominal point
    inner, outer = radial_split(cell, box, 3.0, 4.0)
    assert inner.upper[0] == pytest.approx(4.5) and outer.lower[0] == pytest.approx(4.5)
    assert scale_reached(outer, box) == pytest.approx(3.5)
    assert radial_split(cell, box, 3.0) is None  # no searched scale given: RADIAL x 3 is beyond the cell


def test_a_cell_without_derivatives_is_split_across_its_widest_parameter():
    """Where the jets give no share (an enclosure unbounded on the cell), the split takes the
    parameter widest relative to the box's range, not the frequency that probes may favour."""
    family = gain_family()
    box = family.box
    loop = loop_of(family, box, R, S, 0, T)
    cell = Cell(box.lower.copy(), box.upper.copy(), 1.0, 1.05)
    unbounded = np.array([math.nan, math.nan])
    assert split_dimension(loop, cell, unbounded) == 0
    narrow = Cell(box.nominal.copy(), box.nominal.copy(), 0.0, math.pi / T)
    assert split_dimension(loop, narrow, unbounded) == 1  # a point in the parameters: the frequency
