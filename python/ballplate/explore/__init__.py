"""The interactive explorer: one front end (``static/explorer.js``) and what it shows, computed
through the public API.

:func:`scene` turns the explorer's settings (a JSON-ready dictionary, as the page or the widget
holds them) into everything the front end draws: the plan (``to_dict()``), its numbers, the plane
path and the body path by half-step, the reachable set of its ``n`` and method with the goal as a
dot. :func:`frames` samples the maneuver in time for the play button. Two hosts run them: the page
(:func:`app`, :func:`serve`, ``ballplate explore``; needs the ``explore`` extra) and the Jupyter
widget :class:`ballplate.widgets.Explorer` (the ``widgets`` extra).
"""

from __future__ import annotations

import functools
import io
import math
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _checks
from .._core import InfeasibleTarget
from ..animate import orientation
from ..between import CompositePlan, plan_between, simulate
from ..paper import EXAMPLE
from ..planning import MAX_N, Plan, plan
from ..plot import GEODESIC_COLOUR, HALF_STEP_COLOURS, _pieces
from ..reach import reachable
from ..trajectory import CSV_COLUMNS, TIMINGS

if TYPE_CHECKING:
    from starlette.applications import Starlette

__all__ = [
    "DEFAULTS",
    "FPS",
    "FRAMES_PER_STEP",
    "MAX_FRAMES",
    "STATIC",
    "app",
    "frames",
    "methods",
    "scene",
    "serve",
    "trajectory_csv",
]

#: The front end: ``explorer.js`` (anywidget's ``render({model, el})``), the page around it.
STATIC = Path(__file__).parent / "static"

#: The explorer's settings before any change: the paper's example, started at the origin.
DEFAULTS: dict[str, Any] = {
    "method": "viviani",
    "radius": EXAMPLE["radius"],
    "n": "auto",
    "max_polar_angle": None,
    "timing": "quintic",
    "duration": 4.0,
    "goal": [EXAMPLE["target"][0], EXAMPLE["target"][1], EXAMPLE["psi"]],
    "goal_body": [0.0, 0.0],
    "start": [0.0, 0.0, 0.0, 0.0, 0.0],
}

#: Simulation samples per movement step (and per geodesic) of the drawn paths, and the most
#: samples a path has (a plan of many steps is drawn with fewer a step).
PATH_SAMPLES = 96
MAX_PATH_SAMPLES = 20000

#: The largest ``n`` whose reachable set is drawn (its branches grow with ``n``).
MAX_REACH_N = 64

#: Frames per second of the play button's animation at least, frames per movement step at least
#: (the contact trace is drawn through them), and the most frames it takes.
FPS = 30
FRAMES_PER_STEP = 64
MAX_FRAMES = 2000


def methods() -> dict[str, list[str]]:
    """Every method the core has, with its timings, read from :data:`ballplate.TIMINGS`.

    Returns
    -------
    dict
        Method name to the list of its timings.
    """
    return {method: list(timings) for method, timings in TIMINGS.items()}


def _settings(value: object) -> dict[str, Any]:
    """The settings checked and completed from :data:`DEFAULTS`; errors name the setting."""
    if not isinstance(value, dict):
        raise TypeError(f"settings: must be a dict, not {type(value).__name__}")
    unknown = sorted(set(value) - set(DEFAULTS), key=str)
    if unknown:
        raise ValueError(f"settings: unknown setting {unknown[0]!r}")
    s = {**DEFAULTS, **value}
    known = methods()
    s["method"] = _checks.choice(s["method"], "method", tuple(known))
    s["radius"] = _checks.positive(s["radius"], "radius")
    if s["n"] != "auto":
        s["n"] = _checks.count(s["n"], "n", maximum=MAX_N)
    if s["max_polar_angle"] is not None:
        s["max_polar_angle"] = _checks.real(s["max_polar_angle"], "max_polar_angle")
    s["timing"] = _checks.choice(s["timing"], "timing", tuple(known[s["method"]]))
    s["duration"] = _checks.positive(s["duration"], "duration")
    s["goal"] = list(_checks.finite_numbers(s["goal"], "goal", ("x", "y", "psi")))
    s["goal_body"] = list(_checks.finite_numbers(s["goal_body"], "goal_body", ("u_o", "v_o")))
    s["start"] = list(_checks.finite_numbers(s["start"], "start", ("u_o", "v_o", "u_a", "v_a", "psi")))
    return s


def _plan_of(s: dict[str, Any]) -> Plan | CompositePlan:
    """The plan of checked settings: :func:`~ballplate.plan` from the origin, or
    :func:`~ballplate.plan_between` from any other start or to a goal off the pole."""
    x, y, psi = s["goal"]
    shared = {"method": s["method"], "radius": s["radius"], "max_polar_angle": s["max_polar_angle"]}
    if any(s["start"]) or any(s["goal_body"]):
        goal = (*s["goal_body"], x, y, psi)
        return plan_between(s["start"], goal, n=s["n"], **shared)
    return plan((x, y), psi, s["n"], **shared)


def _finite(value: float) -> float | None:
    """A float for JSON, None where it is not finite (JSON has no NaN)."""
    return float(value) if math.isfinite(value) else None


def _json(value: Any) -> Any:
    """``value`` with every non-finite float as None, for JSON."""
    if isinstance(value, float):
        return _finite(value)
    if isinstance(value, dict):
        return {key: _json(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json(item) for item in value]
    return value


#: Every how many of :func:`~ballplate.reachable`'s ``psi`` samples the drawn bands keep (a
#: view a few hundred pixels wide needs no more).
REACH_STRIDE = 4


def _rounded(values: np.ndarray, digits: int) -> list[float | None]:
    """``values`` rounded, as a list for JSON with None for NaN."""
    return [None if math.isnan(x) else x for x in np.round(values, digits).tolist()]


@functools.lru_cache(maxsize=64)
def _reach(method: str, n: int, limit: float | None) -> dict[str, Any]:
    """The reachable set's bands as JSON (they do not depend on the radius)."""
    reach = reachable(method, 1.0, n, limit)
    keep = slice(None, None, REACH_STRIDE)
    return {
        "n": n,
        "psi": _rounded(reach.psi[keep], 4),
        "bands": [
            {"lower": _rounded(lo[keep], 4), "upper": _rounded(hi[keep], 4)}
            for lo, hi in zip(reach.lower, reach.upper, strict=True)
        ],
    }


def _parking(p: Plan | CompositePlan) -> Plan | None:
    return p if isinstance(p, Plan) else p.parking


def scene(settings: dict[str, Any]) -> dict[str, Any]:
    """Everything the explorer draws for ``settings``, JSON-ready.

    Parameters
    ----------
    settings : dict
        Any of :data:`DEFAULTS`' keys (the rest keep their defaults): ``method`` (one of
        :func:`methods`), ``radius``, ``n`` (an integer or "auto"), ``max_polar_angle`` (None or
        radians), ``timing``, ``duration``, ``goal`` ``[x, y, psi]``, ``goal_body`` ``[u_o, v_o]``
        and ``start`` ``[u_o, v_o, u_a, v_a, psi]``. A start other than the origin's state, or a
        goal off the pole, plans with :func:`~ballplate.plan_between`.

    Returns
    -------
    dict
        ``ok`` and ``error`` (None, or the message of the :class:`~ballplate.InfeasibleTarget` or
        of the bad setting, with ``kind`` "infeasible" or "invalid"); where ``ok``: ``plan`` (the
        plan's ``to_dict()``), ``numbers`` (``n, a, b, theta, residual, max_polar_angle_reached``
        of the parking plan and ``time_ms``, the planning call's time), ``path`` and ``body``
        (pieces ``{"colour", "points"}`` on the plane and on the body), ``reach`` (the bands of
        :func:`~ballplate.reachable` of the plan's ``n``, None for ``n`` above
        :data:`MAX_REACH_N`) and ``dot`` (the goal's
        ``(h_des / R, psi_des)`` of the parking stage). ``settings`` echoes the checked settings.
        Non-finite numbers are None.
    """
    try:
        s = _settings(settings)
    except (TypeError, ValueError) as error:
        return {"ok": False, "kind": "invalid", "error": str(error), "settings": None}
    began = time.perf_counter()
    try:
        p = _plan_of(s)
    except InfeasibleTarget as error:
        return {"ok": False, "kind": "infeasible", "error": str(error), "settings": s}
    except (TypeError, ValueError) as error:
        return {"ok": False, "kind": "invalid", "error": str(error), "settings": s}
    elapsed = time.perf_counter() - began
    parking = _parking(p)
    steps = parking.n if parking is not None else 1
    sim = simulate(p, max(8, min(PATH_SAMPLES, MAX_PATH_SAMPLES // max(steps, 1))))
    pieces = [] if isinstance(p, Plan) and p.n == 0 else list(_pieces(p, sim))  # the empty plan: no path
    path = [{"colour": c, "points": np.round(np.c_[sim.u_a[k], sim.v_a[k]], 9).tolist()} for k, c in pieces]
    # The body path of the parking plan: every step traces the same curve, one step is drawn;
    # a geodesic stage is drawn whole.
    body = []
    for k, colour in pieces:
        rows = np.arange(sim.phi.size)[k]
        if colour != GEODESIC_COLOUR and sim.phi[rows[0]] >= 4 * math.pi - 1e-9:
            continue
        body.append({"colour": colour, "points": np.round(sim.body[k] / s["radius"], 6).tolist()})
    numbers: dict[str, Any] = {"time_ms": elapsed * 1e3, "residual": p.residual}
    if parking is not None:
        numbers.update({name: getattr(parking, name) for name in ("n", "a", "b", "theta", "max_polar_angle_reached")})
        h = math.hypot(*parking.target) / s["radius"]
        dot = [h, math.remainder(parking.psi, 2 * math.pi)]
        reach = _reach(s["method"], parking.n, s["max_polar_angle"]) if 0 < parking.n <= MAX_REACH_N else None
    else:
        numbers.update({"n": 0, "a": math.nan, "b": math.nan, "theta": math.nan, "max_polar_angle_reached": 0.0})
        dot, reach = None, None
    # The paths are finite and the reachable set's bands converted already: only the plan and
    # its numbers (NaN in the empty plan) go through _json.
    return {
        "ok": True, "kind": "between" if isinstance(p, CompositePlan) else "plan", "error": None, "settings": s,
        "plan": _json(p.to_dict()), "numbers": _json(numbers), "path": path, "body": body, "reach": reach,
        "dot": dot, "colours": {"half_steps": list(HALF_STEP_COLOURS), "geodesic": GEODESIC_COLOUR},
    }  # fmt: skip


def frames(settings: dict[str, Any]) -> dict[str, Any]:
    """The maneuver of ``settings`` in time, for the play button.

    Parameters
    ----------
    settings : dict
        As for :func:`scene`.

    Returns
    -------
    dict
        ``ok`` and ``error`` as in :func:`scene`; where ``ok``: ``t`` (the frame times from 0 to
        the duration, :data:`FPS` a second and :data:`FRAMES_PER_STEP` a movement step at least,
        :data:`MAX_FRAMES` at most), ``contact`` (``u_a, v_a`` of each frame), ``body`` (the
        contact point on the body, ``/ R``) and ``rotation`` (the body-to-plane rotation of each frame, row by row, as
        :func:`ballplate.animate.orientation`).
    """
    try:
        s = _settings(settings)
        p = _plan_of(s)
        if isinstance(p, Plan) and p.n == 0:
            raise ValueError("goal: is the start, the empty plan has no motion to play")
        trajectory = p.trajectory(s["duration"], s["timing"])
    except InfeasibleTarget as error:
        return {"ok": False, "kind": "infeasible", "error": str(error)}
    except (TypeError, ValueError) as error:
        return {"ok": False, "kind": "invalid", "error": str(error)}
    steps = max(1, sum(stage.n if isinstance(stage, Plan) else 1 for stage in getattr(p, "stages", (p,))))
    count = min(MAX_FRAMES, max(math.ceil(s["duration"] * FPS), FRAMES_PER_STEP * steps) + 1)
    t = np.linspace(0.0, s["duration"], count)
    state = trajectory.state(t)
    rotation = orientation(state.u_o, state.v_o, state.psi).reshape(count, 9)
    contact, body = np.c_[state.u_a, state.v_a], state.body(s["radius"]) / s["radius"]
    if not all(np.isfinite(x).all() for x in (contact, body, rotation)):  # JSON has no NaN
        return {"ok": False, "kind": "invalid", "error": "settings: the maneuver has undefined states"}
    return {
        "ok": True, "error": None, "t": t.tolist(), "contact": contact.tolist(), "body": body.tolist(),
        "rotation": rotation.tolist(),
    }  # fmt: skip


def trajectory_csv(settings: dict[str, Any], rate: float = 100.0) -> str:
    """The trajectory of ``settings`` as CSV text, as :meth:`Trajectory.to_csv
    <ballplate.Trajectory.to_csv>` writes it.

    Parameters
    ----------
    settings : dict
        As for :func:`scene`; a composite plan gives its parking stage's trajectory.
    rate : float
        Samples per second.

    Returns
    -------
    str
        The header line (``CSV_COLUMNS``) and one line per sample.

    Raises
    ------
    InfeasibleTarget
        The settings have no plan.
    ValueError, TypeError
        A bad setting or rate, or a plan without movement steps; the message names it.
    """
    s = _settings(settings)
    p = _parking(_plan_of(s))
    if p is None or p.n == 0:
        raise ValueError("goal: the plan has no movement steps to sample")
    out = io.StringIO()
    np.savetxt(out, p.trajectory(s["duration"], s["timing"]).sample(rate).table(), delimiter=",",
               header=",".join(CSV_COLUMNS), comments="", fmt="%.17g")  # fmt: skip
    return out.getvalue()


def _needs_extra(error: ImportError) -> ImportError:
    """The error of a missing server library: the ``explore`` extra installs them."""
    return ImportError(f"the explorer's page needs the explore extra (pip install 'ballplate[explore]'): {error}")


def app(allowed_origins: tuple[str, ...] | None = None) -> Starlette:
    """The explorer's web application (Starlette): the page, its static files and the WebSocket.

    Parameters
    ----------
    allowed_origins : tuple of str, optional
        The ``Origin`` headers the WebSocket accepts; by default the page's own
        (``http://127.0.0.1:PORT`` and ``http://localhost:PORT`` of the request's port).

    Returns
    -------
    starlette.applications.Starlette
    """
    try:
        from .server import make_app
    except ImportError as error:
        raise _needs_extra(error) from None
    return make_app(allowed_origins)


def serve(port: int = 8765, *, open_browser: bool = True) -> None:
    """Serve the explorer on ``http://127.0.0.1:port`` until interrupted (localhost only).

    Parameters
    ----------
    port : int
        The TCP port, 1 to 65535 (0: any free port).
    open_browser : bool
        Open the page in the default browser once the server listens.
    """
    port = _checks.count(port, "port", minimum=0, maximum=65535)
    open_browser = _checks.flag(open_browser, "open_browser")
    try:
        from .server import run
    except ImportError as error:
        raise _needs_extra(error) from None
    run(port, open_browser)
