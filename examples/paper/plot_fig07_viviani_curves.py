"""
Fig. 7: symmetric and asymmetric Viviani curves
===============================================

The Viviani curve (33) on the hemisphere is a figure eight through the south pole. With a
constant ``d = a`` it is symmetric (left); with ``d(phi) = a - b sin(phi/2)`` (34) its two lobes
differ (right), and one movement step along it turns the relative angle ``psi``. In grey, the
curves' projections on the coordinate planes.
"""

import matplotlib.pyplot as plt

from ballplate import plot

R = 0.2
fig = plt.figure(figsize=(9, 4.4), layout="constrained")
for column, (a, b) in enumerate([(0.75 * R, 0.0), (0.75 * R, 0.15 * R)], start=1):
    ax = plot.viviani_curves(R, (a, b), ax=fig.add_subplot(1, 2, column, projection="3d"))
    ax.set_title(f"a/R = {a / R:g}, b/R = {b / R:g}")
