"""Figures drawn fast must be the figures drawn plainly.

Three shortcuts make the report's figures cheap: an emptied figure is reused for the next one of
its layout; figures go to the workers in batches of one kind; and ``studio solve`` draws the
plant's and the reduction's figures in the report process while the control stage runs. Each is
checked here against the plain way: a new figure, drawn alone, in a new process.
"""

from __future__ import annotations

import json
import random
import re
import subprocess
import sys

import matplotlib as mpl
import numpy as np
import pytest

from studio.report import figures as mfig
from studio.report.model import build_report
from studio.report.pool import BATCH, FigurePool, all_figures, batches, draw, figure_key
from studio.results import read_results
from tests.conftest import fast_copy


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """A solve by the command, as a user runs it (its report process draws ahead)."""
    tmp = tmp_path_factory.mktemp("reuse")
    out = tmp / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "studio", "solve", str(fast_copy(tmp, report=True)), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return out


def _figures(folder):
    record = read_results(json.loads((folder / "results.json").read_text()))
    return list(all_figures(build_report(record, draw=False).sections))


def _fresh(f):
    mfig._SPARE.clear()
    return draw(f.plot, f.args)


def test_a_reused_figure_draws_exactly_as_a_new_one(solved):
    figures = _figures(solved)
    fresh = [_fresh(f) for f in figures]
    order = list(range(len(figures)))
    random.Random(7).shuffle(order)
    for i in order + order[:5]:  # every figure after others of its layout, some after itself
        again = draw(figures[i].plot, figures[i].args)
        assert again == fresh[i], f"figure {i} ({figures[i].plot}) differs when drawn on a reused figure"
        assert again.size == fresh[i].size
        for a, b in zip(again.curves, fresh[i].curves):
            assert (
                a["curve"] == b["curve"]
                and np.array_equal(a["x"], b["x"], equal_nan=True)
                and np.array_equal(a["y"], b["y"], equal_nan=True)
            )


SWEEP_LIKE = {  # the figure kinds of the uncertainty and synthesis sections, on made-up data
    "margin_histograms": ({"a": np.array([0.4, 0.5, np.inf, 0.6]), "b": np.array([0.7, 0.72, 0.71, 0.9])}, []),
    "parameter_scatter": ({"k": np.arange(6.0), "m": np.arange(6.0) ** 2}, np.array([1, 1, 0, 1, 0, 1], bool), "a"),
    "envelopes": (
        {
            "frequencies": [0.1, 1.0, 10.0],
            "designs": {
                "a": {
                    k: {"min": [-1.0, None, -3.0], "max": [1.0, 2.0, 3.0], "nominal": [0.0, 1.0, 0.5]}
                    for k in ("plant_db", "loop_db", "syp_db", "typ_db")
                }
            },
        },
    ),
    "worst_poles": ({"a": {"sample": 3, "poles": [[0.5, 0.2], [0.5, -0.2], [1.1, 0.0]]}},),
    "trade_off": (
        [
            {
                "feasible": True,
                "objective": 1.0 + i,
                "damping": 0.7 + 0.1 * (i % 2),
                "worst_modulus_margin": 0.5 + 0.01 * i,
            }
            for i in range(6)
        ],
        {"objective": 2.0, "worst_modulus_margin": 0.51},
        "disturbance_rejection",
        "s",
    ),
}
STRESS = [  # same layout as the kinds above, with log or symlog scales, equal aspect, fixed limits, hidden axes
    ("pole_zero", (np.array([-1 + 2j, -1 - 2j, -30.0]), np.array([-5.0]))),
    ("convergence", (np.geomspace(1.0, 1e-3, 30), np.geomspace(10.0, 1e-2, 30), [1e-3, 5e-4], "l1")),
]


@pytest.mark.parametrize("kind", sorted(SWEEP_LIKE))
def test_every_other_figure_kind_reused_after_a_different_one(kind):
    fresh = _fresh(type("F", (), {"plot": kind, "args": SWEEP_LIKE[kind]}))
    for plot, args in STRESS:
        draw(plot, args)
    for other in SWEEP_LIKE:
        if other != kind:
            draw(other, SWEEP_LIKE[other])
    assert draw(kind, SWEEP_LIKE[kind]) == fresh


def test_drawing_leaves_matplotlibs_settings_alone(solved):
    """The report's style is applied while it draws; a user's own plots keep their rcParams."""
    before = dict(mpl.rcParams)
    for f in _figures(solved)[:6]:
        draw(f.plot, f.args)
    assert dict(mpl.rcParams) == before


def test_batches_are_of_one_kind_and_cover_every_figure_once(solved):
    figures = _figures(solved)
    found = batches(figures)
    assert sorted(i for b in found for i in b) == list(range(len(figures)))
    for b in found:
        assert len(b) <= BATCH and len({figures[i].plot for i in b}) == 1
    assert figures[found[0][0]].plot == "simulation_panel"  # the costliest first


def test_a_figure_drawn_before_is_taken_and_a_changed_one_drawn_again(solved):
    from studio.report.document import Figure

    figures = _figures(solved)
    first, second = figures[0], figures[1]
    other_arguments = Figure(second.plot, (*second.args[:-1], "changed"), second.caption)
    drawn = {figure_key(first): "<svg>drawn before</svg>", figure_key(other_arguments): "<svg>stale</svg>"}
    assert figure_key(second) not in drawn
    with FigurePool(figures, 2, drawn) as pool:
        pool.fill()
    assert first.svg == "<svg>drawn before</svg>"
    assert second.svg == _fresh(second)
    assert all(f.svg.startswith("<svg") for f in figures)


def _plots(html: str) -> list[str]:
    """The figures of report.html: their SVGs and their Plotly data."""
    return re.findall(r"<svg\b.*?</svg>", html, flags=re.S) + re.findall(
        r'<script type="application/json" class="plot-spec"[^>]*>.*?</script>', html, flags=re.S
    )


def test_figures_drawn_ahead_are_the_figures_drawn_anew(solved, tmp_path):
    """The solve drew the plant's and the reduction's figures while its control stage ran; a
    re-render in a new process draws every figure anew: the same figures, bit for bit."""
    before = _plots((solved / "report.html").read_text())
    proc = subprocess.run(
        [sys.executable, "-m", "studio", "report", str(solved)], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    after = _plots((solved / "report.html").read_text())
    assert len(before) == len(after) > 20 and before == after
    seconds = json.loads((solved / "results.json").read_text())["provenance"]["seconds"]
    assert seconds["report_figures_ahead"] > 0  # the solve did draw some figures ahead


def test_the_report_command_loads_no_solve_stage(solved):
    script = (
        "import sys, studio\n"
        f"studio.render_report({str(solved)!r})\n"
        "print(sorted(m for m in ('cvxpy', 'casadi', 'numba', 'control', 'studio.control', 'studio.reduction',"
        " 'studio.simulate', 'studio.uncertainty') if m in sys.modules))\n"
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "[]"


def test_starting_the_report_process_loads_no_report_stack():
    proc = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys, studio.report.renderer\n"
            "print(sorted(m for m in ('matplotlib', 'jinja2', 'typst') if m in sys.modules))",
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0 and proc.stdout.strip() == "[]", proc.stderr[-2000:]
