"""
One movement step over a grid of shapes
=======================================

``ballplate.step_map`` computes ``h(a, b)`` and ``eta(a, b)`` of one movement step at every cell
of a ``grid x grid`` lattice of shapes, in parallel in the Rust core; ``viviani_step`` and
``circle_step`` do the same for any arrays of ``a`` and ``b``. Cells outside the admissible region
are NaN. For two circles the closed forms (10)-(11) give the step; for a Viviani curve, RK4 of
(40)-(42).
"""

import matplotlib.pyplot as plt
import numpy as np

import ballplate

R = 0.2
maps = {method: ballplate.step_map(method, R, grid=128) for method in ("circles", "viviani")}

fig, axes = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
for ax, (method, m) in zip(axes, maps.items(), strict=True):
    image = ax.pcolormesh(m.a / R, m.b / R, m.eta, cmap="RdBu_r", shading="nearest")
    ax.contour(m.a / R, m.b / R, m.h / R, levels=8, colors="k", linewidths=0.6)
    fig.colorbar(image, ax=ax, label="$\\eta$ [rad]")
    ax.set(title=f"{method}: $\\eta$ (colour), $h/R$ (lines)", xlabel="$a/R$", ylabel="$b/R$", aspect="equal")

# %%
# The symmetries of the Viviani step: ``h(a, -b) = h(a, b)`` and ``eta(a, -b) = -eta(a, b)``.
a, b = 0.15, np.array([0.005, 0.01, 0.02])
h_plus, eta_plus = ballplate.viviani_step(a, b, radius=R)
h_minus, eta_minus = ballplate.viviani_step(a, -b, radius=R)
print("h(a, b) - h(a, -b):    ", h_plus - h_minus)
print("eta(a, b) + eta(a, -b):", eta_plus + eta_minus)
print("admissible cells:", int(np.isfinite(maps["viviani"].h).sum()), "of", maps["viviani"].h.size)
