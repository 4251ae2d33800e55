"""Type stubs of the Rust extension ``ballplate._core``."""

import numpy as np
import numpy.typing as npt

SOLVE_STEPS: int
MAX_RESIDUAL: float
MAX_N: int

class InfeasibleTarget(ValueError):
    """No admissible movement step reaches the target with the requested number of steps."""

def plan(method_name: str, target: tuple[float, float], psi: float, n: int, radius: float) -> dict[str, float]: ...
def simulate(
    method_name: str, a: float, b: float, theta: float, radius: float, n: int, samples_per_step: int
) -> dict[str, npt.NDArray[np.float64]]: ...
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
