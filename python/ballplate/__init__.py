"""ballplate: motion planning for a hemisphere rolling on a plane without slipping.

After Svinin and Hosoe, "On Motion Planning for Ball-Plate Systems With Limited Contact Area":
the contact point is steered on the body along two circles or a generalized Viviani curve, and
``n`` equal movement steps carry the object to a desired position and orientation on the plane.
"""

from ._core import InfeasibleTarget
from .animate import animate
from .between import CompositePlan, Geodesic, plan_between, simulate
from .comparison import Comparison, ComparisonRow, compare
from .dynamics import (
    Actuation,
    ActuationLimit,
    ActuationSamples,
    DynamicError,
    DynamicSimulation,
    Hemisphere,
    dynamic_error,
    equilibrium_load,
    roll_dynamics,
)
from .execution import FEEDBACKS, PHI_RATE, Disturbance, Execution, MonteCarlo, execute, monte_carlo
from .fastest import Limits
from .parallel import get_num_threads, set_num_threads
from .planning import MAX_N, SOLVE_STEPS, ContactState, Plan, PlanBatch, Simulation, plan, plan_many
from .reach import ReachableSet, reachable, reachable_mask
from .steps import StepMap, circle_step, step_map, viviani_admissible, viviani_step
from .trajectory import DEFAULT_TIMING, TIMINGS, CompositeTrajectory, Continuity, Samples, Trajectory

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_TIMING",
    "FEEDBACKS",
    "MAX_N",
    "PHI_RATE",
    "SOLVE_STEPS",
    "TIMINGS",
    "Actuation",
    "ActuationLimit",
    "ActuationSamples",
    "Comparison",
    "ComparisonRow",
    "CompositePlan",
    "CompositeTrajectory",
    "ContactState",
    "Continuity",
    "Disturbance",
    "DynamicError",
    "DynamicSimulation",
    "Execution",
    "Geodesic",
    "Hemisphere",
    "InfeasibleTarget",
    "Limits",
    "MonteCarlo",
    "Plan",
    "PlanBatch",
    "ReachableSet",
    "Samples",
    "Simulation",
    "StepMap",
    "Trajectory",
    "animate",
    "circle_step",
    "compare",
    "dynamic_error",
    "equilibrium_load",
    "execute",
    "get_num_threads",
    "monte_carlo",
    "plan",
    "plan_between",
    "plan_many",
    "reachable",
    "reachable_mask",
    "roll_dynamics",
    "set_num_threads",
    "simulate",
    "step_map",
    "viviani_admissible",
    "viviani_step",
]
