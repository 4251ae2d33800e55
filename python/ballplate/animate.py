"""An animation of the hemisphere rolling on the plane along a plan (matplotlib, ``ballplate[plot]``)."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from . import _checks
from .between import simulate
from .planning import Plan
from .plot import _first_half, _half_steps, _pyplot

if TYPE_CHECKING:
    from matplotlib.animation import AbstractMovieWriter

#: Simulation samples between two frames: the trace is drawn finer than the frames.
_SAMPLES_PER_FRAME = 4


def orientation(u_o: npt.ArrayLike, v_o: npt.ArrayLike, psi: npt.ArrayLike) -> np.ndarray:
    """Rotations ``(..., 3, 3)`` from the body frame to the plane's frame at the contact state.

    The body's contact frame is ``(c_u/|c_u|, c_v/|c_v|, c/R)`` at ``c(u_o, v_o)`` (2); on the plane
    its first two axes are the columns of ``R_psi`` (1) and its normal points down, into the plane.
    At ``psi = 0`` and the south pole the two frames coincide. The body's centre then sits at
    ``(u_a, v_a, R)`` above the plane contact point.
    """
    u, v, psi = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (u_o, v_o, psi)))
    cu, su, cv, sv = np.cos(u), np.sin(u), np.cos(v), np.sin(v)
    zero, one = np.zeros_like(u), np.ones_like(u)
    # Columns: unit c_u, unit c_v and the outward normal c/R, from (2).
    body = np.stack(
        [np.stack([-cu, zero, su], -1), np.stack([su * sv, cv, cu * sv], -1), np.stack([-su * cv, sv, -cu * cv], -1)],
        -1,
    )
    # The same axes on the plane: R_psi (1) and the normal into the plane.
    cp, sp = np.cos(psi), np.sin(psi)
    plane = np.stack(
        [np.stack([-cp, sp, zero], -1), np.stack([sp, cp, zero], -1), np.stack([zero, zero, -one], -1)], -1
    )
    rotations: np.ndarray = plane @ np.swapaxes(body, -1, -2)
    return rotations


def _hemisphere_mesh(radius: float, resolution: int = 17) -> np.ndarray:
    """Body points ``(resolution, resolution, 3)`` of the lower hemisphere, from the south pole out
    to the rim of the flat face ``z = 0``."""
    polar, azimuth = np.meshgrid(
        np.linspace(0.0, math.pi / 2, resolution), np.linspace(0.0, 2 * math.pi, resolution), indexing="ij"
    )
    return radius * np.stack([np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth), -np.cos(polar)], -1)


def _writer(path: Path, fps: int) -> AbstractMovieWriter:
    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise ValueError(f"path: writing {path.name} needs ffmpeg, which is not installed; use a .gif")
        return animation.FFMpegWriter(fps=fps)
    raise ValueError(f"path: must end in .gif or .mp4, not {path.name!r}")


def animate(
    plan: Plan, path: str | os.PathLike[str], fps: int = 30, *, frames_per_step: int = 40, dpi: int = 80
) -> Path:
    """Write an animation of the hemisphere rolling along ``plan``, the contact trace growing.

    Parameters
    ----------
    plan : Plan
    path : str or os.PathLike
        ``.gif`` (Pillow) or ``.mp4`` (needs ffmpeg).
    fps : int
        Frames per second.
    frames_per_step : int
        Frames per movement step; the animation lasts ``plan.n * frames_per_step / fps`` seconds.
    dpi : int
        Resolution of the frames (they are 6 x 5 inches).

    Returns
    -------
    Path
        The file written.
    """
    if not isinstance(plan, Plan):
        raise TypeError(f"plan: must be a Plan, not {type(plan).__name__}")
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path: must be a file name, not {type(path).__name__}")
    path = Path(path)
    fps = _checks.count(fps, "fps")
    frames_per_step = _checks.count(frames_per_step, "frames_per_step")
    dpi = _checks.count(dpi, "dpi")
    plt = _pyplot()
    writer = _writer(path, fps)
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    radius = plan.radius
    samples = frames_per_step * _SAMPLES_PER_FRAME
    sim = simulate(plan, samples)
    rotations = orientation(sim.u_o, sim.v_o, sim.psi)
    centres = np.stack([sim.u_a, sim.v_a, np.full_like(sim.u_a, radius)], -1)
    first_half = _first_half(sim.phi)
    # One movement step of the contact curve on the body: every step traces the same one.
    body_step = sim.body[: samples + 1]
    mesh = _hemisphere_mesh(radius)

    fig = plt.figure(figsize=(6.0, 5.0))
    ax = fig.add_subplot(projection="3d", computed_zorder=False)  # drawn in zorder: the camera is above
    lo = np.array([sim.u_a.min(), sim.v_a.min()]) - 1.05 * radius
    hi = np.array([sim.u_a.max(), sim.v_a.max()]) + 1.05 * radius
    ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(0.0, 2 * radius))
    ax.set_box_aspect((hi[0] - lo[0], hi[1] - lo[1], 2 * radius), zoom=1.25)
    ax.set(xlabel="$u_a$ [m]", ylabel="$v_a$ [m]", zlabel="z [m]")
    ax.locator_params(nbins=4)
    elev, azim = math.radians(30.0), math.radians(-60.0)
    ax.view_init(elev=math.degrees(elev), azim=math.degrees(azim))
    camera = np.array([math.cos(elev) * math.cos(azim), math.cos(elev) * math.sin(azim), math.sin(elev)])
    plane = [[lo[0], lo[1], 0.0], [hi[0], lo[1], 0.0], [hi[0], hi[1], 0.0], [lo[0], hi[1], 0.0]]
    ax.add_collection3d(Poly3DCollection([plane], facecolor="0.9", edgecolor="0.6", zorder=0))
    ax.plot(*plan.target, 0.0, "k*", markersize=8, zorder=1)
    trace = [
        (piece, ax.plot([], [], [], color=colour, lw=1.2, zorder=1)[0]) for piece, colour in _half_steps(first_half)
    ]
    on_body = [
        (piece, ax.plot([], [], [], color=colour, lw=1.5, zorder=3)[0])
        for piece, colour in _half_steps(first_half[: samples + 1])
    ]
    face = ax.add_collection3d(Poly3DCollection([mesh[-1]], facecolor="sienna", edgecolor="0.3", alpha=0.8, zorder=2))
    (contact,) = ax.plot([], [], [], "ko", markersize=4, zorder=4)
    title = ax.set_title("")
    surface = None

    try:
        with writer.saving(fig, path, dpi):
            for k in range(0, sim.phi.size, _SAMPLES_PER_FRAME):
                for piece, line in trace:
                    shown = slice(piece.start, max(piece.start, min(piece.stop, k + 1)))
                    line.set_data_3d(sim.u_a[shown], sim.v_a[shown], np.zeros(shown.stop - shown.start))
                to_plane = rotations[k].T  # row vectors: p @ Q^T = (Q p^T)^T
                if surface is not None:
                    surface.remove()
                world = mesh @ to_plane + centres[k]
                surface = ax.plot_surface(
                    *np.moveaxis(world, -1, 0), color="tan", alpha=0.5, lw=0.2, edgecolor="0.5", shade=False, zorder=2
                )
                face.set_verts([world[-1]])  # the flat face, body z = 0
                face.set_zorder(3.5 if rotations[k][:, 2] @ camera > 0 else 2)  # hides the curve when it faces us
                for piece, line in on_body:
                    line.set_data_3d(*(body_step[piece] @ to_plane + centres[k]).T)
                contact.set_data_3d([sim.u_a[k]], [sim.v_a[k]], [0.0])
                step = min(int(sim.phi[k] // (4 * math.pi)) + 1, plan.n)
                title.set_text(f"{plan.method}: step {step} of {plan.n}")
                writer.grab_frame()
    finally:
        plt.close(fig)
    return path
