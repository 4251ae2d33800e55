"""
Fig. 9: the shift and the turn of one Viviani step
==================================================

``h(a, b)/R`` (top left), the distance that one movement step carries the contact point on the
plane, and ``eta(a, b)`` (top right), the turn of the relative angle, both from RK4 of (40)-(42)
over ``phi`` in ``[0, 4 pi]`` at every cell of a grid of shapes. Their level lines (bottom, ``h``
blue, ``eta`` red) cross once: (12) and (18) have one solution ``(a, b)`` in the admissible region.
"""

import matplotlib.pyplot as plt

from ballplate import plot

R = 0.2
fig = plt.figure(figsize=(9, 8), layout="constrained")
grid = fig.add_gridspec(2, 2, height_ratios=(1.0, 1.1))
plot.step_surface(R, "h", ax=fig.add_subplot(grid[0, 0], projection="3d"))
plot.step_surface(R, "eta", ax=fig.add_subplot(grid[0, 1], projection="3d"))
plot.step_maps(R, ax=fig.add_subplot(grid[1, :]))
