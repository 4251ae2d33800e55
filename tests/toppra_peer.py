"""toppra, the peer of ``Plan.fastest``: the same plane path as a dense cubic spline, the same box
limits, toppra's own TOPP-RA (interpolation discretization, as ballplate's) on a grid of the same
size. Shared by ``tests/test_fastest.py`` and ``benches/fastest.py``; needs ``toppra``."""

from __future__ import annotations

import numpy as np

import ballplate


def plane_path(plan: ballplate.Plan, samples_per_step: int = 1024) -> tuple[np.ndarray, np.ndarray]:
    """The plan's plane path from its simulation (every RK4 node), by its chord length."""
    sim = ballplate.simulate(plan, samples_per_step=samples_per_step)
    points = np.column_stack([sim.u_a, sim.v_a])
    step = np.linalg.norm(np.diff(points, axis=0), axis=1)
    keep = np.concatenate([[True], step > 0])  # the nodes where two pieces meet appear twice
    points = points[keep]
    ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    return ss, points


def toppra_trajectory(ss: np.ndarray, points: np.ndarray, speed: float, acceleration: float, grid: int):
    """The fastest trajectory by toppra along the spline through ``points`` at ``ss`` under box limits."""
    import toppra
    import toppra.algorithm
    import toppra.constraint

    path = toppra.SplineInterpolator(ss, points)
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.array([[-speed, speed]] * 2)),
        toppra.constraint.JointAccelerationConstraint(np.array([[-acceleration, acceleration]] * 2)),
    ]
    instance = toppra.algorithm.TOPPRA(
        constraints, path, gridpoints=np.linspace(0.0, ss[-1], grid + 1), parametrizer="ParametrizeConstAccel"
    )
    return instance.compute_trajectory(0.0, 0.0)
