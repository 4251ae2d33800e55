"""
Executing a plan under disturbances, open and closed loop
=========================================================

A real plate does not roll the object exactly: the rolling speed has a gain error, the heading is
a little off, the contact slips. ``ballplate.execute`` rolls the true system through (3)-(5) under
a :class:`~ballplate.Disturbance` and, with ``feedback="step"``, plans again with
``plan_between`` from the measured state after every movement step, with correction maneuvers
after the first plan's last step, until the goal is within ``tolerance`` or no correction is
worth making (``stop="settled"``: the miss a correction would leave, which falls only as the cube
root of the miss it corrects, is not expected to beat the current one). Open loop
(``feedback="none"``) the error grows with every step. Left: one execution of each; right: the
final position errors of 40 runs of each (``monte_carlo``, in parallel in the core).
"""

import math

import matplotlib.pyplot as plt

import ballplate
from ballplate import plot

start = ballplate.ContactState(u_o=0.3, v_o=-0.2, u_a=-0.1, v_a=0.05, psi=0.4)
goal = ballplate.ContactState(u_o=0.0, v_o=0.0, u_a=0.2, v_a=0.3, psi=math.pi / 6)  # the paper's example
disturbance = ballplate.Disturbance(speed_gain=0.05, heading=0.02, slip=0.02, seed=1)

fig, axes = plt.subplots(1, 3, figsize=(12, 4), layout="constrained")
for ax, feedback in zip(axes[:2], ("none", "step"), strict=True):
    run = ballplate.execute(start, goal, radius=0.2, disturbance=disturbance, feedback=feedback)
    plot.execution(run, ax=ax)
    ax.set_title(f"feedback={feedback!r}: error {run.position_error:.1e} R ({run.stop})", fontsize="medium")
results = [ballplate.monte_carlo(start, goal, disturbance, runs=40, feedback=f, radius=0.2) for f in ("none", "step")]
plot.final_errors(results, ax=axes[2])
for r in results:
    print(r.to_dict())
