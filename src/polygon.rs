//! Geodesic polygons through the south pole as movement steps: the spherical geometry that the
//! [`triangle`](crate::triangle) and [`rectangle`](crate::rectangle) families share
//! (CONVENTIONS.md, "Geodesic polygon steps"), and the part of their solves of (12) and (18) that
//! does not depend on the family: the bisection of (18) along a family's curve of (12), on which
//! `h/R` is monotone, and the checks of its result. Everything is on the unit sphere: the shape
//! parameters `(a, b)` are angles, the plane lengths are in units of `R`, and `eta` does not depend
//! on `R`.
//!
//! # Development from (3)-(5)
//!
//! [`geodesic`](crate::geodesic)'s module doc derives from (3)-(5) that a body tangent at the angle
//! `chi` from the chart's `e_u` moves the plane point at the angle `pi - chi - psi`, and that along a
//! great circle `chi + psi` is constant: each arc of angle `g` rolls out to a straight segment of
//! length `R g` (great circles have no geodesic curvature). At a vertex the motion stops and the
//! body curve turns on the spot: the contact point is the same on both arcs, and (3)-(5) have no
//! term that moves `u_ca` or `psi` while the contact point rests, so the state carries over
//! unchanged. Only the tangent turns: a left turn seen from inside the body (counter-clockwise
//! about the inward normal, the sense in which the headings at the pole count, about the body's `z`
//! axis) lowers `chi`, which is counted about the outward normal, by the exterior angle; `psi` does
//! not jump, so the plane direction `pi - chi - psi` turns left (about the plane's upward normal) by
//! the same angle. At the start state the body frame is the plane's, so the first side runs at the
//! heading `theta` of the first arc. The polygon thus develops on the plane as the chain of its
//! sides with its exterior angles as turns ([`Development`]), as two circles develop to two plane
//! arcs (a `sigma = +1` circle turns left on the body and on the plane alike).
//!
//! # The turn `eta` (Gauss-Bonnet)
//!
//! Summing the turns over the step, including the exterior angle at the pole between the last side
//! and the next step's first, the plane direction turns by `sum (pi - A_i) = 2 pi - Omega` for a
//! polygon of `k` interior angles `A_i` traversed counter-clockwise (left turns), whose solid angle
//! is `Omega = sum A_i - (k - 2) pi`. The next step therefore starts at the heading `theta - Omega`,
//! and `psi` has grown by `Omega` (the holonomy of the closed curve; a `sigma = +1` circle, which
//! turns left too, raises `psi` by its cap's solid angle). Traversed clockwise, both signs flip. So
//! `eta = sense * Omega`, the heading change of a step is `-eta` (mod `2 pi`), and the composition
//! (13)-(19) takes a polygon step exactly as it takes a circle step: its displacement `P0 P1` at
//! `theta = 0` ([`PolygonStep::chord`]) turned by `R_z(theta)`.
//!
//! # The contact state along the body curve
//!
//! `psi` at any point `X` of the curve, reached over the vertices `V_1 .. V_k`, is the holonomy of
//! the closed curve that returns from `X` to the pole along the meridian, plus what that meridian
//! takes away: `psi(X) = Omega(pole, V_1, .., V_k, X) + tau(X)`, with the signed solid angle
//! `Omega` of the fan of triangles from the pole ([`triangle_solid_angle`]) and the twist `tau` of
//! [`geodesic`](crate::geodesic) (rolling from the pole to `X` adds `tau`). The plane direction of
//! the side from `V_k` is `pi - chi_k - psi(V_k)` (`chi_k` its tangent's angle from `e_u`), and the
//! plane point is the chain of the sides before it: [`GeodesicPolygon::state_at`], a closed form of
//! the whole contact state that needs neither the development nor an integration.
//!
//! # The polar extent
//!
//! On a great-circle arc from `p` with unit tangent `q`, the body point at arc angle `phi` is
//! `cos(phi) p + sin(phi) q`, whose height `z(phi) = cos(phi) p_z + sin(phi) q_z` is a sinusoid; the
//! polar angle from the south pole, `acos(-z)`, grows with `z`. Its only interior maximum is at
//! `phi* = atan2(q_z, p_z)`, where `z = hypot(p_z, q_z) >= 0`: a point on or above the equator. So
//! on an arc inside the lower hemisphere the polar angle is largest at a vertex, and a polygon's
//! polar extent is the largest polar angle of its vertices; [`Arc::max_polar_angle`] computes the
//! general case, interior maximum included.

use crate::budget::TooLarge;
use crate::curves::{Heading, Segment, SmoothPiece};
use crate::family::{sweep, Shape, StepFamily, StepJacobian};
use crate::feasibility::Region;
use crate::geodesic::{twist, ContactState};
use crate::integration::Scheme;
use crate::kinematics::{chart_coordinates, BodyCurve, CurvePoint, HalfAngle};
use crate::numbers::{Dual2, Real};
use nalgebra::{Matrix2, Vector2};
use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt;

/// The inverse trigonometric functions the closed forms of the polygon steps need, on top of
/// [`Real`]: on plain `f64`, and on [`Dual2`] for the Jacobian in `(a, b)`.
pub trait Trig: Real {
    /// The value (the real part of a dual number).
    fn re(self) -> f64;
    /// `atan2(self, x)`.
    fn atan2(self, x: Self) -> Self;
    /// `asin(self)`.
    fn asin(self) -> Self;
    /// `tan(self)`.
    fn tan(self) -> Self {
        let (sin, cos) = self.sin_cos();
        sin / cos
    }
}

impl Trig for f64 {
    #[inline(always)]
    fn re(self) -> f64 {
        self
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    #[inline(always)]
    fn asin(self) -> Self {
        f64::asin(self)
    }
}

impl Trig for Dual2 {
    #[inline(always)]
    fn re(self) -> f64 {
        self.re
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        // d atan2(y, x) = (x dy - y dx) / (x^2 + y^2)
        let inv = 1.0 / (x.re * x.re + self.re * self.re);
        let d = |k: usize| (x.re * self.eps[k] - self.re * x.eps[k]) * inv;
        Dual2 { re: self.re.atan2(x.re), eps: [d(0), d(1)] }
    }
    #[inline(always)]
    fn asin(self) -> Self {
        let df = 1.0 / (1.0 - self.re * self.re).sqrt();
        Dual2 { re: self.re.asin(), eps: [self.eps[0] * df, self.eps[1] * df] }
    }
}

/// Below this magnitude [`tan_minus_angle`] sums its Taylor series.
const SERIES_BELOW: f64 = 0.1;

/// `tan(x) - x`, accurate to rounding also for small `x` (where it is `x^3 / 3 + ...` and the
/// difference would cancel): the Taylor series to `x^15` for `|x| < 0.1` (truncation below 1e-17
/// relative), else the difference itself.
pub fn tan_minus_angle<T: Trig>(x: T) -> T {
    if x.re().abs() >= SERIES_BELOW {
        return x.tan() - x;
    }
    // tan x - x = x^3 (1/3 + 2/15 x^2 + 17/315 x^4 + 62/2835 x^6 + 1382/155925 x^8
    //                  + 21844/6081075 x^10 + 929569/638512875 x^12)
    const C: [f64; 7] = [
        1.0 / 3.0,
        2.0 / 15.0,
        17.0 / 315.0,
        62.0 / 2835.0,
        1382.0 / 155_925.0,
        21_844.0 / 6_081_075.0,
        929_569.0 / 638_512_875.0,
    ];
    let x2 = x * x;
    let mut sum = T::from(C[6]);
    for c in C[..6].iter().rev() {
        sum = sum * x2 + *c;
    }
    sum * x2 * x
}

/// The sense of a polygon with the signed shape parameter `b`: `+1` (counter-clockwise seen from
/// inside, i.e. left turns, in the sense of the headings at the pole) for `b > 0`, else `-1`.
#[inline(always)]
pub fn sense(b: f64) -> f64 {
    if b > 0.0 {
        1.0
    } else {
        -1.0
    }
}

/// One polygon movement step on the unit sphere, in closed form: its plane displacement at
/// `theta = 0` and its turn `eta` of `psi`.
#[derive(Clone, Copy, Debug)]
pub struct PolygonStep<T> {
    /// `P0 P1 / R` at `theta = 0`, the frame of the step's first side; at heading `theta` the
    /// displacement is `R R_z(theta)` times it (15).
    pub chord: [T; 2],
    /// The step's turn `eta` of `psi`, the signed solid angle it encloses; the plane heading of the
    /// next step's first side is `theta - eta` (mod `2 pi`).
    pub eta: T,
}

impl<T: Real> PolygonStep<T> {
    /// `h(a, b) / R`, the length of the displacement.
    pub fn length(&self) -> T {
        (self.chord[0] * self.chord[0] + self.chord[1] * self.chord[1]).sqrt()
    }
}

impl PolygonStep<f64> {
    /// `P0 P1 / R` for a step at heading `theta`: `R_z(theta)` (15) applied to [`PolygonStep::chord`].
    pub fn chord_at(&self, theta: f64) -> [f64; 2] {
        let (s, c) = theta.sin_cos();
        [c * self.chord[0] - s * self.chord[1], s * self.chord[0] + c * self.chord[1]]
    }
}

/// A step's `(h/R, eta)` and its Jacobian in `(a, b)`, from one evaluation of the closed forms on
/// dual numbers.
#[derive(Clone, Copy, Debug)]
pub struct Linearization {
    /// The step at `(a, b)`.
    pub step: PolygonStep<f64>,
    /// Rows `h/R` and `eta`, columns `a` and `b`.
    pub jacobian: Matrix2<f64>,
}

/// The closed form `step` at `(a, b)` and its Jacobian by forward-mode differentiation.
pub fn linearize(step: impl Fn(Dual2, Dual2) -> PolygonStep<Dual2>, a: f64, b: f64) -> Linearization {
    let s = step(Dual2::variable(a, 0), Dual2::variable(b, 1));
    let length = s.length();
    Linearization {
        step: PolygonStep { chord: [s.chord[0].re, s.chord[1].re], eta: s.eta.re },
        jacobian: Matrix2::new(length.eps[0], length.eps[1], s.eta.eps[0], s.eta.eps[1]),
    }
}

/// The development of a polygon step on the plane (module doc): its sides in order, each a segment
/// of its arc's angle (times `R`), and after each side the signed exterior angle by which the plane
/// direction turns there (positive: left); the last turn is the one at the pole, into the next step.
#[derive(Clone, Debug, PartialEq)]
pub struct Development {
    /// The sides' arc angles, in order from the pole.
    pub sides: Vec<f64>,
    /// The signed turn after each side.
    pub turns: Vec<f64>,
}

impl Development {
    /// The plane direction of every side for a step at heading `theta`.
    pub fn headings(&self, theta: f64) -> Vec<f64> {
        let mut heading = theta;
        self.turns
            .iter()
            .map(|turn| {
                let h = heading;
                heading += turn;
                h
            })
            .collect()
    }

    /// The plane points of the vertices (divided by `R`), from the pole's at the origin to the
    /// step's end, for a step at heading `theta`.
    pub fn vertices(&self, theta: f64) -> Vec<[f64; 2]> {
        let mut points = vec![[0.0, 0.0]];
        let mut at = [0.0, 0.0];
        for (side, heading) in self.sides.iter().zip(self.headings(theta)) {
            let (s, c) = heading.sin_cos();
            at = [at[0] + side * c, at[1] + side * s];
            points.push(at);
        }
        points
    }

    /// The step's displacement `P0 P1 / R` at heading `theta`.
    pub fn chord(&self, theta: f64) -> [f64; 2] {
        *self.vertices(theta).last().expect("a development has a start")
    }

    /// The plane direction's total turn over the step, from its first side to the next step's
    /// first: the sum of the exterior angles, `2 pi sense - eta` (module doc).
    pub fn total_turn(&self) -> f64 {
        self.turns.iter().sum()
    }
}

/// The unit body point at polar angle `polar` from the south pole and heading `heading`:
/// `(sin g cos l, sin g sin l, -cos g)`.
pub fn pole_point(polar: f64, heading: f64) -> [f64; 3] {
    let (sg, cg) = polar.sin_cos();
    let (sl, cl) = heading.sin_cos();
    [sg * cl, sg * sl, -cg]
}

/// The polar angle of a body point (of any length) from the south pole, `acos(-z / |p|)`, computed
/// as an angle of `(hypot(x, y), -z)` so that it keeps its precision near the pole.
pub fn polar_angle_of(p: &[f64; 3]) -> f64 {
    p[0].hypot(p[1]).atan2(-p[2])
}

fn dot(p: &[f64; 3], q: &[f64; 3]) -> f64 {
    p[0] * q[0] + p[1] * q[1] + p[2] * q[2]
}

fn cross(p: &[f64; 3], q: &[f64; 3]) -> [f64; 3] {
    [p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]]
}

fn norm(p: &[f64; 3]) -> f64 {
    dot(p, p).sqrt()
}

fn scaled(p: &[f64; 3], k: f64) -> [f64; 3] {
    [p[0] * k, p[1] * k, p[2] * k]
}

/// `alpha p + beta q`.
fn combine(alpha: f64, p: &[f64; 3], beta: f64, q: &[f64; 3]) -> [f64; 3] {
    [alpha * p[0] + beta * q[0], alpha * p[1] + beta * q[1], alpha * p[2] + beta * q[2]]
}

/// The unit tangent at the unit point `p` of the great circle towards `q` (not `+-p`).
fn tangent_towards(p: &[f64; 3], q: &[f64; 3]) -> [f64; 3] {
    let t = combine(1.0, q, -dot(p, q), p);
    scaled(&t, 1.0 / norm(&t))
}

/// Walks from the unit point `p` with unit tangent `t` along the great circle by the angle `angle`:
/// the point and the tangent there.
pub fn walk(p: &[f64; 3], t: &[f64; 3], angle: f64) -> ([f64; 3], [f64; 3]) {
    let (s, c) = angle.sin_cos();
    (combine(c, p, s, t), combine(-s, p, c, t))
}

/// The unit tangent `t` at the unit point `p` turned left by `angle` (counter-clockwise about the
/// inward normal `-p`, the sense of the headings at the pole).
pub fn turn_left(p: &[f64; 3], t: &[f64; 3], angle: f64) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    let normal = cross(&scaled(p, -1.0), t);
    combine(c, t, s, &normal)
}

/// The signed solid angle of the spherical triangle of the unit vectors `p`, `q`, `r`, positive when
/// `p, q, r` run counter-clockwise seen from inside (the sense of the headings at the pole), by the
/// formula of Van Oosterom and Strackee: `tan(Omega / 2) = -p.(q x r) / (1 + p.q + q.r + r.p)`.
pub fn triangle_solid_angle(p: &[f64; 3], q: &[f64; 3], r: &[f64; 3]) -> f64 {
    let denominator = 1.0 + dot(p, q) + dot(q, r) + dot(r, p);
    -2.0 * dot(p, &cross(q, r)).atan2(denominator)
}

/// The angle `chi` of the unit tangent `t` at the unit body point `c` from the chart's
/// `e_u = c_u / cos v_o`, towards `e_v = c_v` ([`geodesic`](crate::geodesic)'s module doc), with the
/// Cartesian `c_u = (z, 0, -x)` and `c_v = (-x y / rho, rho, -z y / rho)`, `rho = hypot(x, z)`.
fn chart_angle(c: &[f64; 3], t: &[f64; 3]) -> f64 {
    let [x, y, z] = *c;
    let rho = x.hypot(z);
    let along_u = (t[0] * z - t[2] * x) / rho;
    let along_v = (-t[0] * x * y - t[2] * z * y) / rho + t[1] * rho;
    along_v.atan2(along_u)
}

/// A great-circle arc on the unit sphere: from the unit point `from` along the unit tangent
/// `direction`, over the angle `angle` (below `pi`). Its body curve on a sphere of radius `R` is
/// [`ArcCurve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc {
    /// The start, a unit vector.
    pub from: [f64; 3],
    /// The unit tangent at the start.
    pub direction: [f64; 3],
    /// The arc's angle, its length on the unit sphere.
    pub angle: f64,
}

impl Arc {
    /// The shorter arc between two unit points, or `None` where it is not defined (equal or
    /// antipodal points, or points that are not finite).
    pub fn between(from: &[f64; 3], to: &[f64; 3]) -> Option<Arc> {
        let angle = norm(&cross(from, to)).atan2(dot(from, to));
        let valid = angle > 1e-15 && angle < PI - 1e-12 && from.iter().chain(to).all(|x| x.is_finite());
        valid.then(|| Arc { from: *from, direction: tangent_towards(from, to), angle })
    }

    /// The unit point at the arc angle `phi` from the start.
    pub fn point(&self, phi: f64) -> [f64; 3] {
        walk(&self.from, &self.direction, phi).0
    }

    /// The arc's end.
    pub fn to(&self) -> [f64; 3] {
        self.point(self.angle)
    }

    /// The largest polar angle of a point of the arc (module doc, "The polar extent"): at an end,
    /// or at `phi* = atan2(q_z, p_z)` if that lies inside the arc.
    pub fn max_polar_angle(&self) -> f64 {
        let ends = polar_angle_of(&self.from).max(polar_angle_of(&self.to()));
        let highest = self.direction[2].atan2(self.from[2]).rem_euclid(2.0 * PI);
        if highest > 0.0 && highest < self.angle {
            ends.max(polar_angle_of(&self.point(highest)))
        } else {
            ends
        }
    }

    /// The arc as a body curve on the sphere of radius `radius`, `phi` in `[0, angle]`.
    pub fn curve(&self, radius: f64) -> ArcCurve {
        ArcCurve { arc: *self, radius }
    }
}

/// The body curve of an [`Arc`] on the sphere of radius `R`:
/// `c(phi) = R (cos(phi) p + sin(phi) q)`, `c_phi = R (-sin(phi) p + cos(phi) q)`.
#[derive(Clone, Copy, Debug)]
pub struct ArcCurve {
    arc: Arc,
    radius: f64,
}

impl<T: Real> BodyCurve<T> for ArcCurve {
    #[inline(always)]
    fn at(&self, angle: &HalfAngle<T>) -> CurvePoint<T> {
        let (sin, cos) = (angle.sin_full(), angle.cos_full());
        let (p, q, r) = (self.arc.from, self.arc.direction, self.radius);
        let at = |k: usize| cos * (r * p[k]) + sin * (r * q[k]);
        let rate = |k: usize| cos * (r * q[k]) - sin * (r * p[k]);
        CurvePoint { point: [at(0), at(1), at(2)], tangent: [rate(0), rate(1), rate(2)] }
    }
}

/// A closed geodesic polygon on the unit sphere, its vertices in the order of traversal, the first
/// at the south pole: the body curve of a polygon step is its arcs, each from one vertex to the next
/// and the last back to the pole.
#[derive(Clone, Debug, PartialEq)]
pub struct GeodesicPolygon {
    /// The vertices, unit vectors; the first is the south pole `(0, 0, -1)`.
    pub vertices: Vec<[f64; 3]>,
}

impl GeodesicPolygon {
    /// The arcs, in order; `None` if two consecutive vertices are equal or antipodal.
    pub fn arcs(&self) -> Option<Vec<Arc>> {
        let k = self.vertices.len();
        (0..k).map(|i| Arc::between(&self.vertices[i], &self.vertices[(i + 1) % k])).collect()
    }

    /// The length of the body curve on the unit sphere (times `R` on the body and on the plane).
    pub fn perimeter(&self) -> f64 {
        self.arcs().map_or(f64::NAN, |arcs| arcs.iter().map(|arc| arc.angle).sum())
    }

    /// The interior angle at every vertex, from the tangents towards its two neighbours.
    pub fn interior_angles(&self) -> Vec<f64> {
        let k = self.vertices.len();
        (0..k)
            .map(|i| {
                let v = &self.vertices[i];
                let back = tangent_towards(v, &self.vertices[(i + k - 1) % k]);
                let on = tangent_towards(v, &self.vertices[(i + 1) % k]);
                norm(&cross(&back, &on)).atan2(dot(&back, &on))
            })
            .collect()
    }

    /// `+1` if the polygon is traversed counter-clockwise seen from inside (left turns, as the
    /// headings at the pole count), else `-1`: the sign of the turn from the first arc's tangent at
    /// the pole to the last arc's.
    pub fn sense(&self) -> f64 {
        let (Some(first), Some(last)) = (self.vertices.get(1), self.vertices.last()) else { return f64::NAN };
        sense(first[0] * last[1] - first[1] * last[0])
    }

    /// The signed solid angle the polygon encloses, by Gauss-Bonnet:
    /// `sense (sum of the interior angles - (k - 2) pi)`.
    pub fn solid_angle(&self) -> f64 {
        let k = self.vertices.len() as f64;
        self.sense() * (self.interior_angles().iter().sum::<f64>() - (k - 2.0) * PI)
    }

    /// The largest polar angle of a point of the polygon's arcs ([`Arc::max_polar_angle`]).
    pub fn max_polar_angle(&self) -> f64 {
        self.arcs().map_or(f64::NAN, |arcs| arcs.iter().map(Arc::max_polar_angle).fold(0.0, f64::max))
    }

    /// The contact state at the arc angle `phi` from the pole along the body curve, rolled from the
    /// start state (the origin, `psi = 0`) on a sphere of radius `radius`, in closed form (module
    /// doc, "The contact state along the body curve"). `phi` in `[0, perimeter]` (to within 1e-12);
    /// `None` outside it,
    /// or for a polygon whose arcs are not defined or that leaves the chart (polar angle `pi / 2`).
    /// From another start state, [`crate::kinematics::PlaneState`]'s `after` carries it over.
    pub fn state_at(&self, radius: f64, phi: f64) -> Option<ContactState> {
        let arcs = self.arcs()?;
        let perimeter: f64 = arcs.iter().map(|arc| arc.angle).sum();
        // (within rounding of the ends: the last arc's end is the perimeter summed in another order)
        if !(phi >= -1e-12 && phi <= perimeter + 1e-12) {
            return None;
        }
        let phi = phi.clamp(0.0, perimeter);
        let pole = [0.0, 0.0, -1.0];
        let (mut plane, mut fan, mut start) = ([0.0, 0.0], 0.0, 0.0);
        for (k, arc) in arcs.iter().enumerate() {
            let local = phi - start;
            let last = k + 1 == arcs.len();
            let psi_at = |fan: f64, x: &[f64; 3]| {
                let (u_o, v_o) = chart_coordinates(&scaled(x, radius), radius);
                (fan + triangle_solid_angle(&pole, &arc.from, x) + twist(u_o, v_o), u_o, v_o)
            };
            let (psi_start, _, _) = psi_at(fan, &arc.from);
            let heading = PI - chart_angle(&arc.from, &arc.direction) - psi_start;
            let (sin, cos) = heading.sin_cos();
            if local <= arc.angle || last {
                let local = local.clamp(0.0, arc.angle);
                let x = arc.point(local);
                if polar_angle_of(&x) >= FRAC_PI_2 {
                    return None;
                }
                let (psi, u_o, v_o) = psi_at(fan, &x);
                let (u_a, v_a) = (radius * (plane[0] + local * cos), radius * (plane[1] + local * sin));
                return Some(ContactState { u_o, v_o, u_a, v_a, psi });
            }
            plane = [plane[0] + arc.angle * cos, plane[1] + arc.angle * sin];
            fan += triangle_solid_angle(&pole, &arc.from, &arc.to());
            start += arc.angle;
        }
        None
    }

    /// The body point (unit) at the arc angle `phi` from the pole along the body curve, `phi` in
    /// `[0, perimeter]` (clamped to the last arc's end beyond it).
    pub fn point(&self, phi: f64) -> [f64; 3] {
        let Some(arcs) = self.arcs() else { return [f64::NAN; 3] };
        let mut start = 0.0;
        for arc in &arcs {
            if phi < start + arc.angle {
                return arc.point(phi - start);
            }
            start += arc.angle;
        }
        arcs.last().map_or([f64::NAN; 3], |arc| arc.to())
    }
}

/// Why a polygon step family has no admissible shape for a required `(h/R, eta)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NoSolution {
    /// An argument is not a number or infinite.
    NotFinite,
    /// The polar limit admits no polygon (not positive, or NaN).
    NoPolarRoom,
    /// `eta = 0`: every polygon of the family encloses a positive solid angle.
    NoTurn,
    /// `|eta|` at or beyond the largest solid angle a polygon of the family encloses within the
    /// hemisphere and the polar limit.
    TurnTooLarge {
        /// The required `|eta|`.
        eta: f64,
        /// The supremum of `|eta|` under the limit.
        most: f64,
    },
    /// The root found misses the requirement by more than [`TOLERANCE`]: the shape lies within
    /// rounding of a degenerate edge of the family's region.
    Unresolved {
        /// The larger of the two residuals.
        residual: f64,
    },
    /// At this `eta`, `h/R` outside the range the family reaches within the limit.
    LengthOutOfRange {
        /// The required `h/R`.
        length: f64,
        /// The smallest `h/R` at this `eta`.
        lo: f64,
        /// The largest `h/R` at this `eta`.
        hi: f64,
    },
}

impl fmt::Display for NoSolution {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            NoSolution::NotFinite => write!(f, "h/R, eta and the polar limit must be finite numbers"),
            NoSolution::NoPolarRoom => write!(f, "a polar limit that is not positive admits no polygon"),
            NoSolution::NoTurn => write!(f, "eta = 0: every polygon encloses a positive solid angle, so it turns psi"),
            NoSolution::TurnTooLarge { eta, most } => {
                write!(f, "|eta| = {eta} is not below {most}, the largest solid angle of a polygon within the limit")
            }
            NoSolution::Unresolved { residual } => {
                write!(f, "the shape is within rounding of the edge of the region: it misses by {residual:e}")
            }
            NoSolution::LengthOutOfRange { length, lo, hi } => {
                write!(f, "h/R = {length} is outside [{lo}, {hi}], the range at this eta within the limit")
            }
        }
    }
}

impl std::error::Error for NoSolution {}

/// The range of `h/R` that a family's steps reach at one `eta` within a polar limit: the image of
/// the admissible region on the line of that `eta`, which decides (18) before any solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LengthRange {
    /// The smallest `h/R` (or its infimum, if `lo_open`).
    pub lo: f64,
    /// The largest `h/R` (or its supremum, if `hi_open`).
    pub hi: f64,
    /// Whether `lo` is only approached: it lies on the hemisphere's own (open) boundary.
    pub lo_open: bool,
    /// Whether `hi` is only approached.
    pub hi_open: bool,
}

impl LengthRange {
    /// Whether a step of the family reaches `length` (false for NaN).
    pub fn contains(&self, length: f64) -> bool {
        let above = if self.lo_open { length > self.lo } else { length >= self.lo };
        let below = if self.hi_open { length < self.hi } else { length <= self.hi };
        above && below
    }

    /// The reason a `length` outside the range has no step.
    pub(crate) fn refusal(&self, length: f64) -> NoSolution {
        NoSolution::LengthOutOfRange { length, lo: self.lo, hi: self.hi }
    }
}

/// A solved polygon step: its shape and its closed form.
#[derive(Clone, Copy, Debug)]
pub struct PolygonSolution {
    /// The shape parameter `a` (radians).
    pub a: f64,
    /// The shape parameter `b` (radians), signed by the sense.
    pub b: f64,
    /// The step at `(a, b)`.
    pub step: PolygonStep<f64>,
}

/// The effective polar limit: `min(max_polar_angle, pi / 2)`, and whether it is the hemisphere's
/// own (open) boundary. `Err` for a limit that admits no polygon.
pub(crate) fn polar_limit(max_polar_angle: f64) -> Result<(f64, bool), NoSolution> {
    if max_polar_angle.is_nan() || max_polar_angle <= 0.0 {
        return Err(NoSolution::NoPolarRoom);
    }
    Ok(if max_polar_angle >= FRAC_PI_2 { (FRAC_PI_2, true) } else { (max_polar_angle, false) })
}

/// The tolerance of a solve on both equations, `|h/R - length|` and `|eta - goal|`, as for the
/// paper's steps.
pub const TOLERANCE: f64 = 1e-12;

/// The root of a monotone `f` on `[lo, hi]` whose ends have the signs of `f_lo` and of `-f_lo`
/// (given, so that `f` is evaluated only inside, where a family's shapes may degenerate at the
/// ends), by bisection to adjacent doubles.
pub(crate) fn bisect(f: impl Fn(f64) -> f64, lo: f64, hi: f64, f_lo: f64) -> f64 {
    let (mut lo, mut hi) = (lo, hi);
    loop {
        let mid = 0.5 * (lo + hi);
        if !(lo < mid && mid < hi) {
            return mid;
        }
        let value = f(mid);
        if value == 0.0 {
            return mid;
        }
        if (value > 0.0) == (f_lo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
}

/// The solution `(a, b)` of a solve if its closed form meets `(length, eta)` to [`TOLERANCE`].
pub(crate) fn checked(a: f64, b: f64, step: PolygonStep<f64>, length: f64, eta: f64) -> Result<PolygonSolution, NoSolution> {
    let residual = (step.length() - length).abs().max((step.eta - eta).abs());
    if residual <= TOLERANCE {
        Ok(PolygonSolution { a, b, step })
    } else {
        Err(NoSolution::Unresolved { residual })
    }
}

/// The turn `Omega = |eta|` a solve of (12) asks for and the effective polar limit
/// ([`polar_limit`]), or why there is no polygon: the checks both families' solve curves open with.
pub(crate) fn required_turn(eta: f64, max_polar_angle: f64) -> Result<(f64, f64, bool), NoSolution> {
    if !eta.is_finite() {
        return Err(NoSolution::NotFinite);
    }
    let (limit, open) = polar_limit(max_polar_angle)?;
    if eta == 0.0 {
        return Err(NoSolution::NoTurn);
    }
    Ok((eta.abs(), limit, open))
}

/// The curve of (12) at one `eta` in a family's shape plane, on whose parameter `h/R` is monotone,
/// so that (18) has one root on it ([`SolveCurve::solve`]).
pub(crate) struct SolveCurve<S> {
    /// The parameter's interval.
    pub(crate) interval: (f64, f64),
    /// Whether `h/R` grows along the interval (else it falls).
    pub(crate) rising: bool,
    /// The range of `h/R` along the curve.
    pub(crate) range: LengthRange,
    /// The effective polar limit ([`polar_limit`]).
    pub(crate) limit: f64,
    /// The shape `(a, b)` at a parameter.
    pub(crate) shape_of: S,
    /// The family's closed form, without the admissibility check.
    pub(crate) step: fn(f64, f64) -> PolygonStep<f64>,
    /// The family's `admissible_within(a, b, max_polar_angle)`.
    pub(crate) admissible_within: fn(f64, f64, f64) -> bool,
}

impl<S: Fn(f64) -> (f64, f64)> SolveCurve<S> {
    /// `h/R` at the parameter `x`.
    pub(crate) fn h_of(&self, x: f64) -> f64 {
        let (a, b) = (self.shape_of)(x);
        (self.step)(a, b).length()
    }

    /// Solves (18), `h/R = length`, on the curve: `length` checked against its range, the root
    /// bisected to adjacent doubles, and the shape checked as admissible and against [`TOLERANCE`]
    /// on both equations (`eta` the turn the curve was built for).
    pub(crate) fn solve(&self, length: f64, eta: f64) -> Result<PolygonSolution, NoSolution> {
        if !self.range.contains(length) {
            return Err(self.range.refusal(length));
        }
        let (lo, hi) = self.interval;
        let h_lo = if self.rising { self.range.lo } else { self.range.hi }; // h at the interval's start
        let (a, b) = (self.shape_of)(bisect(|x| self.h_of(x) - length, lo, hi, h_lo - length));
        if !(self.admissible_within)(a, b, self.limit) {
            return Err(self.range.refusal(length)); // at the hemisphere's own (open) boundary
        }
        checked(a, b, (self.step)(a, b), length, eta)
    }
}

/// Solves (12) and (18) for `(length, eta)` on the curve that `curve` builds for `eta` (after the
/// check that both are finite), or why there is no polygon.
pub(crate) fn solve_on<S: Fn(f64) -> (f64, f64)>(
    length: f64,
    eta: f64,
    curve: impl FnOnce() -> Result<SolveCurve<S>, NoSolution>,
) -> Result<PolygonSolution, NoSolution> {
    if !(length.is_finite() && eta.is_finite()) {
        return Err(NoSolution::NotFinite);
    }
    curve()?.solve(length, eta)
}

/// The registry's view of a polygon family ([`crate::family::StepFamily`], implemented once for
/// every [`PolygonFamily`]): its closed forms on the unit sphere, where the shape `(a, b)` is the
/// pair of angles of the family's module doc. On the trait, as for every family, the shape is a pair
/// of lengths on the body: `R` times those angles.
///
/// # The step's `phi`
///
/// The step's `phi` in `[0, 4 pi]` runs along the arcs in proportion to their length: arc `i` of
/// angle `g_i` spans `4 pi g_i / L` of it (`L` the perimeter), so the body point moves at the same
/// speed `R L / (4 pi)` per unit of `phi` on every arc ([`PolygonPiece`]). Each arc is one smooth
/// piece: at a vertex the body curve has a corner, and the motion stops there (the time laws and
/// the fastest execution stop at every junction of two pieces).
pub trait PolygonFamily {
    /// The family's name, as Python spells it.
    const NAME: &'static str;
    /// The box of the angles `(a, b)` that a step map covers.
    const MAP_BOX: [[f64; 2]; 2];
    /// The relative half-width of the band around the image's boundary where only a solve can
    /// tell ([`crate::feasibility::Region::band`]).
    const BAND: f64;
    /// The polygon of the shape `(a, b)` at heading `theta`; `None` outside the admissible region.
    fn polygon(a: f64, b: f64, theta: f64) -> Option<GeodesicPolygon>;
    /// Whether the shape lies inside the lower hemisphere.
    fn admissible(a: f64, b: f64) -> bool;
    /// The polar extent of the shape.
    fn max_polar_angle(a: f64, b: f64) -> f64;
    /// The step's closed form; `None` outside the admissible region.
    fn step(a: f64, b: f64) -> Option<PolygonStep<f64>>;
    /// The step with its Jacobian in `(a, b)`; `None` outside the admissible region.
    fn linearization(a: f64, b: f64) -> Option<Linearization>;
    /// The range of `h/R` at the turn `eta` within the polar limit.
    fn length_range(eta: f64, max_polar_angle: f64) -> Result<LengthRange, NoSolution>;
    /// The supremum of `|eta|` within the polar limit.
    fn max_turn(max_polar_angle: f64) -> f64;
    /// Solves (12) and (18) for the shape.
    fn solve(length: f64, eta: f64, max_polar_angle: f64) -> Result<PolygonSolution, NoSolution>;
}

/// Declares a polygon family: the unit struct with its doc comment, and its [`PolygonFamily`]
/// delegating to the family module's closed forms, named in the order of the trait's functions.
macro_rules! polygon_family {
    ($(#[$doc:meta])* $family:ident = $name:literal, band $band:expr, map_box $map_box:expr,
     [$polygon:ident, $admissible:ident, $extent:ident, $step:ident, $linearization:ident, $range:ident, $turn:ident, $solve:ident]) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug)]
        pub struct $family;

        impl $crate::polygon::PolygonFamily for $family {
            const NAME: &'static str = $name;
            const MAP_BOX: [[f64; 2]; 2] = $map_box;
            const BAND: f64 = $band;

            fn polygon(a: f64, b: f64, theta: f64) -> Option<$crate::polygon::GeodesicPolygon> {
                $polygon(a, b, theta)
            }

            fn admissible(a: f64, b: f64) -> bool {
                $admissible(a, b)
            }

            fn max_polar_angle(a: f64, b: f64) -> f64 {
                $extent(a, b)
            }

            fn step(a: f64, b: f64) -> Option<$crate::polygon::PolygonStep<f64>> {
                $step(a, b)
            }

            fn linearization(a: f64, b: f64) -> Option<$crate::polygon::Linearization> {
                $linearization(a, b)
            }

            fn length_range(eta: f64, max_polar_angle: f64) -> Result<$crate::polygon::LengthRange, $crate::polygon::NoSolution> {
                $range(eta, max_polar_angle)
            }

            fn max_turn(max_polar_angle: f64) -> f64 {
                $turn(max_polar_angle)
            }

            fn solve(length: f64, eta: f64, max_polar_angle: f64) -> Result<$crate::polygon::PolygonSolution, $crate::polygon::NoSolution> {
                $solve(length, eta, max_polar_angle)
            }
        }
    };
}
pub(crate) use polygon_family;

/// One arc of a polygon step as a smooth piece of the step's `phi` (see [`PolygonFamily`], "The
/// step's `phi`"): at the piece's own `phi` the body point is the arc's at the arc angle
/// `scale phi`, `scale = L / (4 pi)`, turned by the step's heading.
#[derive(Clone, Copy, Debug)]
pub struct PolygonPiece {
    curve: ArcCurve,
    scale: f64,
    heading: Heading,
}

impl SmoothPiece for PolygonPiece {
    #[inline(always)]
    fn evaluate<T: Real>(&self, angle: &HalfAngle<T>) -> CurvePoint<T> {
        // A piece spans less than 2 pi of phi (an arc is shorter than half the perimeter).
        let on = self.curve.at(&HalfAngle::new(angle.phi() * self.scale));
        let tangent = on.tangent.map(|t| t * self.scale);
        self.heading.turn(CurvePoint { point: on.point, tangent })
    }
}

/// The smooth pieces of a polygon step on a body of radius `radius`, turned by `heading`, tiling
/// `[0, 4 pi]` in proportion to the arcs' lengths; for a polygon that is not defined, one piece of
/// NaN (its step is NaN, as outside any family's region).
pub fn polygon_segments(polygon: Option<GeodesicPolygon>, radius: f64, heading: Heading) -> Vec<Segment<PolygonPiece>> {
    let Some(arcs) = polygon.and_then(|p| p.arcs()) else {
        let nan = Arc { from: [f64::NAN; 3], direction: [f64::NAN; 3], angle: f64::NAN };
        return vec![Segment {
            start: 0.0,
            length: 4.0 * PI,
            piece: PolygonPiece { curve: nan.curve(radius), scale: f64::NAN, heading },
        }];
    };
    let perimeter: f64 = arcs.iter().map(|arc| arc.angle).sum();
    let scale = perimeter / (4.0 * PI);
    let mut start = 0.0;
    arcs.iter()
        .map(|arc| {
            let length = 4.0 * PI * (arc.angle / perimeter);
            let segment = Segment { start, length, piece: PolygonPiece { curve: arc.curve(radius), scale, heading } };
            start += length;
            segment
        })
        .collect()
}

/// The image of a polygon family's admissible region under a polar limit, from its closed-form
/// [`LengthRange`]s.
#[derive(Clone, Copy, Debug)]
pub struct PolygonImage {
    limit: f64,
    eta_max: f64,
    h_max: f64,
    band: f64,
    range: fn(f64, f64) -> Result<LengthRange, NoSolution>,
}

/// The `eta` at which [`PolygonImage::new`] samples the ranges for the largest `h/R`.
const H_MAX_SAMPLES: usize = 2048;

impl PolygonImage {
    /// The image of `F`'s region within `max_polar_angle`. Its largest `h/R` is the largest upper
    /// end of the ranges on a fine grid of `eta`, with a margin of 1 % for what lies between the
    /// nodes: a polygon's `h/R` need not be largest at small `eta` (a triangle's is below `|eta|`).
    pub fn new<F: PolygonFamily>(max_polar_angle: f64) -> PolygonImage {
        let eta_max = F::max_turn(max_polar_angle);
        let sampled = (1..H_MAX_SAMPLES)
            .filter_map(|i| F::length_range(eta_max * i as f64 / H_MAX_SAMPLES as f64, max_polar_angle).ok())
            .map(|range| range.hi)
            .fold(0.0, f64::max);
        PolygonImage { limit: max_polar_angle, eta_max, h_max: 1.01 * sampled, band: F::BAND, range: F::length_range }
    }
}

impl Region for PolygonImage {
    fn eta_max(&self) -> f64 {
        self.eta_max
    }

    fn band(&self, x: f64) -> f64 {
        self.band * (1.0 + x)
    }

    fn range_within(&self, eta: f64) -> Option<(f64, f64)> {
        (self.range)(eta, self.limit).ok().map(|range| (range.lo, range.hi))
    }

    fn h_max(&self) -> f64 {
        self.h_max
    }
}

impl<F: PolygonFamily> StepFamily for F {
    const NAME: &'static str = F::NAME;
    const CORNERS: bool = true;
    const MAP_BOX: [[f64; 2]; 2] = F::MAP_BOX;
    type Piece = PolygonPiece;
    type Image = PolygonImage;

    fn segments(a: f64, b: f64, radius: f64, heading: Heading) -> impl Iterator<Item = Segment<PolygonPiece>> {
        polygon_segments(F::polygon(a / radius, b / radius, 0.0), radius, heading).into_iter()
    }

    fn admissible(a: f64, b: f64, radius: f64) -> bool {
        F::admissible(a / radius, b / radius)
    }

    fn max_polar_angle(a: f64, b: f64, radius: f64) -> f64 {
        F::max_polar_angle(a / radius, b / radius)
    }

    fn linearize(a: f64, b: f64) -> Option<StepJacobian> {
        let lin = F::linearization(a, b)?;
        Some(StepJacobian { chord: Vector2::from(lin.step.chord), eta: lin.step.eta, jacobian: lin.jacobian })
    }

    fn image(max_polar_angle: f64) -> PolygonImage {
        PolygonImage::new::<F>(max_polar_angle)
    }

    fn solve(h: f64, eta: f64, max_polar_angle: f64) -> Option<Shape> {
        let sol = F::solve(h, eta, max_polar_angle).ok()?;
        Some(Shape { a: sol.a, b: sol.b, chord: Vector2::from(sol.step.chord), eta: sol.step.eta })
    }

    fn map(a: &[f64], b: &[f64], radius: f64, _steps: usize, _scheme: Scheme) -> Result<(Vec<f64>, Vec<f64>), TooLarge> {
        Ok(sweep(a, b, |a, b| F::step(a / radius, b / radius).map(|s| (radius * s.length(), s.eta))))
    }
}

/// The checks both families' tests run, on a [`checks::Family`]'s functions: each family's tests
/// keep only its shapes and its closed forms.
#[cfg(test)]
pub(crate) mod checks {
    use super::*;
    use crate::integration::{roll_romberg, PhiGrid};
    use crate::kinematics::PlaneState;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngSeed, TestCaseError};

    /// The plane state at every vertex of `polygon` rolled on a sphere of radius `radius` from
    /// `start`: RK4 of (40)-(42) along each arc (`steps` a multiple of 4 per radian of arc, at
    /// least 64 an arc), Romberg-combined; the state carries over at the vertices, where the body
    /// turns on the spot (module doc).
    pub(crate) fn roll_polygon(
        polygon: &GeodesicPolygon,
        radius: f64,
        start: PlaneState<f64>,
        steps: f64,
    ) -> Vec<PlaneState<f64>> {
        let mut states = vec![start];
        let mut state = start;
        for arc in polygon.arcs().expect("a valid polygon") {
            let n = (((arc.angle * steps) / 4.0).ceil() as usize).max(16) * 4;
            state = roll_romberg(&arc.curve(radius), &PhiGrid::new(0.0, arc.angle, n), radius, state);
            states.push(state);
        }
        states
    }

    /// A maneuver of `n` equal polygon steps planned by hand as (12)-(19) plan it: on the branches
    /// of (12) from the smallest `|eta|`, the first that `solve` meets; `theta` from the direction
    /// of `d^(0)` (14), (16)-(17) by [`crate::planner::composition`]; then all `n` steps rolled by
    /// RK4 of (40)-(42) along the arcs of `polygon(a, b, theta)`. Returns the distance of the end
    /// from the target (divided by `R`) and its `psi` error, or `None` if no `n <= 32` and branch
    /// has a step.
    pub(crate) fn plan_and_roll(
        solve: impl Fn(f64, f64) -> Option<(f64, f64, PolygonStep<f64>)>,
        polygon: impl Fn(f64, f64, f64) -> Option<GeodesicPolygon>,
        target: [f64; 2],
        psi_des: f64,
        radius: f64,
    ) -> Option<(usize, f64, f64)> {
        let distance = target[0].hypot(target[1]) / radius;
        for n in 1..=32usize {
            let mut branches: Vec<f64> = (-(n as i64)..=n as i64).map(|k| (psi_des + 2.0 * PI * k as f64) / n as f64).collect();
            branches.sort_by(|x, y| x.abs().total_cmp(&y.abs()));
            for eta in branches {
                let (gain, turn) = crate::planner::composition(n, eta);
                if gain.abs() < 1e-9 {
                    continue;
                }
                let Some((a, b, step)) = solve(distance / gain.abs(), eta) else { continue };
                let total = turn * nalgebra::Vector2::new(step.chord[0], step.chord[1]) * gain; // d^(0), (16)
                let theta = target[1].atan2(target[0]) - total.y.atan2(total.x); // (14)
                let polygon = polygon(a, b, theta)?;
                let mut state = PlaneState::origin();
                for _ in 0..n {
                    state = *roll_polygon(&polygon, radius, state, 1024.0).last()?;
                }
                let miss = (state.u_a - target[0]).hypot(state.v_a - target[1]) / radius;
                return Some((n, miss, (state.psi - n as f64 * eta).abs().max(angle_gap(state.psi, psi_des).abs())));
            }
        }
        None
    }

    /// The difference of two angles, wrapped to `(-pi, pi]`.
    pub(crate) fn angle_gap(x: f64, y: f64) -> f64 {
        let d = (x - y).rem_euclid(2.0 * PI);
        if d > PI {
            d - 2.0 * PI
        } else {
            d
        }
    }

    /// Any `f64`, with the awkward ones often (as in `fuzz_tests`).
    pub(crate) fn number() -> impl Strategy<Value = f64> {
        prop_oneof![
            3 => -2.0..2.0f64,
            2 => proptest::num::f64::ANY,
            1 => prop::sample::select(vec![0.0, -0.0, 5e-324, 1e-320, 1e-300, 1e300, f64::MAX, f64::MIN_POSITIVE,
                                           f64::INFINITY, f64::NEG_INFINITY, f64::NAN, FRAC_PI_2, PI, -PI, 1e-8]),
        ]
    }

    /// A fixed seed, as `fuzz_tests` does, so that CI runs the same cases every time.
    pub(crate) fn fuzz_config(cases: u32) -> Config {
        let defaults = Config::default();
        let rng_seed = match defaults.rng_seed {
            RngSeed::Random => RngSeed::Fixed(20_261_221),
            chosen => chosen,
        };
        Config { cases, failure_persistence: None, rng_seed, ..defaults }
    }

    /// A deterministic spread of numbers in `[0, 1)`: the fractional parts of `k` times the golden
    /// ratio's conjugate, offset by `seed`.
    pub(crate) fn spread(k: usize, seed: f64) -> f64 {
        (seed + k as f64 * 0.618_033_988_749_894_9).fract()
    }

    /// The states of `polygon` (the step at heading `theta`) rolled from the origin by
    /// [`roll_polygon`] on a sphere of radius `radius`, against the closed forms `step` and `development` of the shape `(a, b)`: the chord, `psi`
    /// (the turn `eta`), every vertex and side of the development, the next step's heading
    /// `theta - eta`, and the closed-form state at the end. Returns the worst chord, psi/heading,
    /// vertex and side errors.
    pub(crate) fn agrees_with_rk4(
        polygon: &GeodesicPolygon,
        step: &PolygonStep<f64>,
        development: &Development,
        radius: f64,
        theta: f64,
        (a, b): (f64, f64),
    ) -> [f64; 4] {
        let sides = development.sides.len();
        let mut worst = [0.0_f64; 4]; // chord, psi/heading, vertices, sides
        let states = roll_polygon(polygon, radius, PlaneState::origin(), 2048.0);
        let end = states[sides];
        let chord = step.chord_at(theta);
        let miss = (end.u_a / radius - chord[0]).hypot(end.v_a / radius - chord[1]);
        assert!(miss < 1e-10, "({a}, {b}, {theta}) R {radius}: chord {miss:e}");
        assert!((end.psi - step.eta).abs() < 1e-10, "({a}, {b}): psi {} vs eta {}", end.psi, step.eta);
        // The development: every vertex's plane point and every side's heading.
        let vertices = development.vertices(theta);
        let headings = development.headings(theta);
        for i in 0..sides {
            let (p, q) = (states[i], states[i + 1]);
            let v = vertices[i + 1];
            let gap = (q.u_a / radius - v[0]).hypot(q.v_a / radius - v[1]);
            let side = angle_gap((q.v_a - p.v_a).atan2(q.u_a - p.u_a), headings[i]).abs();
            assert!(gap < 1e-10 && side < 1e-10, "({a}, {b}) side {i}: {gap:e} {side:e}");
            worst[2] = worst[2].max(gap);
            worst[3] = worst[3].max(side);
        }
        // The heading change: the next step's first side runs at theta - eta.
        let next = roll_polygon(polygon, radius, end, 2048.0)[1];
        let heading = (next.v_a - end.v_a).atan2(next.u_a - end.u_a);
        let turn = angle_gap(heading, theta - step.eta).abs();
        assert!(turn < 1e-10, "({a}, {b}): next heading off by {turn:e}");
        assert!(angle_gap(development.total_turn(), -step.eta).abs() < 1e-13);
        // The polygon's closed-form state at its end is the step's.
        let closed = polygon.state_at(radius, polygon.perimeter()).unwrap();
        assert!((closed.u_a / radius - chord[0]).hypot(closed.v_a / radius - chord[1]) < 1e-12);
        assert!((closed.psi - step.eta).abs() < 1e-12);
        worst[0] = miss;
        worst[1] = (end.psi - step.eta).abs().max(turn);
        worst
    }

    /// (18) on every branch of (12) for `n` equal steps: `eta = (psi_des + 2 pi k) / n` and
    /// `h/R = (h_des/R) |sin(eta / 2) / sin(n eta / 2)|`, where `|sin(n eta / 2)| = |sin(psi_des / 2)|`.
    pub(crate) fn requirements(distance: f64, psi_des: f64, n: usize) -> Vec<(f64, f64)> {
        let n_f = n as f64;
        (-(n as i64)..=n as i64)
            .map(|k| (psi_des + 2.0 * PI * k as f64) / n_f)
            .filter(|eta| (0.5 * n_f * eta).sin().abs() > 1e-9)
            .map(|eta| (distance * (0.5 * eta).sin().abs() / (0.5 * n_f * eta).sin().abs(), eta))
            .collect()
    }

    /// A family's public functions, for the checks they share.
    pub(crate) struct Family {
        /// The family's name in the tests' reports.
        pub name: &'static str,
        /// `step(a, b)`.
        pub step: fn(f64, f64) -> Option<PolygonStep<f64>>,
        /// The closed form without the admissibility check.
        pub shape: fn(f64, f64) -> PolygonStep<f64>,
        /// `linearization(a, b)`.
        pub linearization: fn(f64, f64) -> Option<Linearization>,
        /// `development(a, b)`.
        pub development: fn(f64, f64) -> Option<Development>,
        /// `polygon(a, b, theta)`.
        pub polygon: fn(f64, f64, f64) -> Option<GeodesicPolygon>,
        /// `admissible_within(a, b, max_polar_angle)`.
        pub admissible_within: fn(f64, f64, f64) -> bool,
        /// `solve(length, eta, max_polar_angle)`.
        pub solve: fn(f64, f64, f64) -> Result<PolygonSolution, NoSolution>,
    }

    impl Family {
        /// [`agrees_with_rk4`] at every shape, `R` cycling through 0.2, 1, 3 and `theta` spread
        /// by `theta_seed`; reports the worst errors.
        pub(crate) fn closed_forms_agree_with_rk4(&self, shapes: &[(f64, f64)], theta_seed: f64) {
            let mut worst = [0.0_f64; 4];
            for (k, &(a, b)) in shapes.iter().enumerate() {
                let radius = [0.2, 1.0, 3.0][k % 3];
                let theta = -3.0 + 6.0 * spread(k, theta_seed);
                let polygon = (self.polygon)(a, b, theta).unwrap();
                let (step, development) = ((self.step)(a, b).unwrap(), (self.development)(a, b).unwrap());
                let errors = agrees_with_rk4(&polygon, &step, &development, radius, theta, (a, b));
                (0..4).for_each(|i| worst[i] = worst[i].max(errors[i]));
            }
            eprintln!(
                "{} vs RK4: chord {:e}, psi/heading {:e}, vertices {:e}, sides {:e}",
                self.name, worst[0], worst[1], worst[2], worst[3]
            );
        }

        /// At every shape the closed form is its development's chord (to `chord_tolerance`) and its
        /// `eta` the solid angle of its polygon at `theta` (Gauss-Bonnet, to 1e-12), and `more`
        /// holds of the shape and its step; reports the worst Gauss-Bonnet gap.
        pub(crate) fn closed_form_is_the_development_and_gauss_bonnet(
            &self,
            shapes: &[(f64, f64)],
            theta: f64,
            chord_tolerance: impl Fn(&PolygonStep<f64>) -> f64,
            more: impl Fn((f64, f64), &PolygonStep<f64>),
        ) {
            let mut worst = 0.0_f64;
            for &(a, b) in shapes {
                let step = (self.step)(a, b).unwrap();
                let d = (self.development)(a, b).unwrap().chord(0.0);
                assert!((d[0] - step.chord[0]).hypot(d[1] - step.chord[1]) < chord_tolerance(&step), "({a}, {b})");
                // Gauss-Bonnet from the vertices alone: interior angles summed, less pi, signed by sense.
                let gauss_bonnet = (self.polygon)(a, b, theta).unwrap().solid_angle();
                assert!((step.eta - gauss_bonnet).abs() < 1e-12, "({a}, {b}): {} vs {gauss_bonnet}", step.eta);
                worst = worst.max((step.eta - gauss_bonnet).abs());
                more((a, b), &step);
            }
            eprintln!("{} eta vs Gauss-Bonnet: {worst:e}", self.name);
        }

        /// The Jacobian at `(a, b)` against central differences of width 1e-6 (1e-7 relative); a
        /// difference whose `step` is `None` is skipped.
        pub(crate) fn jacobian_matches_central_differences(
            &self,
            lin: &Linearization,
            step: impl Fn(f64, f64) -> Option<PolygonStep<f64>>,
            (a, b): (f64, f64),
        ) {
            let w = 1e-6;
            for k in 0..2 {
                let (da, db) = if k == 0 { (w, 0.0) } else { (0.0, w) };
                let (Some(p), Some(m)) = (step(a + da, b + db), step(a - da, b - db)) else { continue };
                let dh = (p.length() - m.length()) / (2.0 * w);
                let de = (p.eta - m.eta) / (2.0 * w);
                assert!((lin.jacobian[(0, k)] - dh).abs() < 1e-7 * (1.0 + dh.abs()), "{} ({a}, {b}) dh/d{k}", self.name);
                assert!((lin.jacobian[(1, k)] - de).abs() < 1e-7 * (1.0 + de.abs()), "{} ({a}, {b}) deta/d{k}", self.name);
            }
        }

        /// The solve refuses no turn, and lengths far outside the range at the `eta` of `shape`'s
        /// step (the range brackets its `h`), and every requirement of `bad`; returns that step's
        /// `(h/R, eta)`.
        pub(crate) fn refuses(&self, (a, b): (f64, f64), bad: &[(f64, f64, f64)]) -> (f64, f64) {
            let step = (self.step)(a, b).unwrap();
            let (h, eta) = (step.length(), step.eta);
            assert_eq!((self.solve)(h, 0.0, FRAC_PI_2).unwrap_err(), NoSolution::NoTurn);
            for length in [10.0, 1e-9, -1.0] {
                match (self.solve)(length, eta, FRAC_PI_2) {
                    Err(NoSolution::LengthOutOfRange { lo, hi, .. }) => assert!(lo < h && h < hi, "{lo} {hi}"),
                    other => panic!("{length}: {other:?}"),
                }
            }
            for &(h, eta, limit) in bad {
                assert!((self.solve)(h, eta, limit).is_err());
            }
            (h, eta)
        }

        /// The `range` at `eta` under `limit` holds the step of `(a, b)`, the solve succeeds at the
        /// two lengths `inside` and fails just outside both ends.
        pub(crate) fn range_is_the_image(
            &self,
            range: &LengthRange,
            step: &PolygonStep<f64>,
            limit: f64,
            inside: [f64; 2],
            (a, b): (f64, f64),
        ) {
            assert!(range.contains(step.length()), "({a}, {b}): {} not in {range:?}", step.length());
            for (length, inside) in [(inside[0], true), (inside[1], true), (range.lo - 1e-9, false), (range.hi + 1e-9, false)] {
                assert_eq!((self.solve)(length, step.eta, limit).is_ok(), inside, "({a}, {b}) at {length} of {range:?}");
            }
        }

        /// No `n <= 64` equal steps on any branch reach the paper's example (R = 0.2, target
        /// (0.2, 0.3), psi_des = pi / 6) in the hemisphere, and some `n <= 16` reach `distance`.
        pub(crate) fn misses_the_papers_example_and_reaches(&self, distance: f64) {
            let example = 0.2_f64.hypot(0.3) / 0.2;
            for n in 1..=64 {
                for (h, eta) in requirements(example, PI / 6.0, n) {
                    assert!((self.solve)(h, eta, FRAC_PI_2).is_err(), "n {n}, eta {eta}");
                }
            }
            let reached = (1..=16)
                .any(|n| requirements(distance, PI / 6.0, n).into_iter().any(|(h, eta)| (self.solve)(h, eta, FRAC_PI_2).is_ok()));
            assert!(reached);
        }

        /// [`plan_and_roll`] with the family's hemisphere solve and polygon.
        pub(crate) fn plan(&self, target: [f64; 2], psi_des: f64, radius: f64) -> Option<(usize, f64, f64)> {
            let solve = |h: f64, eta: f64| (self.solve)(h, eta, FRAC_PI_2).ok().map(|s| (s.a, s.b, s.step));
            plan_and_roll(solve, self.polygon, target, psi_des, radius)
        }

        /// The composition (13)-(19) takes a polygon step unchanged: for each `(target, psi_des, R)`,
        /// n steps rolled by RK4 land on the target with the requested psi (1e-10).
        pub(crate) fn lands_on_targets(&self, cases: &[([f64; 2], f64, f64)]) {
            for &(target, psi_des, radius) in cases {
                let (n, miss, psi) =
                    self.plan(target, psi_des, radius).unwrap_or_else(|| panic!("{target:?} {psi_des}: no plan"));
                eprintln!("{} plan to {target:?}, psi {psi_des}, R {radius}: n = {n}, miss {miss:e}, psi {psi:e}", self.name);
                assert!(miss < 1e-10 && psi < 1e-10, "{target:?}: n {n}, {miss:e} {psi:e}");
            }
        }

        /// Every function on any numbers returns, the solve within a second, and what the solve
        /// returns is admissible and meets `(length, eta)` to 1e-12.
        pub(crate) fn never_panics(
            &self,
            (a, b, theta): (f64, f64, f64),
            length: f64,
            eta: f64,
            limit: f64,
        ) -> Result<(), TestCaseError> {
            let _ = ((self.step)(a, b), (self.shape)(a, b), (self.linearization)(a, b));
            let _ = (self.development)(a, b).map(|d| d.chord(theta));
            if let Some(p) = (self.polygon)(a, b, theta) {
                let _ = (p.max_polar_angle(), p.solid_angle(), p.point(a), p.interior_angles(), p.state_at(theta, a));
            }
            let _ = (self.admissible_within)(a, b, limit);
            let clock = std::time::Instant::now();
            let solved = (self.solve)(length, eta, limit);
            prop_assert!(clock.elapsed() < std::time::Duration::from_secs(1), "the solve took {:?}", clock.elapsed());
            if let Ok(sol) = solved {
                prop_assert!((self.admissible_within)(sol.a, sol.b, limit));
                prop_assert!((sol.step.length() - length).abs() <= 1e-12 * (1.0 + length) && (sol.step.eta - eta).abs() <= 1e-12);
            }
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::checks::{fuzz_config, number};
    use super::*;
    use crate::integration::{roll_romberg, PhiGrid};
    use crate::kinematics::PlaneState;
    use proptest::prelude::*;

    #[test]
    fn tan_minus_angle_is_accurate_on_both_sides_of_the_switch() {
        for x in [1e-8_f64, 1e-3, 0.05, 0.099_999_999, 0.1, 0.3, -0.07, 1.2] {
            // The direct difference loses ~1e-16 / x^2 relative for small x; there, the series' head.
            let exact =
                if x.abs() < 0.01 { x.powi(3) / 3.0 + 2.0 * x.powi(5) / 15.0 + 17.0 * x.powi(7) / 315.0 } else { x.tan() - x };
            let series = tan_minus_angle(x);
            let tolerance = if x.abs() < 0.01 { 1e-15 * exact.abs() } else { 1e-15 * exact.abs() / x.abs().powi(2) };
            assert!((series - exact).abs() <= tolerance, "{x}: {series} vs {exact}");
        }
        assert!((tan_minus_angle(1e-5) / (1e-15 / 3.0) - 1.0).abs() < 1e-9);
        // Dual derivative: sec^2 x - 1 = tan^2 x.
        for x in [0.02, 0.4] {
            let d = tan_minus_angle(Dual2::variable(x, 0));
            assert!((d.eps[0] - x.tan().powi(2)).abs() < 1e-15);
        }
    }

    #[test]
    fn dual_inverse_trigonometry_has_the_right_derivatives() {
        let (y, x) = (0.3, -0.7);
        let r = Dual2::variable(y, 0).atan2(Dual2::variable(x, 1));
        assert!((r.re - y.atan2(x)).abs() < 1e-16);
        assert!((r.eps[0] - x / (x * x + y * y)).abs() < 1e-15 && (r.eps[1] + y / (x * x + y * y)).abs() < 1e-15);
        let s = Dual2::variable(0.4, 0).asin();
        assert!((s.eps[0] - 1.0 / (1.0 - 0.16_f64).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn arcs_walk_and_their_polar_extent_is_the_densely_sampled_one() {
        let points = [
            pole_point(0.3, 0.2),
            pole_point(1.2, -2.0),
            pole_point(1.4, 1.0),
            pole_point(1.5, 2.5),
            pole_point(0.9, -0.4),
            [0.0, 0.0, -1.0],
            pole_point(2.0, 0.5), // above the equator
        ];
        for p in &points {
            for q in &points {
                let Some(arc) = Arc::between(p, q) else { continue };
                let end = arc.to();
                assert!((0..3).all(|k| (end[k] - q[k]).abs() < 1e-14), "{p:?} {q:?}");
                let sampled =
                    (0..=20_000).map(|i| polar_angle_of(&arc.point(arc.angle * i as f64 / 20_000.0))).fold(0.0, f64::max);
                // Dense sampling can only undershoot an interior maximum, by ~(step)^2.
                let extent = arc.max_polar_angle();
                assert!(extent >= sampled - 1e-14 && extent - sampled < 1e-8, "{p:?} {q:?}: {extent} vs {sampled}");
                if polar_angle_of(p) < FRAC_PI_2 && polar_angle_of(q) < FRAC_PI_2 {
                    // Inside the lower hemisphere the maximum is at an end.
                    assert!((extent - polar_angle_of(p).max(polar_angle_of(q))).abs() < 1e-15);
                }
            }
        }
        assert!(Arc::between(&points[0], &points[0]).is_none());
        assert!(Arc::between(&[0.0, 0.0, -1.0], &[0.0, 0.0, 1.0]).is_none());
        assert!(Arc::between(&[f64::NAN, 0.0, -1.0], &points[1]).is_none());
    }

    /// Irregular convex polygons through the pole, both senses, one reaching near the equator.
    fn polygons() -> Vec<GeodesicPolygon> {
        let pole = [0.0, 0.0, -1.0];
        let mut out = Vec::new();
        for (polars, headings) in [
            (vec![0.4, 0.7, 0.5, 0.3], vec![0.2, 0.9, 1.6, 2.4]),
            (vec![1.2, 1.4, 1.0], vec![-0.5, 0.4, 1.9]),
            (vec![0.05, 0.08, 0.06], vec![3.0, 3.5, 4.4]),
            (vec![1.5, 1.5], vec![0.0, 2.8]),
        ] {
            for flip in [1.0, -1.0] {
                let mut vertices = vec![pole];
                vertices.extend(polars.iter().zip(&headings).map(|(&g, &l)| pole_point(g, flip * l)));
                out.push(GeodesicPolygon { vertices });
            }
        }
        out
    }

    #[test]
    fn the_closed_form_state_along_the_curve_is_rk4_of_3_to_5() {
        let mut worst = 0.0_f64;
        for (i, polygon) in polygons().iter().enumerate() {
            let radius = [0.2, 1.0, 3.0][i % 3];
            let arcs = polygon.arcs().unwrap();
            let (mut start, mut phi0): (PlaneState<f64>, f64) = (PlaneState::origin(), 0.0);
            for arc in &arcs {
                for frac in [0.25, 0.5, 1.0] {
                    let local = frac * arc.angle;
                    let n = ((local * 2048.0 / 4.0).ceil() as usize).max(16) * 4;
                    let rolled: PlaneState<f64> = roll_romberg(&arc.curve(radius), &PhiGrid::new(0.0, local, n), radius, start);
                    let closed = polygon.state_at(radius, phi0 + local).unwrap();
                    let miss =
                        ((rolled.u_a - closed.u_a).hypot(rolled.v_a - closed.v_a) / radius).max((rolled.psi - closed.psi).abs());
                    assert!(miss < 1e-10, "polygon {i} at {}: {rolled:?} vs {closed:?}", phi0 + local);
                    let body = closed.body(radius);
                    let on = arc.point(local);
                    assert!((0..3).all(|k| (body[k] - radius * on[k]).abs() < 1e-13));
                    worst = worst.max(miss);
                    if frac == 1.0 {
                        start = rolled;
                    }
                }
                phi0 += arc.angle;
            }
            // The end: psi is the enclosed solid angle, and the fan of triangles is Gauss-Bonnet.
            let end = polygon.state_at(radius, polygon.perimeter()).unwrap();
            assert!((end.psi - polygon.solid_angle()).abs() < 1e-12, "polygon {i}: {} vs {}", end.psi, polygon.solid_angle());
            assert!(end.u_o.abs() < 1e-12 && end.v_o.abs() < 1e-12);
            assert!(polygon.state_at(radius, -1e-9).is_none() && polygon.state_at(radius, polygon.perimeter() + 1e-9).is_none());
        }
        eprintln!("polygon state_at vs RK4: {worst:e}");
    }

    #[test]
    fn turning_left_at_the_pole_is_the_heading_convention() {
        let pole = [0.0, 0.0, -1.0];
        let t = turn_left(&pole, &[1.0, 0.0, 0.0], 0.25);
        assert!((t[0] - 0.25_f64.cos()).abs() < 1e-16 && (t[1] - 0.25_f64.sin()).abs() < 1e-16 && t[2] == 0.0);
    }

    #[test]
    fn a_flat_closed_development_has_no_chord() {
        // A square on the plane: four sides of 1, four left turns of pi / 2.
        let d = Development { sides: vec![1.0; 4], turns: vec![FRAC_PI_2; 4] };
        let c = d.chord(0.7);
        assert!(c[0].abs() < 1e-15 && c[1].abs() < 1e-15);
        assert!((d.total_turn() - 2.0 * PI).abs() < 1e-15);
        assert_eq!(d.headings(0.0), vec![0.0, FRAC_PI_2, PI, 3.0 * FRAC_PI_2]);
    }

    proptest! {
        #![proptest_config(fuzz_config(600))]

        #[test]
        fn polygons_never_panic(coordinates in prop::collection::vec(number(), 0..16), phi in number(), radius in number(),
                                turn in number()) {
            let clock = std::time::Instant::now();
            let vertices: Vec<[f64; 3]> = coordinates.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
            let polygon = GeodesicPolygon { vertices: vertices.clone() };
            let _ = (polygon.arcs(), polygon.perimeter(), polygon.interior_angles(), polygon.sense(), polygon.solid_angle());
            let _ = (polygon.max_polar_angle(), polygon.point(phi), polygon.state_at(radius, phi));
            for pair in vertices.windows(2) {
                if let Some(arc) = Arc::between(&pair[0], &pair[1]) {
                    let _ = (arc.point(phi), arc.to(), arc.max_polar_angle());
                }
                let _ = (walk(&pair[0], &pair[1], phi), turn_left(&pair[0], &pair[1], turn), polar_angle_of(&pair[0]));
            }
            if vertices.len() >= 3 {
                let _ = triangle_solid_angle(&vertices[0], &vertices[1], &vertices[2]);
            }
            let development = Development { sides: coordinates.clone(), turns: coordinates.iter().map(|x| x * turn).collect() };
            let _ = (development.chord(phi), development.total_turn());
            let _ = (tan_minus_angle(phi), tan_minus_angle(Dual2::variable(phi, 1)), pole_point(phi, turn));
            let _ = polar_limit(phi);
            prop_assert!(clock.elapsed() < std::time::Duration::from_secs(1));
        }
    }

    #[test]
    fn bisection_finds_the_root_of_a_monotone_function() {
        let root = bisect(|x| 0.3 - x * x, 0.0, 1.0, 0.3);
        assert!((root - 0.3_f64.sqrt()).abs() < 1e-16);
        let root = bisect(|x| x - 0.5, 0.0, 1.0, -0.5);
        assert_eq!(root, 0.5);
    }
}
