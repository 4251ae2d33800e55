"""
A trajectory in time, at a control rate
=======================================

``Plan.trajectory(duration, timing)`` turns a plan into the contact point as a function of time;
``to_csv`` writes it at a control rate for a controller to play back. Each timing law buys a
different continuity at the junctions, where the circle plan's plane arcs meet and their
curvature jumps: ``continuity()`` measures it, from the jump of each time derivative.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import ballplate
from ballplate.paper import EXAMPLE

circles = ballplate.plan(method="circles", **EXAMPLE)
viviani = ballplate.plan(method="viviani", **EXAMPLE)

# %%
# The measured order of continuity: the highest ``k`` such that the position and its time
# derivatives up to order ``k`` are continuous at every junction (4: at least through the snap).
for plan in (circles, viviani):
    for timing in ballplate.TIMINGS[plan.method]:
        order = plan.trajectory(8.0, timing).continuity().order
        print(f"{plan.method:8} {timing:8} continuous through order {order}")

# %%
# The circle plan with the paper's quintic, written at 1 kHz and read back. The acceleration
# ``d2u_a, d2v_a`` is continuous; the snap (order 4) jumps at each of the 7 junctions (dashed).
trajectory = circles.trajectory(8.0, "quintic")
with tempfile.TemporaryDirectory() as folder:
    path = Path(folder) / "trajectory.csv"
    rows = trajectory.to_csv(path, rate=1000)
    table = np.genfromtxt(path, delimiter=",", names=True)
print(f"{rows} rows, columns {table.dtype.names}")

fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True, layout="constrained")
axes[0].plot(table["t"], table["u_a"], label="$u_a$")
axes[0].plot(table["t"], table["v_a"], label="$v_a$")
axes[0].set(ylabel="position [m]")
axes[1].plot(table["t"], table["d2u_a"], label="$\\ddot u_a$")
axes[1].plot(table["t"], table["d2v_a"], label="$\\ddot v_a$")
axes[1].set(xlabel="t [s]", ylabel="acceleration [m/s$^2$]")
for ax in axes:
    for t in trajectory.junctions:
        ax.axvline(t, color="0.6", linestyle="--", linewidth=0.6)
    ax.legend(loc="upper left", fontsize=8)
