"""
The paper's actuator: GA-based L1 reduction, then RST pole placement
====================================================================

The starting point of studio: an 8th-order hydraulic anti-roll-bar actuator, reduced to 2nd
order by a genetic algorithm on the L1 norm of the impulse-response error, refined by IPOPT,
then controlled by RST pole placement at Ts = 0.1 s. The problem file is the shipped
``problems/antiroll_bar.yaml``, with the paper's GA settings (its Table 1).
"""

# %%
# Solve the problem file
# ----------------------
from pathlib import Path

import control
import matplotlib.pyplot as plt
import numpy as np

import studio

PROBLEMS = next(p for p in (Path("problems"), Path("../problems")) if p.is_dir())  # the shipped problem files

results = studio.solve(PROBLEMS / "antiroll_bar.yaml")
reduction = results.reduction
print(f"L1 error: hybrid {reduction.error:.5f}, GA alone {reduction.ga.error:.5f}")
for name, model in reduction.baselines.items():
    print(f"          {name}: {model.error:.5f}")
print(f"Hankel lower bound sigma_3: {reduction.lower_bound:.5f}")

# %%
# The reduced model against the plant
# -----------------------------------
# Step responses of the 8th-order plant (HOM) and of the hybrid reduced model (ROM).
hom = results.hom  # the HOM as a python-control transfer function
t = np.linspace(0, 30, 1500)
fig, ax = plt.subplots(figsize=(7, 3.2))
ax.plot(t, control.step_response(hom, t).outputs, "k", label="HOM (order 8)")
ax.plot(t, control.step_response(reduction.rom, t).outputs, "--", label="hybrid ROM (order 2)")
ax.set(xlabel="t (s)", ylabel="step response", title="Step responses")
ax.legend()
fig.tight_layout()

# %%
# The designs on the real plant
# -----------------------------
# Each design was made on a reduced model; what counts is its loop on the HOM. The paper's
# design is stable on its reduced model and unstable on the HOM; the robust design (a convex
# Youla-Kucera refinement) holds the templates on both.
for name, design in results.designs.items():
    m = design.margins["hom"]
    margin = f"modulus margin {m.modulus_margin:.3f}" if m.stable else "no margin"
    print(f"{name:8s} on the HOM: max |pole| {m.max_pole_modulus:.4f}, {margin}")

fig, ax = plt.subplots(figsize=(7, 3.2))
for name, design in results.designs.items():
    curves = design.curves["hom"]
    if design.margins["hom"].stable:
        ax.semilogx(curves.w, curves.syp_db, label=name)
ax.axhline(-20 * np.log10(0.5), color="r", ls=":", label="template: modulus margin 0.5")
ax.set(xlabel="frequency (rad/s)", ylabel="|Syp| (dB)", title="Output sensitivity on the HOM")
ax.legend()
fig.tight_layout()


# %%
# The paper's printed numbers against studio's
# --------------------------------------------
# The problem file lists the paper's printed figures as claims; studio computes each one.
def shown(value) -> str:
    if isinstance(value, list):
        return "[" + ", ".join(shown(v) for v in value[:4]) + (", ...]" if len(value) > 4 else "]")
    return f"{value:.4g}" if isinstance(value, float) else str(value)


for row in results.paper_comparison:
    print(f"{row['quantity'][:50]:50s} paper {shown(row['paper'])}\n{'':50s} studio {shown(row['studio'])}")
