"""
The fastest execution under speed, acceleration and jerk limits
===============================================================

``Plan.fastest(limits)`` gives the shortest trajectory of a plan that keeps limits on the contact
point's speed and acceleration on the plane (TOPP-RA in the core, over the plan's exact jets), and
with ``contact_jerk`` its jerk too. The speed profile shows ``s'`` against the path parameter
``s`` under the maximum-velocity curve; at every grid point some limit is active.
"""

import matplotlib.pyplot as plt
import numpy as np

import ballplate
from ballplate import plot
from ballplate.paper import EXAMPLE

plan = ballplate.plan(method="circles", **EXAMPLE)
limits = ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2)
fast = plan.fastest(limits)
smooth = plan.fastest(ballplate.Limits(contact_speed=0.05, contact_acceleration=0.2, contact_jerk=1.0))
print(f"fastest: {fast.duration:.3f} s, active limit {fast.profile.binding}")
print(f"with a jerk limit of 1 m/s^3: {smooth.duration:.3f} s ({smooth.duration / fast.duration - 1:.1%} longer)")

# %%
# The speed profile: ``s'`` (the arc length's rate, on a circle plan) under the
# maximum-velocity curve, which dips on every arc of small radius (the normal acceleration
# ``s'^2 kappa``) and where the contact point runs along the plane's axes in the box norm.
fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=False)
plot.speed_profile(fast, ax=axes[0])
axes[0].set_title("TOPP-RA profile, Euclidean limits")
t = np.linspace(0.0, smooth.duration, 4001)
for trajectory, label in ((fast, "fastest"), (smooth, "with a jerk limit")):
    t = np.linspace(0.0, trajectory.duration, 4001)
    axes[1].plot(t, np.linalg.norm(trajectory.evaluate(t, 2), axis=1), label=label, linewidth=0.8)
axes[1].axhline(limits.contact_acceleration, color="grey", linestyle="--", linewidth=0.8)
axes[1].set(xlabel="t [s]", ylabel="|acceleration| [m/s$^2$]")
axes[1].legend(fontsize="small")
fig.tight_layout()
