"""Type stubs of the Rust extension ``ballplate._core``."""

from collections.abc import Callable
from typing import Any, TypedDict

import numpy as np
import numpy.typing as npt

# The dictionaries the core returns; private names that exist in these stubs only.
_Floats = npt.NDArray[np.float64]

class _PlanFields(TypedDict):
    n: int
    a: float
    b: float
    theta: float
    h_step: float
    eta_step: float
    residual: float
    max_polar_angle_reached: float

class _PlanColumns(TypedDict):
    a: _Floats
    b: _Floats
    theta: _Floats
    h_step: _Floats
    eta_step: _Floats
    residual: _Floats
    max_polar_angle_reached: _Floats
    n: npt.NDArray[np.int64]
    ok: npt.NDArray[np.bool_]
    reason: list[str]

class _ParkingFields(_PlanFields):
    target: tuple[float, float]
    psi: float

_State = tuple[float, float, float, float, float]

class _BetweenFields(TypedDict):
    first: bool
    last: bool
    parking: _ParkingFields | None
    junctions: list[_State]
    residual: float

class _States(TypedDict):
    u_o: _Floats
    v_o: _Floats
    u_a: _Floats
    v_a: _Floats
    psi: _Floats
    body: _Floats

class _Simulation(_States):
    phi: _Floats
    stage: npt.NDArray[np.int64]

__all__ = [
    "CORNERED",
    "FEEDFORWARD_TAIL",
    "LAWS",
    "MAP_BOXES",
    "MAX_N",
    "MAX_RATE",
    "MAX_RESIDUAL",
    "MAX_SEARCHED_N",
    "MAX_SPEED_GAIN",
    "METHODS",
    "PHI_RATE",
    "SOLVE_STEPS",
    "InfeasibleTarget",
    "admissible",
    "body_curve",
    "check_memory",
    "equilibrium_load",
    "equilibrium_load_jets",
    "execute",
    "fastest_line",
    "fastest_plan",
    "feedforward",
    "geodesic_states",
    "get_num_threads",
    "hemisphere",
    "inverse_dynamics",
    "monte_carlo",
    "movement_steps",
    "path_points",
    "pieces",
    "plan",
    "plan_between",
    "plan_many",
    "polar_angles",
    "reachable",
    "reachable_mask",
    "roll_dynamics",
    "set_num_threads",
    "simd",
    "simulate",
    "simulate_between",
    "smooth_step",
    "tail_rate",
    "time_law",
    "time_law_derivatives",
    "time_law_times",
]

SOLVE_STEPS: int
METHODS: list[str]
CORNERED: list[str]
MAP_BOXES: dict[str, list[list[float]]]
MAX_RESIDUAL: float
MAX_N: int
MAX_SEARCHED_N: int

class InfeasibleTarget(ValueError):
    """No admissible movement step reaches the target with the requested number of steps."""

def plan(
    method_name: str, target: tuple[float, float], psi: float, n: int | None, radius: float, max_polar_angle: float
) -> _PlanFields: ...
def plan_many(
    method_name: str,
    targets: npt.NDArray[np.float64],
    psis: npt.NDArray[np.float64],
    n: npt.NDArray[np.int64],
    radius: float,
    max_polar_angle: float,
    chunk: int,
    progress: Callable[[int], object] | None = None,
) -> _PlanColumns: ...
def reachable(
    method_name: str, n: int, max_polar_angle: float, psi: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def reachable_mask(
    method_name: str, n: int, max_polar_angle: float, h: npt.NDArray[np.float64], psi: npt.NDArray[np.float64]
) -> npt.NDArray[np.bool_]: ...
def plan_between(
    method_name: str,
    start: _State,
    goal: _State,
    n: int | None,
    radius: float,
    max_polar_angle: float,
) -> _BetweenFields: ...
def simulate_between(
    radius: float,
    start: _State,
    first: tuple[float, float] | None,
    parking: tuple[str, float, float, float, int] | None,
    last: tuple[float, float] | None,
    samples_per_step: int,
) -> _Simulation: ...
def geodesic_states(
    u_o: float,
    v_o: float,
    to_pole: bool,
    radius: float,
    start: tuple[float, float, float],
    phi: npt.NDArray[np.float64],
) -> _States: ...
def simulate(
    method_name: str, a: float, b: float, theta: float, radius: float, n: int, samples_per_step: int
) -> _Simulation: ...
def body_curve(
    method_name: str, a: float, b: float, theta: float, radius: float, phi: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]: ...
def pieces(
    method_name: str, a: float, b: float, radius: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def polar_angles(u_o: npt.NDArray[np.float64], v_o: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def path_points(
    method_name: str,
    a: float,
    b: float,
    theta: float,
    radius: float,
    n: int,
    piece: npt.NDArray[np.int64],
    phi: npt.NDArray[np.float64],
    rates: npt.NDArray[np.float64],
) -> dict[str, _Floats]: ...

LAWS: list[str]

def time_law(timing_name: str, lengths: _Floats, duration: float) -> tuple[_Floats, _Floats, _Floats | None]: ...
def time_law_derivatives(
    knots: _Floats, values: _Floats, coefficients: _Floats | None, t: _Floats, piece: npt.NDArray[np.int64]
) -> _Floats: ...
def time_law_times(knots: _Floats, values: _Floats, coefficients: _Floats | None, targets: _Floats) -> _Floats: ...
def smooth_step(tau: _Floats) -> _Floats: ...
def fastest_plan(
    method_name: str,
    a: float,
    b: float,
    theta: float,
    radius: float,
    n: int,
    psi: float,
    speed: float | None,
    acceleration: float | None,
    jerk: float | None,
    norm: str,
    grid: int,
) -> dict[str, Any]: ...
def fastest_line(
    length: float,
    velocity: tuple[float, float],
    speed: float | None,
    acceleration: float | None,
    jerk: float | None,
    norm: str,
    grid: int,
) -> dict[str, Any]: ...
def movement_steps(
    method_name: str,
    a: npt.NDArray[np.float64],
    b: npt.NDArray[np.float64],
    radius: float,
    steps: int,
    extrapolate: bool = False,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def admissible(
    method_name: str, a: npt.NDArray[np.float64], b: npt.NDArray[np.float64], radius: float
) -> npt.NDArray[np.bool_]: ...
def set_num_threads(threads: int) -> None: ...
def get_num_threads() -> int: ...
def check_memory(name: str, bytes: int) -> None: ...
def simd() -> str: ...

PHI_RATE: float
MAX_SPEED_GAIN: float
MAX_RATE: float

def execute(
    method_name: str,
    start: tuple[float, float, float, float, float],
    goal: tuple[float, float, float, float, float],
    radius: float,
    disturbance: tuple[float, float, float, float, float, int],
    feedback: str,
    rate: float,
    tolerance: float,
    max_steps: int | None,
) -> dict[str, Any]: ...
def monte_carlo(
    method_name: str,
    start: tuple[float, float, float, float, float],
    goal: tuple[float, float, float, float, float],
    radius: float,
    disturbance: tuple[float, float, float, float, float, int],
    feedback: str,
    rate: float,
    tolerance: float,
    max_steps: int | None,
    runs: int,
) -> dict[str, Any]: ...

# The hemisphere's dynamics (issue 20).

_Body = tuple[
    float,
    float,
    float,
    float,
    float | None,
    float | None,
    float,
    tuple[float, ...] | None,
    tuple[tuple[float, ...], ...] | None,
]

FEEDFORWARD_TAIL: float

def hemisphere(body: _Body) -> dict[str, Any]: ...
def equilibrium_load(body: _Body, u_o: _Floats, v_o: _Floats) -> _Floats: ...
def equilibrium_load_jets(body: _Body, states: _Floats, velocity: _Floats, acceleration: _Floats) -> _Floats: ...
def inverse_dynamics(
    body: _Body, states: _Floats, velocity: _Floats, acceleration: _Floats, loads: _Floats
) -> dict[str, _Floats]: ...
def roll_dynamics(
    body: _Body,
    start: tuple[float, ...],
    angular_velocity: tuple[float, float],
    t0: float,
    step: float,
    loads: _Floats,
) -> dict[str, Any]: ...
def feedforward(
    body: _Body, step: float, states: _Floats, velocity: _Floats, acceleration: _Floats
) -> dict[str, Any]: ...
def tail_rate(body: _Body, state: tuple[float, float, float, float, float]) -> float: ...
