"""
The hemisphere rolling
======================

``ballplate.animate`` writes the hemisphere rolling on the plane along a plan, the contact trace
growing on the plane and the step's curve on the body. Here a small GIF, made when these pages
were built: a few frames per movement step of the paper's Viviani plan.
"""

import ballplate
from ballplate.paper import EXAMPLE

plan = ballplate.plan(method="viviani", **EXAMPLE)
ballplate.animate(plan, "rolling.gif", fps=8, frames_per_step=8, dpi=60)
