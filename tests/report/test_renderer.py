"""The report process: the same report as in-process rendering; its errors reach the caller."""

from __future__ import annotations

import pytest

import studio
from studio.errors import ProblemError
from studio.report.renderer import ReportRenderer
from studio.report.write import write_report

TINY = {
    "name": "tiny",
    "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 3.0, 2.0]}},
    "control": {"sampling_time": 0.1},
}


def test_same_html_as_in_process(tmp_path):
    data = studio.solve(studio.parse_problem(TINY))
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    with ReportRenderer() as renderer:
        renderer.render(data, tmp_path / "a", ("html",))
    write_report(data, tmp_path / "b", ("html",))
    assert (tmp_path / "a" / "report.html").read_text() == (tmp_path / "b" / "report.html").read_text()


def test_an_error_in_the_report_process_is_raised_here(tmp_path, monkeypatch):
    import studio.report.write as write

    def broken(*args, **kwargs):
        raise ProblemError("results.json: report: something the report cannot draw")

    monkeypatch.setattr(write, "write_report", broken)  # before the fork: the process inherits it
    data = studio.solve(studio.parse_problem(TINY))
    with ReportRenderer() as renderer, pytest.raises(ProblemError, match="cannot draw"):
        renderer.render(data, tmp_path, ("html",))
