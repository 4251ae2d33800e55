"""Step maps and batches of plans past one machine, on Dask (the extra ``ballplate[dask]``).

Each chunk is one task: one call of the core on that chunk's cells or rows, with no shared
state, so a chunk computes the same bits on any worker, and a lost chunk is simply recomputed.
The results are lazy dask arrays; ``to_zarr`` writes them chunk by chunk, so a map or a batch
may be larger than memory. They run on whatever scheduler is active: a ``distributed.Client``
(see :func:`connect`), or Dask's threads by default.

Examples
--------
>>> import ballplate.dask as bd
>>> with bd.connect("local") as client:           # or "tcp://HOST:8786"
...     m = bd.step_map("viviani", 0.2, grid=8192, chunks=2048)
...     m.to_zarr("map.zarr")
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from dataclasses import dataclass, fields
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

try:
    import dask
    import dask.array as da
    import zarr
    from dask.diagnostics import ProgressBar
    from dask.system import CPU_COUNT
    from distributed import Client, LocalCluster, default_client
    from distributed import progress as distributed_progress
except ImportError as error:  # pragma: no cover - depends on the installation
    raise ImportError(f"ballplate.dask needs the dask extra (pip install 'ballplate[dask]'): {error}") from None

from . import _checks, planning
from .planning import SOLVE_STEPS
from .steps import StepMap, lattice, map_cells

__all__ = ["LazyPlanBatch", "LazyStepMap", "connect", "plan_many", "step_map"]

#: Rows per chunk of :func:`plan_many` when it is given numpy arrays.
PLAN_CHUNK: int = 1024


def _store(
    path: str | os.PathLike[str],
    arrays: dict[str, da.Array],
    attrs: dict[str, str | float],
    overwrite: bool,
    progress: bool,
) -> str:
    """Write ``arrays`` into the zarr group ``path`` in one pass: tasks shared by several arrays
    (one core call gives both ``h`` and ``eta``) run once. With ``progress``, a text progress bar
    (distributed's on a client, else dask.diagnostics')."""
    path = os.fspath(path)
    try:
        group = zarr.open_group(path, mode="w" if overwrite else "w-")
    except (FileExistsError, zarr.errors.ContainsGroupError, zarr.errors.ContainsArrayError):
        raise FileExistsError(f"path: {path!r} exists; pass overwrite=True to replace it") from None
    group.attrs.update(attrs)
    stores = [da.to_zarr(array, path, component=name, compute=False) for name, array in arrays.items()]
    if not progress:
        dask.compute(*stores)
        return path
    try:
        client = default_client()
    except ValueError:  # no distributed client: Dask's local scheduler
        with ProgressBar():
            dask.compute(*stores)
        return path
    futures = client.compute(stores)
    distributed_progress(futures)
    client.gather(futures)
    return path


def _computed(lazy: LazyStepMap | LazyPlanBatch) -> dict[str, Any]:
    """Every field of a lazy result, its dask arrays computed in one pass."""
    values = {f.name: getattr(lazy, f.name) for f in fields(lazy)}
    names = [name for name, value in values.items() if isinstance(value, da.Array)]
    values.update(zip(names, dask.compute(*(values[name] for name in names)), strict=True))
    return values


# ---------------------------------------------------------------------------------------------
# Step maps


@dataclass(frozen=True)
class LazyStepMap:
    """:class:`ballplate.StepMap` as lazy dask arrays, all ``(grid, grid)`` in the same chunks."""

    method: str
    radius: float
    a: da.Array
    b: da.Array
    h: da.Array
    eta: da.Array

    def compute(self) -> StepMap:
        """The map in memory, equal bit for bit to ``ballplate.step_map``."""
        return StepMap(**_computed(self))

    def to_zarr(self, path: str | os.PathLike[str], *, overwrite: bool = False, progress: bool = False) -> str:
        """Write ``a, b, h, eta`` as arrays of the zarr group ``path`` (``method``, ``radius`` in its
        attributes), one chunk at a time, with a progress bar if ``progress``; returns ``path``."""
        arrays = {"a": self.a, "b": self.b, "h": self.h, "eta": self.eta}
        return _store(path, arrays, {"method": self.method, "radius": self.radius}, overwrite, progress)


def _map_block(
    a_axis: np.ndarray, b_axis: np.ndarray, *, method: str, radius: float, steps: int, extrapolate: bool
) -> np.ndarray:
    """``(h, eta)`` stacked ``(2, rows, cols)`` for one chunk: the core on its cells."""
    a, b = np.meshgrid(a_axis, b_axis, indexing="ij")
    return np.stack(map_cells(method, a, b, radius, steps, extrapolate))


def _chunk_side(chunks: int | tuple[int, int]) -> tuple[int, int]:
    if isinstance(chunks, tuple):
        if len(chunks) != 2:
            raise ValueError(f"chunks: must be an integer or a pair (rows, cols), not {chunks!r}")
        return _checks.count(chunks[0], "chunks"), _checks.count(chunks[1], "chunks")
    side = _checks.count(chunks, "chunks")
    return side, side


def step_map(
    method: str = "viviani",
    radius: float = 1.0,
    grid: int = 256,
    chunks: int | tuple[int, int] = 4096,
    *,
    steps: int = SOLVE_STEPS,
    extrapolate: bool = True,
) -> LazyStepMap:
    """The step map of :func:`ballplate.step_map`, lazily, in ``chunks x chunks`` blocks of cells.

    Parameters
    ----------
    method, radius, grid, steps, extrapolate
        As for :func:`ballplate.step_map`.
    chunks : int or (int, int)
        Cells per chunk along each axis (the last chunk may be shorter); each chunk is one task,
        one call of the core. See the README for sizes.

    Returns
    -------
    LazyStepMap
        Dask arrays ``a, b, h, eta`` equal bit for bit to ``ballplate.step_map``'s.
    """
    method, radius, a_axis, b_axis = lattice(method, radius, grid, steps, extrapolate, cell_bytes=0)
    rows, cols = _chunk_side(chunks)
    a_axis, b_axis = da.from_array(a_axis, chunks=rows), da.from_array(b_axis, chunks=cols)
    values = da.blockwise(
        _map_block,
        "kij",
        a_axis,
        "i",
        b_axis,
        "j",
        new_axes={"k": 2},
        dtype=float,
        align_arrays=False,
        method=method,
        radius=radius,
        steps=steps,
        extrapolate=bool(extrapolate),
    )
    shape, blocks = (grid, grid), (a_axis.chunks[0], b_axis.chunks[0])
    a = da.broadcast_to(a_axis[:, None], shape, chunks=blocks)
    b = da.broadcast_to(b_axis[None, :], shape, chunks=blocks)
    return LazyStepMap(method=method, radius=radius, a=a, b=b, h=values[0], eta=values[1])


# ---------------------------------------------------------------------------------------------
# Batches of plans


@dataclass(frozen=True)
class LazyPlanBatch:
    """Plans of many rows as lazy dask arrays ``(N,)``, chunked as the input rows: ``a, b, theta``
    and ``residual`` (NaN where a row has no plan), ``n`` (-1 there) and ``ok``."""

    method: str
    radius: float
    a: da.Array
    b: da.Array
    theta: da.Array
    n: da.Array
    residual: da.Array
    ok: da.Array

    def compute(self) -> dict[str, object]:
        """Every field, the arrays as numpy arrays, computed in one pass."""
        return _computed(self)

    def to_zarr(self, path: str | os.PathLike[str], *, overwrite: bool = False, progress: bool = False) -> str:
        """Write the arrays into the zarr group ``path`` (``method``, ``radius`` in its attributes),
        with a progress bar if ``progress``; returns ``path``."""
        arrays = {name: getattr(self, name) for name in _COLUMNS}
        return _store(path, arrays, {"method": self.method, "radius": self.radius}, overwrite, progress)


#: The columns of a batch, in the order of :func:`_plan_block`'s stack.
_COLUMNS = ("a", "b", "theta", "n", "residual", "ok")


def _plan_block(
    rows: np.ndarray, *, method: str, radius: float, max_polar_angle: float | None, auto: bool
) -> np.ndarray:
    """The batch's columns stacked ``(6, m)`` as floats (``n`` and ``ok`` exactly) for one chunk of
    ``rows`` ``(4, m)``: ``x, y, psi`` and ``n`` (exact in float64 up to 2**53, past any valid
    ``n``); one call of the core's batch planner, :func:`ballplate.plan_many`."""
    x, y, psis, n = rows
    batch = planning.plan_many(np.column_stack((x, y)), psis, "auto" if auto else n.astype(np.int64), method=method,
                               radius=radius, max_polar_angle=max_polar_angle)  # fmt: skip
    return np.stack([np.asarray(getattr(batch, name), dtype=float) for name in _COLUMNS])


def _column(value: object, name: str, rows: int, dtype: npt.DTypeLike) -> np.ndarray | da.Array:
    """``value`` (dask, numpy or array_like) as an array of ``rows`` rows."""
    if isinstance(value, da.Array):
        column: np.ndarray | da.Array = value
    else:
        try:
            column = np.asarray(value, dtype=dtype)
        except (TypeError, ValueError, OverflowError):
            raise TypeError(f"{name}: must be an array of numbers") from None
    if column.shape != (rows,):
        raise ValueError(f"{name}: must have shape ({rows},) like the targets, not {column.shape}")
    return column


def plan_many(
    targets: da.Array | npt.ArrayLike,
    psis: da.Array | npt.ArrayLike,
    n: int | Literal["auto"] | da.Array | npt.ArrayLike,
    *,
    method: str = "viviani",
    radius: float = 1.0,
    max_polar_angle: float | None = None,
    chunks: int = PLAN_CHUNK,
) -> LazyPlanBatch:
    """Plan every row, lazily, one task per chunk of rows, each one call of the core's batch
    planner :func:`ballplate.plan_many`: row ``i`` is ``ballplate.plan``'s plan for ``targets[i],
    psis[i], n[i]``.

    Parameters
    ----------
    targets : dask or numpy array, shape (N, 2)
        Desired contact points on the plane.
    psis : dask or numpy array, shape (N,)
        Desired relative angles.
    n : int, array of int of shape (N,), or "auto"
        Movement steps, one for all rows, one per row, or the smallest that works for each row.
    method, radius
        As for :func:`ballplate.plan`.
    max_polar_angle : float, optional
        The contact-area limit, as for :func:`ballplate.plan`.
    chunks : int
        Rows per chunk when ``targets`` is not a dask array; a dask array keeps its chunks of rows.

    Returns
    -------
    LazyPlanBatch
        A row that no admissible step reaches, or with a non-finite target, has ``ok = False``,
        ``n = -1`` and NaN in its float columns.
    """
    method = _checks.method(method)
    radius = _checks.positive(radius, "radius")
    planning._polar_limit(max_polar_angle)
    chunks = _checks.count(chunks, "chunks")
    points: np.ndarray | da.Array = (
        targets if isinstance(targets, da.Array) else _checks.float_array(targets, "targets")
    )
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"targets: must have shape (N, 2), not {points.shape}")
    count = points.shape[0]
    steps: object = n
    auto = isinstance(n, str)
    if isinstance(n, str):
        planning._steps(n)
        steps = np.zeros(count)
    elif np.ndim(n) == 0 and not isinstance(n, da.Array):
        steps = np.full(count, _checks.count(n, "n"))
    columns = [points.T, _column(psis, "psis", count, float)[None, :], _column(steps, "n", count, np.int64)[None, :]]
    # One block of rows (x, y, psi, n) a chunk: a task costs about a millisecond, so few tasks a chunk.
    if any(isinstance(c, da.Array) for c in columns):
        lazy = da.concatenate([da.asarray(c).astype(float) for c in columns], axis=0)
        rows = lazy.rechunk((4, points.chunks[0] if isinstance(points, da.Array) else chunks))
    else:
        rows = da.from_array(np.vstack(columns).astype(float), chunks=(4, chunks))
    stacked = da.map_blocks(
        _plan_block,
        rows,
        chunks=((len(_COLUMNS),), rows.chunks[1]),
        dtype=float,
        method=method,
        radius=radius,
        max_polar_angle=max_polar_angle,
        auto=auto,
    )
    out = dict(zip(_COLUMNS, stacked, strict=True))
    out["n"], out["ok"] = out["n"].astype(np.int64), out["ok"].astype(bool)
    return LazyPlanBatch(method=method, radius=radius, **out)


# ---------------------------------------------------------------------------------------------
# Clusters


@contextlib.contextmanager
def connect(scheduler: str = "local") -> Iterator[Client]:
    """A ``distributed.Client``, the default scheduler inside the ``with`` block.

    Parameters
    ----------
    scheduler : str
        ``"local"`` starts a ``LocalCluster`` on this machine's loopback, one single-threaded
        worker process per core (each core call on one rayon thread, so that workers do not
        compete for cores), closed on exit; ``"tcp://HOST:PORT"`` connects to a running
        scheduler.
    """
    if not isinstance(scheduler, str) or (scheduler != "local" and "://" not in scheduler):
        raise ValueError(f"scheduler: must be 'local' or an address such as 'tcp://HOST:8786', not {scheduler!r}")
    with contextlib.ExitStack() as stack:
        if scheduler == "local":
            cluster = stack.enter_context(local_cluster())
            client = stack.enter_context(Client(cluster))
        else:
            try:
                client = stack.enter_context(Client(scheduler, timeout="10s"))
            except OSError as error:
                raise OSError(f"scheduler: cannot connect to {scheduler!r}: {error}") from None
        yield client


def local_cluster(n_workers: int | None = None, **kwargs: Any) -> LocalCluster:
    """A ``LocalCluster`` of ``n_workers`` (default: the cores) single-threaded worker processes
    on the loopback, each with the core's rayon pool at one thread; ``kwargs`` go to
    ``LocalCluster``."""
    n_workers = CPU_COUNT if n_workers is None else _checks.count(n_workers, "n_workers")
    options = dict(
        n_workers=n_workers,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        env={"RAYON_NUM_THREADS": "1"},
    )
    return LocalCluster(**{**options, **kwargs})
