"""
The Python API on python-control objects
========================================

studio's stages are functions on python-control objects: reduce a ``TransferFunction``, place
an RST controller on its ZOH model, read the loop's margins on the reduced model and on the
plant, then solve a whole problem file and take its robust design's loop back as a
python-control object. The GA runs with a small budget here, to keep the page quick.
"""

# %%
# Reduce a python-control model
# -----------------------------
from pathlib import Path

import control
import matplotlib.pyplot as plt
import numpy as np

import studio

PROBLEMS = next(p for p in (Path("problems"), Path("../problems")) if p.is_dir())  # the shipped problem files

# the paper's 8th-order actuator, eq. (5)
G = control.tf(
    [1.135e4, 1.135e7, 1.897e9, 1.897e12],
    [1, 122.1, 2.175e5, 2.421e7, 8.836e8, 4.288e9, 1.046e11, 1.167e11, 3.271e10],
)
red = studio.reduce(G, order=2, criterion="l1", seed=1, ga={"population": 60, "generations": 60})
print("ROM:", red.rom)
print(
    f"L1 error {red.error:.6f} (GA alone {red.ga.error:.6f}, balanced truncation "
    f"{red.baselines['balanced_truncation'].error:.6f}, Hankel lower bound {red.lower_bound:.4f})"
)

# %%
# RST pole placement on the ROM, margins on the ROM and on the plant
# ------------------------------------------------------------------
Ts = 0.1
Gd = control.c2d(red.rom, Ts)
pair = np.exp(Ts * np.roots([1, 2 * 0.7 * 2.0, 2.0**2]))  # 2 rad/s, damping 0.7
ctrl = studio.place_rst(Gd, list(pair[:1]), integrator=True, auxiliary=[0.5])
print("R =", np.round(ctrl.R, 5), " S =", np.round(ctrl.S, 5))
for name, plant in (("ROM", Gd), ("HOM", control.c2d(G, Ts))):
    info = studio.analyse_loop(plant, ctrl)
    print(
        f"{name}: stable {info.stable}, max |pole| {info.max_pole_modulus:.4f}, "
        f"modulus margin {info.modulus_margin}, delay margin {info.delay_margin} s"
    )

# %%
# A whole problem file, and its robust design's loop as a python-control object
# -----------------------------------------------------------------------------
problem = studio.load_problem(PROBLEMS / "antiroll_bar.yaml")
settings = problem.model_dump(mode="json", by_alias=True)
settings["reduction"]["ga"].update(population=60, generations=60)
res = studio.solve(studio.parse_problem(settings))
robust = res.designs["robust"]
m = robust.margins["hom"]
print(
    f"robust design on the HOM: stable {m.stable}, modulus margin {m.modulus_margin:.3f}, delay margin {m.delay_margin:.3f} s"
)

L = robust.loop("hom")  # the open loop on the HOM, a discrete control.TransferFunction
w = np.logspace(-2, np.log10(np.pi / Ts), 400)
response = L(np.exp(1j * w * Ts))
fig, ax = plt.subplots(figsize=(5, 5))
ax.plot(response.real, response.imag, label="L on the HOM")
theta = np.linspace(0, 2 * np.pi, 300)
ax.plot(-1 + m.modulus_margin * np.cos(theta), m.modulus_margin * np.sin(theta), "r:", label="modulus margin")
ax.plot(-1, 0, "k+")
ax.set(xlim=(-2.5, 1.5), ylim=(-2, 2), aspect="equal", xlabel="Re L", ylabel="Im L", title="Nyquist, robust design")
ax.legend(fontsize=8)
fig.tight_layout()
