"""An independent implementation of the contact kinematics, for tests only.

It integrates (3)-(5) literally, in the angle form of the chart (2), with SciPy's adaptive DOP853;
the body curves follow CONVENTIONS.md and their tangents come from complex-step differentiation,
so that nothing here shares code or derivations with the library under test.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

RTOL, ATOL = 1e-12, 1e-14


def _turn(theta: float, v: np.ndarray) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])


def circle(a: float, sigma: float, radius: float, theta: float):
    """CONVENTIONS.md: c(phi) = p0 + a w - a cos(phi) w + a sin(phi) t, phi in [0, 2 pi]."""
    k = a / radius
    w = np.array([0.0, sigma * np.sqrt(1 - k * k), k])
    t = np.array([1.0, 0.0, 0.0])
    p0 = np.array([0.0, 0.0, -radius])
    return lambda phi: _turn(theta, p0 + a * w - a * np.cos(phi) * w + a * np.sin(phi) * t)


def viviani(a: float, b: float, radius: float, theta: float):
    """(33) with d = a - b sin(phi/2) (34), phi in [0, 4 pi]."""

    def curve(phi):
        d = a - b * np.sin(phi / 2)
        point = np.array(
            [
                2 * np.sqrt(d * (radius - d)) * np.sin(phi / 2),
                (d - radius) * np.sin(phi),
                -d + (d - radius) * np.cos(phi),
            ]
        )
        return _turn(theta, point)

    return curve


def pieces(method: str, a: float, b: float, radius: float, theta: float):
    """The smooth pieces of one movement step as (curve, phi_length)."""
    if method == "circles":
        return [(circle(a, 1.0, radius, theta), 2 * np.pi), (circle(b, -1.0, radius, theta), 2 * np.pi)]
    return [(viviani(a, b, radius, theta), 4 * np.pi)]


def _tangent(curve, phi: float) -> np.ndarray:
    step = 1e-30
    return np.imag(curve(phi + 1j * step)) / step


def _rates(curve, radius: float):
    def rhs(phi, state):
        _, _, psi = state
        x, y, z = curve(phi)
        u_o, v_o = np.arctan2(-x, -z), np.arcsin(np.clip(y / radius, -1, 1))
        c_u = radius * np.array([-np.cos(u_o) * np.cos(v_o), 0.0, np.sin(u_o) * np.cos(v_o)])
        c_v = radius * np.array([np.sin(u_o) * np.sin(v_o), np.cos(v_o), np.cos(u_o) * np.sin(v_o)])
        c_phi = _tangent(curve, phi)
        du_o = c_u @ c_phi / (radius**2 * np.cos(v_o) ** 2)  # (38)
        dv_o = c_v @ c_phi / radius**2  # (39)
        return [
            -radius * np.cos(psi) * np.cos(v_o) * du_o + radius * np.sin(psi) * dv_o,  # (3)
            radius * np.sin(psi) * np.cos(v_o) * du_o + radius * np.cos(psi) * dv_o,  # (4)
            np.sin(v_o) * du_o,  # (5)
        ]

    return rhs


def solve(method: str, a: float, b: float, radius: float, theta: float, n: int, *, dense: bool = False) -> list:
    """Every smooth piece of the ``n``-step maneuver from the origin, in order, as SciPy solutions
    over the piece's own ``phi`` (with dense output if asked)."""
    state, solutions = np.zeros(3), []
    for _ in range(n):
        for curve, length in pieces(method, a, b, radius, theta):
            rates = _rates(curve, radius)
            sol = solve_ivp(
                rates, (0.0, length), state, method="DOP853", rtol=RTOL, atol=ATOL * radius, dense_output=dense
            )
            state = sol.y[:, -1]
            solutions.append(sol)
    return solutions


def roll(method: str, a: float, b: float, radius: float, theta: float, n: int) -> np.ndarray:
    """The plane state ``(u_a, v_a, psi)`` after ``n`` movement steps from the origin."""
    return solve(method, a, b, radius, theta, n)[-1].y[:, -1]


def closure(plan) -> float:
    """``max(|u_ca(end) - target| / R, |psi(end) - psi_des| mod 2 pi)`` of a plan, independently."""
    u_a, v_a, psi = roll(plan.method, plan.a, plan.b, plan.radius, plan.theta, plan.n)
    miss = np.hypot(u_a - plan.target[0], v_a - plan.target[1]) / plan.radius
    turn = abs((psi - plan.psi + np.pi) % (2 * np.pi) - np.pi)
    return max(miss, turn)


def chart_point(u_o: float, v_o: float, radius: float) -> np.ndarray:
    """(2): the body point of the chart coordinates."""
    return radius * np.array([-np.sin(u_o) * np.cos(v_o), np.sin(v_o), -np.cos(u_o) * np.cos(v_o)])


def great_circle(start: np.ndarray, end: np.ndarray):
    """The shorter great-circle arc from body point ``start`` to ``end`` (same sphere), by its arc
    angle: ``c(phi) = cos(phi) start + sin(phi) |start| w``, ``w`` the unit tangent towards
    ``end``; returns ``(curve, angle)``."""
    radius = np.linalg.norm(start)
    p, q = start / radius, end / np.linalg.norm(end)
    angle = np.arctan2(np.linalg.norm(np.cross(p, q)), p @ q)
    w = q - (p @ q) * p
    w = w / np.linalg.norm(w)
    return (lambda phi: radius * (np.cos(phi) * p + np.sin(phi) * w)), angle


def roll_from(state: np.ndarray, curves, radius: float) -> np.ndarray:
    """The plane state ``(u_a, v_a, psi)`` after rolling along each ``(curve, phi_length)`` in turn,
    from ``state``: (3)-(5) integrated with DOP853."""
    state = np.asarray(state, dtype=float)
    for curve, length in curves:
        sol = solve_ivp(_rates(curve, radius), (0.0, length), state, method="DOP853", rtol=RTOL, atol=ATOL * radius)
        state = sol.y[:, -1]
    return state


def between_closure(composite) -> float:
    """The five-coordinate miss of a composite plan at its goal, integrated independently: each
    geodesic stage as the great-circle arc between its body point and the pole, the parking stage
    as ``n`` movement steps of its ``(a, b, theta)``, all from the start state in turn."""
    radius, start, goal = composite.radius, composite.start, composite.goal
    pole = np.array([0.0, 0.0, -radius])
    curves, point = [], chart_point(start.u_o, start.v_o, radius)
    for stage in composite.stages:
        if hasattr(stage, "a"):  # the parking stage: closed curves through the pole
            curves += stage.n * pieces(stage.method, stage.a, stage.b, radius, stage.theta)
            continue
        to = pole if stage.toward_pole else chart_point(goal.u_o, goal.v_o, radius)
        curves.append(great_circle(point, to))
        point = to
    u_a, v_a, psi = roll_from([start.u_a, start.v_a, start.psi], curves, radius)
    x, y, z = point
    u_o, v_o = np.arctan2(-x, -z), np.arcsin(np.clip(y / radius, -1, 1))
    miss = np.hypot(u_a - goal.u_a, v_a - goal.v_a) / radius
    turn = abs((psi - goal.psi + np.pi) % (2 * np.pi) - np.pi)
    return max(miss, abs(u_o - goal.u_o), abs(v_o - goal.v_o), turn)
