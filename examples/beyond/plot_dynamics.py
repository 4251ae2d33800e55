"""
From plan to motion: the load that drives the hemisphere
========================================================

A robot on the flat face of the hemisphere, reduced to its centre of mass (the load), moves; the
body rolls so that the contact point stays under the total centre of mass. The quasi-static
actuation puts the load where it holds each contact point of the paper's Viviani plan in
equilibrium; executed by the dynamics it misses the goal unless the plan is slow. The dynamic
feedforward (stable inversion) starts moving the load before the body moves and follows the plan
exactly at the same duration.
"""

import matplotlib.pyplot as plt
import numpy as np

import ballplate
from ballplate import plot
from ballplate.paper import EXAMPLE

body = ballplate.Hemisphere(radius=0.2, mass=1.0, load_mass=1.0)
plan = ballplate.plan(method="viviani", **EXAMPLE)
trajectory = plan.trajectory(32.0)

fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), layout="constrained")
plot.actuation(trajectory.actuation(body), ax=axes[0])
feedforward = trajectory.actuation(body, dynamic=True)
plot.actuation(feedforward, ax=axes[1])
result = ballplate.dynamic_error(plan, body, np.geomspace(16, 256, 5))
plot.dynamic_error(result, ax=axes[2])

sim = ballplate.roll_dynamics(body, feedforward)
goal = trajectory.state([32.0])
print("feedforward's final miss [R]:", abs(sim.final.u_a - goal.u_a[0]) / body.radius)
