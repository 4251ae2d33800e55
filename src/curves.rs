//! The body curves of a movement step: two circles through the south pole (Section III-A) and the
//! generalized Viviani curve (33)-(34) with its admissible region (35)-(37).
//!
//! Every curve starts at the south pole `p0 = (0, 0, -R)` and is turned about the body `z` axis by
//! the heading `theta` (CONVENTIONS.md: "The body curve of a plan").

use crate::integration::{best_step_table, PhiGrid, StepTable};
use crate::kinematics::{BodyCurve, CurvePoint, HalfAngle};
use crate::numbers::{Lanes, Real};
use std::f64::consts::PI;

/// A rotation about the body `z` axis by `theta`.
#[derive(Clone, Copy, Debug)]
pub struct Heading {
    cos: f64,
    sin: f64,
}

impl Heading {
    /// The rotation by `theta`.
    pub fn new(theta: f64) -> Self {
        let (sin, cos) = theta.sin_cos();
        Self { cos, sin }
    }

    #[inline(always)]
    fn apply<T: Real>(&self, v: [T; 3]) -> [T; 3] {
        [v[0] * self.cos - v[1] * self.sin, v[0] * self.sin + v[1] * self.cos, v[2]]
    }

    #[inline(always)]
    fn turn<T: Real>(&self, p: CurvePoint<T>) -> CurvePoint<T> {
        if self.sin == 0.0 && self.cos == 1.0 {
            return p; // theta = 0, as in every map: skip the multiplications by 1 and 0
        }
        CurvePoint { point: self.apply(p.point), tangent: self.apply(p.tangent) }
    }
}

/// One circle of radius `a` through the south pole, tangent there to the heading
/// `t = (cos theta, sin theta, 0)`, for `phi` in `[0, 2 pi]`:
/// `c(phi) = p0 + a w - a cos(phi) w + a sin(phi) t`, `w = sigma sqrt(1 - (a/R)^2) s + (a/R) z_hat`,
/// with `s` the left normal of `t`. `sigma = +1` turns left on the plane, `-1` right.
#[derive(Clone, Copy, Debug)]
pub struct Circle<T> {
    /// The circle's radius on the body, in `[0, R / sqrt(2))` for the lower hemisphere.
    pub a: T,
    /// `+1` for a circle that turns left on the plane, `-1` right.
    pub sigma: f64,
    /// Radius `R` of the body.
    pub radius: f64,
    /// The heading `theta` of the tangent at the pole.
    pub heading: Heading,
}

impl<T: Real> BodyCurve<T> for Circle<T> {
    #[inline(always)]
    fn at(&self, angle: &HalfAngle<T>) -> CurvePoint<T> {
        let k = self.a / self.radius;
        let w_s = (-(k * k) + 1.0).sqrt() * self.sigma;
        let (sin, cos) = (angle.sin_full(), angle.cos_full());
        let a = self.a;
        self.heading.turn(CurvePoint {
            point: [a * sin, a * w_s * (-cos + 1.0), a * k * (-cos + 1.0) - self.radius],
            tangent: [a * cos, a * w_s * sin, a * k * sin],
        })
    }
}

/// The generalized Viviani curve (33) with `d(phi) = a - b sin(phi/2)` (34), `phi` in `[0, 4 pi]`.
#[derive(Clone, Copy, Debug)]
pub struct Viviani<T> {
    /// The parameter `a` of `d(phi)` (34).
    pub a: T,
    /// The parameter `b` of `d(phi)` (34); 0 for the symmetric curve (33).
    pub b: T,
    /// Radius `R` of the body.
    pub radius: f64,
    /// The heading `theta` of the curve's first tangent line (14).
    pub heading: Heading,
}

impl<T: Real> BodyCurve<T> for Viviani<T> {
    #[inline(always)]
    fn at(&self, angle: &HalfAngle<T>) -> CurvePoint<T> {
        let r = self.radius;
        let (s, c) = (angle.sin, angle.cos);
        let (sin, cos) = (angle.sin_full(), angle.cos_full());
        let d = self.a - self.b * s; // (34)
        let dd = -(self.b * c * 0.5); // d'(phi): (33) is differentiated with d varying
        let root = (d * (-d + r)).sqrt(); // sqrt(d (R - d))
        let dm = d - r; // d - R
        self.heading.turn(CurvePoint {
            // (33)
            point: [root * s * 2.0, dm * sin, -d + dm * cos],
            tangent: [root * c + s * (-(d * 2.0) + r) * dd / root, dd * sin + dm * cos, dd * (cos - 1.0) - dm * sin],
        })
    }
}

/// (35)-(37): the generalized Viviani curve with parameters `(a, b)` on a sphere of radius `R` is
/// a well-defined figure eight. (35) keeps `R/2 < d(phi) < R`; (36)-(37) make the curvature at the
/// "west" (`phi = pi`) and "east" (`phi = 3 pi`) points face the centre.
pub fn viviani_admissible(a: f64, b: f64, radius: f64) -> bool {
    let (a, b) = (a / radius, b / radius);
    // (a sphere of radius > 0: a negative radius would make the region's image negative lengths)
    let eq35 = radius > 0.0 && 0.5 < a && a < 1.0 && b.abs() < 1.0 - a && b.abs() < a - 0.5;
    let eq36 = 3.0 * b + 2.0 * a - 4.0 * b * b - 6.0 * a * b - 2.0 * a * a > 0.0;
    let eq37 = 3.0 * b - 2.0 * a + 4.0 * b * b - 6.0 * a * b + 2.0 * a * a < 0.0;
    eq35 && eq36 && eq37
}

/// A circle of radius `a` stays on the lower hemisphere iff `0 <= a < R / sqrt(2)`.
pub fn circle_admissible(a: f64, radius: f64) -> bool {
    (0.0..radius * std::f64::consts::FRAC_1_SQRT_2).contains(&a)
}

/// The largest polar angle (from the south pole) of a body point on a circle of radius `a`
/// through the pole: its far point `p0 + 2 a w` has `cos = 1 - 2 (a/R)^2`, so the angle is
/// `2 asin(a/R)`.
pub fn circle_max_polar_angle(a: f64, radius: f64) -> f64 {
    2.0 * (a / radius).clamp(-1.0, 1.0).asin()
}

/// The largest polar angle of a body point on the Viviani curve `(a, b)`. By (33), `cos` of the
/// polar angle is `1 - (1 - d/R)(1 - cos phi)`; for `b >= 0` both factors are largest at
/// `phi = pi`, where `d = a - b` (for `b < 0` at `phi = 3 pi`, `d = a + b`), so the angle is
/// `acos(2 (a - |b|)/R - 1)`.
pub fn viviani_max_polar_angle(a: f64, b: f64, radius: f64) -> f64 {
    (2.0 * (a - b.abs()) / radius - 1.0).clamp(-1.0, 1.0).acos()
}

/// (35)-(37), and every body point within `max_polar_angle` of the south pole.
pub fn viviani_admissible_within(a: f64, b: f64, radius: f64, max_polar_angle: f64) -> bool {
    viviani_admissible(a, b, radius) && viviani_max_polar_angle(a, b, radius) <= max_polar_angle
}

/// On the lower hemisphere, and every body point within `max_polar_angle` of the south pole.
pub fn circle_admissible_within(a: f64, radius: f64, max_polar_angle: f64) -> bool {
    circle_admissible(a, radius) && circle_max_polar_angle(a, radius) <= max_polar_angle
}

/// The two ways of drawing a movement step on the body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// Two circles through the south pole, of radii `a` and `b` (6)-(11).
    Circles,
    /// The generalized Viviani curve (33)-(34).
    Viviani,
}

impl Method {
    /// The method's name, as Python spells it: "circles" or "viviani".
    pub fn name(self) -> &'static str {
        match self {
            Method::Circles => "circles",
            Method::Viviani => "viviani",
        }
    }

    /// The method of a name (see [`Method::name`]), or `None` for any other string.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "circles" => Some(Method::Circles),
            "viviani" => Some(Method::Viviani),
            _ => None,
        }
    }
}

/// One movement step drawn on the body: the shape `(a, b)` of `method` turned by `theta`.
/// Both methods are parameterized by `phi` in `[0, 4 pi]`; for circles `phi` in `[0, 2 pi]` is the
/// circle of radius `a` and `[2 pi, 4 pi]` the circle of radius `b` at `phi - 2 pi`.
#[derive(Clone, Copy, Debug)]
pub struct MovementStep {
    /// How the step is drawn.
    pub method: Method,
    /// The first circle's radius, or the parameter `a` of (34).
    pub a: f64,
    /// The second circle's radius, or the parameter `b` of (34).
    pub b: f64,
    /// Radius `R` of the body.
    pub radius: f64,
    /// The heading of the step on the body, the angle of the first tangent line (14).
    pub theta: f64,
}

/// A smooth piece of a movement step, over `phi` in `[start, start + length]` of the step.
#[derive(Clone, Copy, Debug)]
pub enum Piece {
    /// One of the two circles of a circle step.
    Circle(Circle<f64>),
    /// The whole Viviani curve of a step.
    Viviani(Viviani<f64>),
}

impl Piece {
    /// The same piece with its parameters carried into another number type.
    #[inline(always)]
    pub fn evaluate<T: Real>(&self, angle: &HalfAngle<T>) -> CurvePoint<T> {
        match *self {
            Piece::Circle(c) => Circle { a: T::from(c.a), sigma: c.sigma, radius: c.radius, heading: c.heading }.at(angle),
            Piece::Viviani(v) => Viviani { a: T::from(v.a), b: T::from(v.b), radius: v.radius, heading: v.heading }.at(angle),
        }
    }
}

/// A piece evaluated on [`Lanes`] of several points at once (a wrapper, so that rolling a
/// [`Piece`] on `f64` needs no type annotation).
#[derive(Clone, Copy, Debug)]
pub struct LanePiece<'a>(pub &'a Piece);

impl<const L: usize> BodyCurve<Lanes<L>> for LanePiece<'_> {
    #[inline(always)]
    fn at(&self, angle: &HalfAngle<Lanes<L>>) -> CurvePoint<Lanes<L>> {
        self.0.evaluate(angle)
    }
}

impl Piece {
    /// The step table of this piece on `grid` with `levels` levels, [`LANES`](crate::integration::LANES) points at a time
    /// ([`best_step_table`]).
    pub fn step_table(&self, grid: &PhiGrid, radius: f64, levels: usize) -> StepTable {
        best_step_table::<LanePiece<'_>>(&LanePiece(self), grid, radius, levels)
    }
}

impl BodyCurve<f64> for Piece {
    #[inline(always)]
    fn at(&self, angle: &HalfAngle<f64>) -> CurvePoint<f64> {
        self.evaluate(angle)
    }
}

/// A smooth piece and where it lies in the step's `phi`.
#[derive(Clone, Copy, Debug)]
pub struct Segment {
    /// The `phi` of the step where the piece starts.
    pub start: f64,
    /// The piece's span of `phi`.
    pub length: f64,
    /// The curve, parameterized by its own `phi` from 0.
    pub piece: Piece,
}

impl MovementStep {
    /// The smooth pieces of the step, in order; each is integrated on its own so that RK4 never
    /// steps across the speed jump where two circles meet.
    pub fn segments(&self) -> Vec<Segment> {
        let heading = Heading::new(self.theta);
        let radius = self.radius;
        match self.method {
            Method::Circles => vec![
                Segment { start: 0.0, length: 2.0 * PI, piece: Piece::Circle(Circle { a: self.a, sigma: 1.0, radius, heading }) },
                Segment {
                    start: 2.0 * PI,
                    length: 2.0 * PI,
                    piece: Piece::Circle(Circle { a: self.b, sigma: -1.0, radius, heading }),
                },
            ],
            Method::Viviani => vec![Segment {
                start: 0.0,
                length: 4.0 * PI,
                piece: Piece::Viviani(Viviani { a: self.a, b: self.b, radius, heading }),
            }],
        }
    }

    /// The segment holding the step's `phi` (in `[0, 4 pi]`) and the segment's own parameter there.
    pub fn locate(&self, phi: f64) -> (Segment, f64) {
        let segments = self.segments();
        let last = *segments.last().expect("a step has at least one segment");
        let segment = segments.into_iter().find(|s| phi < s.start + s.length).unwrap_or(last);
        (segment, phi - segment.start)
    }

    /// The body point of the step at its `phi`.
    pub fn point(&self, phi: f64) -> [f64; 3] {
        let (segment, local) = self.locate(phi);
        segment.piece.at(&HalfAngle::new(local)).point
    }

    /// The largest polar angle (from the south pole) of a body point of the step.
    pub fn max_polar_angle(&self) -> f64 {
        match self.method {
            Method::Circles => circle_max_polar_angle(self.a, self.radius).max(circle_max_polar_angle(self.b, self.radius)),
            Method::Viviani => viviani_max_polar_angle(self.a, self.b, self.radius),
        }
    }

    /// Whether the shape lies in the region where the method is defined.
    pub fn admissible(&self) -> bool {
        match self.method {
            Method::Circles => circle_admissible(self.a, self.radius) && circle_admissible(self.b, self.radius),
            Method::Viviani => viviani_admissible(self.a, self.b, self.radius),
        }
    }
}
