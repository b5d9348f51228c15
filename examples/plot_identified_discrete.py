"""
A plant identified in discrete time
===================================

An identification tool gives the plant in q^-1 at the controller's sampling period
(``problems/antiroll_bar_discrete.yaml``: the actuator identified at 0.1 s, 8th order). studio
reduces it in discrete time, on the l1 norm of the impulse-response sequence, with the order
chosen from a 5 % budget, designs on the discrete reduced model and checks on the identified
model itself: no conversion to continuous time.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import scipy.signal

import studio

PROBLEMS = next(p for p in (Path("problems"), Path("../problems")) if p.is_dir())  # the shipped problem files

results = studio.solve(PROBLEMS / "antiroll_bar_discrete.yaml")
red = results.reduction
print(f"order kept: {red.order}: the first whose l1 error is within {red.tolerance:.4g} (5 % of the plant's)")
for row in red.orders:
    print(f"  order {row.order}: l1 error {row.hybrid:.4g} (balanced truncation {row.balanced_truncation:.4g})")

# %%
# Impulse responses, sample by sample
# -----------------------------------
hom = results.analysis
k = np.arange(60)
_, h_hom = scipy.signal.dimpulse((hom.num, hom.den, 0.1), n=k.size)
_, h_rom = scipy.signal.dimpulse((red.rom.num[0][0], red.rom.den[0][0], 0.1), n=k.size)
fig, ax = plt.subplots(figsize=(7, 3.2))
ax.stem(k * 0.1, h_hom[0].ravel(), linefmt="k-", markerfmt="ko", basefmt=" ", label="identified (order 8)")
ax.plot(k * 0.1, h_rom[0].ravel(), "C1s", ms=4, label=f"reduced (order {red.order})")
ax.set(xlabel="t (s)", ylabel="impulse response", title="Impulse-response sequences")
ax.legend()
fig.tight_layout()

# %%
# The design on the identified model
# ----------------------------------
for name, design in results.designs.items():
    m = design.margins["hom"]
    print(f"{name} on the identified model: stable {m.stable}, modulus margin {m.modulus_margin}")
