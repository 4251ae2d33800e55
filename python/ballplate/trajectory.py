"""Trajectories in time (Section III-A.3): a time law, chained with the plane path of a plan.

The core gives the contact state at any ``phi`` of a smooth piece of the maneuver and the plane
path's derivatives ``d^k u_ca / d phi^k`` (``k = 1..4``), from jets of (40)-(42). Here a time law
gives ``phi(t)`` and its time derivatives, and Faa di Bruno's formula chains the two.

A circle plan is ``2 n`` plane arcs. Its time laws act on the arc length ``s``, which on an arc of
body circle radius ``a`` is ``s = a phi``; CONVENTIONS.md ("Time domain") gives what continuity of
``s`` and its derivatives buys at a junction, where the curvature jumps. A Viviani plan's body
curve is smooth, so its time laws act on the maneuver's ``phi`` (``4 pi`` a step) as a whole.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, cast

import numpy as np
import numpy.typing as npt

from . import _checks, _core
from .between import CompositePlan, Geodesic
from .planning import ContactState, Plan

if TYPE_CHECKING:
    from .dynamics import Actuation, Hemisphere
    from .fastest import FastestProfile, Limits

#: Every time law a plan may ask for.
LAWS: tuple[str, ...] = tuple(_core.LAWS)

#: The laws that stop at every junction without running past it: the only ones for a family
#: whose body curve has a corner at every junction (``_checks.CORNERED``).
_AT_REST = ("rest", "smooth")


def _timings(method: str) -> tuple[str, ...]:
    """The time laws of a family: at rest at every vertex for a polygon (its body curve has a
    corner there), every law for a step of several pieces that meet tangentially (circles), and
    the laws of the whole maneuver's ``phi`` for a step of one smooth piece (viviani)."""
    if method in _checks.CORNERED:
        return _AT_REST
    if len(_core.pieces(method, 0.1, 0.1, 1.0)[0]) > 1:
        return LAWS
    return tuple(law for law in LAWS if law != "rest")


#: The timings of each method.
TIMINGS: dict[str, tuple[str, ...]] = {method: _timings(method) for method in _checks.METHODS}

#: The time law of each method's trajectory where none is given: the paper's quintic, or where a
#: family must rest at every vertex (a polygon), the minimum-jerk quintic on every side.
DEFAULT_TIMING: dict[str, str] = {
    method: "quintic" if "quintic" in laws else "rest" for method, laws in TIMINGS.items()
}

#: The derivative orders a trajectory evaluates: position, velocity, acceleration, jerk, snap.
ORDERS = 5

#: A jump of a derivative at a junction above this fraction of the derivative's largest
#: magnitude over the trajectory counts as a discontinuity.
CONTINUITY_TOLERANCE = 1e-9

#: A phi this close to a half-step's ends [rad] is at the end, not past it.
_ROUNDING = 1e-9


def _timing(timing: str | None, method: str) -> str:
    """The time law ``timing`` of a ``method`` plan, checked; ``None``: ``DEFAULT_TIMING``'s."""
    if timing is None:
        return DEFAULT_TIMING[method]
    timing = _checks.choice(timing, "timing", LAWS)
    if timing not in TIMINGS[method]:
        raise ValueError(f"timing: {method} plans have {TIMINGS[method]}, not {timing!r}")
    return timing


def smooth_step(tau: npt.ArrayLike) -> np.ndarray:
    """The C-infinity step ``sigma(tau) = 1 / (1 + exp(1/tau - 1/(1 - tau)))`` and its derivatives.

    ``sigma`` is 0 before ``(0, 1)`` and 1 after, and not analytic at 0 and 1, where every
    derivative vanishes. The derivatives are the logistic function's, chained with those of
    ``x = 1/(1 - tau) - 1/tau`` (computed in the core).

    Parameters
    ----------
    tau : array_like, shape (N,)

    Returns
    -------
    ndarray, shape (5, N)
        ``sigma`` and ``d^k sigma / d tau^k`` for ``k = 1..4``; NaN where ``tau`` is NaN.
    """
    tau = np.ascontiguousarray(np.atleast_1d(_checks.float_array(tau, "tau")).ravel())
    return _core.smooth_step(tau)


@dataclass(frozen=True)
class _TimeLaw:
    """A rest-to-rest law ``x(t)`` through ``values`` at ``knots``, piece by piece: a polynomial of
    ``tau = (t - t_i) / T_i`` with ``coefficients`` (of ``tau^0, tau^1, ...``), or
    (``coefficients is None``) the smooth step from one value to the next. Built and evaluated
    in the core (its module ``time_law``)."""

    knots: np.ndarray
    values: np.ndarray
    coefficients: np.ndarray | None

    def _arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        contiguous = np.ascontiguousarray
        c = None if self.coefficients is None else contiguous(self.coefficients, dtype=float)
        return contiguous(self.knots, dtype=float), contiguous(self.values, dtype=float), c

    def piece(self, t: np.ndarray) -> np.ndarray:
        """The piece each time lies in; a knot begins a piece, the last piece holds the end."""
        piece: np.ndarray = np.clip(np.searchsorted(self.knots, t, side="right") - 1, 0, len(self.knots) - 2)
        return piece

    def derivatives(self, t: np.ndarray, piece: np.ndarray) -> np.ndarray:
        """``x`` and ``d^k x / d t^k``, ``k = 1..4``, on the given pieces: ``(5, len(t))``."""
        t, piece = np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(piece, dtype=np.int64)
        return _core.time_law_derivatives(*self._arrays(), t, piece)

    def times_of(self, values: np.ndarray) -> np.ndarray:
        """When a non-decreasing law reaches ``values``: bisection to the last bit."""
        return _core.time_law_times(*self._arrays(), np.ascontiguousarray(values, dtype=float))


def _time_law(timing: str, lengths: np.ndarray, duration: float) -> _TimeLaw:
    """The law of ``timing`` over pieces of the given lengths (of the law's variable), from the
    core: the duration is shared in proportion to the lengths, except by "rest", which shares it
    in proportion to their cube roots (the one share that makes its jerk continuous)."""
    knots, values, coefficients = _core.time_law(timing, np.ascontiguousarray(lengths, dtype=float), duration)
    return _TimeLaw(knots, values, coefficients)


#: Bytes a sample of :meth:`Trajectory.sample` needs, with the core's path points behind it.
_SAMPLE_BYTES = 512

#: The columns of :meth:`Trajectory.to_csv`, in order.
CSV_COLUMNS = (
    "t", "phase", "u_a", "v_a", "du_a", "dv_a", "d2u_a", "d2v_a", "d3u_a", "d3v_a", "d4u_a", "d4v_a",
    "psi", "u_o", "v_o", "x_o", "y_o", "z_o",
)  # fmt: skip


@dataclass(frozen=True)
class Samples:
    """A trajectory sampled at a control rate: times ``t = i / rate`` from 0 up to the duration.

    ``derivatives[:, k]`` is ``d^k u_ca / d t^k`` ``(N, 2)`` for ``k = 0..4`` (position, velocity,
    acceleration, jerk, snap); ``phase`` is the movement step's ``phi`` (:meth:`Trajectory.phase`);
    ``state`` is the contact state (:class:`~ballplate.ContactState` of arrays) and ``body`` its
    contact point on the body ``(N, 3)``.
    """

    rate: float
    t: np.ndarray
    phase: np.ndarray
    derivatives: np.ndarray
    state: ContactState
    body: np.ndarray

    def table(self) -> np.ndarray:
        """The samples as one array.

        Returns
        -------
        ndarray, shape (N, len(CSV_COLUMNS))
            Columns as in ``CSV_COLUMNS``.
        """
        s = self.state
        return np.column_stack(
            [self.t, self.phase, self.derivatives.reshape(len(self.t), -1), s.psi, s.u_o, s.v_o, self.body]
        )


@dataclass(frozen=True)
class Continuity:
    """The measured continuity of a trajectory at its junctions.

    Attributes
    ----------
    junctions : ndarray, shape (J,)
        The junction times.
    jumps : ndarray, shape (J, 5)
        ``|d^k u_ca(t+) - d^k u_ca(t-)|`` at each junction, for ``k = 0..4``: the two one-sided
        values come from the pieces on either side.
    scale : ndarray, shape (5,)
        The largest ``|d^k u_ca|`` over the trajectory (on 4097 equally spaced times).
    speed : ndarray, shape (J,)
        ``|d u_ca / dt|`` at each junction.
    tolerance : float
        The relative jump above which a derivative counts as discontinuous.
    relative : ndarray, shape (5,)
        The largest jump of each order over ``scale`` (a property).
    order : int
        The order of continuity that the jumps imply (a property).
    stops : ndarray
        The junctions where the contact point is at rest (a property).
    """

    junctions: np.ndarray
    jumps: np.ndarray
    scale: np.ndarray
    speed: np.ndarray
    tolerance: float

    @property
    def relative(self) -> np.ndarray:
        """The largest jump of each order, as a fraction of ``scale``: shape (5,)."""
        relative: np.ndarray = self.jumps.max(axis=0, initial=0.0) / self.scale
        return relative

    @property
    def order(self) -> int:
        """The highest ``k`` such that the derivatives of orders ``0..k`` are all continuous at every
        junction (-1 if the position jumps). 4, the highest order measured, means at least 4."""
        continuous = self.relative <= self.tolerance
        return ORDERS - 1 if continuous.all() else int(np.argmin(continuous)) - 1

    @property
    def stops(self) -> np.ndarray:
        """The junction times where the contact point is at rest: its speed there at most
        ``tolerance`` times the largest speed, ``scale[1]``."""
        stops: np.ndarray = self.junctions[self.speed <= self.tolerance * self.scale[1]]
        return stops


@dataclass(frozen=True)
class Trajectory:
    """A plan's maneuver in time: the contact point on the plane, its derivatives and the contact
    state, from rest at ``t = 0`` to rest at the target at ``t = duration``.

    Build it with :meth:`Plan.trajectory <ballplate.Plan.trajectory>`.

    Parameters
    ----------
    plan : Plan
    duration : float
        The maneuver's duration, ``> 0``.
    timing : str or None
        The time law; ``None`` (the default) takes ``DEFAULT_TIMING[plan.method]``: ``"quintic"``,
        or ``"rest"`` for a polygon plan. For circle plans it acts on the arc length ``s`` of the
        plane path, arc by arc (``2 n`` arcs, arc ``a`` then arc ``b`` in each step):

        ``"cubic"``
            The paper's cubic with (24)-(25): ``s`` is a C2 cubic spline through the junctions, at
            rest at both ends. Junctions are passed moving, with continuous velocity; the
            acceleration jumps there, its normal part ``s'^2 kappa`` changing sign (26).
        ``"quintic"``
            The paper's quintic: a quintic in time on every arc, stopping at each junction
            (``s' = 0``), with the acceleration ``s''`` and the jerk ``s'''`` continuous (25), (29),
            at rest with zero acceleration at both ends. The snap jumps: the paper's further
            condition (32) leaves the system over-determined. It does overshoot: where
            ``s'' != 0`` at a junction the velocity changes sign there, so the contact point runs
            past the junction along the arc it arrives on and comes back (``s'' > 0``), or backs
            from it along the next arc before going on (``s'' < 0``), on the arc's circle continued.
            For the paper's example ``s''`` is non-zero at every junction, of alternating sign: the
            point runs past the end of every arc ``a`` by up to 3.5e-5 m and comes back, and backs
            up to 2.1e-5 m behind the start of every later arc ``a`` (the same for any duration).
        ``"rest"``
            Minimum jerk (``10 tau^3 - 15 tau^4 + 6 tau^5``) on every arc: stops at each junction
            with zero velocity and acceleration, never running backward; the arcs' durations make
            the jerk continuous, and the snap jumps.
        ``"smooth"``
            The C-infinity step :func:`smooth_step` on every arc: every derivative is zero at the
            junctions, hence continuous.

        ``"fastest"``
            Not a timing to ask for: :meth:`Plan.fastest <ballplate.Plan.fastest>` makes it, the
            TOPP-RA profile under its ``limits`` (any method), a law on the path parameter ``s``
            of its ``profile`` over every piece.

        For polygon plans (triangle, rectangle) the law acts on the arc length side by side, as
        for circles, but only ``"rest"`` and ``"smooth"`` apply (a ``ValueError`` names the
        timing otherwise): the body curve has a corner at every vertex, so the contact point must
        come to rest there, and only these two stop at every junction without running past it.
        ``"cubic"`` passes the junctions moving, and ``"quintic"`` overshoots a junction where its
        acceleration is not zero, off the polygon. :meth:`continuity` reports the rest: its
        ``speed`` is 0 at every junction, each a vertex.

        For Viviani plans the law acts on the maneuver's ``phi`` in ``[0, 4 pi n]``, rest to rest
        over the whole duration: ``"cubic"`` ``3 tau^2 - 2 tau^3``, ``"quintic"``
        ``10 tau^3 - 15 tau^4 + 6 tau^5`` and ``"smooth"`` :func:`smooth_step`, with ``tau = t /
        duration``.

    Notes
    -----
    How the duration is shared between the arcs of a circle plan: "cubic", "quintic" and "smooth"
    give each arc a share in proportion to its length (``2 pi a`` or ``2 pi b``), so that "smooth"
    reaches the same peak speed on every arc; "rest" gives each arc a share in proportion to the
    cube root of its length, the one share that makes the jerk continuous. A Viviani plan has one
    law over the whole duration, and its steps take the time the law gives them.

    Attributes
    ----------
    junctions : ndarray
        The times where two arcs meet (circles, ``2 n - 1`` of them; a polygon, ``k n - 1`` for
        ``k`` sides, each a vertex) or two steps meet (viviani, ``n - 1``).
    """

    plan: Plan
    duration: float
    timing: str | None = None
    junctions: np.ndarray = field(init=False, repr=False, compare=False)
    #: The limits of a fastest trajectory (:meth:`Plan.fastest <ballplate.Plan.fastest>`), else None.
    limits: Limits | None = field(default=None, init=False, compare=False)
    #: The TOPP-RA profile of a fastest trajectory, else None.
    profile: FastestProfile | None = field(default=None, init=False, repr=False, compare=False)
    _law: _TimeLaw = field(init=False, repr=False, compare=False)
    # Piece p of the core's maneuver: its phi is (x - _offset[p]) * _gain[p] for the law's x.
    _offset: np.ndarray = field(init=False, repr=False, compare=False)
    _gain: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.plan, Plan):
            raise TypeError(f"plan: must be a Plan, not {type(self.plan).__name__}")
        duration = _checks.positive(self.duration, "duration")
        timing = _timing(self.timing, self.plan.method)
        p = self.plan
        if p.pieces > 1:  # a law on the arc length, piece by piece (the body speed is constant on each)
            phi_lengths, speeds = _core.pieces(p.method, p.a, p.b, p.radius)
            speed = np.tile(speeds, p.n)
            lengths = np.tile(phi_lengths, p.n) * speed
            offset, gain = np.concatenate([[0.0], np.cumsum(lengths)[:-1]]), 1 / speed
        else:
            lengths = np.array([4 * np.pi * p.n])
            offset, gain = 4 * np.pi * np.arange(p.n), np.ones(p.n)
        law = _time_law(timing, lengths, duration)
        if p.pieces > 1:
            junctions = law.knots[1:-1].copy()
        else:
            junctions = law.times_of(4 * np.pi * np.arange(1, p.n))
        junctions.flags.writeable = False
        for name, value in [("duration", duration), ("timing", timing), ("junctions", junctions),
                            ("_law", law), ("_offset", offset), ("_gain", gain)]:  # fmt: skip
            object.__setattr__(self, name, value)

    @classmethod
    def _timed(
        cls,
        plan: Plan,
        law: _TimeLaw,
        offset: np.ndarray,
        gain: np.ndarray,
        junctions: np.ndarray,
        limits: Limits,
        profile: FastestProfile,
    ) -> Trajectory:
        """A fastest trajectory (timing ``"fastest"``): ``law`` runs the path parameter ``s``,
        and piece ``p`` of the core's maneuver is at ``phi = (s - offset[p]) * gain[p]``."""
        trajectory = object.__new__(cls)
        junctions = np.array(junctions, dtype=float)
        junctions.flags.writeable = False
        for name, value in [("plan", plan), ("duration", float(law.knots[-1])), ("timing", "fastest"),
                            ("junctions", junctions), ("limits", limits), ("profile", profile), ("_law", law),
                            ("_offset", offset), ("_gain", gain)]:  # fmt: skip
            object.__setattr__(trajectory, name, value)
        return trajectory

    # -- internals ----------------------------------------------------------------------------

    def _times(self, t: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        t = np.atleast_1d(_checks.float_array(t, "t")).ravel()
        return t, np.isfinite(t) & (t >= 0) & (t <= self.duration)

    def _core_piece(self, law_piece: np.ndarray, x: np.ndarray) -> np.ndarray:
        if self.timing == "fastest":  # the law runs s over every piece: the piece that holds it
            piece: np.ndarray = np.clip(np.searchsorted(self._offset, x, side="right") - 1, 0, len(self._offset) - 1)
            return piece
        if self.plan.pieces > 1:
            return law_piece
        return np.clip(np.floor(x / (4 * np.pi)), 0, self.plan.n - 1).astype(np.int64)

    def _at(
        self, t: np.ndarray, law_piece: np.ndarray | None = None, core_piece: np.ndarray | None = None
    ) -> dict[str, np.ndarray]:
        """Everything at times ``t`` inside ``[0, duration]``, on the pieces the times lie in unless
        given: the core's path points, ``derivatives`` ``(N, 5, 2)`` in time, and ``phase``."""
        law_piece = self._law.piece(t) if law_piece is None else law_piece
        x = self._law.derivatives(t, law_piece)
        core_piece = self._core_piece(law_piece, x[0]) if core_piece is None else core_piece
        gain = self._gain[core_piece]
        phi = (x[0] - self._offset[core_piece]) * gain
        p = self.plan
        out = _core.path_points(p.method, p.a, p.b, p.theta, p.radius, p.n,
                                np.ascontiguousarray(core_piece, dtype=np.int64),
                                np.ascontiguousarray(phi), np.ascontiguousarray((x[1:] * gain).T))  # fmt: skip
        position = np.column_stack([out["u_a"], out["v_a"]])
        out["derivatives"] = np.concatenate([position[:, None, :], out["derivatives"]], axis=1)
        # The span of the step's phi that holds the time: the piece of a plan of several pieces (an
        # arc of a circle plan, a side of a polygon); for one piece a step, the half-step of the
        # maneuver's phi.
        if p.pieces > 1:
            starts, spans = p.segments
            piece = core_piece % p.pieces
            start, span, local = starts[piece], spans[piece], phi
        else:
            maneuver_phi = 4 * np.pi * core_piece + phi if self.timing == "fastest" else x[0]
            half = np.clip(np.floor(maneuver_phi / (2 * np.pi)), 0, 2 * p.n - 1)
            start, span, local = 2 * np.pi * (half % 2), 2 * np.pi, maneuver_phi - 2 * np.pi * half
        # phi stays in the time's span: within rounding of it, clipped to it; a circle run past its
        # ends (the quintic's overshoot), mod its span; the span's end, just short of it.
        near = (local > -_ROUNDING) & (local < span + _ROUNDING)
        local = np.where(near, np.clip(local, 0, span), np.mod(local, span))
        out["phase"] = np.minimum(start + local, np.nextafter(start + span, 0))
        return out

    def _defined(self, t: npt.ArrayLike, *keys: str) -> list[np.ndarray]:
        """The named results of :meth:`_at` at times ``t``, NaN outside ``[0, duration]``."""
        t, valid = self._times(t)
        got = self._at(t[valid]) if valid.any() else None
        results = []
        for key in keys:
            shape = {"body": (3,), "derivatives": (ORDERS, 2)}.get(key, ())
            result = np.full((len(t), *shape), np.nan)
            if got is not None:
                result[valid] = got[key]
            results.append(result)
        return results

    # -- public -------------------------------------------------------------------------------

    def evaluate(self, t: npt.ArrayLike, order: int = 0) -> np.ndarray:
        """The contact point on the plane or one of its time derivatives.

        From the core's ``phi``-derivatives of the plane path, chained with the time law's
        (Faa di Bruno), not from finite differences. A time that is a junction is evaluated on the
        piece it begins.

        Parameters
        ----------
        t : array_like
            Times.
        order : int
            0 for the position ``u_ca``, 1 to 4 for the velocity, acceleration, jerk or snap.

        Returns
        -------
        ndarray, shape (len(t), 2)
            NaN at times outside ``[0, duration]``.

        Raises
        ------
        ValueError
            ``order`` is not an integer from 0 to 4.
        """
        order = _checks.count(order, "order", minimum=0)
        if order >= ORDERS:
            raise ValueError(f"order: must be an integer from 0 to {ORDERS - 1}, not {order}")
        (derivatives,) = self._defined(t, "derivatives")
        return derivatives[:, order]

    def phase(self, t: npt.ArrayLike) -> np.ndarray:
        """The movement step's parameter ``phi`` at times ``t``.

        ``phi < 2 pi`` on the first half-step (circle ``a``), ``phi >= 2 pi`` on the second
        (circle ``b``). The half-step is the one the time lies in, so a circle plan's
        ``"quintic"``, which runs past a junction and back, stays on its half-step meanwhile (its
        ``phi`` taken mod ``2 pi`` within it), and where the contact point rests at a half-step's
        end (the smooth laws), as at ``t = duration``, ``phi`` is the largest number below
        ``2 pi`` or ``4 pi``.

        Parameters
        ----------
        t : array_like
            Times.

        Returns
        -------
        ndarray, shape (len(t),)
            ``phi`` in ``[0, 4 pi)``; NaN at times outside ``[0, duration]``.
        """
        (phase,) = self._defined(t, "phase")
        return phase

    def state(self, t: npt.ArrayLike) -> ContactState:
        """The contact state at times ``t``.

        Parameters
        ----------
        t : array_like
            Times.

        Returns
        -------
        ContactState
            Of arrays ``u_o, v_o, u_a, v_a, psi``, ``len(t)`` each; NaN at times outside
            ``[0, duration]``. ``state.body(plan.radius)`` is the contact point on the body.
        """
        keys = ("u_o", "v_o", "u_a", "v_a", "psi")
        return ContactState(*self._defined(t, *keys))

    def sample(self, rate: float) -> Samples:
        """The trajectory at a control rate.

        Parameters
        ----------
        rate : float
            Samples per second, ``> 0``.

        Returns
        -------
        Samples
            At ``t = i / rate`` for ``i = 0, 1, ...`` up to the duration, which is the last sample
            only when ``duration * rate`` is an integer.

        Raises
        ------
        ValueError
            ``rate`` is not a finite number ``> 0``.
        MemoryError
            The samples would not fit in the memory available; the message gives the size.
        """
        rate = _checks.positive(rate, "rate")
        samples = self.duration * rate * (1 + 1e-12)
        _checks.fits("rate", math.floor(min(samples, 2.0**63)) + 1, _SAMPLE_BYTES)
        count = math.floor(samples) + 1
        t = np.minimum(np.arange(count) / rate, self.duration)
        phase, derivatives, body = self._defined(t, "phase", "derivatives", "body")
        return Samples(rate=rate, t=t, phase=phase, derivatives=derivatives, state=self.state(t), body=body)

    def to_csv(self, path: str | os.PathLike[str], rate: float) -> int:
        """Write :meth:`sample` ``(rate)`` to a CSV file.

        Parameters
        ----------
        path : str or os.PathLike
            The file; its first line names the columns, ``CSV_COLUMNS``.
        rate : float
            Samples per second, ``> 0``.

        Returns
        -------
        int
            The number of rows written below the header.
        """
        table = self.sample(rate).table()
        np.savetxt(path, table, delimiter=",", header=",".join(CSV_COLUMNS), comments="", fmt="%.17g")
        return len(table)

    def continuity(self) -> Continuity:
        """Measure the continuity at the junctions.

        Returns
        -------
        Continuity
            The jump of every derivative order at every junction, from the pieces on its two
            sides, and the order of continuity it implies.
        """
        t = self.junctions
        if self.timing == "fastest":  # a junction that is a knot of the law ends a piece of it
            law, pieces = self._law.piece(t), np.arange(1, len(t) + 1)
            left = self._at(t, np.where(self._law.knots[law] == t, law - 1, law), pieces - 1)
            right = self._at(t, law, pieces)
        elif self.plan.pieces > 1:
            law = np.arange(len(t))
            left = self._at(t, law, law)
            right = self._at(t, law + 1, law + 1)
        else:
            law, steps = np.zeros(len(t), dtype=np.int64), np.arange(1, len(t) + 1)
            left = self._at(t, law, steps - 1)
            right = self._at(t, law, steps)
        jumps = np.linalg.norm(right["derivatives"] - left["derivatives"], axis=2)
        everywhere = self._at(np.linspace(0.0, self.duration, 4097))["derivatives"]
        scale = np.linalg.norm(everywhere, axis=2).max(axis=0)
        speed = np.linalg.norm(left["derivatives"][:, 1], axis=1)
        return Continuity(junctions=t, jumps=jumps, scale=scale, speed=speed, tolerance=CONTINUITY_TOLERANCE)

    def actuation(self, body: Hemisphere, dynamic: bool = False) -> Actuation:
        """The load's path on the face that drives the body along this trajectory.

        Parameters
        ----------
        body : Hemisphere
        dynamic : bool
            False: the quasi-static actuation, the equilibrium load of every contact point
            (:func:`~ballplate.equilibrium_load`), from 0 to the duration, with its velocity and
            acceleration from the trajectory's jets. True: the dynamic feedforward, the load path
            for which the dynamics follow the trajectory exactly (stable inversion, solved in the
            core); it starts before 0 and ends after the duration, where its tails are within
            ``1e-9 R`` of the rests.

        Returns
        -------
        Actuation

        Raises
        ------
        ActuationLimit
            The load would leave the face (the contact point goes beyond what it can hold) or,
            for the feedforward, the body would lift off or slip; it gives the time and the reason.
        """
        from . import dynamics

        return dynamics._actuation(self, body, dynamic)


def _turned(psi: float, v: np.ndarray) -> np.ndarray:
    """``R_z(-psi) v`` for vectors ``v`` along the last axis: how a stage that starts at relative
    angle ``psi`` sees the paper's maneuver from ``psi = 0``."""
    c, s = math.cos(psi), math.sin(psi)
    return np.stack([c * v[..., 0] + s * v[..., 1], c * v[..., 1] - s * v[..., 0]], axis=-1)


@dataclass(frozen=True)
class CompositeTrajectory:
    """A :class:`~ballplate.CompositePlan` in time: its stages one after another, at rest at every
    junction between them.

    Build it with :meth:`CompositePlan.trajectory <ballplate.CompositePlan.trajectory>`.

    Parameters
    ----------
    plan : CompositePlan
    duration : float
        ``> 0``; each stage gets a share in proportion to the length of its path
        (:attr:`CompositePlan.lengths`).
    timing : str or None
        One of ``TIMINGS[plan.method]``, or ``None`` for ``DEFAULT_TIMING[plan.method]``. The
        parking stage is :class:`Trajectory` with this timing over its share; a geodesic stage
        runs its arc angle by the same law over its one piece (for ``"rest"`` the minimum-jerk
        quintic), a straight segment on the plane.

    Attributes
    ----------
    junctions : ndarray
        The times where two stages meet; the contact point rests there.
    """

    plan: CompositePlan
    duration: float
    timing: str | None = None
    junctions: np.ndarray = field(init=False, repr=False, compare=False)
    #: The limits of a fastest trajectory (:meth:`CompositePlan.fastest
    #: <ballplate.CompositePlan.fastest>`), else None.
    limits: Limits | None = field(default=None, init=False, compare=False)
    _knots: np.ndarray = field(init=False, repr=False, compare=False)
    _pieces: tuple[_TimeLaw | Trajectory, ...] = field(init=False, repr=False, compare=False)

    @classmethod
    def _timed(
        cls, plan: CompositePlan, pieces: tuple[_TimeLaw | Trajectory, ...], limits: Limits
    ) -> CompositeTrajectory:
        """A fastest trajectory (timing ``"fastest"``) of its stages' own fastest laws, one after
        another."""
        spans = [p.duration if isinstance(p, Trajectory) else float(p.knots[-1]) for p in pieces]
        knots = np.concatenate([[0.0], np.cumsum(spans)])
        trajectory = object.__new__(cls)
        junctions = knots[1:-1].copy()
        junctions.flags.writeable = False
        for name, value in [("plan", plan), ("duration", float(knots[-1])), ("timing", "fastest"),
                            ("junctions", junctions), ("limits", limits), ("_knots", knots),
                            ("_pieces", pieces)]:  # fmt: skip
            object.__setattr__(trajectory, name, value)
        return trajectory

    def __post_init__(self) -> None:
        if not isinstance(self.plan, CompositePlan):
            raise TypeError(f"plan: must be a CompositePlan, not {type(self.plan).__name__}")
        if not self.plan.stages:
            raise ValueError("plan: has no stages (the start is the goal); there is no motion to time")
        duration = _checks.positive(self.duration, "duration")
        timing = _timing(self.timing, self.plan.method)
        lengths = self.plan.lengths
        knots = np.concatenate([[0.0], np.cumsum(lengths)]) * (duration / lengths.sum())
        knots[-1] = duration
        pieces: list[_TimeLaw | Trajectory] = []
        for stage, span in zip(self.plan.stages, np.diff(knots), strict=True):
            if isinstance(stage, Geodesic):
                pieces.append(_time_law(timing, np.array([stage.polar_angle]), span))
            else:
                pieces.append(Trajectory(stage, span, timing))
        junctions = knots[1:-1].copy()
        junctions.flags.writeable = False
        for name, value in [("duration", duration), ("timing", timing), ("junctions", junctions),
                            ("_knots", knots), ("_pieces", tuple(pieces))]:  # fmt: skip
            object.__setattr__(self, name, value)

    def _each(self, t: npt.ArrayLike, visit: Callable[[int, np.ndarray, np.ndarray], None]) -> None:
        """Calls ``visit(k, local_times, rows)`` for the times of each stage ``k`` (a junction
        begins a stage; the last stage holds the end); times outside ``[0, duration]`` are skipped."""
        t = np.atleast_1d(_checks.float_array(t, "t")).ravel()
        valid = np.isfinite(t) & (t >= 0) & (t <= self.duration)
        stage = np.clip(np.searchsorted(self._knots, t, side="right") - 1, 0, len(self._pieces) - 1)
        for k in range(len(self._pieces)):
            rows = np.flatnonzero(valid & (stage == k))
            if rows.size:
                visit(k, t[rows] - self._knots[k], rows)

    def evaluate(self, t: npt.ArrayLike, order: int = 0) -> np.ndarray:
        """The contact point on the plane (``order = 0``) or its time derivative of order 1-4.

        Parameters
        ----------
        t : array_like
        order : int

        Returns
        -------
        ndarray, shape (len(t), 2)
            NaN at times outside ``[0, duration]``.
        """
        order = _checks.count(order, "order", minimum=0)
        if order >= ORDERS:
            raise ValueError(f"order: must be an integer from 0 to {ORDERS - 1}, not {order}")
        result = np.full((np.size(t), 2), np.nan)

        def visit(k: int, local: np.ndarray, rows: np.ndarray) -> None:
            piece, start = self._pieces[k], self.plan.starts[k]
            if isinstance(piece, Trajectory):
                value = _turned(float(start.psi), piece.evaluate(local, order))
            else:
                stage = cast("Geodesic", self.plan.stages[k])  # a time law times a geodesic stage
                end = stage.end
                direction = np.array([end.u_a - start.u_a, end.v_a - start.v_a]) / stage.length
                x = piece.derivatives(local, piece.piece(local))[order]
                value = self.plan.radius * x[:, None] * direction
            result[rows] = value + np.array([start.u_a, start.v_a]) if order == 0 else value

        self._each(t, visit)
        return result

    def state(self, t: npt.ArrayLike) -> ContactState:
        """The contact state at times ``t``.

        Parameters
        ----------
        t : array_like
            Times.

        Returns
        -------
        ContactState
            Of arrays, NaN at times outside ``[0, duration]``.
        """
        result = np.full((5, np.size(t)), np.nan)

        def visit(k: int, local: np.ndarray, rows: np.ndarray) -> None:
            piece, start = self._pieces[k], self.plan.starts[k]
            if isinstance(piece, Trajectory):
                s = piece.state(local)
                plane = _turned(float(start.psi), np.column_stack([s.u_a, s.v_a])) + np.array([start.u_a, start.v_a])
                got: tuple[float | np.ndarray, ...] = (s.u_o, s.v_o, plane[:, 0], plane[:, 1], s.psi + start.psi)
            else:
                stage = cast("Geodesic", self.plan.stages[k])  # a time law times a geodesic stage
                phi = np.clip(piece.derivatives(local, piece.piece(local))[0], 0.0, stage.polar_angle)
                got = tuple(stage.states(phi))
            result[:, rows] = got

        self._each(t, visit)
        return ContactState(*result)

    def actuation(self, body: Hemisphere, dynamic: bool = False) -> Actuation:
        """The load's path on the face that drives the body along this trajectory.

        Parameters
        ----------
        body : Hemisphere
        dynamic : bool
            False: the quasi-static actuation, the equilibrium load of every contact point
            (:func:`~ballplate.equilibrium_load`), from 0 to the duration, with its velocity and
            acceleration from the trajectory's jets. True: the dynamic feedforward, the load path
            for which the dynamics follow the trajectory exactly (stable inversion, solved in the
            core); it starts before 0 and ends after the duration, where its tails are within
            ``1e-9 R`` of the rests.

        Returns
        -------
        Actuation

        Raises
        ------
        ActuationLimit
            The load would leave the face (the contact point goes beyond what it can hold) or,
            for the feedforward, the body would lift off or slip; it gives the time and the reason.
        """
        from . import dynamics

        return dynamics._actuation(self, body, dynamic)
