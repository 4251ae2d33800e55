"""
Fig. 10: the Viviani plan
=========================

The paper's example planned with a generalized Viviani curve per movement step (Section
III-B.3): four times one figure eight on the hemisphere (right) carry the contact point to the
target on the plane (left). Unlike the circle plan, the body curve is smooth, so a smooth time law
gives a smooth trajectory.
"""

import matplotlib.pyplot as plt
import numpy as np

import ballplate
from ballplate import plot
from ballplate.paper import EXAMPLE

plan = ballplate.plan(method="viviani", **EXAMPLE)
print(f"a = {plan.a:.4f} m, b = {plan.b:.4f} m, theta = {plan.theta:.4f} rad")  # paper: 0.1495, 0.0072, -0.1491

fig = plt.figure(figsize=(9, 4.2), layout="constrained")
plot.plane_path(plan, ax=fig.add_subplot(1, 2, 1))
plot.body_path(plan, ax=fig.add_subplot(1, 2, 2, projection="3d"))

# %%
# Every plan is re-simulated through (40)-(42) before it is returned; its residual is how far the
# simulated end misses the target and ``psi_des``. The step's curve stays on the lower hemisphere.
end = ballplate.simulate(plan)
print(f"end: u_a = {end.u_a[-1]:.12f}, v_a = {end.v_a[-1]:.12f}, psi = {end.psi[-1]:.12f}")
print(f"residual: {plan.residual:.1e}")
curve = plan.body_curve(np.linspace(0.0, 4 * np.pi, 401))
print(f"highest point of the step's curve: z = {curve[:, 2].max():.4f} m (the flat face is z = 0)")
