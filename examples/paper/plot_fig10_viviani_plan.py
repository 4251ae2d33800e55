"""
Fig. 10: the Viviani plan
=========================

The paper's example planned with a generalized Viviani curve per movement step (Section
III-B.3): four times one figure eight on the hemisphere (right) carry the contact point to the
target on the plane (left). Unlike the circle plan, the body curve is smooth, so a smooth time law
gives a smooth trajectory.
"""

import matplotlib.pyplot as plt

import ballplate
from ballplate import plot
from ballplate.paper import EXAMPLE

plan = ballplate.plan(method="viviani", **EXAMPLE)
print(f"a = {plan.a:.4f} m, b = {plan.b:.4f} m, theta = {plan.theta:.4f} rad")  # paper: 0.1495, 0.0072, -0.1491
print(f"residual of the re-simulated maneuver: {plan.residual:.1e}")

fig = plt.figure(figsize=(9, 4.2), layout="constrained")
plot.plane_path(plan, ax=fig.add_subplot(1, 2, 1))
plot.body_path(plan, ax=fig.add_subplot(1, 2, 2, projection="3d"))
