"""Reachable sets: the ``(h_des / R, psi_des)`` that ``n`` equal movement steps reach."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from . import _checks, _core
from .planning import _polar_limit

#: Samples of ``psi_des`` over ``(-pi, pi]`` in :func:`reachable`.
PSI_SAMPLES = 721


@dataclass(frozen=True)
class ReachableSet:
    """The set of ``(h_des / R, psi_des)`` that ``n`` steps reach, branch by branch of (12).

    For a branch ``k``, one step turns by ``eta = (psi_des + 2 pi k) / n`` and (18) maps the range
    of ``h/R`` that admissible steps with that ``eta`` reach onto ``h_des / R`` between
    ``lower[k]`` and ``upper[k]``. The set is the union of the branches' bands.

    Attributes
    ----------
    method : str
    radius : float
    n : int
    max_polar_angle : float or None
    psi : ndarray, shape (M,)
        ``psi_des`` samples in ``(-pi, pi]``.
    branch : ndarray of int64, shape (K,)
        The branches ``k``.
    lower, upper : ndarray, shape (K, M)
        The band of ``h_des / R`` of each branch at each ``psi``; NaN where the branch's ``eta``
        is beyond every admissible step.
    """

    method: str
    radius: float
    n: int
    max_polar_angle: float | None
    psi: np.ndarray
    branch: np.ndarray
    lower: np.ndarray
    upper: np.ndarray


def reachable(method: str, radius: float, n: int, max_polar_angle: float | None = None) -> ReachableSet:
    """The boundary of the set of ``(h_des / R, psi_des)`` that ``n`` steps reach.

    Parameters
    ----------
    method : {"viviani", "circles", "triangle", "rectangle"}
    radius : float
        Radius of the hemisphere (``h_des / R`` does not depend on it).
    n : int
        Number of movement steps, ``>= 1``.
    max_polar_angle : float, optional
        As for :func:`~ballplate.plan`.

    Returns
    -------
    ReachableSet
    """
    method = _checks.method(method)
    radius = _checks.positive(radius, "radius")
    n = _checks.count(n, "n")
    limit = _polar_limit(max_polar_angle)
    psi = np.linspace(-math.pi, math.pi, PSI_SAMPLES)[1:]
    branch, lower, upper = _core.reachable(method, n, limit, psi)
    used = np.isfinite(upper).any(axis=1)
    return ReachableSet(
        method=method,
        radius=radius,
        n=n,
        max_polar_angle=None if max_polar_angle is None else limit,
        psi=psi,
        branch=branch[used],
        lower=lower[used],
        upper=upper[used],
    )


def reachable_mask(
    h_des: npt.ArrayLike,
    psi_des: npt.ArrayLike,
    method: str,
    radius: float,
    n: int,
    max_polar_angle: float | None = None,
) -> npt.NDArray[np.bool_]:
    """Whether ``n`` steps reach each pair of distance ``h_des`` and angle ``psi_des``.

    Parameters
    ----------
    h_des : array_like
        Distances from the origin to the targets (the same units as ``radius``).
    psi_des : array_like
        Desired relative angles, broadcast against ``h_des``.
    method, radius, n, max_polar_angle
        As for :func:`reachable`.

    Returns
    -------
    ndarray of bool
        The broadcast shape of ``h_des`` and ``psi_des``; False where either is not finite.
    """
    method = _checks.method(method)
    radius = _checks.positive(radius, "radius")
    n = _checks.count(n, "n")
    limit = _polar_limit(max_polar_angle)
    h = _checks.float_array(h_des, "h_des")
    psi = _checks.float_array(psi_des, "psi_des")
    try:
        h, psi = np.broadcast_arrays(h, psi)
    except ValueError:
        raise ValueError(f"psi_des: shape {psi.shape} does not broadcast against h_des {h.shape}") from None
    finite = np.isfinite(h) & np.isfinite(psi) & (h >= 0)
    flat_h = np.ascontiguousarray(np.where(finite, h, 1.0).ravel() / radius)
    flat_psi = np.ascontiguousarray(np.where(finite, psi, 0.0).ravel())
    mask = _core.reachable_mask(method, n, limit, flat_h, flat_psi).reshape(h.shape)
    reached: npt.NDArray[np.bool_] = mask & finite
    return reached
