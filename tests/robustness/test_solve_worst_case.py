"""``uncertainty.worst_case`` in ``studio solve``: results.json keys, the report section, errors."""

import json
import re

import pytest

from studio import cli
from studio.results.record import read_results
from tests.conftest import write_problem

PROBLEM = """name: w
plant:
  transfer_function: {num: [1.0], den: [NUM_DEN]}
control:
  sampling_time: 0.1
  designs:
    pi: {type: given, model: hom, R: [0.3, -0.25], S: [1.0, -1.0]}
uncertainty:
  parameters:
    gain: {relative: 0.2}
  worst_case: WORST
"""


def text(worst="{tolerance: 0.05, max_seconds: 2}", den="1.0, 1.0"):
    return PROBLEM.replace("WORST", worst).replace("NUM_DEN", den)


def test_solve_writes_every_designs_worst_case_and_its_report_section(tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main(["solve", str(write_problem(tmp_path, text())), "--out", str(out)]) == 0
    data = json.loads((out / "results.json").read_text())
    w = data["control"]["designs"]["pi"]["worst_case"]
    for key in ("stability_margin", "modulus_margin", "delay_margin", "sup_peak_db"):
        assert {"lower", "upper", "gap", "critical", "certified"} <= set(w[key])
    assert {"seconds", "boxes", "tolerance", "reached", "stable_over_box"} <= set(w)
    m = w["modulus_margin"]
    assert m["certified"] == "lower" and m["lower"] <= m["upper"]
    assert set(m["critical"]["parameters"]) == {"gain"} and m["critical"]["frequency"] > 0
    assert read_results(data).control.designs["pi"].worst_case.modulus_margin.lower == m["lower"]
    assert "Worst case over the uncertainty box" in (out / "report.html").read_text()


def test_worst_case_true_takes_the_defaults():
    import yaml

    import studio

    p = studio.parse_problem(yaml.safe_load(text("true")))
    assert p.uncertainty.worst_case.tolerance == 0.01 and p.uncertainty.worst_case.reach == 3.0
    assert studio.parse_problem(yaml.safe_load(text("false"))).uncertainty.worst_case is None


@pytest.mark.parametrize(
    "worst, den, pattern",
    [
        ("{tolerance: 2}", "1.0, 1.0", r"uncertainty\.worst_case\.tolerance"),
        ("{max_boxes: 5}", "1.0, 1.0", r"uncertainty\.worst_case\.max_boxes"),
        ("{bogus: 1}", "1.0, 1.0", r"uncertainty\.worst_case\.bogus"),
        ("true", "1.0", r"uncertainty\.worst_case: the plant must be strictly proper"),
    ],
)
@pytest.mark.parametrize("command", ["solve", "check"])
def test_bad_worst_case_exits_2_with_one_line(tmp_path, capsys, worst, den, pattern, command):
    path = write_problem(tmp_path, text(worst, den))
    argv = [command, str(path), *(["--out", str(tmp_path / "out")] if command == "solve" else [])]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert re.search(pattern, " ".join(err.split())), err
    assert "Traceback" not in err and sum(line.startswith("error:") for line in err.splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_the_sweep_section_flags_a_sample_below_the_certified_bound():
    from studio.model.worst_case import WorstBound, WorstCase
    from studio.report.sections.uncertainty import certified_rows

    def case(lower):
        bound = WorstBound(lower, 0.6, None, None, "lower")
        none = WorstBound(None, None, None, None, "none")
        return WorstCase(bound, bound, none, none, True, 1.0, 10, 0.01, True, None)

    summary = {
        "designs": {
            "a": {"worst": {"stable": True, "modulus_margin": 0.52}},
            "b": {"worst": {"stable": True, "modulus_margin": 0.49}},
            "c": {"worst": {"stable": True, "modulus_margin": 0.3}},
        }
    }
    rows, status = certified_rows(summary, {"a": case(0.5), "b": case(0.5)})
    assert [r[0] for r in rows] == ["a", "b"] and status == ["pass", "fail"]
    assert "CHECK FAILED" in rows[1][-1]
