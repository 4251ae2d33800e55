"""
Fig. 5: the circle plan
=======================

The paper's example planned with two circles per movement step (Section III-A.2): ``a`` and ``b``
solve (12) and (18), ``theta`` orients the first tangent line (14). The contact point on the
plane (left) and on the hemisphere (right): four steps of the same two circles on the body carry
it to the target.
"""

import math

import matplotlib.pyplot as plt

import ballplate
from ballplate import plot
from ballplate.paper import EXAMPLE

plan = ballplate.plan(method="circles", **EXAMPLE)
print(f"a = {plan.a:.4f} m, b = {plan.b:.4f} m, theta = {plan.theta:.4f} rad")  # paper: 0.0846, 0.0751, -1.6410

fig = plt.figure(figsize=(9, 4.2), layout="constrained")
plot.plane_path(plan, ax=fig.add_subplot(1, 2, 1))
plot.body_path(plan, ax=fig.add_subplot(1, 2, 2, projection="3d"))

# %%
# The shape solves (12) and (18): by the closed forms (10)-(11), ``n`` steps turn ``psi`` by
# ``psi_des``, and one step moves the contact point by the ``h`` that (18) asks for.
h, eta = ballplate.circle_step(plan.a, plan.b, radius=plan.radius)
h_des = math.hypot(*plan.target)
print(f"n eta(a, b) = {plan.n * eta:.12f}, psi_des = {plan.psi:.12f}")
print(f"h(a, b) = {h:.12f}, (18): {h_des * math.sin(plan.psi / (2 * plan.n)) / math.sin(plan.psi / 2):.12f}")
