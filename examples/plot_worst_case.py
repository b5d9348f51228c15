"""
A worst-case certificate over an uncertainty box
================================================

The actuator's payload, oil bulk modulus and hydraulic stiffness vary from car to car
(``problems/antiroll_bar_uncertain.yaml``: +-30 %, +-20 %, +-10 %). A sweep would say how often
the robust design holds; the worst case says whether it holds for *every* actuator of the box:
certified lower bounds of the modulus and delay margins (ball arithmetic over boxes of
parameters and frequencies), the plant that attains each, and the gap between the two. This
page asks for a 5 % gap, looser than the problem file's, to stay quick.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import studio

PROBLEMS = next(p for p in (Path("problems"), Path("../problems")) if p.is_dir())  # the shipped problem files

worst = studio.worst_case(PROBLEMS / "antiroll_bar_uncertain.yaml", "robust", tolerance=0.05)
print(f"stable over the whole box: {worst.stable_over_box}")
for name in ("modulus_margin", "delay_margin"):
    bound = getattr(worst, name)
    print(f"{name}: certified >= {bound.lower:.4f}, attained {bound.upper:.4f} (gap {100 * bound.gap:.2f} %)")
    print(f"    critical plant: {bound.critical.parameters}, at {bound.critical.frequency:.3f} rad/s")
print(f"|Sup| certified <= {worst.sup_peak_db.upper:.2f} dB")

# %%
# The critical plant's Nyquist curve
# ----------------------------------
# The nominal loop and the loop of the plant that attains the least modulus margin, with the
# certified and attained margins as circles about -1.
nyq = worst.nyquist
fig, ax = plt.subplots(figsize=(5, 5))
for label, points in (("nominal plant", nyq.nominal), ("critical plant", nyq.critical)):
    ax.plot(points.real, points.imag, label=label)
theta = np.linspace(0, 2 * np.pi, 300)
for radius, style, label in (
    (worst.modulus_margin.lower, "r-", "certified"),
    (worst.modulus_margin.upper, "r:", "attained"),
):
    ax.plot(-1 + radius * np.cos(theta), radius * np.sin(theta), style, lw=0.8, label=f"{label} margin")
ax.plot(-1, 0, "k+")
ax.set(xlim=(-2.5, 1.0), ylim=(-1.75, 1.75), aspect="equal", xlabel="Re L", ylabel="Im L", title="Nyquist")
ax.legend(fontsize=8, loc="lower right")
fig.tight_layout()
