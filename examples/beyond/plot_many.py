"""
Many plans at once, and what n steps can reach
==============================================

``ballplate.plan_many`` plans every row of an array of targets in parallel in the Rust core;
rows that no admissible step reaches are marked with a reason instead of raising.
``ballplate.reachable`` gives the set of ``(psi_des, h_des/R)`` that ``n`` equal steps reach, from
the image of the admissible region: the verdict for a far target costs no Newton iterations.
"""

import numpy as np

import ballplate
from ballplate import plot

rng = np.random.default_rng(7)
targets = rng.uniform(-1.0, 1.0, size=(2000, 2))
psis = rng.uniform(-np.pi, np.pi, size=2000)
batch = ballplate.plan_many(targets, psis, 4, method="viviani", radius=0.2)
print(f"{batch.ok.sum()} of {len(batch)} targets reachable in 4 steps")
print(f"largest residual: {np.nanmax(batch.residual):.1e}")
print("reasons for rows without a plan:", sorted({r for r in batch.reason if r})[:3])

# %%
# The reachable sets of 1, 2, 4 and 8 Viviani steps: the larger ``n``, the farther and the more
# turned a target can be.
ax = plot.reachable("viviani", 0.2, ns=(1, 2, 4, 8))
ax.figure.set_size_inches(7, 4)
