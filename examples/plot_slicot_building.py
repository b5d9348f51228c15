"""
A SLICOT benchmark: the hospital building, 48 states
====================================================

The Los Angeles University Hospital building of the SLICOT benchmark collection, read from
its MATLAB file as a state space (``problems/building.yaml``), reduced to order 10 by the
H-infinity norm: the GA, then IPOPT, against balanced truncation. studio keeps the matrices
and never expands the transfer function into coefficients. The GA runs here with a smaller
budget than the problem file's (40 individuals, 40 generations), to keep this page quick.
"""

from pathlib import Path

import control
import matplotlib.pyplot as plt
import numpy as np
import scipy.io

import studio

PROBLEMS = next(p for p in (Path("problems"), Path("../problems")) if p.is_dir())  # the shipped problem files

problem = studio.load_problem(PROBLEMS / "building.yaml")
settings = problem.model_dump(mode="json", by_alias=True)
settings["plant"]["state_space"]["file"] = str(PROBLEMS / "models" / "build.mat")
settings["reduction"]["ga"].update(population=40, generations=40, stall_generations=40)
results = studio.solve(studio.parse_problem(settings))
reduction = results.reduction
print(f"HOM order {results.analysis.order}; ROM order {reduction.order}")
print(f"H-infinity error: hybrid {reduction.error:.4g}, GA alone {reduction.ga.error:.4g}")
print(f"                  balanced truncation {reduction.baselines['balanced_truncation'].error:.4g}")
print(f"Hankel lower bound (no order-10 model does better): {reduction.lower_bound:.4g}")

# %%
# Hankel singular values
# ----------------------
# The (r+1)-th Hankel singular value bounds every order-r model's H-infinity error from below.
hsv = results.analysis.hankel_singular_values
fig, ax = plt.subplots(figsize=(7, 3.0))
ax.semilogy(np.arange(1, hsv.size + 1), hsv, "o", ms=4)
ax.axvline(reduction.order + 0.5, color="grey", lw=0.8)
ax.set(xlabel="index", ylabel="Hankel singular value", title="Hankel singular values of the building")
fig.tight_layout()

# %%
# Frequency responses
# -------------------
# The plant's response from its matrices, the reduced models' from their coefficients.
data = scipy.io.loadmat(PROBLEMS / "models" / "build.mat")
A, B, C = (np.asarray(data[k].todense() if hasattr(data[k], "todense") else data[k], float) for k in "ABC")
w = np.logspace(0, 2.5, 800)
plant = np.array([(C @ np.linalg.solve(1j * wk * np.eye(A.shape[0]) - A, B)).item() for wk in w])
fig, ax = plt.subplots(figsize=(7, 3.5))
ax.loglog(w, np.abs(plant), "k", label="building (48 states)")
ax.loglog(w, np.abs(reduction.rom(1j * w)), "--", label="hybrid ROM (10)")
bt = reduction.baselines["balanced_truncation"]
ax.loglog(w, np.abs(control.tf(bt.num, bt.den)(1j * w)), ":", label="balanced truncation (10)")
ax.set(xlabel="frequency (rad/s)", ylabel="|G(jw)|", title="The building and its order-10 models")
ax.legend()
fig.tight_layout()
