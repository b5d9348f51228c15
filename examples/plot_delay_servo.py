"""
An integrating servo with a transport delay
===========================================

A position servo 100 / (s (s + 1) (s + 10)^2) behind a 0.05 s input delay
(``problems/servo_integrator.yaml``). The integrator is kept exactly in the reduced model, the
delay too, and the ZOH of the fractional delay is exact. Two designs share a dominant pair: with
the auxiliary poles at z = 0 the loop is fast on the reduced model and unstable on the plant;
with them at z = 0.6 both hold a modulus margin near 0.6.
"""

from pathlib import Path

import matplotlib.pyplot as plt

import studio

PROBLEMS = next(p for p in (Path("problems"), Path("../problems")) if p.is_dir())  # the shipped problem files

results = studio.solve(PROBLEMS / "servo_integrator.yaml")
print(f"reduced to order {results.reduction.order}; the integrator kept: {results.reduction.unstable_order} pole")
for name, design in results.designs.items():
    for model, m in design.margins.items():
        margin = (
            f"modulus margin {m.modulus_margin:.3f}, delay margin {m.delay_margin:.3f} s" if m.stable else "unstable"
        )
        print(f"{name:12s} on the {model.upper()}: max |pole| {m.max_pole_modulus:.4f}, {margin}")

fig, ax = plt.subplots(figsize=(7, 3.2))
for name, design in results.designs.items():
    run = design.simulation["hom"]["disturbed"]
    ax.plot(run.signals["t"], run.signals["y"], label=name)
ax.set(xlabel="t (s)", ylabel="y", ylim=(-1, 3), title="Reference step and output disturbance on the HOM")
ax.legend()
fig.tight_layout()
