# %% [markdown]
# # studio from Python: reduce a python-control model, design a robust RST, read its margins
#
# A script in percent-cell format: open it in Jupyter (jupytext) or VS Code and run cell by cell,
# or run it whole with `python examples/notebook_quickstart.py`.

# %%
import control
import numpy as np

import studio

# the paper's 8th-order actuator, eq. (5), as a python-control transfer function
G = control.tf(
    [1.135e4, 1.135e7, 1.897e9, 1.897e12],
    [1, 122.1, 2.175e5, 2.421e7, 8.836e8, 4.288e9, 1.046e11, 1.167e11, 3.271e10],
)

# %% GA + IPOPT (the hybrid) to second order by L1; a small GA budget keeps this quick
red = studio.reduce(G, order=2, criterion="l1", seed=1, ga={"population": 60, "generations": 60})
print("ROM:", red.rom)
print(
    f"L1 error {red.error:.6f} (GA alone {red.ga.error:.6f}, balanced truncation "
    f"{red.baselines['balanced_truncation'].error:.6f}, Hankel lower bound {red.lower_bound:.4f})"
)

# %% ZOH at Ts = 0.1 s with python-control, then RST pole placement on the ROM
Ts = 0.1
Gd = control.c2d(red.rom, Ts)
poles = np.roots([1, -2 * np.exp(-0.7 * 2 * Ts) * np.cos(2 * Ts * np.sqrt(1 - 0.7**2)), np.exp(-2 * 0.7 * 2 * Ts)])
ctrl = studio.place_rst(Gd, list(poles[:1]) + [0.5], integrator=True)
print("R =", np.round(ctrl.R, 5), " S =", np.round(ctrl.S, 5))

# %% the loop's margins on the ROM and on the discretised HOM (the real plant)
for name, plant in (("ROM", Gd), ("HOM", control.c2d(G, Ts))):
    info = studio.analyse_loop(plant, ctrl)
    print(
        f"{name}: stable {info.stable}, max |pole| {info.max_pole_modulus:.4f}, "
        f"modulus margin {info.modulus_margin}, delay margin {info.delay_margin} s"
    )

# %% the whole problem file, with the robust (Youla, cvxpy) design the file asks for
problem = studio.load_problem("problems/antiroll_bar.yaml")
problem = studio.parse_problem(
    {
        **problem.model_dump(mode="json"),
        "reduction": {**problem.reduction.model_dump(mode="json"), "ga": {"population": 60, "generations": 60}},
    }
)
res = studio.solve(problem)
robust = res.designs["robust"]
m = robust.margins["hom"]
print(
    f"robust design on the HOM: stable {m.stable}, modulus margin {m.modulus_margin:.3f}, "
    f"delay margin {m.delay_margin:.3f} s"
)
print("open loop L(z) on the HOM:", robust.loop("hom").dt, "s sampling")
res  # noqa: B018 -- in Jupyter this cell shows the report's summary (Results._repr_html_)
