"""
A controller small enough to implement
======================================

The actuator's robust design (a pole-placement design refined by a convex Youla-Kucera
problem) has R and S of degree 8. ``type: reduced`` brings them down while keeping, on the
reduced model and on the real plant, stability, the modulus and delay margins, the settling of
the disturbance and reference steps and the integral gain (``problems/antiroll_bar_reduced.yaml``).
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import studio

PROBLEMS = next(p for p in (Path("problems"), Path("../problems")) if p.is_dir())  # the shipped problem files

results = studio.solve(PROBLEMS / "antiroll_bar_reduced.yaml")
full = results.designs["robust"]
print(f"full design: degree {len(full.R) - 1}")
for name in ("robust_3", "robust_auto"):
    d = results.designs[name]
    r = d.reduction
    hom = d.margins["hom"]
    print(
        f"{name}: degree {r.order}, criterion {r.criterion_value:.4f}, meets keep {r.meets_keep}; "
        f"on the HOM: modulus margin {hom.modulus_margin:.3f}, delay margin {hom.delay_margin:.3f} s"
    )
    for note in r.notes or ():
        print("   ", note)

# %%
# The full and reduced loops on the real plant
# --------------------------------------------
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.5), sharex=True)
for name in ("robust", "robust_3", "robust_auto"):
    curves = results.designs[name].curves["hom"]
    ax1.semilogx(curves.w, curves.syp_db, label=name)
    ax2.semilogx(curves.w, curves.sup_db, label=name)
ax1.axhline(-20 * np.log10(0.5), color="r", ls=":", label="modulus margin 0.5")
ax1.set(xlabel="frequency (rad/s)", ylabel="dB", title="|Syp| on the HOM")
ax2.set(xlabel="frequency (rad/s)", title="|Sup| on the HOM")
ax1.legend(fontsize=8)
fig.tight_layout()

# %%
# Disturbance rejection on the real plant
# ---------------------------------------
fig, ax = plt.subplots(figsize=(7, 3.2))
for name in ("robust", "robust_3", "robust_auto"):
    run = results.designs[name].simulation["hom"]["disturbed"]
    ax.plot(run.signals["t"], run.signals["y"], label=name)
ax.set(xlabel="t (s)", ylabel="y", title="Reference step, then an output disturbance, on the HOM")
ax.legend(fontsize=8)
fig.tight_layout()
