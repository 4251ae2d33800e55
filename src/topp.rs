//! The fastest execution of a path: time-optimal path parametrization by reachability analysis
//! (TOPP-RA; Pham and Pham, "A new approach to time-optimal path parameterization based on
//! reachability analysis", IEEE T-RO 2018), over the exact jets of a plan's plane path.
//!
//! Along a path `p(s)` with `u = s''` and `x = s'^2`, every limit reduces itself to canonical rows
//! at the points of a grid, each affine in `(u, x)`: `lo <= a u + b x + c <= hi`, or a plane
//! vector `|a u + b x + c| <= bound` in the Euclidean norm ([`Row`]). A [`Constraint`] only
//! produces its rows from the path's jets; the solver never knows which limit is which.
//!
//! - Discretization: on grid interval `i` the acceleration `u_i` is constant, so `x` is affine in
//!   `s` there, `x(s) = x_i + 2 (s - s_i) u_i`. The rows are imposed at both ends of every
//!   interval (toppra's "interpolation" scheme), written in `(u_i, x_i)`; a limit on `x` alone
//!   (the speed) also along the whole interval, where its bound bends ([`Chord`]: the line
//!   tangent to the bound). The profile is then
//!   checked at [`VERIFY_POINTS`] points per interval, on jets interpolated between the exact
//!   jets at the grid points (two-point Hermite interpolation, exact jets inside an interval that
//!   bends too much for it): where a limit is exceeded between two grid points, that point's rows
//!   join the interval's and the profile is solved again (at most [`MAX_ROUNDS`] times), the
//!   intervals whose motion changed verified again. Limits then hold along the whole profile, not
//!   only at grid points.
//! - The per-interval problem has two variables: for a given `x` every row bounds `u` to an
//!   interval in closed form (a linear row by division, a Euclidean row by the roots of a
//!   quadratic), so feasibility of `x` is one pass over the rows, and the largest feasible `x` (a
//!   convex problem: the set is an interval) is found by regula falsi (Illinois) with bisection
//!   steps, to adjacent doubles. Nothing is
//!   approximated: the Euclidean norm is exact, not a polygon.
//! - Backward pass: the controllable sets `K_N = {0}`, `K_i = {x : some u keeps every row of
//!   interval i and x + 2 Delta_i u in K_{i+1}}`. Forward pass: from `x_0 = 0`, the greatest `u_i`
//!   that keeps the rows and reaches `K_{i+1}`.
//! - A switch from accelerating to braking inside interval `i` (the greedy `u_i` is set by
//!   `K_{i+1}`, not by a limit, while `x_i` is inside `K_i`) is resolved inside the interval: the largest `u` the rows allow up to
//!   a switching point, the least after it, so that a limit is active at both grid points.
//! - Corners (a piece boundary where the tangent turns) force `s' = 0` there, as do the ends. At a
//!   tangent-continuous junction (the circles' curvature jumps) the path parameter is scaled
//!   piece by piece so that `|dp/ds|` is continuous, and the profile passes it moving, unless a
//!   jerk limit is given: the acceleration cannot jump, so the motion stops where the curvature
//!   jumps too ([`CURVATURE_JUMP`]).
//!
//! Jerk is the one limit that is not a row (it needs `s'''`); `jerk_limited` handles it apart.

use crate::budget::{self, TooLarge};
use crate::trajectory::Maneuver;
use rayon::prelude::*;
use std::fmt;

/// The most a returned profile exceeds any limit by, relative, where it was verified: a profile
/// that would exceed one by more (a path or limits so small that their squares are subnormal) is
/// refused.
pub const MAX_EXCESS: f64 = 1e-6;

/// Samples per grid interval at which the profile is verified.
pub const VERIFY_SAMPLES: usize = 10;

/// Bytes a grid interval needs: the jets at its samples, its rows, arcs and the law's pieces.
const INTERVAL_BYTES: u128 = ((VERIFY_SAMPLES + 1) * 64 + 1024) as u128;

/// The most an interval may bend (its length times the rate at which the path's derivatives grow)
/// for the jets inside it to be interpolated from its ends (two-point Hermite interpolation) rather
/// than evaluated.
pub const MAX_BEND: f64 = 0.1;

/// Equally spaced points per grid interval (and its two ends) at which the profile is verified,
/// with the ends of each arc where it switches from accelerating to braking inside the interval.
/// A limit's peak between them is found at the vertex of a parabola through three, off by about
/// `(k delta / 20)^3` relative for an interval of length `delta` that bends at a rate `k` (below
/// 1e-7 where `k delta <= 0.1`, [`MAX_BEND`]; 40 points were needed while the speed limit was cut
/// at them, round after round, before [`Chord`]).
pub const VERIFY_POINTS: usize = 20;

/// The fewest samples inside an arc of an interval that switches from accelerating to braking
/// (besides its ends), for a parabola through three of them to find a peak on a short arc.
const ARC_SAMPLES: usize = 4;

/// A peak between three samples that their parabola puts within this fraction of a bound (or
/// beyond) is checked; of a limit's rows at a cut, those within it of their bound (or beyond) are
/// added ([`Row::near_bound`]).
const PEAK_BAND: f64 = 1e-3;

/// Rounds of tightening (rows added where a limit is exceeded between grid points) at most.
pub const MAX_ROUNDS: usize = 8;

/// A limit exceeded by more than this fraction between grid points gets its rows there.
pub const TIGHTEN_ABOVE: f64 = 1e-7;

/// A piece boundary whose tangents differ by more than this angle (radians) is a corner.
pub const CORNER_ANGLE: f64 = 1e-7;

/// A tangent-continuous piece boundary whose `d^2 p / ds^2` changes by more than this fraction of
/// its size on both sides is a jump of the curvature (a circle plan's junctions).
pub const CURVATURE_JUMP: f64 = 1e-6;

/// A grid point whose `x` is below the controllable set's end by more than this fraction is
/// inside the set (not on a braking curve).
pub const SWITCH_MARGIN: f64 = 1e-9;

/// The fewest grid intervals of a smooth piece.
pub const MIN_INTERVALS: usize = 2;

/// How a plane vector is bounded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Norm {
    /// Its length.
    Euclidean,
    /// Each plane axis on its own (toppra's joint limits).
    Box,
}

/// The jets of a plane path at one point: `d^k p / ds^k` for `k = 1..4`.
pub type Jet = [[f64; 2]; 4];

/// The motion along the path at one point: `s'`, `s''`, `s'''`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// `s'`.
    pub speed: f64,
    /// `s''`.
    pub acceleration: f64,
    /// `s'''`.
    pub jerk: f64,
}

/// One canonical row in `(u, x)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Row {
    /// `lo <= a u + b x + c <= hi`.
    Affine {
        /// The coefficient of `u`.
        a: f64,
        /// The coefficient of `x`.
        b: f64,
        /// The constant.
        c: f64,
        /// The lower bound.
        lo: f64,
        /// The upper bound.
        hi: f64,
    },
    /// `|a u + b x + c| <= bound`, a plane vector in the Euclidean norm.
    Disc {
        /// The coefficient of `u`.
        a: [f64; 2],
        /// The coefficient of `x`.
        b: [f64; 2],
        /// The constant.
        c: [f64; 2],
        /// The bound on the length.
        bound: f64,
    },
}

impl Row {
    /// The same row written at the start of an interval for a point `offset` further along it,
    /// where `x` is `x + 2 offset u`.
    fn shifted(self, offset: f64) -> Self {
        let t = 2.0 * offset;
        match self {
            Row::Affine { a, b, c, lo, hi } => Row::Affine { a: a + t * b, b, c, lo, hi },
            Row::Disc { a, b, c, bound } => Row::Disc { a: [a[0] + t * b[0], a[1] + t * b[1]], b, c, bound },
        }
    }

    /// The interval of `u` that the row allows at `x`, `Err` if a row without `u` (`a = 0`) is
    /// broken. A Euclidean row whose discriminant is negative (no `u`) gives an inverted interval,
    /// `lo > hi`, continuous in `x`: its lower end minus its upper end is a continuous measure of
    /// infeasibility, which the root searches bracket.
    fn u_range(&self, x: f64) -> Result<(f64, f64), ()> {
        match *self {
            Row::Affine { a, b, c, lo, hi } => {
                let w = b * x + c;
                if a == 0.0 {
                    return if lo <= w && w <= hi { Ok((f64::NEG_INFINITY, f64::INFINITY)) } else { Err(()) };
                }
                let (p, q) = ((lo - w) / a, (hi - w) / a);
                Ok(if a > 0.0 { (p, q) } else { (q, p) })
            }
            Row::Disc { a, b, c, bound } => {
                let w = [b[0] * x + c[0], b[1] * x + c[1]];
                let aa = a[0] * a[0] + a[1] * a[1];
                if aa == 0.0 {
                    return if w[0].hypot(w[1]) <= bound { Ok((f64::NEG_INFINITY, f64::INFINITY)) } else { Err(()) };
                }
                // |a u + w|^2 <= bound^2: aa u^2 + 2 (a.w) u + |w|^2 - bound^2 <= 0, whose
                // discriminant over 4 is aa bound^2 - (a x w)^2 (Lagrange's identity).
                let cross = a[0] * w[1] - a[1] * w[0];
                let disc = aa * bound * bound - cross * cross;
                let half = disc.signum() * disc.abs().sqrt() / aa;
                let centre = -(a[0] * w[0] + a[1] * w[1]) / aa;
                Ok((centre - half, centre + half))
            }
        }
    }

    /// Whether the row's value at `(u, x)` comes within [`PEAK_BAND`] of its bound, relative, or
    /// is beyond it.
    fn near_bound(&self, u: f64, x: f64) -> bool {
        let near = |w: f64, bound: f64| bound.is_finite() && (w - bound).abs() <= PEAK_BAND * bound.abs();
        match *self {
            Row::Affine { a, b, c, lo, hi } => {
                let w = a * u + b * x + c;
                !(lo..=hi).contains(&w) || near(w, hi) || near(w, lo)
            }
            Row::Disc { a, b, c, bound } => {
                (a[0] * u + b[0] * x + c[0]).hypot(a[1] * u + b[1] * x + c[1]) >= (1.0 - PEAK_BAND) * bound
            }
        }
    }

    /// The bounds on `x` of a row without `u` (`a = 0`) that is affine, else `None`.
    fn x_range(&self) -> Option<(f64, f64)> {
        match *self {
            Row::Affine { a: 0.0, b, c, lo, hi } => Some(if b > 0.0 {
                ((lo - c) / b, (hi - c) / b)
            } else if b < 0.0 {
                ((hi - c) / b, (lo - c) / b)
            } else if lo <= c && c <= hi {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                (f64::INFINITY, f64::NEG_INFINITY)
            }),
            _ => None,
        }
    }
}

/// A limit along the path: its canonical rows at a point, and how much of it a motion uses there.
pub trait Constraint: Sync {
    /// The limit's name, as the Python side spells it.
    fn name(&self) -> &'static str;
    /// The rows at a point of jet `jet`, appended to `out` (none for a limit that is not a row).
    fn rows(&self, jet: &Jet, out: &mut Vec<Row>);
    /// For a limit on `x` alone, its rows along a whole interval of length `delta` on which
    /// `d p / ds` is `velocity` ([`Chord`]), appended to `out`; none by default.
    fn chords(&self, _velocity: &[[f64; 8]; 2], _delta: f64, _out: &mut Vec<Chord>) {}
    /// The limit's value over its bound for `motion` at a point of jet `jet` (at most 1 holds).
    fn utilization(&self, jet: &Jet, motion: &Motion) -> f64 {
        let [a, b] = self.parts(jet, motion);
        a.max(b)
    }
    /// The utilization as the larger of two parts that are smooth along a smooth motion: in the
    /// box norm the two axes (their larger has a corner where they cross, at which a parabola
    /// through samples misses the peak), in the Euclidean norm the whole and 0.
    fn parts(&self, jet: &Jet, motion: &Motion) -> [f64; 2];
    /// The time derivative the limit bounds (1 speed, 2 acceleration, 3 jerk): slowing the whole
    /// motion down by a factor `f` in time divides its utilization by `f^order`.
    fn order(&self) -> i32;
}

fn parts_of(v: [f64; 2], norm: Norm) -> [f64; 2] {
    match norm {
        Norm::Euclidean => [v[0].hypot(v[1]), 0.0],
        Norm::Box => [v[0].abs(), v[1].abs()],
    }
}

/// The contact point's speed on the plane, `|p_s| s' <= bound`: rows in `x` alone, exact in both
/// norms (`|p_s|^2 x <= bound^2`, or per axis).
#[derive(Clone, Copy, Debug)]
pub struct Speed {
    /// The bound [m/s].
    pub bound: f64,
    /// How the velocity is measured.
    pub norm: Norm,
}

impl Constraint for Speed {
    fn name(&self) -> &'static str {
        "contact_speed"
    }

    fn order(&self) -> i32 {
        1
    }

    fn rows(&self, jet: &Jet, out: &mut Vec<Row>) {
        let d = jet[0];
        let hi = self.bound * self.bound;
        let row = |b: f64| Row::Affine { a: 0.0, b, c: 0.0, lo: f64::NEG_INFINITY, hi };
        match self.norm {
            Norm::Euclidean => out.push(row(d[0] * d[0] + d[1] * d[1])),
            Norm::Box => out.extend([row(d[0] * d[0]), row(d[1] * d[1])]),
        }
    }

    fn chords(&self, velocity: &[[f64; 8]; 2], delta: f64, out: &mut Vec<Chord>) {
        let chord = |axes: [bool; 2]| Chord { velocity: *velocity, axes, hi: self.bound * self.bound, delta };
        let axes: &[[bool; 2]] = match self.norm {
            Norm::Euclidean => &[[true, true]],
            Norm::Box => &[[true, false], [false, true]],
        };
        out.extend(axes.iter().map(|&a| chord(a)).filter(Chord::bends));
    }

    fn parts(&self, jet: &Jet, motion: &Motion) -> [f64; 2] {
        parts_of(jet[0], self.norm).map(|v| v * motion.speed / self.bound)
    }
}

/// A limit on `x` alone along a whole interval, `b(sigma) x(sigma) <= hi` for every `sigma` in
/// `[0, delta]`, where `x(sigma) = x + 2 sigma u` and `b` is the sum of the squares of the chosen
/// axes of `d p / ds` (the speed limit: `hi` the bound squared). Where the bound `hi / b` is
/// convex in `sigma` (per axis, wherever the path turns), the rows at the interval's two ends
/// leave the chord `x(sigma)` above it in between (measured on the paper's circle plan in the box
/// norm: 971 of 1000 intervals over the bound after the first solve, by up to 1.1e-3). The chord
/// keeps the bound at every `sigma`: for a given `x`, `u <= min (hi / b(sigma) - x) / (2 sigma)`
/// over `(0, delta]` (`Chord::u_max`).
#[derive(Clone, Copy, Debug)]
pub struct Chord {
    /// `d p / ds` on the interval, per axis, as a polynomial in `t = sigma / delta` ([`Hermite`]).
    velocity: [[f64; 8]; 2],
    /// The axes whose squares `b` sums.
    axes: [bool; 2],
    /// The bound on `b x`.
    hi: f64,
    /// The interval's length.
    delta: f64,
}

/// The most steps that [`Chord::u_max`] takes toward the point where the bound is tangent (a
/// tangent point that tends to the start, where `x` tends to the bound there, is approached by
/// halving), and the relative step below which it stops (the bound it returns is then off by
/// about its square).
const CHORD_STEPS: usize = 40;
const CHORD_STEP: f64 = 1e-3;

/// How far below the chord between its ends, relative, a bound may dip inside the interval for
/// the rows at the ends to keep it ([`Chord::bends`]): far below [`TIGHTEN_ABOVE`].
const CHORD_DIP: f64 = 1e-9;

impl Chord {
    /// Whether the bound dips below the chord between its values at the ends by more than
    /// [`CHORD_DIP`] at a quarter point (the dip of a smooth bound is a parabola in `t` to
    /// leading order, largest near the middle): else the rows at the ends keep it.
    fn bends(&self) -> bool {
        let start = self.hi / self.squared_speed_at_start();
        let bound = |t: f64| start + t * self.bound(t)[0];
        let end = bound(1.0);
        let scale = start.max(end);
        [0.25, 0.5, 0.75].iter().any(|&t| (1.0 - t) * start + t * end - bound(t) > CHORD_DIP * scale)
    }

    /// `b(0)`.
    fn squared_speed_at_start(&self) -> f64 {
        self.velocity.iter().zip(&self.axes).filter(|(_, &on)| on).map(|(c, _)| c[0] * c[0]).sum()
    }

    /// At `t = sigma / delta`, the bound `g = hi / b`'s difference quotient `(g(t) - g(0)) / t`
    /// and its first two derivatives `g'`, `g''` in `t`. The quotient is written without the
    /// difference, which rounding would swamp where `t` is small: with `v = v(0) + t w(t)` per
    /// axis, `b(0) - b(t) = -t sum w (v + v(0))`.
    fn bound(&self, t: f64) -> [f64; 3] {
        let (mut b, mut b1, mut b2, mut quotient) = (0.0, 0.0, 0.0, 0.0);
        for (c, &on) in self.velocity.iter().zip(&self.axes) {
            if on {
                // w(t) = (v(t) - v(0)) / t and its first two derivatives, by Horner's scheme; v's
                // from them.
                let (mut w, mut w1, mut w2) = (0.0, 0.0, 0.0);
                for &cn in c[1..].iter().rev() {
                    w2 = w2 * t + 2.0 * w1;
                    w1 = w1 * t + w;
                    w = w * t + cn;
                }
                let (v, v1, v2) = (c[0] + t * w, w + t * w1, 2.0 * w1 + t * w2);
                b += v * v;
                b1 += 2.0 * v * v1;
                b2 += 2.0 * (v1 * v1 + v * v2);
                quotient += w * (v + c[0]);
            }
        }
        let g = self.hi / b;
        [-g * quotient / self.squared_speed_at_start(), -g * b1 / b, g * (2.0 * b1 * b1 - b * b2) / (b * b)]
    }

    /// The least upper bound on `u` over the interval for a start `x`, `min (g - x) / (2 delta t)`
    /// over `t` in `(0, 1]`: the line `x + 2 sigma u` from `(0, x)` tangent to the bound. The
    /// slope's derivative in `t` has the sign of `-(g - t g' - x)`, `-(g(0) - x) <= 0` at the start:
    /// where it is still `>= 0` at the end, the end binds (as where `g` is concave); else a root
    /// in between, where the line touches the bound, is found by Newton's method safeguarded by
    /// bisection (Newton's steps from the end are monotone where `g` is convex). Every value it
    /// returns was evaluated, so it is never below the least; off the tangent point, by about
    /// the square of the distance to it; where `g` is not convex, a local least may stand for
    /// the least. The verification checks the result.
    fn u_max(&self, x: f64) -> f64 {
        let span = 2.0 * self.delta;
        // g(0) - x, and the bound and the root's function in it, free of g(t) - g(0).
        let gap = self.hi / self.squared_speed_at_start() - x;
        let at = |t: f64| {
            let [quotient, g1, g2] = self.bound(t);
            ((gap / t + quotient) / span, gap + t * (quotient - g1), -t * g2)
        };
        let (value, mut phi, mut slope) = at(1.0);
        let mut best = value;
        if phi.is_nan() || phi >= 0.0 {
            return best;
        }
        if gap.is_nan() || gap <= 0.0 {
            // x on the bound at the start, where it is convex: the line tends to the tangent
            // there, `g'(0)` (where it is concave, the root's function is `t (q - g')` with `q`
            // the difference quotient, positive near the start, and the search below finds the
            // tangent point).
            let [slope_at_start, _, bend_at_start] = self.bound(0.0);
            if bend_at_start >= 0.0 {
                return best.min(slope_at_start / span);
            }
        }
        // (lo, hi): where the tangent passes above (0, x), and below it. The first step is to the
        // root of the root's function modelled as gap - c t^2 (its form where g is convex,
        // `g - t g' - x = g(0) - x - g''(0) t^2 / 2 + ...`), c from its value at the end.
        let (mut lo, mut hi, mut t) = (0.0, 1.0, 1.0);
        let mut first = Some((gap / (gap - phi)).sqrt());
        for _ in 0..CHORD_STEPS {
            if phi >= 0.0 {
                lo = t;
            } else {
                hi = t;
            }
            let newton = first.take().unwrap_or(t - phi / slope);
            let next = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
            let converged = (t - next).abs() <= CHORD_STEP * t;
            t = next;
            let value;
            (value, phi, slope) = at(t);
            best = best.min(value);
            if converged {
                break;
            }
        }
        best
    }
}

/// The contact point's acceleration on the plane, `|p_s u + p_ss x| <= bound`: one Euclidean row
/// or two affine rows (per axis), exact.
#[derive(Clone, Copy, Debug)]
pub struct Acceleration {
    /// The bound [m/s^2].
    pub bound: f64,
    /// How the acceleration is measured.
    pub norm: Norm,
}

impl Constraint for Acceleration {
    fn name(&self) -> &'static str {
        "contact_acceleration"
    }

    fn order(&self) -> i32 {
        2
    }

    fn rows(&self, jet: &Jet, out: &mut Vec<Row>) {
        let (d1, d2, bound) = (jet[0], jet[1], self.bound);
        match self.norm {
            Norm::Euclidean => out.push(Row::Disc { a: d1, b: d2, c: [0.0; 2], bound }),
            Norm::Box => out.extend((0..2).map(|k| Row::Affine { a: d1[k], b: d2[k], c: 0.0, lo: -bound, hi: bound })),
        }
    }

    fn parts(&self, jet: &Jet, motion: &Motion) -> [f64; 2] {
        let (u, x) = (motion.acceleration, motion.speed * motion.speed);
        parts_of([jet[0][0] * u + jet[1][0] * x, jet[0][1] * u + jet[1][1] * x], self.norm).map(|v| v / self.bound)
    }
}

/// The contact point's jerk on the plane, `|p_sss s'^3 + 3 p_ss s' s'' + p_s s'''| <= bound`: not
/// a row in `(u, x)`; `jerk_limited` keeps it.
#[derive(Clone, Copy, Debug)]
pub struct Jerk {
    /// The bound [m/s^3].
    pub bound: f64,
    /// How the jerk is measured.
    pub norm: Norm,
}

impl Constraint for Jerk {
    fn name(&self) -> &'static str {
        "contact_jerk"
    }

    fn order(&self) -> i32 {
        3
    }

    fn rows(&self, _jet: &Jet, _out: &mut Vec<Row>) {}

    fn parts(&self, jet: &Jet, m: &Motion) -> [f64; 2] {
        let (v, a, j) = (m.speed, m.acceleration, m.jerk);
        let jerk = |k: usize| jet[2][k] * v * v * v + 3.0 * jet[1][k] * v * a + jet[0][k] * j;
        parts_of([jerk(0), jerk(1)], self.norm).map(|p| p / self.bound)
    }
}

/// The limits of one fastest execution; `None` where a limit is not given.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// The contact point's speed on the plane [m/s].
    pub contact_speed: Option<f64>,
    /// The contact point's acceleration on the plane [m/s^2].
    pub contact_acceleration: Option<f64>,
    /// The contact point's jerk on the plane [m/s^3].
    pub contact_jerk: Option<f64>,
    /// How each plane vector is measured.
    pub norm: Norm,
}

impl Limits {
    /// The limits given (`None` leaves one out), each a finite number `> 0`.
    pub fn new(
        contact_speed: Option<f64>,
        contact_acceleration: Option<f64>,
        contact_jerk: Option<f64>,
        norm: Norm,
    ) -> Result<Self, TimingError> {
        for (name, value) in
            [("contact_speed", contact_speed), ("contact_acceleration", contact_acceleration), ("contact_jerk", contact_jerk)]
        {
            if let Some(value) = value.filter(|v| !(*v > 0.0 && v.is_finite())) {
                return Err(TimingError::Limit { name, value });
            }
        }
        Ok(Limits { contact_speed, contact_acceleration, contact_jerk, norm })
    }

    /// The constraints of the limits given, in the order speed, acceleration, jerk.
    pub fn constraints(&self) -> Vec<Box<dyn Constraint>> {
        let norm = self.norm;
        let mut out: Vec<Box<dyn Constraint>> = vec![];
        if let Some(bound) = self.contact_speed {
            out.push(Box::new(Speed { bound, norm }));
        }
        if let Some(bound) = self.contact_acceleration {
            out.push(Box::new(Acceleration { bound, norm }));
        }
        if let Some(bound) = self.contact_jerk {
            out.push(Box::new(Jerk { bound, norm }));
        }
        out
    }
}

/// A path the solver times: smooth pieces, each over its own parameter `phi` in
/// `[0, length(piece)]`, with the plane path's `phi`-derivatives `d^k p / d phi^k`, `k = 1..4`.
pub trait Path: Sync {
    /// The number of smooth pieces.
    fn pieces(&self) -> usize;
    /// The span of `phi` of a piece.
    fn length(&self, piece: usize) -> f64;
    /// `d^k p / d phi^k`, `k = 1..4`, of piece `piece` at each of `phi`.
    fn jets(&self, piece: usize, phi: &[f64]) -> Vec<Jet>;
}

/// A straight segment of the plane, `p(phi) = p0 + phi v` for `phi` in `[0, length]` (a geodesic
/// stage: `phi` its arc angle, `|v| = R`).
#[derive(Clone, Copy, Debug)]
pub struct Line {
    /// The span of `phi`.
    pub length: f64,
    /// `dp / d phi`.
    pub velocity: [f64; 2],
}

impl Path for Line {
    fn pieces(&self) -> usize {
        1
    }

    fn length(&self, _piece: usize) -> f64 {
        self.length
    }

    fn jets(&self, _piece: usize, phi: &[f64]) -> Vec<Jet> {
        vec![[self.velocity, [0.0; 2], [0.0; 2], [0.0; 2]]; phi.len()]
    }
}

/// Why a path could not be timed.
#[derive(Clone, Debug, PartialEq)]
pub enum TimingError {
    /// Too few grid intervals for the path's pieces.
    Grid {
        /// The fewest the path takes.
        minimum: usize,
    },
    /// No limit bounds the speed anywhere: the fastest execution takes no time.
    Unbounded,
    /// The limits leave no motion at some point of the path (the path parameter `s` there).
    Stalled {
        /// Where.
        s: f64,
    },
    /// The grid is too coarse for the limits along the path: a constant `s''` on an interval
    /// cannot follow them, so that the profile comes to rest between two stops (at `s`), or
    /// breaks a limit by more than [`MAX_EXCESS`] after every round of tightening (`None`).
    Coarse {
        /// Where the profile came to rest.
        s: Option<f64>,
    },
    /// A limit that is not a finite number `> 0`.
    Limit {
        /// The limit's name, as the Python side spells it.
        name: &'static str,
        /// What was given.
        value: f64,
    },
    /// The grid would not fit in memory.
    TooLarge(TooLarge),
    /// The profile is not representable in `f64`: not finite, or its limits not kept to
    /// [`MAX_EXCESS`] (a path or limits of extreme sizes, subnormal ones among them).
    Unrepresentable,
}

impl fmt::Display for TimingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TimingError::Grid { minimum } => {
                write!(f, "timing_grid: must be at least {minimum} ({MIN_INTERVALS} intervals a smooth piece)")
            }
            TimingError::Unbounded => write!(f, "limits: bound no speed along this path (give a speed or an acceleration limit)"),
            TimingError::Stalled { s } => write!(f, "limits: leave no motion at s = {s} along the path"),
            TimingError::Coarse { s } => {
                let at = s.map_or(String::new(), |s| format!(" (the profile comes to rest at s = {s})"));
                write!(f, "timing_grid: a constant s'' on each interval cannot follow these limits along this path{at}; try a finer grid")
            }
            TimingError::Limit { name, value } => write!(f, "{name}: must be a finite number > 0, not {value}"),
            TimingError::TooLarge(e) => e.fmt(f),
            TimingError::Unrepresentable => {
                write!(f, "limits: the fastest execution along this path is not representable in floating point (limits or a path of extreme sizes)")
            }
        }
    }
}

impl std::error::Error for TimingError {}

/// The grid along a path: the path parameter `s` of every grid point, the piece and `phi` of each
/// interval's ends, where the motion must stop, and the jets at every verification sample.
struct Grid {
    /// `s_0 < ... < s_N`.
    s: Vec<f64>,
    /// Whether `s' = 0` at each grid point (the ends and the corners).
    stop: Vec<bool>,
    /// The piece each interval lies on.
    piece: Vec<usize>,
    /// `jets[i]`: the exact jets in `s` at equally spaced points of interval `i`, its two ends
    /// included: the two ends, or VERIFY_SAMPLES + 1 points where the interval bends more than
    /// [`MAX_BEND`].
    jets: Vec<Vec<Jet>>,
    /// `between[i]`: the [`Hermite`] polynomials between consecutive jets of interval `i`, built
    /// once for the rows, the chords and every verification.
    between: Vec<Vec<Hermite>>,
    /// Per piece: `s` where it starts, and `ds / d phi`.
    offset: Vec<f64>,
    scale: Vec<f64>,
    /// Whether a limit reads the jerk (`d^3 p / ds^3`), and the motion stops where the curvature
    /// jumps.
    continuous: bool,
}

fn angle_between(p: [f64; 2], q: [f64; 2]) -> f64 {
    (p[0] * q[1] - p[1] * q[0]).atan2(p[0] * q[0] + p[1] * q[1]).abs()
}

/// The jet a distance `h` further along, by its Taylor expansion (`d^5 p` taken as 0).
fn taylor(jet: &Jet, h: f64) -> Jet {
    let [d1, d2, d3, d4] = *jet;
    let at = |k: usize| {
        [d1[k] + h * (d2[k] + h * (d3[k] / 2.0 + h * d4[k] / 6.0)), d2[k] + h * (d3[k] + h * d4[k] / 2.0), d3[k] + h * d4[k]]
    };
    let (x, y) = (at(0), at(1));
    [[x[0], y[0]], [x[1], y[1]], [x[2], y[2]], d4]
}

/// Whether the jets between two exact ones a distance `delta` apart are interpolated accurately
/// by [`Hermite`]: the Taylor expansion of `start` misses `end` in `d p / ds` by about
/// `(k delta)^4 / 24` and in `d^2 p / ds^2` by `(k delta)^3 / 6` relative, where `k` is the rate
/// at which the path's derivatives grow (a curvature); both must give `k delta <= MAX_BEND`
/// (scaled to a curvature of `1 / length`, the whole path's, where the path is straight), and the
/// interpolation's error, of order `(k delta)^8 / 10^7`, is then far below any bar.
fn interpolable(start: &Jet, end: &Jet, delta: f64, length: f64) -> bool {
    let size = |d: [f64; 2]| d[0].hypot(d[1]);
    let expanded = taylor(start, delta);
    let speed = size(start[0]).max(size(end[0]));
    let mismatch = |k: usize| {
        let scale = size(start[k]).max(size(end[k])).max(speed / length.powi(k as i32));
        size([expanded[k][0] - end[k][0], expanded[k][1] - end[k][1]]) / scale
    };
    (24.0 * mismatch(0)).powf(0.25) <= MAX_BEND && (6.0 * mismatch(1)).cbrt() <= MAX_BEND
}

/// The jets between two exact ones: per plane axis, the polynomial of degree 7 in
/// `t = offset / length` that has the value and the first three derivatives of `d p / ds` at both
/// ends (two-point Hermite interpolation).
#[derive(Clone, Copy, Debug)]
struct Hermite {
    /// Per axis, the coefficients of `t^0 .. t^7`.
    coefficients: [[f64; 8]; 2],
    length: f64,
}

impl Hermite {
    fn new(start: &Jet, end: &Jet, length: f64) -> Self {
        // The inverse of the end conditions' matrix on the coefficients of t^4 .. t^7.
        const INVERSE: [[f64; 4]; 4] =
            [[35.0, -15.0, 2.5, -1.0 / 6.0], [-84.0, 39.0, -7.0, 0.5], [70.0, -34.0, 6.5, -0.5], [-20.0, 10.0, -2.0, 1.0 / 6.0]];
        let (l2, l3) = (length * length, length * length * length);
        let coefficients = [0, 1].map(|k| {
            let c = [start[0][k], start[1][k] * length, start[2][k] * l2 / 2.0, start[3][k] * l3 / 6.0];
            let r = [
                end[0][k] - (c[0] + c[1] + c[2] + c[3]),
                end[1][k] * length - (c[1] + 2.0 * c[2] + 3.0 * c[3]),
                end[2][k] * l2 - (2.0 * c[2] + 6.0 * c[3]),
                end[3][k] * l3 - 6.0 * c[3],
            ];
            let high = INVERSE.map(|row| row[0] * r[0] + row[1] * r[1] + row[2] * r[2] + row[3] * r[3]);
            [c[0], c[1], c[2], c[3], high[0], high[1], high[2], high[3]]
        });
        Hermite { coefficients, length }
    }

    /// The jet at `offset` from the start up to `d^ORDER p / ds^ORDER` (NaN beyond): the limits
    /// read the velocity and the acceleration, and the jerk limit `d^3 p / ds^3`.
    fn up_to<const ORDER: usize>(&self, offset: f64) -> Jet {
        let t = offset / self.length;
        let l = self.length;
        let mut jet = [[f64::NAN; 2]; 4];
        for (k, c) in self.coefficients.iter().enumerate() {
            // The polynomial and its first three derivatives in t, by Horner's scheme.
            let (mut q0, mut q1, mut q2, mut q3) = (0.0, 0.0, 0.0, 0.0);
            for n in (0..8).rev() {
                let m = n as f64;
                q0 = q0 * t + c[n];
                if ORDER >= 2 && n >= 1 {
                    q1 = q1 * t + m * c[n];
                }
                if ORDER >= 3 && n >= 2 {
                    q2 = q2 * t + m * (m - 1.0) * c[n];
                }
                if ORDER >= 4 && n >= 3 {
                    q3 = q3 * t + m * (m - 1.0) * (m - 2.0) * c[n];
                }
            }
            let scaled = [q0, q1 / l, q2 / (l * l), q3 / (l * l * l)];
            for (d, value) in jet.iter_mut().zip(scaled).take(ORDER) {
                d[k] = value;
            }
        }
        jet
    }
}

/// The jet in `phi` as a jet in `s = offset + scale phi`.
fn in_s(jet: Jet, scale: f64) -> Jet {
    let mut out = jet;
    let mut factor = 1.0;
    for d in &mut out {
        factor /= scale;
        *d = [d[0] * factor, d[1] * factor];
    }
    out
}

impl Grid {
    /// The grid of `intervals` intervals along `path`, at rest at its ends and corners, and also
    /// where its curvature jumps if the acceleration must be `continuous`.
    fn new(path: &dyn Path, intervals: usize, continuous: bool) -> Result<Self, TimingError> {
        let pieces = path.pieces();
        let minimum = MIN_INTERVALS * pieces;
        if intervals < minimum {
            return Err(TimingError::Grid { minimum });
        }
        budget::check("timing_grid", intervals as u128, INTERVAL_BYTES).map_err(TimingError::TooLarge)?;
        // The scale of each piece: |dp/ds| continuous across tangent-continuous junctions; a
        // corner starts afresh with |dp/ds| = 1.
        let ends: Vec<(Jet, Jet)> = (0..pieces)
            .map(|p| {
                let j = path.jets(p, &[0.0, path.length(p)]);
                (j[0], j[1])
            })
            .collect();
        let speed = |d: [f64; 2]| d[0].hypot(d[1]);
        let mut scale = Vec::with_capacity(pieces);
        let mut corner = vec![false; pieces + 1];
        corner[0] = true;
        corner[pieces] = true;
        for p in 0..pieces {
            let start = ends[p].0[0];
            let k = if p == 0 {
                speed(start)
            } else {
                let before = ends[p - 1].1[0];
                let bent = angle_between(before, start) > CORNER_ANGLE || speed(before) == 0.0 || speed(start) == 0.0;
                let k = scale[p - 1] * speed(start) / speed(before);
                // d^2 p / ds^2 on both sides, each in its piece's s: a jump is a jump of the
                // acceleration of a motion that passes moving.
                let jumps = || {
                    let (b, a) = (in_s(ends[p - 1].1, scale[p - 1])[1], in_s(ends[p].0, k)[1]);
                    speed([b[0] - a[0], b[1] - a[1]]) > CURVATURE_JUMP * (speed(b) + speed(a))
                };
                if bent || (continuous && jumps()) {
                    corner[p] = true;
                    speed(start)
                } else {
                    k
                }
            };
            scale.push(if k > 0.0 && k.is_finite() { k } else { 1.0 });
        }
        let lengths: Vec<f64> = (0..pieces).map(|p| scale[p] * path.length(p)).collect();
        let total: f64 = lengths.iter().sum();
        // Intervals shared in proportion to the pieces' lengths, at least MIN_INTERVALS each.
        let mut count: Vec<usize> =
            lengths.iter().map(|l| ((l / total * intervals as f64).floor() as usize).max(MIN_INTERVALS)).collect();
        while count.iter().sum::<usize>() > intervals {
            let p = (0..pieces).filter(|&p| count[p] > MIN_INTERVALS).max_by_key(|&p| count[p]).expect("a piece to shrink");
            count[p] -= 1;
        }
        while count.iter().sum::<usize>() < intervals {
            let p = (0..pieces)
                .max_by(|&p, &q| (lengths[p] / count[p] as f64).total_cmp(&(lengths[q] / count[q] as f64)))
                .expect("a piece to grow");
            count[p] += 1;
        }
        // The exact jets at the grid points, piece by piece in parallel, interpolated in between;
        // an interval that bends too much for that (a coarse grid, a sharp bend) gets the exact
        // jets at VERIFY_SAMPLES + 1 points.
        let total_s: f64 = lengths.iter().sum();
        let jets: Vec<Vec<Vec<Jet>>> = (0..pieces)
            .into_par_iter()
            .map(|p| {
                let (n, length) = (count[p], path.length(p));
                let phi: Vec<f64> = (0..=n).map(|j| length * j as f64 / n as f64).collect();
                let ends: Vec<Jet> = path.jets(p, &phi).into_iter().map(|j| in_s(j, scale[p])).collect();
                let delta = lengths[p] / n as f64;
                let coarse: Vec<usize> = (0..n).filter(|&i| !interpolable(&ends[i], &ends[i + 1], delta, total_s)).collect();
                let fine_phi: Vec<f64> = coarse
                    .iter()
                    .flat_map(|&i| {
                        let (from, to) = (phi[i], phi[i + 1]);
                        (0..=VERIFY_SAMPLES).map(move |j| from + (to - from) * j as f64 / VERIFY_SAMPLES as f64)
                    })
                    .collect();
                let mut fine = path.jets(p, &fine_phi).into_iter().map(|j| in_s(j, scale[p]));
                let mut coarse = coarse.into_iter().peekable();
                (0..n)
                    .map(|i| {
                        if coarse.next_if_eq(&i).is_some() {
                            fine.by_ref().take(VERIFY_SAMPLES + 1).collect()
                        } else {
                            vec![ends[i], ends[i + 1]]
                        }
                    })
                    .collect()
            })
            .collect();
        let mut grid = Grid {
            s: vec![0.0],
            stop: vec![true],
            piece: vec![],
            jets: vec![],
            between: vec![],
            offset: vec![],
            scale,
            continuous,
        };
        for (p, jets) in jets.into_iter().enumerate() {
            let start = *grid.s.last().expect("the first grid point");
            grid.offset.push(start);
            let n = count[p];
            for (i, interval) in jets.into_iter().enumerate() {
                grid.piece.push(p);
                grid.jets.push(interval);
                let end = if i + 1 == n { lengths[p] } else { lengths[p] * (i + 1) as f64 / n as f64 };
                grid.s.push(start + end);
                grid.stop.push(i + 1 == n && corner[p + 1]);
            }
        }
        grid.between = (0..grid.intervals())
            .into_par_iter()
            .map(|i| {
                let jets = &grid.jets[i];
                let spacing = grid.delta(i) / (jets.len() - 1) as f64;
                jets.windows(2).map(|w| Hermite::new(&w[0], &w[1], spacing)).collect()
            })
            .collect();
        Ok(grid)
    }

    fn intervals(&self) -> usize {
        self.piece.len()
    }

    /// The jet at any offset into interval `i`, interpolated ([`Hermite`]) between the exact
    /// jets around it, up to the derivative the limits read.
    fn interpolant(&self, i: usize) -> impl Fn(f64) -> Jet + '_ {
        let between = &self.between[i];
        let spacing = self.delta(i) / between.len() as f64;
        move |offset: f64| {
            let k = ((offset / spacing).floor().max(0.0) as usize).min(between.len() - 1);
            let (hermite, offset) = (&between[k], offset - k as f64 * spacing);
            if self.continuous {
                hermite.up_to::<3>(offset)
            } else {
                hermite.up_to::<2>(offset)
            }
        }
    }

    fn delta(&self, i: usize) -> f64 {
        self.s[i + 1] - self.s[i]
    }
}

/// The rows of one interval, each with the constraint it came from and the offset into the
/// interval of the point it was written at.
#[derive(Default)]
struct Rows {
    rows: Vec<Row>,
    owner: Vec<usize>,
    at: Vec<f64>,
    /// The rows along the whole interval ([`Chord`]), with their owners: not rows written at a
    /// point, so the arcs of a switch that keep the rows written along their own parts
    /// ([`Rows::written`]) do not keep them.
    chords: Vec<(Chord, usize)>,
}

impl Rows {
    fn push(&mut self, row: Row, owner: usize, at: f64) {
        self.rows.push(row);
        self.owner.push(owner);
        self.at.push(at);
    }

    fn extend(&mut self, other: &Rows) {
        self.rows.extend_from_slice(&other.rows);
        self.owner.extend_from_slice(&other.owner);
        self.at.extend_from_slice(&other.at);
    }

    /// The rows written at offsets that `keep`.
    fn written(&self, keep: impl Fn(f64) -> bool) -> Rows {
        let mut out = Rows::default();
        for ((&row, &owner), &at) in self.rows.iter().zip(&self.owner).zip(&self.at) {
            if keep(at) {
                out.push(row, owner, at);
            }
        }
        out
    }
}

/// The bounds on `u` that every row sets at `x`, with the reach `[lo, hi]` at the interval's end,
/// and the rows that set the two ends (`None`: the reach); `None` if a row without `u` is broken.
/// The interval is empty (`lo > hi`) where no `u` keeps every row.
#[allow(clippy::type_complexity, reason = "the interval and the owners of its ends")]
fn bounds(rows: &Rows, x: f64, delta: f64, reach: (f64, f64)) -> Option<(f64, f64, Option<usize>, Option<usize>)> {
    let (mut lo, mut hi) = ((reach.0 - x) / (2.0 * delta), (reach.1 - x) / (2.0 * delta));
    let (mut lo_by, mut hi_by) = (None, None);
    for (row, &owner) in rows.rows.iter().zip(&rows.owner) {
        let (p, q) = row.u_range(x).ok()?;
        if p > lo {
            (lo, lo_by) = (p, Some(owner));
        }
        if q < hi {
            (hi, hi_by) = (q, Some(owner));
        }
    }
    for &(chord, owner) in &rows.chords {
        let q = chord.u_max(x);
        if q < hi {
            (hi, hi_by) = (q, Some(owner));
        }
    }
    Some((lo, hi, lo_by, hi_by))
}

/// The interval of `u` that every row allows at `x` and that reaches `[lo, hi]` at the interval's
/// end, with the rows that set its two ends (`None`: the reach); `None` if it is empty.
#[allow(clippy::type_complexity, reason = "the interval and the owners of its ends")]
fn u_range(rows: &Rows, x: f64, delta: f64, reach: (f64, f64)) -> Option<(f64, f64, Option<usize>, Option<usize>)> {
    bounds(rows, x, delta, reach).filter(|b| b.0 <= b.1)
}

/// How far `x` is from feasible: the lower bound on `u` minus the upper one (`<= 0` feasible),
/// continuous in `x`; infinite where a row without `u` is broken.
fn gap(rows: &Rows, x: f64, delta: f64, reach: (f64, f64)) -> f64 {
    bounds(rows, x, delta, reach).map_or(f64::INFINITY, |b| b.0 - b.1)
}

/// How far beyond a secant step's feasible point [`boundary`] probes, relative.
const PROBE: f64 = 8.0 * f64::EPSILON;

/// The point between `good` (where `f <= 0`) and `bad` (where `f > 0`) where `f` changes sign, to
/// adjacent doubles, on `good`'s side: regula falsi with the Illinois modification, a bisection
/// step every fourth step (and wherever `f` is infinite), so it ends as bisection would at worst.
fn boundary(f: impl Fn(f64) -> f64, mut good: f64, mut bad: f64) -> f64 {
    let (mut fg, mut fb) = (f(good), f(bad));
    let mut kept = 0i32; // +k: good kept k times in a row, -k: bad
    for step in 0.. {
        let middle = 0.5 * (good + bad);
        // (f(good) = 0 is feasible, not yet the boundary: the set of f <= 0 is an interval.)
        if middle == good || middle == bad {
            break;
        }
        let secant = good - fg * (bad - good) / (fb - fg);
        let inside = (secant - good) * (secant - bad) < 0.0;
        let x = if step % 4 == 3 || !fg.is_finite() || !fb.is_finite() || !inside { middle } else { secant };
        let fx = f(x);
        if fx <= 0.0 {
            (good, fg) = (x, fx);
            kept = if kept < 0 { kept - 1 } else { -1 };
            if kept <= -2 {
                fb *= 0.5;
            }
            // A secant step that lands on the boundary (exactly, where f is piecewise linear,
            // as with affine rows) leaves the bad end far: a probe a few roundings beyond it
            // closes the bracket at once.
            if x != middle {
                let probe = good + PROBE * good.abs().max(f64::MIN_POSITIVE) * (bad - good).signum();
                if (probe - good) * (probe - bad) < 0.0 {
                    let fp = f(probe);
                    if fp > 0.0 {
                        (bad, fb, kept) = (probe, fp, 0);
                    } else {
                        (good, fg) = (probe, fp);
                    }
                }
            }
        } else {
            (bad, fb) = (x, fx);
            kept = if kept > 0 { kept + 1 } else { 1 };
            if kept >= 2 {
                fg *= 0.5;
            }
        }
    }
    good
}

/// The largest `x >= 0` that keeps every row with some `u` and reaches `reach`, given that `x = 0`
/// does (the feasible set is an interval). Rows without `u` cap `x` in closed form; the rest by
/// [`boundary`]. Infinite if unbounded.
fn largest_x(rows: &Rows, delta: f64, reach: (f64, f64), hint: f64) -> f64 {
    let cap = rows.rows.iter().filter_map(Row::x_range).fold(f64::INFINITY, |c, r| c.min(r.1));
    let f = |x: f64| gap(rows, x, delta, reach);
    if cap.is_finite() && f(cap) <= 0.0 {
        return cap;
    }
    let (mut lo, mut hi) = (0.0, if hint > 0.0 && hint.is_finite() { hint.min(cap) } else { 1.0f64.min(cap) });
    while f(hi) <= 0.0 {
        lo = hi;
        hi = (hi * 4.0).min(cap);
        if !hi.is_finite() {
            return f64::INFINITY;
        }
    }
    boundary(f, lo, hi)
}

/// The fastest profile along a path: `x = s'^2` at the grid points, and the motion on each
/// interval as pieces of constant `s''` in time.
#[derive(Clone, Debug)]
pub struct Profile {
    /// `s` at the grid points.
    pub s: Vec<f64>,
    /// The times at which the law passes the grid points.
    pub t: Vec<f64>,
    /// `s'^2` at the grid points.
    pub x: Vec<f64>,
    /// The limit active at each grid point, by its index among the constraints (`None`: none).
    pub active: Vec<Option<usize>>,
    /// Per piece of the path: `s` where it starts and `ds / d phi` on it.
    pub offset: Vec<f64>,
    /// See `offset`.
    pub scale: Vec<f64>,
    /// The grid point where each piece starts (the first, 0, and one per junction).
    pub piece_starts: Vec<usize>,
    /// The time law: its knots (times), the value of `s` at each, and per piece between two knots
    /// the coefficients of `s` as a cubic in `tau = (t - t_k) / (t_{k+1} - t_k)`.
    pub knots: Vec<f64>,
    /// See `knots`.
    pub values: Vec<f64>,
    /// See `knots`.
    pub coefficients: Vec<[f64; 4]>,
    /// The largest utilization of each constraint over the verification samples.
    pub utilization: Vec<f64>,
    /// The rounds of tightening it took.
    pub rounds: usize,
    /// The duration of the TOPP-RA profile without the limits that are not rows (the jerk): the
    /// optimum that a jerk limit is measured against (the duration itself where there is none).
    pub unlimited_duration: f64,
    /// The maximum-velocity curve: the largest `x` that the rows of the interval starting at
    /// each grid point allow (the last point repeats the last interval's), infinite where no row
    /// bounds it.
    pub mvc: Vec<f64>,
}

impl Profile {
    /// The duration.
    pub fn duration(&self) -> f64 {
        *self.knots.last().expect("a profile has knots")
    }
}

/// A piece of motion with constant `s''`: from `s0` at speed `v0`, `u` for `dt`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Arc {
    s0: f64,
    v0: f64,
    u: f64,
    dt: f64,
}

/// The time `dt` to run `ds` from speed `v0` to speed `v1` at constant acceleration.
fn run_time(ds: f64, v0: f64, v1: f64) -> f64 {
    2.0 * ds / (v0 + v1)
}

/// The TOPP-RA profile of `path` under `constraints` (their rows; a constraint without rows is
/// ignored here) on `intervals` grid intervals.
pub fn fastest(path: &dyn Path, constraints: &[&dyn Constraint], intervals: usize) -> Result<Profile, TimingError> {
    // A jerk limit needs a continuous acceleration: the motion stops where the curvature jumps.
    let continuous = constraints.iter().any(|c| c.order() >= 3);
    let grid = Grid::new(path, intervals, continuous)?;
    let n = grid.intervals();
    let mut rows = grid_rows(&grid, constraints);
    let mut rounds = 0;
    // Per interval, the arcs last verified and what the verification found.
    let mut verified: Vec<Option<(Vec<Arc>, Verified)>> = vec![None; n];
    // The last solve, and the intervals that got rows since.
    let mut solution: Option<Solution> = None;
    let mut changed = vec![true; n];
    // Per interval, the rounds that gave it rows; and whether a switch inside it keeps each arc's
    // own rows (an interval that keeps getting rows takes every row from then on, and solves
    // again). Not under a jerk limit: the profile is then averaged over a window in time, and the
    // short arcs at the limits that such a switch makes are spikes of the acceleration whose
    // averaged jerk jumps with the window (measured on the paper's Viviani plan: from 1.47 to 0.57
    // of the bound between windows of 0.27 s and 0.35 s), so that at the best window the jerk
    // limit need not be active. A switch on every row of its interval makes no such spike.
    let mut tightened = vec![0; n];
    let mut per_arc = vec![!continuous; n];
    loop {
        let now = solve(&grid, constraints, &rows, &changed, solution.as_ref(), &per_arc)?;
        let arcs = &now.arcs;
        // Verification of every interval whose motion changed (or that got rows last round), in
        // parallel; the others' results stand.
        let tighten = rounds < MAX_ROUNDS;
        let results: Vec<Option<Verified>> = (0..n)
            .into_par_iter()
            .map(|i| {
                let again = verified[i].as_ref().is_none_or(|(before, v)| *before != arcs[i] || !v.rows.is_empty());
                again.then(|| verify(&grid, i, &arcs[i], constraints, tighten))
            })
            .collect();
        changed.fill(false);
        for (i, result) in results.into_iter().enumerate() {
            if let Some(v) = result {
                for &(c, at, row) in &v.rows {
                    rows[i].push(row, c, at);
                }
                changed[i] = !v.rows.is_empty();
                verified[i] = Some((arcs[i].clone(), v));
            }
            if changed[i] {
                tightened[i] += 1;
                per_arc[i] = tightened[i] < PER_ARC_ROUNDS;
            }
        }
        let added = changed.contains(&true);
        let utilization =
            (0..constraints.len()).map(|c| verified.iter().flatten().map(|(_, v)| v.used[c]).fold(0.0f64, f64::max)).collect();
        if !added {
            let active = now.active();
            let Solution { x, arcs, .. } = now;
            let (knots, values, coefficients) = time_law(&arcs);
            let piece_starts = (0..n).filter(|&i| i == 0 || grid.piece[i] != grid.piece[i - 1]).collect();
            let free = (f64::NEG_INFINITY, f64::INFINITY);
            let mut mvc: Vec<f64> =
                (0..n).into_par_iter().map(|i| largest_x(&rows[i], grid.delta(i), free, x[i].max(x[i + 1]))).collect();
            mvc.push(mvc[n - 1]);
            let mut t = vec![0.0];
            for interval in &arcs {
                let last = *t.last().expect("the first time");
                t.push(last + interval.iter().map(|a| a.dt).sum::<f64>());
            }
            let mut profile = Profile {
                t,
                s: grid.s,
                x,
                active,
                offset: grid.offset,
                scale: grid.scale,
                piece_starts,
                knots,
                values,
                coefficients,
                utilization,
                rounds,
                mvc,
                unlimited_duration: 0.0,
            };
            profile.unlimited_duration = profile.duration();
            return Ok(profile);
        }
        solution = Some(now);
        rounds += 1;
    }
}

/// What the verification of one interval found: each constraint's largest utilization, and the
/// rows to add where one is exceeded.
#[derive(Clone, Debug)]
struct Verified {
    used: Vec<f64>,
    rows: Vec<(usize, f64, Row)>,
}

/// Verification of interval `i`'s `arcs` at [`VERIFY_POINTS`] `+ 1` equally spaced points on the
/// jets interpolated between the exact ones ([`Hermite`]), at the vertex of the parabola through
/// three of them where a limit peaks between them near its bound, and at a switch on both of its
/// arcs. Where a limit is exceeded inside the interval by more than [`TIGHTEN_ABOVE`] (and rows
/// may still be added, `tighten`), its rows at those points.
fn verify(grid: &Grid, i: usize, arcs: &[Arc], constraints: &[&dyn Constraint], tighten: bool) -> Verified {
    let (delta, start) = (grid.delta(i), grid.s[i]);
    let jet_at = grid.interpolant(i);
    let h = delta / VERIFY_POINTS as f64;
    let k = constraints.len();
    // The points checked: (offset, motion, whether rows may be added there: inside the interval
    // only, its ends hold its rows already); and the two parts of every constraint's utilization
    // at each, point by point (`used[m * k + c][part]`).
    let mut points: Vec<(f64, Motion, bool)> = Vec::with_capacity(2 * (VERIFY_POINTS + 1 + arcs.len()));
    let mut used: Vec<[f64; 2]> = Vec::with_capacity(points.capacity() * k);
    let check = |points: &mut Vec<(f64, Motion, bool)>, used: &mut Vec<[f64; 2]>, offset: f64, motion: Motion| {
        let jet = jet_at(offset);
        used.extend(constraints.iter().map(|c| c.parts(&jet, &motion)));
        points.push((offset, motion, offset > 0.0 && offset < delta));
    };
    // Each arc on its own span, from its start to its end: the equally spaced samples inside it
    // (or, on an arc that holds fewer than ARC_SAMPLES of them, ARC_SAMPLES equally spaced on
    // it), and its ends. A switch is a jump of s'' and a kink of s'(s), which no parabola
    // through samples on both of its sides follows: measured on a plan of 49 Viviani steps on
    // 2000 intervals, the acceleration peaked 3.7e-5 over its bound between a sample and the
    // switch; and on a random circle plan, 3.1e-5 on an arc of 0.034 of its interval.
    let mut runs = Vec::with_capacity(arcs.len());
    for (j, arc) in arcs.iter().enumerate() {
        let (from, to) = (arc.s0 - start, arcs.get(j + 1).map_or(delta, |next| next.s0 - start));
        let first = points.len();
        let mut inner: Vec<f64> = (1..VERIFY_POINTS).map(|m| h * m as f64).filter(|&o| o > from && o < to).collect();
        if inner.len() < ARC_SAMPLES {
            inner = (1..=ARC_SAMPLES).map(|m| from + (to - from) * m as f64 / (ARC_SAMPLES + 1) as f64).collect();
        }
        for offset in std::iter::once(from).chain(inner).chain(std::iter::once(to)) {
            check(&mut points, &mut used, offset, motion_on(arc, start + offset));
        }
        runs.push(first..points.len());
    }
    // Where a part of a limit peaks between two samples of an arc near its bound: the vertex of
    // the parabola through three (a limit that peaks there by 1e-6 was found so).
    for (c, part) in (0..k).flat_map(|c| [(c, 0), (c, 1)]) {
        for (arc, run) in arcs.iter().zip(&runs).filter(|(_, run)| run.len() >= 3) {
            for m in run.start + 1..run.end - 1 {
                let [x0, x1, x2] = [m - 1, m, m + 1].map(|j| points[j].0);
                let y = [m - 1, m, m + 1].map(|j| used[j * k + c][part]);
                // The parabola's peak, not the samples, near the bound (on a random circle plan's
                // sharp bend, samples 1.2e-3 below the bound on both sides of a peak 6.8e-4
                // above it).
                let Some((vertex, peak)) = parabola_peak([x0, x1, x2], y) else { continue };
                if peak > 1.0 - PEAK_BAND {
                    // (Each vertex once, from the triple it lies nearest the middle of; next to
                    // an end of the arc, anywhere up to that end.)
                    let from = if m == run.start + 1 { x0 } else { 0.5 * (x0 + x1) };
                    let to = if m + 2 == run.end { x2 } else { 0.5 * (x1 + x2) };
                    if vertex > from && vertex <= to {
                        check(&mut points, &mut used, vertex, motion_on(arc, start + vertex));
                    }
                }
            }
        }
    }
    let mut out = Verified { used: vec![0.0; k], rows: vec![] };
    for (c, constraint) in constraints.iter().enumerate() {
        let along = || used.iter().skip(c).step_by(k).map(|p| p[0].max(p[1]));
        out.used[c] = along().fold(0.0, f64::max);
        // Rows at every point where the limit is exceeded, and where it is exceeded most, at
        // r / 8^k toward both ends of the interval as well (r its distance from the end), as many
        // as take the excess below the bar: next to an end where the limit is active the excess
        // at distance r is of order r^2 (a chord of a convex bound), and each round would only
        // halve r.
        if !tighten || out.used[c] <= 1.0 + TIGHTEN_ABOVE {
            continue;
        }
        let mut cuts: Vec<(f64, Motion)> = vec![];
        let mut worst: Option<(f64, f64)> = None;
        for (&(at, motion, inside), u) in points.iter().zip(along()) {
            if inside && u > 1.0 + TIGHTEN_ABOVE {
                cuts.push((at, motion));
                worst = worst.filter(|w| w.1 >= u).or(Some((at, u)));
            }
        }
        if let Some((offset, u)) = worst {
            let halvings = ((u - 1.0) / TIGHTEN_ABOVE).log(64.0).ceil().clamp(0.0, 8.0) as i32;
            for j in 1..=halvings {
                for at in [offset * 8f64.powi(-j), delta - (delta - offset) * 8f64.powi(-j)] {
                    cuts.push((at, motion_at(arcs, start + at)));
                }
            }
        }
        // Of a limit's rows at a cut, those near their bound there (in the box norm, the axis
        // that binds; the other joins when it is exceeded in its turn).
        for (at, motion) in cuts {
            let mut rows = vec![];
            constraint.rows(&jet_at(at), &mut rows);
            let (u, x) = (motion.acceleration, motion.speed * motion.speed);
            out.rows.extend(rows.into_iter().filter(|row| row.near_bound(u, x)).map(|row| (c, at, row.shifted(at))));
        }
    }
    out
}

/// The vertex of the parabola through three points `(x_j, y_j)`, `x_0 < x_1 < x_2`, and its value
/// there, where the parabola is concave.
fn parabola_peak(x: [f64; 3], y: [f64; 3]) -> Option<(f64, f64)> {
    let (d0, d1) = (x[1] - x[0], x[2] - x[1]);
    // p(x) = y1 + a (x - x1) + b (x - x1)^2 through the three.
    let b = ((y[2] - y[1]) / d1 + (y[0] - y[1]) / d0) / (d0 + d1);
    let a = (y[2] - y[1]) / d1 - b * d1;
    (b < 0.0).then(|| (x[1] - a / (2.0 * b), y[1] - a * a / (4.0 * b)))
}

/// The motion at `s` on one interval's arcs (one, or two around a switch).
fn motion_at(arcs: &[Arc], s: f64) -> Motion {
    motion_on(arcs.iter().rev().find(|a| s >= a.s0).unwrap_or(&arcs[0]), s)
}

/// The motion at `s` on `arc` (continued beyond its ends).
fn motion_on(arc: &Arc, s: f64) -> Motion {
    let x = (arc.v0 * arc.v0 + 2.0 * arc.u * (s - arc.s0)).max(0.0);
    Motion { speed: x.sqrt(), acceleration: arc.u, jerk: 0.0 }
}

/// Every interval's rows at its two ends, and its chords where it is interpolated by one
/// [`Hermite`] polynomial, in parallel.
fn grid_rows(grid: &Grid, constraints: &[&dyn Constraint]) -> Vec<Rows> {
    (0..grid.intervals())
        .into_par_iter()
        .map(|i| {
            let mut r = Rows::default();
            let delta = grid.delta(i);
            let velocity = (grid.between[i].len() == 1).then(|| grid.between[i][0].coefficients);
            for (k, c) in constraints.iter().enumerate() {
                if let Some(velocity) = &velocity {
                    let mut chords = vec![];
                    c.chords(velocity, delta, &mut chords);
                    r.chords.extend(chords.into_iter().map(|chord| (chord, k)));
                }
                let (mut start, mut end) = (vec![], vec![]);
                c.rows(grid.jets[i].first().expect("an interval's start"), &mut start);
                c.rows(grid.jets[i].last().expect("an interval's end"), &mut end);
                start.into_iter().for_each(|row| r.push(row, k, 0.0));
                end.into_iter().for_each(|row| r.push(row.shifted(grid.delta(i)), k, grid.delta(i)));
            }
            r
        })
        .collect()
}

/// A solve's result: the controllable sets' upper ends, `x` at the grid points, each interval's
/// arcs and the limits its solve found active at its start and at its end. The next round's
/// solve recomputes only what its new rows change.
#[derive(Clone, Debug, Default)]
struct Solution {
    top: Vec<f64>,
    x: Vec<f64>,
    arcs: Vec<Vec<Arc>>,
    ends: Vec<(Option<usize>, Option<usize>)>,
}

impl Solution {
    /// The limit active at each grid point (`None`: none), by its index among the constraints.
    fn active(&self) -> Vec<Option<usize>> {
        let n = self.ends.len();
        (0..=n).map(|i| (i > 0).then(|| self.ends[i - 1].1).flatten().or(self.ends.get(i).and_then(|e| e.0))).collect()
    }
}

/// How close, relative to the scale of `u`, a row's bound on `u` comes to the reach's for both to
/// set it.
const TIE: f64 = 1e-12;

/// Bisections of the interval that find a switch on the rows of its arcs' own parts
/// ([`switch_inside`]): to the last bits of the interval.
const SWITCH_BISECTIONS: usize = 60;

/// The rounds of new rows after which the arcs of a switch take every row of their interval, not
/// only their own parts' ([`switch_inside`]): a switch that keeps moving settles so.
const PER_ARC_ROUNDS: usize = 3;

/// The TOPP-RA passes over `rows`. With the solution `before` of the same grid, an interval whose
/// rows are not `changed` and whose inputs are `before`'s keeps its result, which computing it
/// again would give.
fn solve(
    grid: &Grid,
    constraints: &[&dyn Constraint],
    rows: &[Rows],
    changed: &[bool],
    before: Option<&Solution>,
    per_arc: &[bool],
) -> Result<Solution, TimingError> {
    let n = grid.intervals();
    let kept = |i: usize| before.filter(|_| !changed[i]);
    // Backward pass: the controllable sets' upper ends (their lower ends are 0: at rest every
    // kinematic limit is kept with u = 0).
    let mut top = vec![0.0; n + 1];
    for i in (0..n).rev() {
        if let Some(b) = kept(i).filter(|b| b.top[i + 1] == top[i + 1]) {
            top[i] = b.top[i];
            continue;
        }
        let reach = (0.0, top[i + 1]);
        if u_range(&rows[i], 0.0, grid.delta(i), reach).is_none() {
            return Err(TimingError::Stalled { s: grid.s[i] });
        }
        top[i] = if grid.stop[i] { 0.0 } else { largest_x(&rows[i], grid.delta(i), reach, top[i + 1]) };
        if !top[i].is_finite() {
            return Err(TimingError::Unbounded);
        }
    }
    // Forward pass: the greatest u that keeps the rows and stays controllable.
    let mut out = Solution { top: vec![], x: vec![0.0; n + 1], arcs: Vec::with_capacity(n), ends: Vec::with_capacity(n) };
    let x = &mut out.x;
    for i in 0..n {
        let same = |b: &&Solution| b.x[i] == x[i] && b.top[i] == top[i] && b.top[i + 1] == top[i + 1];
        if let Some(b) = kept(i).filter(same) {
            out.arcs.push(b.arcs[i].clone());
            out.ends.push(b.ends[i]);
            x[i + 1] = b.x[i + 1];
            continue;
        }
        let delta = grid.delta(i);
        let reach = (0.0, top[i + 1]);
        let range = u_range(&rows[i], x[i], delta, reach);
        let (u, mut by) = match range {
            Some((_, hi, _, hi_by)) => (hi, hi_by),
            // x_i a rounding above the controllable set's end: brake as hard as the set allows.
            None => ((top[i + 1] - x[i]) / (2.0 * delta), None),
        };
        if by.is_none() {
            // The reach and a row that set u alike (to roundings of u's scale): the row is active.
            let scale = u.abs() + x[i] / (2.0 * delta);
            let free = (f64::NEG_INFINITY, f64::INFINITY);
            by = u_range(&rows[i], x[i], delta, free).filter(|r| r.1 - u <= TIE * scale).and_then(|r| r.3);
        }
        let next = (x[i] + 2.0 * delta * u).clamp(0.0, top[i + 1]);
        let (v0, v1) = (x[i].sqrt(), next.sqrt());
        if v0 + v1 == 0.0 {
            return Err(TimingError::Coarse { s: Some(grid.s[i]) });
        }
        let mut interval = vec![Arc { s0: grid.s[i], v0, u: (next - x[i]) / (2.0 * delta), dt: run_time(delta, v0, v1) }];
        let mut ends = (by, None);
        // A switch from accelerating to braking: the reach sets u while x_i is inside the
        // controllable set (on a braking curve, x_i = top_i, the single arc is the braking one).
        let inside = x[i] < top[i] * (1.0 - SWITCH_MARGIN);
        if by.is_none() {
            let jet_at = grid.interpolant(i);
            let rows_at = |d: f64| {
                let (jet, mut out) = (jet_at(d), Rows::default());
                for (k, c) in constraints.iter().enumerate() {
                    let mut at_d = vec![];
                    c.rows(&jet, &mut at_d);
                    at_d.into_iter().for_each(|row| out.push(row.shifted(d), k, d));
                }
                out
            };
            let at_switch = per_arc[i].then_some(&rows_at as &dyn Fn(f64) -> Rows);
            if let Some(split) = inside.then(|| switch_inside(&rows[i], x[i], next, delta, grid.s[i], at_switch)).flatten() {
                (interval, ends) = (split.0, (split.1, split.2));
            }
        }
        out.arcs.push(interval);
        out.ends.push(ends);
        x[i + 1] = next;
    }
    out.top = top;
    Ok(out)
}

/// Inside an interval whose greedy `u` is set by the reach: accelerate with the largest `u` the
/// rows allow at `x0`, then brake with the least `u` that arrives at `x1` (rows at the end), if
/// the two meet inside. Returns the two arcs and the limits active at the two ends.
///
/// With `at_switch` (the rows of every limit at an offset into the interval), each arc then keeps
/// only the rows written along its own part and the rows at the switch: a row written past the
/// switch bounds a motion the accelerating arc never makes, and with it no limit need be active
/// on that arc. The switch is where the two arcs so bounded meet, found by bisection (the
/// accelerating arc is below the braking one at the start, above it at the end). At a row's
/// offset the two may not meet exactly: the arc above is lowered onto the other. Where that
/// breaks a row, the arcs of every row stand.
#[allow(clippy::type_complexity, reason = "two arcs and two owners")]
fn switch_inside(
    rows: &Rows,
    x0: f64,
    x1: f64,
    delta: f64,
    s0: f64,
    at_switch: Option<&dyn Fn(f64) -> Rows>,
) -> Option<(Vec<Arc>, Option<usize>, Option<usize>)> {
    let free = (f64::NEG_INFINITY, f64::INFINITY);
    // The arcs' u and the rows that set them: the accelerating arc's largest at x0, the braking
    // arc's least into x1 (the row set is in (u, x_start): u with x_start = x1 - 2 delta u).
    let arcs_of = |accelerating: &Rows, braking: &Rows| {
        let (_, up, _, up_by) = u_range(accelerating, x0, delta, free)?;
        let (down, down_by) = least_braking(braking, x0, x1, delta)?;
        (!up.is_nan() && !down.is_nan() && up > down).then_some((up, up_by, down, down_by))
    };
    // x0 + 2 up d = x1 - 2 down (delta - d).
    let meeting = |up: f64, down: f64| (x1 - x0 - 2.0 * down * delta) / (2.0 * (up - down));
    let (up, up_by, down, down_by) = arcs_of(rows, rows)?;
    let d = meeting(up, down);
    if !(d > 0.0 && d < delta) {
        return None;
    }
    let mut split = (up, up_by, down, down_by, d);
    if let Some(rows_at) = at_switch {
        // The rows of each arc at a switch at d: those written along its own part, and those at d.
        let own_rows = |d: f64| {
            let at_d = rows_at(d);
            let (mut accelerating, mut braking) = (rows.written(|at| at <= d), rows.written(|at| at >= d));
            accelerating.extend(&at_d);
            braking.extend(&at_d);
            (accelerating, braking)
        };
        let own = |d: f64| {
            let (accelerating, braking) = own_rows(d);
            arcs_of(&accelerating, &braking)
        };
        // How far the accelerating arc is above the braking one at d.
        let above = |up: f64, down: f64, d: f64| (x0 + 2.0 * up * d) - (x1 - 2.0 * down * (delta - d));
        let (mut below_at, mut above_at) = (0.0, delta);
        for _ in 0..SWITCH_BISECTIONS {
            let middle = 0.5 * (below_at + above_at);
            if middle == below_at || middle == above_at {
                break; // (adjacent doubles: the rest would repeat this point)
            }
            match own(middle) {
                Some((up, _, down, _)) if above(up, down, middle) < 0.0 => below_at = middle,
                Some(_) => above_at = middle,
                None => break,
            }
        }
        let d = above_at;
        let (accelerating, braking) = own_rows(d);
        if let Some((up, up_by, down, down_by)) = arcs_of(&accelerating, &braking).filter(|_| d > 0.0 && d < delta) {
            // At a row's offset the arcs may not meet exactly: the one above is lowered onto the
            // other (less acceleration, or less braking), within the rows' other bounds.
            let gap = above(up, down, d);
            let (up, down) = if gap > 0.0 { (up - gap / (2.0 * d), down) } else { (up, down - gap / (2.0 * (delta - d))) };
            let accelerating_keeps = u_range(&accelerating, x0, delta, free).is_some_and(|r| r.0 <= up && up <= r.1);
            let (lo, hi, _) = braking_range(&braking, x1, delta);
            if accelerating_keeps && lo <= down && down <= hi && up > down {
                split = (up, up_by, down, down_by, d);
            }
        }
    }
    let (up, up_by, down, down_by, d) = split;
    let xm = x0 + 2.0 * up * d;
    let (v0, vm, v1) = (x0.sqrt(), xm.max(0.0).sqrt(), x1.sqrt());
    let arcs = vec![
        Arc { s0, v0, u: up, dt: run_time(d, v0, vm) },
        Arc { s0: s0 + d, v0: vm, u: down, dt: run_time(delta - d, vm, v1) },
    ];
    Some((arcs, up_by, down_by))
}

/// The interval of `u` that the rows allow on the line into `x1`, `x_start = x1 - 2 delta u`, with
/// the row that sets its lower end. On that line each row bounds `u` alone: it is the row written
/// at the interval's end ([`Row::shifted`] by `-delta`) at `x = x1`, an interval of `u` in closed
/// form.
fn braking_range(rows: &Rows, x1: f64, delta: f64) -> (f64, f64, Option<usize>) {
    let (mut lo, mut hi, mut by) = (f64::NEG_INFINITY, f64::INFINITY, None);
    for (row, &owner) in rows.rows.iter().zip(&rows.owner) {
        // (A row without u on this line bounds x1 alone, which the forward pass kept.)
        let Ok((p, q)) = row.shifted(-delta).u_range(x1) else { continue };
        if p > lo {
            (lo, by) = (p, Some(owner));
        }
        hi = hi.min(q);
    }
    (lo, hi, by)
}

/// The least `u` such that the interval's rows hold with `x_start = x1 - 2 delta u`: braking as
/// hard as the rows allow into `x1` ([`braking_range`]), with the row that sets it, if the greedy
/// single arc from `x0` is among the `u` allowed; `x_start >= 0` is `u <= x1 / (2 delta)`.
fn least_braking(rows: &Rows, x0: f64, x1: f64, delta: f64) -> Option<(f64, Option<usize>)> {
    let (lo, hi, by) = braking_range(rows, x1, delta);
    let good = (x1 - x0) / (2.0 * delta);
    (lo <= good && good <= hi.min(x1 / (2.0 * delta)) && lo.is_finite()).then_some((lo, by))
}

/// The knots, values and cubic coefficients (in `tau`) of the arcs, in time.
#[allow(clippy::type_complexity, reason = "the law's three arrays")]
fn time_law(arcs: &[Vec<Arc>]) -> (Vec<f64>, Vec<f64>, Vec<[f64; 4]>) {
    let mut knots = vec![0.0];
    let mut values = vec![];
    let mut coefficients = vec![];
    for arc in arcs.iter().flatten() {
        let t = *knots.last().expect("the first knot");
        // An arc shorter than the clock resolves at t (a switch at the very end of its
        // interval) is no piece of the law: a piece of no span has no polynomial in tau.
        if t + arc.dt <= t {
            continue;
        }
        knots.push(t + arc.dt);
        values.push(arc.s0);
        coefficients.push([arc.s0, arc.v0 * arc.dt, 0.5 * arc.u * arc.dt * arc.dt, 0.0]);
    }
    let last = arcs.last().and_then(|a| a.last()).expect("a profile has arcs");
    values.push(last.s0 + last.v0 * last.dt + 0.5 * last.u * last.dt * last.dt);
    (knots, values, coefficients)
}

/// A time law of cubic pieces: piece `k` runs from `t0` for `dt`, with `s` a cubic in
/// `tau = (t - t0) / dt` of coefficients `c`.
#[derive(Clone, Copy, Debug)]
struct Cubic {
    t0: f64,
    dt: f64,
    c: [f64; 4],
}

impl Cubic {
    /// `s, s', s'', s'''` at `t` (extrapolated beyond the piece).
    fn at(&self, t: f64) -> [f64; 4] {
        let (h, c) = (self.dt, self.c);
        let r = (t - self.t0) / h;
        [
            c[0] + r * (c[1] + r * (c[2] + r * c[3])),
            (c[1] + r * (2.0 * c[2] + 3.0 * r * c[3])) / h,
            (2.0 * c[2] + 6.0 * r * c[3]) / (h * h),
            6.0 * c[3] / (h * h * h),
        ]
    }

    /// `int_t0^t s`.
    fn integral(&self, t: f64) -> f64 {
        let (h, c) = (self.dt, self.c);
        let r = (t - self.t0) / h;
        h * r * (c[0] + r * (c[1] / 2.0 + r * (c[2] / 3.0 + r * c[3] / 4.0)))
    }
}

fn cubics(profile: &Profile) -> Vec<Cubic> {
    profile.coefficients.iter().zip(profile.knots.windows(2)).map(|(&c, k)| Cubic { t0: k[0], dt: k[1] - k[0], c }).collect()
}

/// One stop-to-stop section of a law: its pieces, with the integrals of `s` from the section's
/// start to theirs.
struct Section {
    pieces: Vec<Cubic>,
    prefix: Vec<f64>,
}

impl Section {
    fn start(&self) -> f64 {
        self.pieces[0].t0
    }

    fn end(&self) -> f64 {
        let last = self.pieces.last().expect("a section has pieces");
        last.t0 + last.dt
    }

    /// The piece holding `t` (right-continuous), `None` before or after the section.
    fn find(&self, t: f64) -> Option<usize> {
        if t < self.start() || t >= self.end() {
            return None;
        }
        Some(self.pieces.partition_point(|p| p.t0 <= t).saturating_sub(1))
    }

    /// `s, s', s'', s'''` at `t`, held at rest before and after the section.
    fn at(&self, t: f64) -> [f64; 4] {
        match self.find(t) {
            Some(k) => self.pieces[k].at(t),
            None if t < self.start() => [self.pieces[0].c[0], 0.0, 0.0, 0.0],
            None => {
                let last = self.pieces.last().expect("a section has pieces");
                [last.at(self.end())[0], 0.0, 0.0, 0.0]
            }
        }
    }

    /// `int_start^t s` (negative before the start).
    fn integral(&self, t: f64) -> f64 {
        match self.find(t) {
            Some(k) => self.prefix[k] + self.pieces[k].integral(t),
            None if t < self.start() => self.pieces[0].c[0] * (t - self.start()),
            None => {
                let last = self.pieces.len() - 1;
                let total = self.prefix[last] + self.pieces[last].integral(self.end());
                total + self.at(t)[0] * (t - self.end())
            }
        }
    }

    /// The moving average `s_w(t) = (1/w) int_{t-w}^t s` over `[start, end + w]`, as cubic pieces
    /// that start at `offset`: its derivative is `(s(t) - s(t - w)) / w`, so its third derivative
    /// is the change of the acceleration across the window over `w`, bounded.
    fn averaged(&self, w: f64, offset: f64) -> Vec<Cubic> {
        let (a, b) = (self.start(), self.end());
        let mut breaks: Vec<f64> = self.pieces.iter().flat_map(|p| [p.t0, p.t0 + w]).chain([b, b + w]).collect();
        breaks.sort_by(f64::total_cmp);
        breaks.dedup_by(|x, y| (*x - *y).abs() <= 1e-14 * (b - a + w));
        let mut out = Vec::with_capacity(breaks.len());
        for k in breaks.windows(2) {
            let (t0, dt) = (k[0], k[1] - k[0]);
            if dt <= 0.0 {
                continue;
            }
            // s(t) and s(t - w) at the middle of the piece (each within one piece of the law
            // there), carried back to t0: the average is a cubic on the piece.
            let mid = 0.5 * dt;
            let (now, then) = (self.at(t0 + mid), self.at(t0 - w + mid));
            let value = (self.integral(t0) - self.integral(t0 - w)) / w;
            let (d1, d2, d3) = ((now[0] - then[0]) / w, (now[1] - then[1]) / w, (now[2] - then[2]) / w);
            let (v0, a0) = (d1 - mid * d2 + 0.5 * mid * mid * d3, d2 - mid * d3);
            out.push(Cubic { t0: t0 - a + offset, dt, c: [value, v0 * dt, 0.5 * a0 * dt * dt, d3 * dt * dt * dt / 6.0] });
        }
        out
    }
}

/// The sections of a law between its stops (where `s' = 0` at a piece's start).
fn sections(pieces: &[Cubic]) -> Vec<Section> {
    let mut out: Vec<Section> = vec![];
    for &p in pieces {
        if p.c[1] == 0.0 || out.is_empty() {
            out.push(Section { pieces: vec![], prefix: vec![] });
        }
        let section = out.last_mut().expect("a section");
        let prefix = match (section.pieces.last(), section.prefix.last()) {
            (Some(q), Some(&r)) => r + q.integral(q.t0 + q.dt),
            _ => 0.0,
        };
        section.pieces.push(p);
        section.prefix.push(prefix);
    }
    out
}

/// Golden-section steps of the search for the window.
const WINDOW_SEARCH: usize = 40;

/// Rounds of successive parabolic interpolation around each peak of a limit between the samples
/// of a jerk-limited law ([`utilization_of`]): on random plans under a jerk limit, one round left
/// peaks up to 4.9e-6 over the bound that the slow-down had not seen.
const PEAK_ROUNDS: usize = 6;

/// A jerk-limited law from a TOPP-RA profile. Each stop-to-stop section is averaged over a moving
/// window `w` in time, so that the acceleration becomes continuous and the jerk bounded while the
/// stops stay; then the whole law is slowed down uniformly by the least factor `f` that brings
/// every limit, the jerk's included, within its bound (a limit of order `k` scales as `f^-k`). The
/// window minimizes the duration `f (T + sections w)`, by golden-section search in `log w`. Every
/// limit is checked on the exact jets at [`VERIFY_SAMPLES`] points of every piece of the law and
/// at both ends of each.
fn jerk_limited(path: &dyn Path, profile: &Profile, constraints: &[&dyn Constraint]) -> Profile {
    let parts = sections(&cubics(profile));
    let total = profile.duration();
    let law = |w: f64| -> Vec<Cubic> {
        let mut offset = 0.0;
        let mut out = vec![];
        for part in &parts {
            out.extend(part.averaged(w, offset));
            offset += part.end() - part.start() + w;
        }
        out
    };
    // The slow-down of a law, with the peaks between samples found by `rounds` of refinement:
    // one while the window is searched for, PEAK_ROUNDS for the law returned.
    let factor = |pieces: &[Cubic], rounds: usize| -> (f64, Vec<f64>) {
        let used = utilization_of(path, profile, pieces, constraints, rounds);
        let f = used.iter().zip(constraints).map(|(&u, c)| u.max(0.0).powf(1.0 / c.order() as f64)).fold(0.0, f64::max);
        (f, used)
    };
    let cost = |w: f64| {
        let pieces = law(w);
        let end = pieces.last().map_or(0.0, |p| p.t0 + p.dt);
        factor(&pieces, 1).0 * end
    };
    let (mut lo, mut hi) = ((1e-4 * total).ln(), (2.0 * total).ln());
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut p, mut q) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut fp, mut fq) = (cost(p.exp()), cost(q.exp()));
    for _ in 0..WINDOW_SEARCH {
        if fp <= fq {
            (hi, q, fq) = (q, p, fp);
            p = hi - g * (hi - lo);
            fp = cost(p.exp());
        } else {
            (lo, p, fp) = (p, q, fq);
            q = lo + g * (hi - lo);
            fq = cost(q.exp());
        }
    }
    let w = (if fp <= fq { p } else { q }).exp();
    let pieces = law(w);
    let (f, used) = factor(&pieces, PEAK_ROUNDS);
    // Slowed down by f: t -> f t; the coefficients in tau stay, the knots stretch.
    let mut knots = vec![0.0];
    let mut coefficients = vec![];
    let mut values = vec![];
    for piece in &pieces {
        knots.push(f * (piece.t0 + piece.dt));
        coefficients.push(piece.c);
        values.push(piece.c[0]);
    }
    let last = pieces.last().expect("a law has pieces");
    values.push(last.at(last.t0 + last.dt)[0]);
    let utilization = used.iter().zip(constraints).map(|(&u, c)| u / f.powi(c.order())).collect();
    // The grid points' times; at a stop, where s is flat to third order and a search in s would
    // miss the time by far more than a rounding, the exact start of the section it begins (or the
    // end of the law).
    let mut starts = Vec::with_capacity(parts.len());
    let mut offset = 0.0;
    for part in &parts {
        starts.push((part.pieces[0].c[0], offset));
        offset += part.end() - part.start() + w;
    }
    let end = last.t0 + last.dt;
    let last_point = profile.s.len() - 1;
    let t = (0..=last_point)
        .map(|i| {
            let s = profile.s[i];
            let stop = if i == last_point {
                Some(end)
            } else {
                starts.iter().find(|start| start.0 == s && profile.x[i] == 0.0).map(|start| start.1)
            };
            f * stop.unwrap_or_else(|| time_of(&pieces, s))
        })
        .collect();
    Profile {
        t,
        knots,
        values,
        coefficients,
        utilization,
        active: vec![None; profile.s.len()],
        unlimited_duration: profile.duration(),
        ..profile.clone()
    }
}

/// When a law of cubic pieces with non-decreasing `s` first reaches `s`: bisection to adjacent
/// doubles inside the piece that holds it.
fn time_of(pieces: &[Cubic], s: f64) -> f64 {
    let k = pieces.partition_point(|p| p.c[0] < s).saturating_sub(1);
    let p = &pieces[k];
    let (mut lo, mut hi) = (p.t0, p.t0 + p.dt);
    if p.at(hi)[0] < s {
        return hi;
    }
    loop {
        let middle = 0.5 * (lo + hi);
        if middle <= lo || middle >= hi {
            return hi;
        }
        if p.at(middle)[0] < s {
            lo = middle;
        } else {
            hi = middle;
        }
    }
}

/// The largest utilization of each constraint along a law of cubic pieces, at [`VERIFY_SAMPLES`]
/// points of each piece and at both of its ends, and around each part's peaks between them by
/// `rounds` of successive parabolic interpolation, on the exact jets of the path there.
fn utilization_of(
    path: &dyn Path,
    profile: &Profile,
    pieces: &[Cubic],
    constraints: &[&dyn Constraint],
    rounds: usize,
) -> Vec<f64> {
    let n = VERIFY_SAMPLES;
    let k = constraints.len();
    let sample = |piece: &Cubic, r: f64| {
        let d = piece.at(piece.t0 + piece.dt * r / n as f64);
        (d[0], Motion { speed: d[1].max(0.0), acceleration: d[2], jerk: d[3] })
    };
    let samples: Vec<(f64, Motion)> = pieces.iter().flat_map(|p| (0..=n).map(move |j| sample(p, j as f64))).collect();
    let parts = parts_along(path, profile, &samples, constraints);
    let mut used = vec![0.0f64; k];
    for (i, p) in parts.iter().enumerate() {
        used[i % k] = used[i % k].max(p[0].max(p[1]));
    }
    // Where a part of a limit peaks between the samples of a piece (equally spaced in time):
    // the vertex of the parabola through three, and `rounds` times the vertex of the parabola
    // through the best three of those points (successive parabolic interpolation). Without it, on
    // random plans under a jerk limit of 1 m/s^3, the slow-down missed peaks by up to 4.3e-5.
    let mut peaks: Vec<Peak> = vec![];
    for q in 0..pieces.len() {
        for (c, part) in (0..k).flat_map(|c| [(c, 0), (c, 1)]) {
            let y = |j: usize| parts[(q * (n + 1) + j) * k + c][part];
            for m in 1..n {
                let (y0, y1, y2) = (y(m - 1), y(m), y(m + 1));
                if y1 >= y0 && y1 >= y2 && y0 - 2.0 * y1 + y2 < 0.0 {
                    peaks.push(Peak {
                        piece: q,
                        constraint: c,
                        part,
                        at: [(m - 1) as f64, m as f64, (m + 1) as f64],
                        value: [y0, y1, y2],
                    });
                }
            }
        }
    }
    for _ in 0..rounds {
        // The vertex of the parabola through the three, where it is a peak strictly inside them.
        let vertices: Vec<Option<f64>> = peaks
            .iter()
            .map(|&Peak { at: [r0, r1, r2], value, .. }| {
                parabola_peak([r0, r1, r2], value).map(|(vertex, _)| vertex).filter(|&v| v > r0 && v < r2 && v != r1)
            })
            .collect();
        let points: Vec<(f64, Motion)> =
            peaks.iter().zip(&vertices).filter_map(|(p, v)| v.map(|r| sample(&pieces[p.piece], r))).collect();
        let values = parts_along(path, profile, &points, constraints);
        let mut at = 0;
        let mut kept = vec![];
        for (mut peak, vertex) in peaks.into_iter().zip(vertices) {
            let Some(v) = vertex else { continue };
            let (c, part) = (peak.constraint, peak.part);
            let y = values[at * k + c][part];
            at += 1;
            used[c] = used[c].max(y);
            let ([r0, r1, r2], [y0, y1, y2]) = (peak.at, peak.value);
            (peak.at, peak.value) = match (v < r1, y >= y1) {
                (true, true) => ([r0, v, r1], [y0, y, y1]),
                (true, false) => ([v, r1, r2], [y, y1, y2]),
                (false, true) => ([r1, v, r2], [y1, y, y2]),
                (false, false) => ([r0, r1, v], [y0, y1, y]),
            };
            kept.push(peak);
        }
        peaks = kept;
    }
    used
}

/// A peak of a part of a limit along a piece of a law ([`utilization_of`]): three points around
/// it, in units of the samples' spacing, and the part's values there.
struct Peak {
    piece: usize,
    constraint: usize,
    part: usize,
    at: [f64; 3],
    value: [f64; 3],
}

/// The parts of every constraint's utilization ([`Constraint::parts`]) at each of `points` (`s`
/// and the motion there), constraint by constraint in the order of `points`, on the exact jets:
/// one batch a piece of the path, in increasing `s`.
fn parts_along(path: &dyn Path, profile: &Profile, points: &[(f64, Motion)], constraints: &[&dyn Constraint]) -> Vec<[f64; 2]> {
    let k = constraints.len();
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    let mut out = vec![[0.0; 2]; points.len() * k];
    let count = profile.offset.len();
    let mut next = 0;
    for piece in 0..count {
        let first = next;
        while next < order.len() && (piece + 1 == count || points[order[next]].0 < profile.offset[piece + 1]) {
            next += 1;
        }
        let (start, scale, length) = (profile.offset[piece], profile.scale[piece], path.length(piece));
        let phi: Vec<f64> = order[first..next].iter().map(|&j| ((points[j].0 - start) / scale).clamp(0.0, length)).collect();
        for (jet, &j) in path.jets(piece, &phi).into_iter().zip(&order[first..next]) {
            let jet = in_s(jet, scale);
            for (c, constraint) in constraints.iter().enumerate() {
                out[j * k + c] = constraint.parts(&jet, &points[j].1);
            }
        }
    }
    out
}

/// The fastest profile of `path` under `constraints`: TOPP-RA under those that are rows, then,
/// if a jerk limit is among them, `jerk_limited` over it.
pub fn fastest_under(path: &dyn Path, constraints: &[Box<dyn Constraint>], intervals: usize) -> Result<Profile, TimingError> {
    let all: Vec<&dyn Constraint> = constraints.iter().map(|c| c.as_ref()).collect();
    let mut profile = fastest(path, &all, intervals)?;
    // A duration beyond the largest double (a line of 1.8e308 m at 0.6 m/s), or one whose jerk
    // windows would be (they reach twice the duration, once per section between stops; 9.2e307 s
    // on a line of 1.8e308 m): nothing to average over (the window search ran on infinities and
    // did not end).
    let jerk = all.iter().any(|c| c.order() >= 3);
    let sections = profile.x.iter().filter(|&&x| x == 0.0).count() as f64;
    if !(profile.duration() * if jerk { 1.0 + 2.0 * sections } else { 1.0 }).is_finite() {
        return Err(TimingError::Unrepresentable);
    }
    if jerk {
        // The optimum without the jerk limit: passing the curvature's jumps moving, with the
        // switches of the kinematic limits alone.
        let kinematic: Vec<&dyn Constraint> = all.iter().copied().filter(|c| c.order() < 3).collect();
        let optimum = fastest(path, &kinematic, intervals)?.duration();
        profile = Profile { unlimited_duration: optimum, ..jerk_limited(path, &profile, &all) };
    }
    let numbers = profile.knots.iter().chain(profile.coefficients.iter().flatten()).chain(&profile.t).chain(&profile.utilization);
    if !numbers.copied().all(f64::is_finite) {
        Err(TimingError::Unrepresentable)
    } else if profile.utilization.iter().any(|&u| u > 1.0 + MAX_EXCESS) {
        Err(TimingError::Coarse { s: None })
    } else {
        Ok(profile)
    }
}

/// A [`Maneuver`]'s plane path, turned by `R_z(-psi)` (a stage that starts at relative angle
/// `psi`; 0 for a plan from the origin).
pub struct TurnedManeuver<'a> {
    /// The maneuver.
    pub maneuver: &'a Maneuver,
    /// The turn.
    pub psi: f64,
}

impl Path for TurnedManeuver<'_> {
    fn pieces(&self) -> usize {
        self.maneuver.pieces()
    }

    fn length(&self, piece: usize) -> f64 {
        self.maneuver.length(piece)
    }

    fn jets(&self, piece: usize, phi: &[f64]) -> Vec<Jet> {
        let (sin, cos) = self.psi.sin_cos();
        let turn = |v: [f64; 2]| [cos * v[0] + sin * v[1], cos * v[1] - sin * v[0]];
        self.maneuver.jets(piece, phi).into_iter().map(|jet| jet.map(turn)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(length: f64) -> Line {
        Line { length, velocity: [0.6, 0.8] }
    }

    #[test]
    fn a_line_takes_the_bang_bang_time() {
        // Speed v and acceleration a along a straight line of length L: L / v + v / a if it
        // reaches v (L >= v^2 / a), else 2 sqrt(L / a). With the switching points on grid points
        // every x on the line is exact.
        for (length, v, a, norm) in
            [(2.0, 1.0, 2.0, Norm::Euclidean), (0.1, 1.0, 2.0, Norm::Euclidean), (3.0, 0.6, 0.3, Norm::Box)]
        {
            let speed = Speed { bound: v, norm };
            let acceleration = Acceleration { bound: a, norm };
            let profile = fastest(&line(length), &[&speed, &acceleration], 200).unwrap();
            // In the box norm the binding axis is the y axis, 0.8 of the path's speed.
            let (v, a) = if norm == Norm::Box { (v / 0.8, a / 0.8) } else { (v, a) };
            let expected = if length >= v * v / a { length / v + v / a } else { 2.0 * (length / a).sqrt() };
            assert!((profile.duration() - expected).abs() < 1e-12 * expected, "{} {expected}", profile.duration());
            assert!(profile.utilization.iter().all(|&u| u <= 1.0 + 1e-12), "{:?}", profile.utilization);
        }
    }

    /// Two straight segments meeting at a right angle: a corner.
    struct Corner;

    impl Path for Corner {
        fn pieces(&self) -> usize {
            2
        }

        fn length(&self, piece: usize) -> f64 {
            [1.0, 0.5][piece]
        }

        fn jets(&self, piece: usize, phi: &[f64]) -> Vec<Jet> {
            let v = [[1.0, 0.0], [0.0, 2.0]][piece];
            vec![[v, [0.0; 2], [0.0; 2], [0.0; 2]]; phi.len()]
        }
    }

    #[test]
    fn a_corner_stops_the_motion() {
        // Each leg (length 1 m) from rest to rest: 2 sqrt(L / a) = 2 s at a = 1, or L / v + v / a.
        let acceleration = Acceleration { bound: 1.0, norm: Norm::Euclidean };
        let profile = fastest(&Corner, &[&acceleration], 200).unwrap();
        assert!((profile.duration() - 4.0).abs() < 1e-12, "{}", profile.duration());
        let corner = profile.piece_starts[1];
        assert_eq!(profile.x[corner], 0.0);
        assert!((profile.s[corner] - 1.0).abs() < 1e-15 && (profile.scale[1] - 2.0).abs() < 1e-15);
    }

    #[test]
    fn a_jerk_limit_is_kept_and_active() {
        let (speed, acceleration) =
            (Speed { bound: 1.0, norm: Norm::Euclidean }, Acceleration { bound: 2.0, norm: Norm::Euclidean });
        let jerk = Jerk { bound: 5.0, norm: Norm::Euclidean };
        let all: Vec<Box<dyn Constraint>> = vec![Box::new(speed), Box::new(acceleration), Box::new(jerk)];
        let profile = fastest_under(&line(2.0), &all, 200).unwrap();
        assert!(profile.utilization.iter().all(|&u| u <= 1.0 + 1e-12), "{:?}", profile.utilization);
        assert!(profile.utilization.iter().cloned().fold(0.0, f64::max) > 1.0 - 1e-12);
        // Slower than the bang-bang optimum 2.5 s, which it reports.
        assert!((profile.unlimited_duration - 2.5).abs() < 1e-12 && profile.duration() > 2.5, "{}", profile.duration());
        assert!(profile.duration() < 4.0, "{}", profile.duration());
    }

    #[test]
    fn a_jerk_limited_law_stops_at_a_corner() {
        let acceleration = Acceleration { bound: 1.0, norm: Norm::Euclidean };
        let jerk = Jerk { bound: 5.0, norm: Norm::Euclidean };
        let all: Vec<Box<dyn Constraint>> = vec![Box::new(acceleration), Box::new(jerk)];
        let profile = fastest_under(&Corner, &all, 200).unwrap();
        assert!(profile.coefficients.iter().flatten().chain(&profile.knots).all(|v| v.is_finite()));
        assert!(profile.utilization.iter().all(|&u| u <= 1.0 + 1e-12), "{:?}", profile.utilization);
        // At rest at the corner, its time between the legs' own (each leg alone from rest to rest).
        let corner = profile.t[profile.piece_starts[1]];
        assert!(corner > 2.0 && corner < profile.duration() - 2.0, "{corner} {}", profile.duration());
        let cubics = cubics(&profile);
        let at = cubics.iter().find(|c| (c.t0 - corner).abs() <= 1e-12 * corner).expect("a piece starts at the corner");
        assert!(at.c[1].abs() <= 1e-12, "{at:?}");
    }

    /// The paper's circle plan (R = 0.2, target (0.2, 0.3), psi_des = pi/6, n = 4), its shape
    /// as the planner solves it.
    fn paper_circle_maneuver() -> Maneuver {
        let step = crate::families::MovementStep {
            method: crate::families::Method::Circles,
            a: 0.08461715867329195,
            b: 0.0750503367956833,
            radius: 0.2,
            theta: -1.640965303278847,
        };
        Maneuver::new(&step, 4).unwrap()
    }

    /// The first solve of the paper's circle plan on 1000 intervals under box limits of 0.05 m/s
    /// and 0.2 m/s^2, handed to `check` with its grid, constraints and rows.
    fn first_box_solve_of_the_paper_circle_plan(check: impl FnOnce(&Grid, &[&dyn Constraint], Vec<Rows>, Solution)) {
        let maneuver = paper_circle_maneuver();
        let path = TurnedManeuver { maneuver: &maneuver, psi: 0.0 };
        let limits = Limits::new(Some(0.05), Some(0.2), None, Norm::Box).unwrap();
        let boxed = limits.constraints();
        let constraints: Vec<&dyn Constraint> = boxed.iter().map(|c| c.as_ref()).collect();
        let grid = Grid::new(&path, 1000, false).unwrap();
        let n = grid.intervals();
        let rows = grid_rows(&grid, &constraints);
        let first = solve(&grid, &constraints, &rows, &vec![true; n], None, &vec![true; n]).unwrap();
        check(&grid, &constraints, rows, first);
    }

    #[test]
    fn a_solve_that_keeps_the_unchanged_intervals_is_the_full_solve() {
        first_box_solve_of_the_paper_circle_plan(|grid, constraints, mut rows, first| {
            let n = grid.intervals();
            // A slower speed limit at the start of one interval: a change that runs back along the
            // braking curve before it and forward until the profile joins the old one again.
            let mut changed = vec![false; n];
            for i in [400, 401, 700] {
                let mut slower = vec![];
                Speed { bound: 0.03, norm: Norm::Box }.rows(&grid.jets[i][0], &mut slower);
                slower.into_iter().for_each(|row| rows[i].push(row, 0, 0.0));
                changed[i] = true;
            }
            let kept = solve(grid, constraints, &rows, &changed, Some(&first), &vec![true; n]).unwrap();
            let full = solve(grid, constraints, &rows, &vec![true; n], None, &vec![true; n]).unwrap();
            assert!(kept.x != first.x, "the change matters");
            assert_eq!((&kept.top, &kept.x, &kept.arcs, &kept.ends), (&full.top, &full.x, &full.arcs, &full.ends));
        });
    }

    #[test]
    fn a_jerk_limited_circle_plan_is_finite_and_rests_at_its_junctions() {
        let maneuver = paper_circle_maneuver();
        let path = TurnedManeuver { maneuver: &maneuver, psi: 0.0 };
        let limits = Limits::new(Some(0.05), Some(0.2), Some(1.0), Norm::Euclidean).unwrap();
        let profile = fastest_under(&path, &limits.constraints(), 1000).unwrap();
        let bad = profile.coefficients.iter().position(|c| !c.iter().all(|v| v.is_finite()));
        assert!(bad.is_none(), "{bad:?}");
        assert!(profile.knots.windows(2).all(|k| k[1] > k[0]));
        // Its curvature jumps at every junction: the motion rests at all 7.
        assert!(profile.piece_starts.iter().all(|&i| profile.x[i] == 0.0));
        assert!(profile.utilization.iter().all(|&u| u <= 1.0 + 1e-12), "{:?}", profile.utilization);
    }

    #[test]
    fn hermite_interpolation_is_exact_for_a_polynomial_of_degree_seven() {
        // d p / ds = (s^7 - 3 s^4 + s, 2 s^5 - s^2 + 1) on [0.3, 0.8], and its derivatives.
        let jet = |s: f64| -> Jet {
            [
                [s.powi(7) - 3.0 * s.powi(4) + s, 2.0 * s.powi(5) - s * s + 1.0],
                [7.0 * s.powi(6) - 12.0 * s.powi(3) + 1.0, 10.0 * s.powi(4) - 2.0 * s],
                [42.0 * s.powi(5) - 36.0 * s * s, 40.0 * s.powi(3) - 2.0],
                [210.0 * s.powi(4) - 72.0 * s, 120.0 * s * s],
            ]
        };
        let (start, length) = (0.3, 0.5);
        let hermite = Hermite::new(&jet(start), &jet(start + length), length);
        for k in 0..=20 {
            let offset = length * k as f64 / 20.0;
            let (got, want) = (hermite.up_to::<4>(offset), jet(start + offset));
            for (g, w) in got.iter().flatten().zip(want.iter().flatten()) {
                assert!((g - w).abs() <= 1e-12 * (1.0 + w.abs()), "{offset}: {g} {w}");
            }
        }
    }

    #[test]
    fn interpolated_jets_match_the_exact_ones_inside_the_intervals() {
        // The paper's circle plan on 1000 intervals: every interval is interpolated, and at its
        // quarter points d p/ds and d^2 p/ds^2 match the maneuver's own jets, relative, far
        // below the bar of 1e-6; on 16 intervals some bend too much and take the exact jets.
        let maneuver = paper_circle_maneuver();
        let path = TurnedManeuver { maneuver: &maneuver, psi: 0.3 };
        let grid = Grid::new(&path, 1000, false).unwrap();
        assert!(grid.jets.iter().all(|j| j.len() == 2));
        let mut worst = [0.0f64; 2];
        for i in (0..grid.intervals()).step_by(7) {
            let (p, delta) = (grid.piece[i], grid.delta(i));
            let hermite = Hermite::new(&grid.jets[i][0], &grid.jets[i][1], delta);
            for q in 1..4 {
                let offset = delta * q as f64 / 4.0;
                let phi = (grid.s[i] + offset - grid.offset[p]) / grid.scale[p];
                let exact = in_s(path.jets(p, &[phi])[0], grid.scale[p]);
                let got = hermite.up_to::<4>(offset);
                for k in 0..2 {
                    let size = exact[k][0].hypot(exact[k][1]).max(1.0);
                    worst[k] = worst[k].max((got[k][0] - exact[k][0]).hypot(got[k][1] - exact[k][1]) / size);
                }
            }
        }
        // (The maneuver's jets at one point, evaluated alone or along the grid, differ by 7e-11:
        // psi integrated on other steps. Measured: 7.1e-11 and 9.4e-10.)
        assert!(worst[0] < 2e-10 && worst[1] < 2e-9, "{worst:?}");
        let coarse = Grid::new(&path, 16, false).unwrap();
        assert!(coarse.jets.iter().any(|j| j.len() == VERIFY_SAMPLES + 1));
    }

    #[test]
    fn a_duration_whose_jerk_windows_overflow_is_refused() {
        // The Rust fuzz on seed 2314935124794016675: 9.2e307 s of TOPP-RA, whose windows of up
        // to twice the duration overflow; the window search did not end.
        let limits = Limits::new(None, Some(f64::MIN_POSITIVE), Some(1e-320), Norm::Box).unwrap();
        let line = Line { length: f64::MAX, velocity: [2.411861256338053e-71, 0.26188759556003616] };
        assert_eq!(fastest_under(&line, &limits.constraints(), 3).unwrap_err(), TimingError::Unrepresentable);
    }

    /// `min (hi / b(t) - x) / (2 delta t)` over `t` in `(0, 1]` on a grid of 400,000 points, the
    /// least found: independent of Newton's method.
    fn brute_force_u_max(chord: &Chord, x: f64) -> f64 {
        let count = 200_000;
        let axes = || chord.velocity.iter().zip(&chord.axes).filter(|(_, &on)| on).map(|(c, _)| c);
        let b0: f64 = axes().map(|c| c[0] * c[0]).sum();
        // g(t) - x as g(0) - x plus g(t) - g(0) = hi (b(0) - b(t)) / (b(t) b(0)), where
        // b(0) - b(t) = -sum (v(t) - v(0)) (v(t) + v(0)) and v(t) - v(0) is summed from its terms:
        // free of the difference of g's values, which rounding swamps where t is small.
        let h = |t: f64| {
            let (mut b, mut difference) = (0.0, 0.0);
            for c in axes() {
                let change: f64 = (1..8).map(|n| c[n] * t.powi(n as i32)).sum();
                let v = c[0] + change;
                b += v * v;
                difference -= change * (v + c[0]);
            }
            (chord.hi / b0 - x + chord.hi * difference / (b * b0)) / (2.0 * chord.delta * t)
        };
        // 200,000 points spaced evenly, and as many in log t from 1e-12 to 1e-3, where the
        // tangent point tends to the start.
        let uniform = (1..=count).map(|k| k as f64 / count as f64);
        let near_start = (0..=count).map(|k| 10f64.powf(-12.0 + 9.0 * k as f64 / count as f64));
        uniform.chain(near_start).map(h).fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn a_chord_keeps_the_speed_bound_along_its_interval_as_a_dense_search_does() {
        // The paper's circle plan on 1000 intervals in the box norm: on every 50th interval, at
        // starts from well below the bound to on it (where the tangent point tends to the start),
        // the least bound on u that Newton's method finds is that of a dense search, to 1e-9 of
        // the scale of u (both round x off the bound: 1e-10 relative where x is a millionth below it).
        let maneuver = paper_circle_maneuver();
        let path = TurnedManeuver { maneuver: &maneuver, psi: 0.0 };
        let grid = Grid::new(&path, 1000, false).unwrap();
        let speed = Speed { bound: 0.05, norm: Norm::Box };
        let (mut checked, mut bending) = (0, 0);
        for i in (0..grid.intervals()).step_by(50) {
            let delta = grid.delta(i);
            let velocity = Hermite::new(&grid.jets[i][0], &grid.jets[i][1], delta).coefficients;
            for axes in [[true, false], [false, true]] {
                let chord = Chord { velocity, axes, hi: speed.bound * speed.bound, delta };
                bending += usize::from(chord.bends());
                let start = chord.hi / chord.squared_speed_at_start();
                for fraction in [0.5, 0.99, 0.999999, 1.0] {
                    let x = fraction * start;
                    let (got, want) = (chord.u_max(x), brute_force_u_max(&chord, x));
                    assert!((got - want).abs() <= 1e-9 * want.abs().max(start / delta), "{i} {axes:?} {fraction}: {got} {want}");
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 160);
        // The axes' bounds bend on most intervals (a circle's velocity turns): the case the
        // chords are for.
        assert!(bending >= 30, "{bending}");
    }

    /// In a module of this name, so that `.ci/run`'s rounds on random seeds run it too.
    mod fuzz_tests {
        use super::*;

        proptest::proptest! {
            #![proptest_config(crate::polygon::checks::fuzz_config(300))]

            /// Any chord, any start: no panic, a bound no looser than the end row's, and, on a
            /// smooth interval (a velocity of size about 1 whose coefficient of `t^n` is at most
            /// `0.1^n`, as [`MAX_BEND`] keeps an interval), never tighter than a dense search, and the
            /// same where the bound is convex, to 1e-7 of the scale of u.
            #[test]
            fn chords_never_panic_and_keep_to_the_dense_search(coefficients in proptest::array::uniform8(crate::polygon::checks::number()),
                                                              axes in proptest::prelude::any::<[bool; 2]>(),
                                                              hi in crate::polygon::checks::number(),
                                                              delta in crate::polygon::checks::number(),
                                                              fraction in crate::polygon::checks::number(),
                                                              smooth in proptest::prelude::any::<bool>()) {
                let mut velocity = [coefficients, coefficients.map(|c| 0.5 * c)];
                // (A number in [-1, 1], 0 where it is not finite.)
                let unit = |c: f64| if c.is_finite() { c.clamp(-1.0, 1.0) } else { 0.0 };
                let (hi, delta, fraction) = if smooth {
                    // |v(0)| in [0.5, 1], each further coefficient at most 0.1^n.
                    for (n, c) in velocity[0].iter_mut().enumerate() {
                        *c = if n == 0 { 0.75 + 0.25 * unit(*c) } else { 0.1f64.powi(n as i32) * unit(*c) };
                    }
                    velocity[1] = velocity[0].map(|c| -0.3 * c);
                    (10f64.powf(3.0 * unit(hi)), 10f64.powf(-2.0 + 2.0 * unit(delta)), 0.5 + 0.5 * unit(fraction))
                } else {
                    (hi, delta, fraction)
                };
                let chord = Chord { velocity, axes, hi, delta };
                let start = hi / chord.squared_speed_at_start();
                let x = fraction * start;
                let clock = std::time::Instant::now();
                let got = chord.u_max(x);
                proptest::prop_assert!(clock.elapsed().as_secs_f64() < 0.1);
                let end = (hi / chord.squared_speed_at_start() - x + chord.bound(1.0)[0]) / (2.0 * delta);
                proptest::prop_assert!(got.is_nan() || end.is_nan() || got <= end, "{got} above the end's {end}");
                if smooth && axes != [false, false] {
                    // Never tighter than the dense search; the same where the bound is convex
                    // (second differences of hi / b on 101 points, with b summed directly).
                    let want = brute_force_u_max(&chord, x);
                    let tolerance = 1e-7 * want.abs().max(start / delta);
                    proptest::prop_assert!(got >= want - tolerance, "{got} below {want}");
                    let bound = |t: f64| {
                        let b: f64 = velocity.iter().zip(&axes).filter(|(_, &on)| on)
                            .map(|(c, _)| (0..8).map(|n| c[n] * t.powi(n as i32)).sum::<f64>().powi(2)).sum();
                        hi / b
                    };
                    let convex = (1..100).all(|k| bound((k - 1) as f64 / 100.0) - 2.0 * bound(k as f64 / 100.0) + bound((k + 1) as f64 / 100.0) >= 0.0);
                    proptest::prop_assert!(!convex || got - want <= tolerance, "{got} {want}");
                }
            }
        }
    }

    #[test]
    fn where_the_bound_bends_the_first_solve_keeps_the_speed_limit_between_grid_points() {
        // The paper's circle plan in the box norm: with the rows at the grid points alone, 971 of
        // the 1000 intervals exceeded the speed limit between them after the first solve (by up
        // to 1.1e-3); with the chords, none does by more than 1e-12 (measured: 3e-14).
        first_box_solve_of_the_paper_circle_plan(|grid, constraints, _, first| {
            let worst =
                (0..grid.intervals()).map(|i| verify(grid, i, &first.arcs[i], constraints, true).used[0]).fold(0.0, f64::max);
            assert!(worst <= 1.0 + 1e-12 && worst > 1.0 - 1e-9, "{worst}");
        });
    }

    #[test]
    fn too_small_a_grid_is_refused() {
        assert_eq!(
            fastest(&line(1.0), &[&Speed { bound: 1.0, norm: Norm::Box }], 1).unwrap_err(),
            TimingError::Grid { minimum: 2 }
        );
        let jerk = Jerk { bound: 1.0, norm: Norm::Box };
        assert_eq!(fastest(&line(1.0), &[&jerk], 10).unwrap_err(), TimingError::Unbounded);
    }
}
