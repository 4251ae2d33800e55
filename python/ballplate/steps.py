"""One movement step, over whole arrays of shapes: the maps of Fig. 9."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypeVar, cast

import numpy as np
import numpy.typing as npt

from . import _checks, _core
from .planning import SOLVE_STEPS


def _pair(a: npt.ArrayLike, b: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    a, b = _checks.float_array(a, "a"), _checks.float_array(b, "b")
    try:
        a, b = np.broadcast_arrays(a, b)
    except ValueError:
        raise ValueError(f"b: shape {b.shape} does not broadcast with the shape {a.shape} of a") from None
    shape = a.shape
    return np.ascontiguousarray(a.ravel()), np.ascontiguousarray(b.ravel()), shape


def _rk4_steps(steps: int, extrapolate: bool) -> int:
    steps = _checks.count(steps, "steps")
    if _checks.flag(extrapolate, "extrapolate") and steps % 2:
        raise ValueError(f"steps: must be even when extrapolating, not {steps}")
    return steps


_Scalar = TypeVar("_Scalar", bound=np.generic)


def _scalar_or_array(values: npt.NDArray[_Scalar], shape: tuple[int, ...]) -> _Scalar | npt.NDArray[_Scalar]:
    values = values.reshape(shape)
    if shape == ():
        return cast(_Scalar, values[()])  # numpy's stubs type a 0-d array's [()] as an array
    return values


def circle_step(
    a: npt.ArrayLike, b: npt.ArrayLike, radius: float = 1.0
) -> tuple[float | npt.NDArray[np.float64], float | npt.NDArray[np.float64]]:
    """``(h, eta)`` of a two-circle step with radii ``a`` (left) and ``b`` (right), (10)-(11).

    Broadcasts over arrays. NaN where a circle leaves the lower hemisphere (``a, b`` outside
    ``[0, R / sqrt(2))``).

    Parameters
    ----------
    a, b : array_like
        Radii of the two circles on the body, broadcast together.
    radius : float
        Radius ``R`` of the hemisphere.

    Returns
    -------
    h, eta : float or ndarray
        The step's displacement on the plane (10) and its turn of ``psi`` (11), in the broadcast
        shape of ``a`` and ``b``.
    """
    radius = _checks.positive(radius, "radius")
    a, b, shape = _pair(a, b)
    h, eta = _core.movement_steps("circles", a, b, radius, 1)
    return _scalar_or_array(h, shape), _scalar_or_array(eta, shape)


def viviani_step(
    a: npt.ArrayLike, b: npt.ArrayLike, radius: float = 1.0, *, steps: int = SOLVE_STEPS, extrapolate: bool = True
) -> tuple[float | npt.NDArray[np.float64], float | npt.NDArray[np.float64]]:
    """``(h, eta)`` of a generalized Viviani step (33)-(34), by RK4 of (40)-(42) over
    ``phi`` in ``[0, 4 pi]`` with ``steps`` steps.

    With ``extrapolate`` (the default) the result is the Richardson
    extrapolation ``(16 RK4(steps) - RK4(steps / 2)) / 15``, which cancels RK4's ``h^4`` error term;
    ``steps`` must then be even. ``extrapolate=False`` gives plain RK4.

    Broadcasts over arrays, computed in parallel without the GIL. NaN outside the admissible
    region (35)-(37).

    Parameters
    ----------
    a, b : array_like
        Parameters of (34), ``d(phi) = a - b sin(phi/2)``, broadcast together.
    radius : float
        Radius ``R`` of the hemisphere.
    steps : int
        RK4 steps over ``[0, 4 pi]``; even when extrapolating.
    extrapolate : bool
        Richardson-extrapolate RK4 at ``steps`` and ``steps / 2``.

    Returns
    -------
    h, eta : float or ndarray
        The step's displacement on the plane and its turn of ``psi``, in the broadcast shape of
        ``a`` and ``b``.
    """
    radius = _checks.positive(radius, "radius")
    extrapolate = _checks.flag(extrapolate, "extrapolate")
    steps = _rk4_steps(steps, extrapolate)
    a, b, shape = _pair(a, b)
    h, eta = _core.movement_steps("viviani", a, b, radius, steps, extrapolate)
    return _scalar_or_array(h, shape), _scalar_or_array(eta, shape)


def viviani_admissible(a: npt.ArrayLike, b: npt.ArrayLike, radius: float = 1.0) -> np.bool_ | npt.NDArray[np.bool_]:
    """The boolean mask of the admissible region (35)-(37) of the generalized Viviani curve.

    Parameters
    ----------
    a, b : array_like
        Parameters of (34), broadcast together.
    radius : float
        Radius ``R`` of the hemisphere.

    Returns
    -------
    bool or ndarray of bool
        True where ``(a, b)`` draws a well-defined figure eight on the lower hemisphere.
    """
    radius = _checks.positive(radius, "radius")
    a, b, shape = _pair(a, b)
    return _scalar_or_array(_core.admissible("viviani", a, b, radius), shape)


#: Bytes a step map needs per cell: ``a, b, h, eta`` and the core's work arrays.
_MAP_CELL_BYTES = 80
#: Bytes a grid line takes while the lattice's axes are made (the centres and their temporaries).
_AXIS_BYTES = 48


@dataclass(frozen=True)
class StepMap:
    """``h(a, b)`` and ``eta(a, b)`` on a grid (Fig. 9), from :func:`step_map`.

    Attributes
    ----------
    method : {"viviani", "circles", "triangle", "rectangle"}
    radius : float
        Radius ``R`` of the hemisphere.
    a, b : ndarray, shape (grid, grid)
        The shapes at the cell centres, ``a`` along axis 0.
    h, eta : ndarray, shape (grid, grid)
        The step's displacement and turn; NaN outside the admissible region.
    """

    method: str
    radius: float
    a: np.ndarray
    b: np.ndarray
    h: np.ndarray
    eta: np.ndarray


def lattice(
    method: str, radius: float, grid: int, steps: int, extrapolate: bool, *, cell_bytes: int
) -> tuple[str, float, np.ndarray, np.ndarray]:
    """The checked ``method`` and ``radius`` of a step map and its axes: the ``grid`` cell centres
    of ``a`` (axis 0) and of ``b`` (axis 1).

    The lattice covers the box ``_core.MAP_BOXES[method]`` of ``(a/R, b/R)``: for viviani Fig. 9's
    ``a/R`` in ``(1/2, 1)``, ``b/R`` in ``(-1/4, 1/4)``; for the polygons, their angles' ranges;
    for circles, the hemisphere limit ``a, b`` in ``(0, R / sqrt(2))``. Before the axes are made,
    a ``MemoryError`` refuses a grid whose axes, and ``cell_bytes`` a cell of the whole map (0
    for a map computed chunk by chunk), would not fit in memory.
    """
    method = _checks.method(method)
    radius = _checks.positive(radius, "radius")
    grid = _checks.count(grid, "grid", minimum=2)
    _rk4_steps(steps, extrapolate)
    _checks.fits("grid", grid * (grid * cell_bytes + _AXIS_BYTES), 1)
    centres = (np.arange(grid) + 0.5) / grid
    (a_lo, a_hi), (b_lo, b_hi) = _core.MAP_BOXES[method]
    a_axis, b_axis = a_lo + (a_hi - a_lo) * centres, b_lo + (b_hi - b_lo) * centres
    return method, radius, a_axis * radius, b_axis * radius


def map_cells(
    method: str, a: np.ndarray, b: np.ndarray, radius: float, steps: int, extrapolate: bool
) -> tuple[np.ndarray, np.ndarray]:
    """``(h, eta)`` of the step map's cells ``a, b``: one core call on all of them (``steps`` and
    ``extrapolate`` act only on a family that integrates its step)."""
    cells, other, shape = _pair(a, b)
    h, eta = _core.movement_steps(method, cells, other, radius, steps, extrapolate)
    return h.reshape(shape), eta.reshape(shape)


def step_map(
    method: str = "viviani", radius: float = 1.0, grid: int = 256, *, steps: int = SOLVE_STEPS, extrapolate: bool = True
) -> StepMap:
    """The step map of ``method`` over a ``grid x grid`` lattice of cell centres.

    The lattice covers the box ``_core.MAP_BOXES[method]`` of ``(a/R, b/R)``: for viviani Fig. 9's
    ``a/R`` in ``(1/2, 1)``, ``b/R`` in ``(-1/4, 1/4)``; for the polygons, their angles' ranges;
    for circles, the hemisphere limit ``a, b`` in ``(0, R / sqrt(2))``. Computed in chunks, in
    parallel without the GIL; Ctrl-C interrupts it between chunks. ``ballplate.dask.step_map``
    computes the same map chunk by chunk on a Dask cluster, also maps larger than memory.

    Parameters
    ----------
    method : {"viviani", "circles", "triangle", "rectangle"}
    radius : float
        Radius ``R`` of the hemisphere.
    grid : int
        Cells along each axis, ``>= 2``.
    steps, extrapolate
        The integration of a Viviani step, as in :func:`viviani_step`; unused for circles.

    Returns
    -------
    StepMap

    Raises
    ------
    MemoryError
        The map would not fit in the memory available; the message gives the size it needs.
    ValueError, TypeError
        Invalid arguments; the message names the argument.
    """
    method, radius, a_axis, b_axis = lattice(method, radius, grid, steps, extrapolate, cell_bytes=_MAP_CELL_BYTES)
    a, b = np.meshgrid(a_axis, b_axis, indexing="ij")
    h, eta = map_cells(method, a, b, radius, steps, extrapolate)
    return StepMap(method=method, radius=radius, a=a, b=b, h=h, eta=eta)
