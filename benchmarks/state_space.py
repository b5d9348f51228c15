"""Issue 16's floors on the SLICOT benchmark models (2-core machine).

    python benchmarks/state_space.py

Prints: HSV + balanced truncation + H-infinity of the BT error for the beam (n = 348), floor
<= 5 s; the whole ``studio solve`` of problems/building.yaml (floor <= 60 s), of
problems/beam.yaml (floor <= 120 s), of problems/fom.yaml (the 1006-state FOM benchmark,
floor <= 300 s) and of an 84-state H-infinity reduction to order 10 (floor <= 60 s), each in a
new process. The issue's 84-state model is a benchmark not shipped here; the stand-in is a
convection-diffusion equation on (0, 1) by central differences, n = 84, written by
``convection_diffusion`` below (a published model class, not tuned to studio).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def beam_kernel() -> float:
    import numpy as np
    import scipy.io

    from studio.plant.analysis import analyse_hom
    from studio.plant.realisation import block_realisation, state_space_plant
    from studio.reduction.baselines import balanced_truncation
    from studio.reduction.norms import hinf_norm

    data = scipy.io.loadmat(ROOT / "problems" / "models" / "beam.mat")
    t0 = time.perf_counter()
    g = state_space_plant(data["A"].toarray(), np.asarray(data["B"], float), np.asarray(data["C"], float), 0.0)
    hsv = analyse_hom(g).hankel_singular_values
    bm = block_realisation(g)
    bt = balanced_truncation(bm, 10)
    hinf, _ = hinf_norm(bm - block_realisation(bt))
    seconds = time.perf_counter() - t0
    ref = data["hsv"].ravel()
    print(f"beam: sigma_1 {hsv[0]:.6g} (file {ref[0]:.6g}), sigma_11 {hsv[10]:.6g} <= ||G - G_bt||_inf {hinf:.6g}")
    return seconds


def convection_diffusion(path: Path, n: int = 84, c: float = 20.0) -> None:
    """x_t = x_zz - c x_z on (0, 1), Dirichlet ends, n interior points; input at z = 1/4, output at 3/4."""
    import numpy as np

    h = 1.0 / (n + 1)
    A = (np.diag(-2.0 * np.ones(n)) + np.diag(np.ones(n - 1), 1) + np.diag(np.ones(n - 1), -1)) / h**2
    A += c * (np.diag(np.ones(n - 1), -1) - np.diag(np.ones(n - 1), 1)) / (2 * h)
    B = np.zeros((n, 1))
    B[n // 4, 0] = 1.0 / h
    C = np.zeros((1, n))
    C[0, 3 * n // 4] = 1.0
    np.savez(path, A=A, B=B, C=C)


CD84 = """name: cd84
plant:
  state_space:
    file: cd84.npz
reduction:
  order: 10
  criterion: hinf
  ga: {population: 60, generations: 100, elite: 4, stall_generations: 100, seed: 1}
"""


def solve(name: str, problem: Path | None = None) -> tuple[float, str]:
    import json

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        path = problem if problem is not None else ROOT / "problems" / f"{name}.yaml"
        subprocess.run(
            [sys.executable, "-m", "studio", "solve", str(path), "--out", tmp], check=True, capture_output=True
        )
        seconds = time.perf_counter() - t0
        red = json.loads((Path(tmp) / "results.json").read_text())["reduction"]
    line = (
        f"hybrid {red['hybrid']['error']:.6g} vs BT {red['baselines']['balanced_truncation']['error']:.6g}, "
        f"GA {red['ga']['error']:.6g}, sigma_(r+1) {red['lower_bound']:.6g}"
    )
    return seconds, line


def main() -> None:
    rows = [("HSV + BT + H-inf of the BT error, beam (n = 348)", beam_kernel(), 5.0, "")]
    for name, floor in (("building", 60.0), ("beam", 120.0), ("fom", 300.0)):
        seconds, line = solve(name)
        rows.append((f"studio solve problems/{name}.yaml", seconds, floor, line))
    with tempfile.TemporaryDirectory() as tmp:
        convection_diffusion(Path(tmp) / "cd84.npz")
        (Path(tmp) / "cd84.yaml").write_text(CD84)
        seconds, line = solve("cd84", Path(tmp) / "cd84.yaml")
        rows.append(("studio solve, 84-state convection-diffusion, H-inf to order 10", seconds, 60.0, line))
    print("| figure | seconds | floor | result |\n| --- | --- | --- | --- |")
    for what, seconds, floor, line in rows:
        print(f"| {what} | {seconds:.2f} | <= {floor:g} {'ok' if seconds <= floor else 'NOT MET'} | {line} |")


if __name__ == "__main__":
    from record import run_recorded

    run_recorded(main, __file__)
