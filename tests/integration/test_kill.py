"""kill -9 at any moment of a solve: the output folder holds the previous complete set or the new one."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from tests.conftest import MINIMAL, write_problem

PROBLEM = (
    MINIMAL
    + """description: RUN
reduction: {order: 1, ga: {population: 20, generations: 20, elite: 2}}
control:
  sampling_time: 0.1
  designs:
    pp: {type: pole_placement, closed_loop: {continuous: [{natural_frequency: 2.0, damping: 0.8}]}}
report: {formats: [html, pdf]}
"""
)


def _running(path) -> list[int]:
    """Processes whose command line names ``path`` (Linux /proc; empty elsewhere)."""
    found = []
    for entry in Path("/proc").glob("[0-9]*"):
        try:
            if str(path).encode() in (entry / "cmdline").read_bytes():
                found.append(int(entry.name))
        except OSError:
            continue
    return found


def _solve(path, out):
    return subprocess.Popen(
        [sys.executable, "-m", "studio", "solve", str(path), "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


def test_kill_minus_9_never_mixes_two_runs(tmp_path):
    out = tmp_path / "out"
    first = write_problem(tmp_path, PROBLEM.replace("RUN", "first-run"), "first.yaml")
    assert _solve(first, out).wait(timeout=240) == 0
    second = write_problem(tmp_path, PROBLEM.replace("RUN", "second-run"), "second.yaml")
    seen = set()
    for delay in (0.4, 0.9, 1.4, 1.9, 2.3):  # the solve takes about 2.4 s: start-up, pipeline, report, writing
        proc = _solve(second, out)
        time.sleep(delay)
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        names = sorted(p.name for p in out.iterdir())
        assert names == ["curves.parquet", "report.html", "report.pdf", "results.json"], names
        run = json.loads((out / "results.json").read_text())["problem"]["description"]
        assert run in ("first-run", "second-run")
        assert run in (out / "report.html").read_text(encoding="utf-8")  # the report of the same run
        seen.add(run)
    # a killed run leaves its staging folder; the next run removes it
    assert _solve(second, out).wait(timeout=240) == 0
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]
    # and no process of a killed run outlives it (the report process and its figure workers)
    deadline = time.monotonic() + 10
    while _running(second) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _running(second), _running(second)
    assert json.loads((out / "results.json").read_text())["problem"]["description"] == "second-run"
