"""
Fig. 6: the velocity of the contact point in time
=================================================

The circle plan of Fig. 5 as a trajectory in time (Section III-A.3), 8 s long, with the time law
of the paper's 3rd-order (left) and 5th-order (right) polynomials. Solid: ``du_a/dt``, dotted:
``dv_a/dt``. The cubic passes the junctions between arcs moving, with the velocity continuous
(24)-(25); the quintic stops at each junction.
"""

import matplotlib.pyplot as plt

import ballplate
from ballplate import plot
from ballplate.paper import EXAMPLE

plan = ballplate.plan(method="circles", **EXAMPLE)

fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True, layout="constrained")
for ax, timing in zip(axes, ("cubic", "quintic"), strict=True):
    trajectory = plan.trajectory(8.0, timing)
    plot.velocity(trajectory, ax=ax)
    ax.set_title(f"{timing} timing")
    # The order of the highest time derivative that is continuous at every junction, measured:
    print(f"{timing}: continuous through order {trajectory.continuity().order}")
