"""
Synthesis from goals
====================

``type: synthesis`` asks for goals, not poles: a modulus margin of 0.5, a delay margin of one
sampling period and a bound on ``|Sup|``, to hold on the reduced model and on the real plant. An
outer search runs over the closed-loop poles, an inner convex problem (cvxpy, Clarabel) over
the Youla-Kucera parameter, and the fastest disturbance rejection on the plant wins.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import studio

PROBLEMS = next(p for p in (Path("problems"), Path("../problems")) if p.is_dir())  # the shipped problem files

problem = studio.load_problem(PROBLEMS / "antiroll_bar.yaml")
design = studio.synthesise(
    problem,
    goals={"modulus_margin": 0.5, "delay_margin": 0.1, "sup_max_db": 20.0},
    objective="disturbance_rejection",
    robust_over=["rom", "hom"],
    search={"dampings": [0.8, 1.0], "auxiliary": [0.3]},
)
s = design.synthesis
print(f"objective: {s.objective} = {s.objective_value:.3f} {s.objective_unit}")
print(f"chosen: natural frequency {s.natural_frequency:.3f} rad/s, damping {s.damping}, FIR length {s.fir_length}")
for model, scores in design.scores.items():
    print(f"{model}: " + ", ".join(f"{goal} {score:.3f}" for goal, score in scores.items()) + "  (>= 1: met)")

# %%
# The sensitivities against the templates
# ---------------------------------------
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.5), sharex=True)
for model, curves in design.curves.items():
    ax1.semilogx(curves.w, curves.syp_db, label=model)
    ax2.semilogx(curves.w, curves.sup_db, label=model)
ax1.axhline(-20 * np.log10(0.5), color="r", ls=":", label="modulus margin 0.5")
ax2.axhline(20.0, color="r", ls=":", label="|Sup| <= 20 dB")
ax1.set(xlabel="frequency (rad/s)", ylabel="dB", title="|Syp|")
ax2.set(xlabel="frequency (rad/s)", title="|Sup|")
ax1.legend(fontsize=8)
ax2.legend(fontsize=8)
fig.tight_layout()
