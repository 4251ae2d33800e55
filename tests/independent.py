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


def _pole_point(polar: float, heading: float) -> np.ndarray:
    """The unit body point at ``polar`` from the south pole and ``heading`` (the body's x-y angle)."""
    return np.array([np.sin(polar) * np.cos(heading), np.sin(polar) * np.sin(heading), -np.cos(polar)])


def polygon_vertices(method: str, a: float, b: float, radius: float, theta: float) -> list[np.ndarray]:
    """The unit vertices of a polygon step from its geometry (issue 17, CONVENTIONS.md), the pole
    first; ``a / R`` and ``b / R`` are the angles.

    Triangle: the legs of polar angle ``a / R`` at the headings ``theta`` and ``theta + b / R``.
    Rectangle: the first side at ``theta``, the last arriving from the point at ``|b| / R`` and
    heading ``theta + sign(b) A``, ``cos A = -tan(a / 2R) tan(|b| / 2R)``; the vertex opposite the
    pole is the pole reflected in the centre, the midpoint of the other diagonal (a spherical
    rectangle is symmetric under the half turn about its centre)."""
    alpha, beta = a / radius, b / radius
    pole = np.array([0.0, 0.0, -1.0])
    if method == "triangle":
        return [pole, _pole_point(alpha, theta), _pole_point(alpha, theta + beta)]
    angle = np.arccos(-np.tan(alpha / 2) * np.tan(abs(beta) / 2))
    first, last = _pole_point(alpha, theta), _pole_point(abs(beta), theta + np.sign(beta) * angle)
    centre = (first + last) / np.linalg.norm(first + last)
    return [pole, first, 2 * (pole @ centre) * centre - pole, last]


def arc(start: np.ndarray, end: np.ndarray, radius: float):
    """The great-circle arc from the unit ``start`` to ``end`` as ``(curve, angle)``, ``phi`` the arc
    angle."""
    along = end - (start @ end) * start
    along = along / np.linalg.norm(along)
    angle = np.arccos(np.clip(start @ end, -1.0, 1.0))
    return (lambda phi: radius * (np.cos(phi) * start + np.sin(phi) * along)), angle


def pieces(method: str, a: float, b: float, radius: float, theta: float):
    """The smooth pieces of one movement step as (curve, phi_length)."""
    if method == "circles":
        return [(circle(a, 1.0, radius, theta), 2 * np.pi), (circle(b, -1.0, radius, theta), 2 * np.pi)]
    if method == "viviani":
        return [(viviani(a, b, radius, theta), 4 * np.pi)]
    vertices = polygon_vertices(method, a, b, radius, theta)
    return [arc(p, q, radius) for p, q in zip(vertices, vertices[1:] + vertices[:1], strict=True)]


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


# -- The hemisphere's dynamics (issue 20) ------------------------------------------------------
#
# Newton-Euler in maximal coordinates: the body's centre of mass, orientation quaternion, velocity
# and angular velocity are integrated by DOP853; at every evaluation the constraint forces (contact
# force, torsional torque, the load's drive force) are solved as Lagrange multipliers together
# with the accelerations, from the constraints at the acceleration level: the centre moves with the
# rolling velocity (no slip, height R), no spin about the vertical, and the load on its path.


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _rotation(q: np.ndarray) -> np.ndarray:
    """The rotation matrix of the quaternion ``(w, x, y, z)`` (normalized here)."""
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])  # fmt: skip


def contact_orientation(u_o: float, v_o: float, psi: float, radius: float) -> np.ndarray:
    """The body's orientation at a contact state: the chart's unit frame at the contact point
    (``c_u / |c_u|``, ``c_v / |c_v|``, ``c / R``) is carried to where (3)-(4) put the plane
    velocity of each chart direction, ``(-cos psi, sin psi, 0)``, ``(sin psi, cos psi, 0)``, and the
    downward normal."""
    su, cu, sv, cv = np.sin(u_o), np.cos(u_o), np.sin(v_o), np.cos(v_o)
    body = np.column_stack([[-cu, 0.0, su], [su * sv, cv, cu * sv], [-su * cv, sv, -cu * cv]])
    plane = np.column_stack([[-np.cos(psi), np.sin(psi), 0.0], [np.sin(psi), np.cos(psi), 0.0], [0.0, 0.0, -1.0]])
    return plane @ body.T


def newton_euler(body, load, start, t_eval: np.ndarray, *, rtol: float = 1e-11) -> dict:
    """The body's motion under ``load(t) -> (p, p', p'')`` (each ``(2,)``, the load on the face)
    from the contact state ``start`` at rest, by Newton-Euler with Lagrange multipliers.

    Returns the centre ``O`` ``(T, 3)``, the orientation ``Q`` ``(T, 3, 3)``, the contact force
    ``(T, 3)`` and the torsional torque ``(T,)`` at ``t_eval``.
    """
    M, m, R, g = body.mass, body.load_mass, body.radius, body.gravity
    com = np.array(body.center_of_mass)
    inertia = np.array(body.inertia)
    h = body.load_height
    gravity = np.array([0.0, 0.0, -g])
    up = np.array([0.0, 0.0, R])

    def solve(t, y):
        x_g, q, omega = y[:3], y[3:7], y[10:13]
        Q = _rotation(q)
        p, dp, ddp = load(t)
        o = x_g - Q @ com
        contact, point = o - up, o + Q @ np.array([p[0], p[1], h])
        inertia_w = Q @ inertia @ Q.T
        rel_v, rel_a = Q @ np.array([dp[0], dp[1], 0.0]), Q @ np.array([ddp[0], ddp[1], 0.0])
        # Unknowns: a_G, alpha, a_L, F (contact), tau (torsion), F_L (on the load).
        A = np.zeros((16, 16))
        b = np.zeros(16)
        eye = np.eye(3)
        A[0:3, 0:3], A[0:3, 9:12], A[0:3, 13:16] = M * eye, -eye, eye  # M a_G = F - F_L + M g
        b[0:3] = M * gravity
        # I alpha + w x I w = (P - G) x F + tau z - (L - G) x F_L
        A[3:6, 3:6], A[3:6, 9:12] = inertia_w, -_skew(contact - x_g)
        A[3:6, 12], A[3:6, 13:16] = -up / R, _skew(point - x_g)
        b[3:6] = -np.cross(omega, inertia_w @ omega)
        A[6:9, 6:9], A[6:9, 13:16] = m * eye, -eye  # m a_L = F_L + m g
        b[6:9] = m * gravity
        # a_O = alpha x R z, with a_O = a_G + alpha x (O - G) + w x (w x (O - G)).
        A[9:12, 0:3], A[9:12, 3:6] = eye, -_skew(contact - x_g)
        b[9:12] = -np.cross(omega, np.cross(omega, o - x_g))
        A[12, 5] = 1.0  # no spin: alpha_z = 0
        # The load on its path: a_L = a_G + alpha x (L - G) + w x (w x (L - G)) + 2 w x Q p' + Q p''.
        A[13:16, 6:9], A[13:16, 0:3], A[13:16, 3:6] = eye, -eye, _skew(point - x_g)
        b[13:16] = np.cross(omega, np.cross(omega, point - x_g)) + 2 * np.cross(omega, rel_v) + rel_a
        return np.linalg.solve(A, b), q

    def rate(t, y):
        z, q = solve(t, y)
        omega = y[10:13]
        w, x, yy, zz = q
        ox, oy, oz = omega
        dq = 0.5 * np.array([-ox * x - oy * yy - oz * zz, ox * w + oy * zz - oz * yy,
                             oy * w + oz * x - ox * zz, oz * w + ox * yy - oy * x])  # fmt: skip
        return np.concatenate([y[7:10], dq, z[0:3], z[3:6]])

    Q0 = contact_orientation(start.u_o, start.v_o, start.psi, R)
    w = 0.5 * np.sqrt(max(1.0 + np.trace(Q0), 0.0))
    q0 = np.array([w, Q0[2, 1] - Q0[1, 2], Q0[0, 2] - Q0[2, 0], Q0[1, 0] - Q0[0, 1]]) / np.array(
        [1, 4 * w, 4 * w, 4 * w]
    )
    x0 = np.array([start.u_a, start.v_a, R]) + Q0 @ com
    y0 = np.concatenate([x0, q0, np.zeros(6)])
    sol = solve_ivp(rate, (t_eval[0], t_eval[-1]), y0, method="DOP853", t_eval=t_eval, rtol=rtol, atol=rtol * 1e-2)
    Qs = np.array([_rotation(q) for q in sol.y[3:7].T])
    centers = sol.y[0:3].T - np.einsum("tij,j->ti", Qs, com)
    forces = np.array([solve(t, y)[0][9:13] for t, y in zip(sol.t, sol.y.T, strict=True)])
    return {"center": centers, "orientation": Qs, "force": forces[:, :3], "torsion": forces[:, 3]}


def mechanical_energy(body, state, omega: np.ndarray, load: np.ndarray, load_velocity: np.ndarray) -> np.ndarray:
    """Kinetic and potential energy of the body and the load at contact states (arrays), with the
    body's angular velocity ``(N, 3)`` and the load's position and velocity on the face ``(N, 2)``."""
    R = body.radius
    out = []
    com, inertia = np.array(body.center_of_mass), np.array(body.inertia)
    for i in range(len(omega)):
        Q = contact_orientation(state.u_o[i], state.v_o[i], state.psi[i], R)
        w = omega[i]
        g_arm = np.array([0.0, 0.0, R]) + Q @ com  # from the contact point, which is at rest
        l_arm = np.array([0.0, 0.0, R]) + Q @ np.array([load[i, 0], load[i, 1], body.load_height])
        v_g = np.cross(w, g_arm)
        v_l = np.cross(w, l_arm) + Q @ np.array([load_velocity[i, 0], load_velocity[i, 1], 0.0])
        kinetic = 0.5 * (body.mass * v_g @ v_g + body.load_mass * v_l @ v_l + w @ Q @ inertia @ Q.T @ w)
        out.append(kinetic + body.gravity * (body.mass * g_arm[2] + body.load_mass * l_arm[2]))
    return np.array(out)
