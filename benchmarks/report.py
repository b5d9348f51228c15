"""Report benchmark: the whole `studio solve problems/antiroll_bar.yaml` (Table 1 GA budget), and
the report rendering alone, on this machine.

    python benchmarks/report.py

Floors (issue 18): the report (HTML + PDF) <= 1.5 s; the whole solve <= 5 s; ``studio report DIR``
(a new process) <= 2 s. (Issue 5's were 5 s and 20 s.)
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from studio.report import write_report  # noqa: E402
from studio.results import read_results  # noqa: E402


def main():
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "antiroll_bar"
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "studio", "solve", str(ROOT / "problems" / "antiroll_bar.yaml"), "--out", str(out)],
            check=True, capture_output=True,
        )
        whole = time.perf_counter() - t0
        results = json.loads((out / "results.json").read_text())
        stages = results["provenance"]["seconds"]
        renders = []
        for _ in range(3):
            t = time.perf_counter()
            write_report(read_results(results), out)
            renders.append(time.perf_counter() - t)
        commands = []
        for _ in range(3):
            t = time.perf_counter()
            subprocess.run([sys.executable, "-m", "studio", "report", str(out)], check=True, capture_output=True)
            commands.append(time.perf_counter() - t)
        pages = len(__import__("pypdf").PdfReader(out / "report.pdf").pages)
        html_kb = (out / "report.html").stat().st_size / 1024
    print("| measurement | seconds |")
    print("|---|---|")
    print(f"| whole `studio solve problems/antiroll_bar.yaml` (new process, imports included) | {whole:.2f} |")
    for k, v in stages.items():
        print(f"| stage: {k} | {v:.3f} |")
    print(f"| report rendering alone (HTML + PDF), median of 3 (floor 1.5) | {statistics.median(renders):.2f} |")
    print(f"| `studio report DIR`, new process, median of 3 (floor 2) | {statistics.median(commands):.2f} |")
    print(f"| whole solve floor | 5 |")
    print(f"\nPDF pages: {pages}; HTML size: {html_kb:.0f} kB")


if __name__ == "__main__":
    main()
