"""
Choosing the order: the error against the order
================================================

``order: auto`` reduces at increasing orders and keeps the first whose error meets a budget.
This example reduces the paper's actuator at orders 1 to 4, and draws the hybrid's, the GA's
and balanced truncation's L1 error beside the Hankel lower bound.
"""

import control
import matplotlib.pyplot as plt

import studio

G = control.tf(
    [1.135e4, 1.135e7, 1.897e9, 1.897e12],
    [1, 122.1, 2.175e5, 2.421e7, 8.836e8, 4.288e9, 1.046e11, 1.167e11, 3.271e10],
)
red = studio.reduce(
    G,
    order="auto",
    orders=[1, 2, 3, 4],
    tolerance={"relative": 0.05},
    criterion="l1",
    seed=1,
    ga={"population": 60, "generations": 80},
)
print(f"order kept: {red.order} (L1 error {red.error:.4f})")

orders = [row.order for row in red.orders]
fig, ax = plt.subplots(figsize=(7, 3.5))
ax.semilogy(orders, [row.hybrid for row in red.orders], "o-", label="hybrid (GA + IPOPT)")
ax.semilogy(orders, [row.ga for row in red.orders], "s--", label="GA alone")
ax.semilogy(orders, [row.balanced_truncation for row in red.orders], "^:", label="balanced truncation")
ax.semilogy(orders, [row.lower_bound for row in red.orders], "k_", ms=20, label="lower bound")
ax.axvline(red.order, color="grey", lw=0.8)
ax.set(xlabel="order", ylabel="L1 error", xticks=orders, title="Error against order")
ax.legend()
fig.tight_layout()
