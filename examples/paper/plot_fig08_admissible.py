"""
Fig. 8: the admissible shapes of a Viviani step
===============================================

A generalized Viviani curve (33)-(34) is a well-defined figure eight on the lower hemisphere for
``(a/R, b/R)`` inside the lines (35) (light green) and the hyperbolae (36)-(37) (dark green),
where the curvature at the curve's east and west points keeps its sign.
"""

import ballplate
from ballplate import plot

ax = plot.admissible_region(0.2)
ax.figure.set_size_inches(6, 3.8)

# %%
# The same region as a mask, for any array of shapes:
print(ballplate.viviani_admissible([0.15, 0.15, 0.21], [0.01, 0.06, 0.0], radius=0.2))
