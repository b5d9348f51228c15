"""Issue 16's floors on the SLICOT benchmark models (2-core machine).

    python benchmarks/state_space.py

Prints: HSV + balanced truncation + H-infinity of the BT error for the beam (n = 348), floor
<= 5 s; the whole ``studio solve`` of problems/building.yaml (floor <= 60 s) and of
problems/beam.yaml (floor <= 120 s), each in a new process.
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


def solve(name: str) -> tuple[float, str]:
    import json

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "studio", "solve", str(ROOT / "problems" / f"{name}.yaml"), "--out", tmp],
                       check=True, capture_output=True)
        seconds = time.perf_counter() - t0
        red = json.loads((Path(tmp) / "results.json").read_text())["reduction"]
    line = (f"hybrid {red['hybrid']['error']:.6g} vs BT {red['baselines']['balanced_truncation']['error']:.6g}, "
            f"GA {red['ga']['error']:.6g}, sigma_(r+1) {red['lower_bound']:.6g}")
    return seconds, line


def main() -> None:
    rows = [("HSV + BT + H-inf of the BT error, beam (n = 348)", beam_kernel(), 5.0, "")]
    for name, floor in (("building", 60.0), ("beam", 120.0)):
        seconds, line = solve(name)
        rows.append((f"studio solve problems/{name}.yaml", seconds, floor, line))
    print("| figure | seconds | floor | result |\n| --- | --- | --- | --- |")
    for what, seconds, floor, line in rows:
        print(f"| {what} | {seconds:.2f} | <= {floor:g} {'ok' if seconds <= floor else 'NOT MET'} | {line} |")


if __name__ == "__main__":
    main()
