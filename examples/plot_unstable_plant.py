"""
An unstable plant: the unstable part kept, the loop stabilised
==============================================================

An open-loop unstable plant (a pole at s = +0.5) with fast stable dynamics. Every reduced
model keeps the unstable pole exactly; only the stable part is reduced, and its error is the
reported error. An RST design on the reduced model then stabilises the real plant.
"""

import matplotlib.pyplot as plt
import numpy as np

import studio

problem = studio.parse_problem(
    {
        "name": "unstable_plant",
        "plant": {"zpk": {"zeros": [-3.0], "poles": [0.5, -2.0, [-4.0, 6.0], -20.0], "gain": 200.0}},
        "reduction": {"order": 3, "criterion": "hinf", "ga": {"population": 60, "generations": 80, "seed": 1}},
        "control": {
            "sampling_time": 0.05,
            "designs": {
                "placed": {
                    "type": "pole_placement",
                    "closed_loop": {"continuous": [{"natural_frequency": 3.0, "damping": 0.8}], "auxiliary": [0.3] * 3},
                }
            },
        },
        "simulation": {"duration": 6.0, "disturbance": {"time": 3.0, "size": 0.1}},
    }
)
results = studio.solve(problem)
print("HOM poles:", np.round(results.analysis.poles, 3))
print("ROM poles:", np.round(results.reduction.rom.poles(), 3))
print(f"unstable poles kept exactly: {results.reduction.unstable_order}")
print(f"H-infinity error of the stable part: {results.reduction.error:.4g}")

# %%
# The closed loop on the plant
# ----------------------------
design = results.designs["placed"]
for model, m in design.margins.items():
    print(f"{model}: stable {m.stable}, max |pole| {m.max_pole_modulus:.4f}, modulus margin {m.modulus_margin:.3f}")

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(8, 3.5))
theta = np.linspace(0, 2 * np.pi, 400)
ax1.plot(np.cos(theta), np.sin(theta), "k", lw=0.8)
poles = design.margins["hom"].closed_loop_poles
ax1.plot(poles.real, poles.imag, "x", label="closed-loop poles on the HOM")
ax1.set(aspect="equal", xlabel="Re z", ylabel="Im z", title="Closed-loop poles")
ax1.legend(loc="lower left", fontsize=8)
run = design.simulation["hom"]["disturbed"]
ax2.plot(run.signals["t"], run.signals["y"], label="y")
ax2.plot(run.signals["t_samples"], run.signals["y_star"], "--", label="y* (reference model)")
ax2.set(xlabel="t (s)", title="Reference and disturbance steps on the HOM")
ax2.legend()
fig.tight_layout()
