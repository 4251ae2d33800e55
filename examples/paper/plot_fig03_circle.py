"""
Fig. 3: one circle on the sphere, one arc on the plane
======================================================

A circle of radius ``a`` through the south pole of the hemisphere (left) rolls the contact point
along a circular arc on the plane (right), of radius ``r(a)`` (6) and central angle ``zeta(a)`` (7),
with chord ``h(a)`` (8). The arc is integrated through the kinematics (40)-(42); the labels are
the closed forms.
"""

import math

import matplotlib.pyplot as plt

import ballplate
from ballplate import plot
from ballplate.paper import EXAMPLE

R = EXAMPLE["radius"]  # 0.2 m
# The first circle of the paper's circle plan (Section III-A.2): a = 0.0846 m.
a = ballplate.plan(method="circles", **EXAMPLE).a

fig = plt.figure(figsize=(9, 4.2), layout="constrained")
plot.circle_body(a, R, ax=fig.add_subplot(1, 2, 1, projection="3d"))
plot.circle_plane(a, R, ax=fig.add_subplot(1, 2, 2))

# %%
# The circle also turns the relative angle by ``delta_psi(a)`` (9), the solid angle of the cap
# that it encloses on the unit sphere. Two circles of equal radius, one turning left and one
# right, make a step whose turns cancel, (11):
print(f"delta_psi(a) = {2 * math.pi * (1 - math.sqrt(1 - (a / R) ** 2)):.6f} rad")
h, eta = ballplate.circle_step(a, a, radius=R)
print(f"h(a, a) = {h:.6f} m, eta(a, a) = {eta:.1e} rad")
