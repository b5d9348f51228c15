"""Report benchmark: the whole `studio solve problems/antiroll_bar.yaml` (Table 1 GA budget), the
report rendering alone, and `studio report DIR`, on this machine.

    python benchmarks/report.py [--runs N]

Floors (issue 18): the report (HTML + PDF) <= 1.5 s; the whole solve <= 5 s; ``studio report DIR``
(a new process) <= 2 s. (Issue 5's were 5 s and 20 s.)

Each figure is the median of N runs (default 5), with the fastest and the slowest beside it: this
2-core VM's speed drifts (the same pure-Python loop, timed before every run and printed as the
"reference", has varied by 60 % back to back), so the fastest run is the code's own speed and the
median that of the machine as it was. The commands run as a user runs them, in new processes, with
Python's bytecode cache on (its default; a PYTHONDONTWRITEBYTECODE=1 in the environment is lifted
for the runs, and a first, unmeasured run writes the cache).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def timed(command) -> float:
    t = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True, env=ENV, cwd=ROOT)
    return time.perf_counter() - t


def reference() -> float:
    """Seconds of a fixed pure-Python loop: how fast the machine is right now."""
    t = time.perf_counter()
    total = 0
    for i in range(3_000_000):
        total += i
    return time.perf_counter() - t


def spread(xs) -> str:
    return f"{statistics.median(xs):.2f} ({min(xs):.2f} – {max(xs):.2f})"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=5)
    runs = parser.parse_args().runs
    from studio.report import write_report
    from studio.results import read_results

    problem = str(ROOT / "problems" / "antiroll_bar.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "antiroll_bar"
        solve = [sys.executable, "-m", "studio", "solve", problem, "--out", str(out)]
        timed(solve)  # writes the bytecode cache; not measured
        wholes, stages, references = [], [], []
        for _ in range(runs):
            references.append(reference())
            wholes.append(timed(solve))
            stages.append(json.loads((out / "results.json").read_text())["provenance"]["seconds"])
        results = json.loads((out / "results.json").read_text())
        renders = []
        for _ in range(runs):
            references.append(reference())
            t = time.perf_counter()
            write_report(read_results(results), out)
            renders.append(time.perf_counter() - t)
        commands = []
        for _ in range(runs):
            references.append(reference())
            commands.append(timed([sys.executable, "-m", "studio", "report", str(out)]))
        pages = len(__import__("pypdf").PdfReader(out / "report.pdf").pages)
        html_kb = (out / "report.html").stat().st_size / 1024
    print(f"median of {runs} runs (fastest – slowest)\n")
    print("| measurement | seconds | floor |")
    print("|---|---|---|")
    print(f"| whole `studio solve problems/antiroll_bar.yaml` (new process, imports included) | {spread(wholes)} | 5 |")
    for k in stages[0]:
        values = [s[k] for s in stages if k in s]
        print(f"| stage: {k} | {statistics.median(values):.3f} | |")
    print(f"| report rendering alone (HTML + PDF + curves.parquet), in process | {spread(renders)} | 1.5 |")
    print(f"| `studio report DIR`, new process | {spread(commands)} | 2 |")
    print(f"| reference: a fixed pure-Python loop, before each run | {spread(references)} | |")
    print(f"\nPDF pages: {pages}; HTML size: {html_kb:.0f} kB")


if __name__ == "__main__":
    from record import run_recorded

    run_recorded(main, __file__)
