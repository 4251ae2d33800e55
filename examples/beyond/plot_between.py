"""
Between two contact states, in three stages
===========================================

``ballplate.plan_between`` plans from any contact state to any other, as the paper's footnote 1
suggests: a geodesic roll from the start's contact point to the south pole, the paper's parallel
parking (its target and ``psi_des`` corrected for the two geodesics), and a geodesic roll from the
pole to the goal's contact point. The geodesics' plane segments are closed forms of (3)-(5); the
whole maneuver is re-simulated stage by stage for its residual. Geodesic stages are drawn green.
"""

import matplotlib.pyplot as plt

import ballplate
from ballplate import plot

start = ballplate.ContactState(u_o=0.5, v_o=-0.3, u_a=-0.1, v_a=0.05, psi=0.4)
goal = ballplate.ContactState(u_o=-0.4, v_o=0.6, u_a=0.3, v_a=0.25, psi=-0.8)
composite = ballplate.plan_between(start, goal, method="viviani", radius=0.2, n=4)

for stage in composite.stages:
    print(type(stage).__name__)
print(f"residual over all five coordinates: {composite.residual:.1e}")

fig = plt.figure(figsize=(9, 4.2), layout="constrained")
plot.plane_path(composite, ax=fig.add_subplot(1, 2, 1))
plot.body_path(composite, ax=fig.add_subplot(1, 2, 2, projection="3d"))
