"""Type stubs of the Rust extension ``ballplate._core``."""

from typing import Any, Callable

import numpy as np
import numpy.typing as npt

SOLVE_STEPS: int
MAX_RESIDUAL: float
MAX_N: int
MAX_SEARCHED_N: int

class InfeasibleTarget(ValueError):
    """No admissible movement step reaches the target with the requested number of steps."""

def plan(
    method_name: str, target: tuple[float, float], psi: float, n: int | None, radius: float, max_polar_angle: float
) -> dict[str, float]: ...
def plan_many(
    method_name: str,
    targets: npt.NDArray[np.float64],
    psis: npt.NDArray[np.float64],
    n: npt.NDArray[np.int64],
    radius: float,
    max_polar_angle: float,
    chunk: int,
    progress: Callable[[int], object] | None = None,
) -> dict[str, Any]: ...
def reachable(
    method_name: str, n: int, max_polar_angle: float, psi: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def reachable_mask(
    method_name: str, n: int, max_polar_angle: float, h: npt.NDArray[np.float64], psi: npt.NDArray[np.float64]
) -> npt.NDArray[np.bool_]: ...
def plan_between(
    method_name: str,
    start: tuple[float, float, float, float, float],
    goal: tuple[float, float, float, float, float],
    n: int | None,
    radius: float,
    max_polar_angle: float,
) -> dict[str, object]: ...
def simulate_between(
    radius: float,
    start: tuple[float, float, float, float, float],
    first: tuple[float, float] | None,
    parking: tuple[str, float, float, float, int] | None,
    last: tuple[float, float] | None,
    samples_per_step: int,
) -> dict[str, npt.NDArray[np.float64] | npt.NDArray[np.int64]]: ...
def geodesic_states(
    u_o: float, v_o: float, to_pole: bool, radius: float, start: tuple[float, float, float], phi: npt.NDArray[np.float64]
) -> dict[str, npt.NDArray[np.float64]]: ...
def simulate(
    method_name: str, a: float, b: float, theta: float, radius: float, n: int, samples_per_step: int
) -> dict[str, npt.NDArray[np.float64] | npt.NDArray[np.int64]]: ...
def body_curve(
    method_name: str, a: float, b: float, theta: float, radius: float, phi: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]: ...
def path_points(
    method_name: str,
    a: float,
    b: float,
    theta: float,
    radius: float,
    n: int,
    piece: npt.NDArray[np.int64],
    phi: npt.NDArray[np.float64],
) -> dict[str, npt.NDArray[np.float64]]: ...
def movement_steps(
    method_name: str, a: npt.NDArray[np.float64], b: npt.NDArray[np.float64], radius: float, steps: int,
    extrapolate: bool = False,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def viviani_admissible(
    a: npt.NDArray[np.float64], b: npt.NDArray[np.float64], radius: float
) -> npt.NDArray[np.bool_]: ...
def set_num_threads(threads: int) -> None: ...
def get_num_threads() -> int: ...
def check_memory(name: str, bytes: int) -> None: ...
def simd() -> str: ...

PHI_RATE: float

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
) -> dict[str, object]: ...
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
) -> dict[str, object]: ...
