"""Start-up benchmark (issue 24): how long a user waits for `studio solve`, from outside.

    python benchmarks/start.py [--runs 7]

Three solves in a new process each (imports, numba's cache and the report process included):

* the antiroll plant and reduction with a 1-generation GA, no control, no report;
* the same with the paper's Table 1 GA (150 x 1500): the difference is the GA's own cost;
* the whole `studio solve problems/antiroll_bar.yaml`, HTML, PDF and curves.parquet.

Also the L1 fitness kernels (numba's start-up, then one call on 150 individuals for numba and
for its numpy twin) behind ``reduction.recurrences.COMPILE_BREAK_EVEN``. This VM's speed drifts
(a fixed Python loop, the "reference", has varied several-fold within an hour), so the
reference is printed beside every figure.
"""

from __future__ import annotations

import argparse
import compileall
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).parent))
from report import reference  # noqa: E402 - the report benchmark's machine-speed loop

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "problems" / "antiroll_bar.yaml"

KERNEL_CODE = """
import json, time
t0 = time.perf_counter()
import numba
t1 = time.perf_counter()
import numpy as np
from dataclasses import replace
from studio.problem import load_problem
from studio.reduction.fitness import BatchFitness
from studio.reduction.rom import RomParametrisation
from studio.reduction.target import build_target
from studio.workflows.check import prepare_plant
plant, _ = prepare_plant(load_problem({problem!r}))
f = BatchFitness.build(build_target(plant.hom).stable, RomParametrisation(2), "l1")
genes = np.random.default_rng(0).uniform(-1, 1, (150, 4))
t2 = time.perf_counter()
f(genes)
t3 = time.perf_counter()
def per_call(fn):
    t = time.perf_counter()
    for _ in range(20):
        fn(genes)
    return (time.perf_counter() - t) / 20
print(json.dumps({{"numba_import": t1 - t0, "first_call": t3 - t2, "numba_call": per_call(f),
                  "numpy_call": per_call(replace(f, compiled=False))}}))
"""


def solve_seconds(problem: Path, out: Path) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "studio", "solve", str(problem), "--out", str(out)], check=True,
                   capture_output=True, cwd=ROOT)  # fmt: skip
    return time.perf_counter() - t0


def variants(folder: Path) -> dict[str, Path]:
    """The 1-generation and Table 1 reduction problems (no control, no report), and the paper's."""
    base = yaml.safe_load(PROBLEM.read_text())
    out = {}
    for name, generations in (("1-generation GA, no report", 1), ("Table 1 GA 150 x 1500, no report", 1500)):
        p = {"name": "start", "plant": base["plant"], "reduction": base["reduction"], "report": {"formats": []}}
        p["reduction"]["ga"]["generations"] = generations
        path = folder / f"g{generations}.yaml"
        path.write_text(yaml.safe_dump(p, sort_keys=False))
        out[name] = path
    out["whole antiroll_bar.yaml with HTML, PDF, curves"] = PROBLEM
    return out


def main(argv=None) -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        problems = variants(folder)
        # an installed studio has its bytecode compiled; a development tree under
        # PYTHONDONTWRITEBYTECODE would compile every changed module at each start instead
        compileall.compile_dir(ROOT / "studio", quiet=1)
        solve_seconds(problems["1-generation GA, no report"], folder / "warm")  # caches written
        print(f"| solve (new process, median of {args.runs}, fastest-slowest) | seconds | reference loop (s) |")
        print("| --- | --- | --- |")
        for name, path in problems.items():
            times, refs = [], []
            for i in range(args.runs):
                refs.append(reference())
                times.append(solve_seconds(path, folder / f"out{i}"))
            print(f"| {name} | {statistics.median(times):.2f} ({min(times):.2f}-{max(times):.2f}) | "
                  f"{statistics.median(refs):.2f} |")  # fmt: skip
        out = subprocess.run([sys.executable, "-c", KERNEL_CODE.format(problem=str(PROBLEM))], check=True,
                             capture_output=True, text=True, cwd=ROOT)  # fmt: skip
        k = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"\nnumba import {k['numba_import']:.2f} s, first kernel call {k['first_call']:.2f} s; one call on 150 "
              f"individuals: numba {1e3 * k['numba_call']:.2f} ms, numpy {1e3 * k['numpy_call']:.2f} ms")  # fmt: skip


if __name__ == "__main__":
    from record import run_recorded

    run_recorded(main, __file__)
