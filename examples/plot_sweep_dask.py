"""
A sweep on Dask
===============

``studio sweep`` (``studio.sweep`` from Python) solves the nominal problem, keeps its designs
fixed, and checks each on every plant drawn from the uncertainty section, on a Dask cluster:
an embedded ``LocalCluster`` by default, or an existing one given by its scheduler's address
(``scheduler="tcp://host:8786"``). The results are the same, value for value, whatever the
number of workers. Here: 300 Latin-hypercube actuators of
``problems/antiroll_bar_uncertain.yaml`` on two worker processes, and the robust design's
modulus margin over them. The ``__main__`` guard lets the worker processes import this script.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pyarrow.parquet as pq

import studio

PROBLEMS = next(p for p in (Path("problems"), Path("../problems")) if p.is_dir())  # the shipped problem files

if __name__ == "__main__":
    out = Path(tempfile.mkdtemp()) / "sweep"
    summary = studio.sweep(PROBLEMS / "antiroll_bar_uncertain.yaml", out, samples=300, workers=2, formats=[])
    for name, design in summary["designs"].items():
        low, high = design["p_stable_wilson95"]
        print(f"{name:8s} P(stable) = {design['p_stable']:.3f}  (95 % Wilson interval [{low:.3f}, {high:.3f}])")

    table = pq.read_table(out / "sweep" / "samples.parquet").to_pydict()
    margin = np.asarray(table["robust.modulus_margin"], float)
    beta_e = np.asarray(table["beta_e"], float)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.5))
    ax1.hist(margin[np.isfinite(margin)], bins=30)
    ax1.axvline(0.5, color="r", ls=":", label="target 0.5")
    ax1.set(xlabel="modulus margin", ylabel="samples", title="robust design")
    ax1.legend()
    ax2.scatter(beta_e, margin, s=6)
    ax2.set(xlabel="beta_e (N/m^2)", ylabel="modulus margin", title="against the oil's bulk modulus")
    fig.tight_layout()
