"""
One controller for a family of models
=====================================

A servo identified at three loads: its resonance moves from 6 to 12 rad/s
(``problems/servo_family.yaml``). The nominal model is the problem's plant, the two others its
``models``; every design is analysed on all three. A pole-placement design on the nominal model
loses margin on the light load; a synthesis with ``robust_over: all`` holds a modulus margin of
0.5 on every model. Its reference step still rings on the heavy load: no goal asks for damping.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import studio

PROBLEMS = next(p for p in (Path("problems"), Path("../problems")) if p.is_dir())  # the shipped problem files

results = studio.solve(PROBLEMS / "servo_family.yaml")
for name, design in results.designs.items():
    for model, m in design.margins.items():
        print(f"{name:7s} on {model:6s}: stable {m.stable}, modulus margin {m.modulus_margin:.3f}")

# %%
# The output sensitivity on each model
# ------------------------------------
fig, axes = plt.subplots(1, 2, figsize=(9, 3.5), sharey=True)
for ax, name in zip(axes, ("placed", "tuned")):
    for model, curves in results.designs[name].curves.items():
        ax.semilogx(curves.w, curves.syp_db, label=model)
    ax.axhline(-20 * np.log10(0.5), color="r", ls=":", label="modulus margin 0.5")
    ax.set(xlabel="frequency (rad/s)", title=f"|Syp|, {name}")
axes[0].set_ylabel("dB")
axes[1].legend(fontsize=8)
fig.tight_layout()

# %%
# The disturbance response on each model
# --------------------------------------
fig, ax = plt.subplots(figsize=(7, 3.2))
for model, runs in results.designs["tuned"].simulation.items():
    run = runs["disturbed"]
    ax.plot(run.signals["t"], run.signals["y"], label=model)
ax.set(xlabel="t (s)", ylabel="y", title="The synthesised controller on the three loads")
ax.legend()
fig.tight_layout()
