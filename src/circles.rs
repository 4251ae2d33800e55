//! The step family of two circles through the south pole (Section III-A): the body curve, the
//! movement step in closed form, (6)-(11), the solution of (12) and (18) for the radii `(a, b)`,
//! and the image of the admissible region.
//!
//! The image, closed form: with `s = sqrt(1 - (a/R)^2)`, (11) fixes `s_b - s_a = eta / 2 pi`, and
//! the limit `P` reads `s >= cos(P/2)` ([`circle_max_polar_angle`]). Along that segment both chords
//! (8) shrink as `s_a` grows while the cross term of (10) keeps the factor `cos(eta/2) > 0`, so `h`
//! falls monotonically and the segment's ends are the range's ends.

use crate::budget::TooLarge;
use crate::curves::{Heading, Segment, SmoothPiece};
use crate::family::{sweep, Shape, StepFamily, StepJacobian};
use crate::feasibility::Region;
use crate::integration::Scheme;
use crate::kinematics::{BodyCurve, CurvePoint, HalfAngle};
use crate::numbers::{Dual2, Real};
use nalgebra::{Matrix2, Rotation2, Vector2};
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};

/// The family: one step is a circle of radius `a` turning left on the plane (`sigma = +1`), then
/// one of radius `b` turning right (`sigma = -1`), both through the pole and tangent there to the
/// heading; `phi` in `[0, 2 pi]` is the first, `[2 pi, 4 pi]` the second at `phi - 2 pi`.
#[derive(Clone, Copy, Debug)]
pub struct CircleSteps;

impl StepFamily for CircleSteps {
    const NAME: &'static str = "circles";
    // The circles meet at the pole tangent to the heading.
    const CORNERS: bool = false;
    // The hemisphere limit of both radii.
    const MAP_BOX: [[f64; 2]; 2] = [[0.0, FRAC_1_SQRT_2], [0.0, FRAC_1_SQRT_2]];
    type Piece = Circle<f64>;
    type Image = CircleImage;

    fn segments(a: f64, b: f64, radius: f64, heading: Heading) -> impl Iterator<Item = Segment<Circle<f64>>> {
        [
            Segment { start: 0.0, length: 2.0 * PI, piece: Circle { a, sigma: 1.0, radius, heading } },
            Segment { start: 2.0 * PI, length: 2.0 * PI, piece: Circle { a: b, sigma: -1.0, radius, heading } },
        ]
        .into_iter()
    }

    fn admissible(a: f64, b: f64, radius: f64) -> bool {
        circle_admissible(a, radius) && circle_admissible(b, radius)
    }

    fn max_polar_angle(a: f64, b: f64, radius: f64) -> f64 {
        circle_max_polar_angle(a, radius).max(circle_max_polar_angle(b, radius))
    }

    fn linearize(a: f64, b: f64) -> Option<StepJacobian> {
        if !Self::admissible(a, b, 1.0) {
            return None;
        }
        let (chord, eta) = unit_circle_step(Dual2::variable(a, 0), Dual2::variable(b, 1));
        let h = (chord[0] * chord[0] + chord[1] * chord[1]).sqrt();
        Some(StepJacobian {
            chord: Vector2::new(chord[0].re, chord[1].re),
            eta: eta.re,
            jacobian: Matrix2::new(h.eps[0], h.eps[1], eta.eps[0], eta.eps[1]),
        })
    }

    fn image(max_polar_angle: f64) -> CircleImage {
        let floor = if max_polar_angle >= FRAC_PI_2 { FRAC_1_SQRT_2 } else { (max_polar_angle / 2.0).cos() };
        CircleImage { floor }
    }

    fn solve(h: f64, eta: f64, max_polar_angle: f64) -> Option<Shape> {
        let (a, b) = solve_radii(h, eta, 1.0, max_polar_angle)?;
        let step = circle_step(a, b, 1.0)?;
        Some(Shape { a, b, chord: step.chord, eta: step.eta })
    }

    fn map(a: &[f64], b: &[f64], radius: f64, _steps: usize, _scheme: Scheme) -> Result<(Vec<f64>, Vec<f64>), TooLarge> {
        Ok(circle_steps(a, b, radius))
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

impl SmoothPiece for Circle<f64> {
    #[inline(always)]
    fn evaluate<T: Real>(&self, angle: &HalfAngle<T>) -> CurvePoint<T> {
        Circle { a: T::from(self.a), sigma: self.sigma, radius: self.radius, heading: self.heading }.at(angle)
    }
}

/// A circle of radius `a` stays on the lower hemisphere iff `0 <= a < R / sqrt(2)`.
pub fn circle_admissible(a: f64, radius: f64) -> bool {
    (0.0..radius * FRAC_1_SQRT_2).contains(&a)
}

/// The largest polar angle (from the south pole) of a body point on a circle of radius `a`
/// through the pole: its far point `p0 + 2 a w` has `cos = 1 - 2 (a/R)^2`, so the angle is
/// `2 asin(a/R)`.
pub fn circle_max_polar_angle(a: f64, radius: f64) -> f64 {
    2.0 * (a / radius).clamp(-1.0, 1.0).asin()
}

/// On the lower hemisphere, and every body point within `max_polar_angle` of the south pole.
pub fn circle_admissible_within(a: f64, radius: f64, max_polar_angle: f64) -> bool {
    circle_admissible(a, radius) && circle_max_polar_angle(a, radius) <= max_polar_angle
}

/// The image of the two-circle region: the range of `h` follows in closed form from the least
/// `s = sqrt(1 - (a/R)^2)` that the limit allows.
#[derive(Clone, Copy, Debug)]
pub struct CircleImage {
    /// The least `s`, `cos(P/2)`.
    floor: f64,
}

impl Region for CircleImage {
    fn eta_max(&self) -> f64 {
        2.0 * PI * (1.0 - self.floor)
    }

    fn band(&self, x: f64) -> f64 {
        1e-12 * (1.0 + x)
    }

    fn range_within(&self, eta: f64) -> Option<(f64, f64)> {
        // s_b = s_a + eta / 2 pi; s_a runs from floor to 1 - eta / 2 pi (where b = 0).
        let shift = eta / (2.0 * PI);
        let radius = |s: f64| (1.0 - s * s).max(0.0).sqrt();
        let h = |s_a: f64| step_length(radius(s_a), radius(s_a + shift), 1.0);
        Some((h(1.0 - shift), h(self.floor)))
    }
}

/// (10)-(11) for every cell: `h(a, b)` (a length) and `eta(a, b)` of a two-circle step.
pub fn circle_steps(a: &[f64], b: &[f64], radius: f64) -> (Vec<f64>, Vec<f64>) {
    sweep(a, b, |a, b| circle_step(a, b, radius).map(|s| (s.chord.norm(), s.eta)))
}

/// `sqrt(1 - (a/R)^2)`, the cosine of the circle's angular radius seen from the sphere centre.
fn cos_angular_radius(a: f64, radius: f64) -> f64 {
    (1.0 - (a / radius).powi(2)).sqrt()
}

/// (6): radius of the plane arc traced while the body traces a circle of radius `a`.
pub fn plane_radius(a: f64, radius: f64) -> f64 {
    a / cos_angular_radius(a, radius)
}

/// (7): central angle of that plane arc.
pub fn central_angle(a: f64, radius: f64) -> f64 {
    2.0 * PI * cos_angular_radius(a, radius)
}

/// (8): chord of the plane arc, the displacement of the contact point.
pub fn circle_chord(a: f64, radius: f64) -> f64 {
    2.0 * plane_radius(a, radius) * (central_angle(a, radius) / 2.0).sin()
}

/// (9): change of the relative angle `psi` over one circle with `sigma = +1`.
pub fn circle_psi_change(a: f64, radius: f64) -> f64 {
    2.0 * PI * (1.0 - cos_angular_radius(a, radius))
}

/// The closed-form movement step of two circles: its plane displacement at `theta = 0` and its
/// change of `psi`.
#[derive(Clone, Copy, Debug)]
pub struct CircleStep {
    /// `P0 P1` in the frame of the step's first tangent (`theta = 0`); `|chord|` is (10).
    pub chord: Vector2<f64>,
    /// (11): `eta(a, b) = zeta(b) - zeta(a)`.
    pub eta: f64,
}

/// One movement step of two circles, radii `a` (left turn) then `b` (right turn). `None` unless
/// both circles lie on the lower hemisphere, `0 <= a, b < R / sqrt(2)`.
pub fn circle_step(a: f64, b: f64, radius: f64) -> Option<CircleStep> {
    if !(circle_admissible(a, radius) && circle_admissible(b, radius)) {
        return None;
    }
    let (zeta_a, zeta_b) = (central_angle(a, radius), central_angle(b, radius));
    let (r_a, r_b) = (plane_radius(a, radius), plane_radius(b, radius));
    // Arc a turns left by zeta(a); arc b then turns right by zeta(b) from heading zeta(a).
    let first = Vector2::new(zeta_a.sin(), 1.0 - zeta_a.cos()) * r_a;
    let second = Rotation2::new(zeta_a) * Vector2::new(zeta_b.sin(), zeta_b.cos() - 1.0) * r_b;
    Some(CircleStep { chord: first + second, eta: zeta_b - zeta_a })
}

/// [`circle_step`] on the unit sphere on any number type (dual numbers for its Jacobian): the
/// chord `(x, y)` and `eta`.
fn unit_circle_step<T: Real>(a: T, b: T) -> ([T; 2], T) {
    let s = |r: T| (-(r * r) + 1.0).sqrt(); // cos of the angular radius
    let (s_a, s_b) = (s(a), s(b));
    let (zeta_a, zeta_b) = (s_a * (2.0 * PI), s_b * (2.0 * PI)); // (7)
    let (r_a, r_b) = (a / s_a, b / s_b); // (6)
    let ((sin_a, cos_a), (sin_b, cos_b)) = (zeta_a.sin_cos(), zeta_b.sin_cos());
    let first = [sin_a * r_a, (-cos_a + 1.0) * r_a];
    let turned = [sin_b * r_b, (cos_b - 1.0) * r_b];
    let second = [cos_a * turned[0] - sin_a * turned[1], sin_a * turned[0] + cos_a * turned[1]];
    ([first[0] + second[0], first[1] + second[1]], zeta_b - zeta_a)
}

/// (10): `h(a, b)`, the length of the step's displacement, from the two chords (8).
pub fn step_length(a: f64, b: f64, radius: f64) -> f64 {
    let (h_a, h_b) = (circle_chord(a, radius), circle_chord(b, radius));
    let half = (central_angle(a, radius) - central_angle(b, radius)) / 2.0;
    (h_a * h_a + h_b * h_b + 2.0 * h_a * h_b * half.cos()).sqrt()
}

/// Solves (12) and (18), `eta(a, b) = eta` and `h(a, b) = h`, for radii on the lower hemisphere
/// whose circles keep within `max_polar_angle` of the south pole (`pi / 2`: no further limit),
/// that is `s >= cos(max_polar_angle / 2)`.
///
/// With `s = sqrt(1 - (a/R)^2)`, (11) reads `2 pi (s_a - s_b) = -eta`, a line in `(s_a, s_b)`, so
/// the system reduces to one equation in `s_a`. Its roots are bracketed on a fine scan and refined
/// by bisection to machine precision; of several roots the one with the smaller larger radius (the
/// smaller contact area) is returned.
pub fn solve_radii(h: f64, eta: f64, radius: f64, max_polar_angle: f64) -> Option<(f64, f64)> {
    if max_polar_angle.is_nan() || max_polar_angle <= 0.0 {
        return None; // no circle of positive radius keeps within a non-positive (or NaN) angle
    }
    let shift = eta / (2.0 * PI); // s_b = s_a + shift
    let floor = if max_polar_angle >= FRAC_PI_2 { FRAC_1_SQRT_2 } else { (max_polar_angle / 2.0).cos() };
    let lo = floor.max(floor - shift);
    let hi = 1.0_f64.min(1.0 - shift);
    if lo >= hi {
        return None;
    }
    let radius_of = |s: f64| radius * (1.0 - s * s).max(0.0).sqrt();
    let residual = |s_a: f64| step_length(radius_of(s_a), radius_of(s_a + shift), radius) - h;
    const SCAN: usize = 256;
    let nodes: Vec<f64> = (0..=SCAN).map(|i| lo + (hi - lo) * i as f64 / SCAN as f64).collect();
    let mut best: Option<(f64, f64)> = None;
    for pair in nodes.windows(2) {
        let (mut left, mut right) = (pair[0], pair[1]);
        let (mut f_left, f_right) = (residual(left), residual(right));
        let bracketed = f_left == 0.0 || f_left.signum() != f_right.signum();
        if bracketed && !(f_left.is_nan() || f_right.is_nan()) {
            while right - left > f64::EPSILON * right.abs() {
                let mid = 0.5 * (left + right);
                // Adjacent doubles: where the relative test cannot end it (ends near 0), stop.
                if !(left < mid && mid < right) {
                    break;
                }
                let f_mid = residual(mid);
                if f_mid.signum() == f_left.signum() && f_mid != 0.0 {
                    (left, f_left) = (mid, f_mid);
                } else {
                    right = mid;
                }
            }
            let s_a = 0.5 * (left + right);
            let (a, b) = (radius_of(s_a), radius_of(s_a + shift));
            let within = |r| circle_admissible_within(r, radius, max_polar_angle);
            let interior = a > 0.0 && b > 0.0 && within(a) && within(b);
            if interior && best.is_none_or(|(ba, bb)| a.max(b) < ba.max(bb)) {
                best = Some((a, b));
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::families::{Method, MovementStep};
    use crate::integration::{roll, PhiGrid};
    use crate::kinematics::PlaneState;

    fn roll_circle(a: f64, sigma: f64, radius: f64, start: PlaneState<f64>) -> PlaneState<f64> {
        let circle = Circle { a, sigma, radius, heading: Heading::new(0.0) };
        roll(&circle, &PhiGrid::new(0.0, 2.0 * PI, 4000), radius, start, |_, _| {})
    }

    #[test]
    fn one_integrated_circle_reproduces_6_to_9() {
        for (a, radius) in [(0.05, 0.2), (0.1, 0.2), (0.3, 1.0), (0.65, 1.0)] {
            let end = roll_circle(a, 1.0, radius, PlaneState::origin());
            assert!((end.u_a.hypot(end.v_a) - circle_chord(a, radius)).abs() < 1e-10, "h({a})");
            assert!((end.psi - circle_psi_change(a, radius)).abs() < 1e-10, "delta psi({a})");
            // The chord of a left-turning arc of radius r(a) and angle zeta(a) (6)-(7).
            let (r, zeta) = (plane_radius(a, radius), central_angle(a, radius));
            assert!((end.u_a - r * zeta.sin()).abs() < 1e-10);
            assert!((end.v_a - r * (1.0 - zeta.cos())).abs() < 1e-10);
        }
    }

    #[test]
    fn closed_form_step_matches_the_integrated_step() {
        for (a, b) in [(0.0846, 0.0751), (0.03, 0.12), (0.13, 0.01)] {
            let step = circle_step(a, b, 0.2).unwrap();
            let body = MovementStep { method: Method::Circles, a, b, radius: 0.2, theta: 0.0 };
            let end = body
                .segments()
                .iter()
                .fold(PlaneState::origin(), |s, seg| roll(&seg.piece, &PhiGrid::new(0.0, seg.length, 4000), 0.2, s, |_, _| {}));
            assert!((end.u_a - step.chord.x).abs() < 1e-10 && (end.v_a - step.chord.y).abs() < 1e-10);
            assert!((end.psi - step.eta).abs() < 1e-10);
            assert!((step.chord.norm() - step_length(a, b, 0.2)).abs() < 1e-14, "(10)");
        }
    }

    #[test]
    fn rolling_along_a_rational_plane_circle_returns_to_the_start() {
        // q = 5/4: plane circle of radius sqrt(q^2 - 1) = 3/4 = r(0.6); 5 body circles, 4 loops.
        let end = (0..5).fold(PlaneState::origin(), |s, _| roll_circle(0.6, 1.0, 1.0, s));
        assert!(end.u_a.abs() < 1e-10 && end.v_a.abs() < 1e-10, "{end:?}");
        assert!((end.psi - 2.0 * PI).abs() < 1e-10);
    }

    #[test]
    fn the_linearized_step_is_the_closed_form_with_its_derivatives() {
        for (a, b) in [(0.423, 0.375), (0.15, 0.6), (0.65, 0.05)] {
            let lin = CircleSteps::linearize(a, b).unwrap();
            let step = circle_step(a, b, 1.0).unwrap();
            assert!((lin.chord - step.chord).amax() < 1e-14 && (lin.eta - step.eta).abs() < 1e-14);
            let eps = 1e-6;
            for k in 0..2 {
                let at = |d: f64| {
                    let s = if k == 0 { circle_step(a + d, b, 1.0) } else { circle_step(a, b + d, 1.0) }.unwrap();
                    (s.chord.norm(), s.eta)
                };
                let ((h_p, e_p), (h_m, e_m)) = (at(eps), at(-eps));
                assert!((lin.jacobian[(0, k)] - (h_p - h_m) / (2.0 * eps)).abs() < 1e-8, "dh/d{k} at ({a}, {b})");
                assert!((lin.jacobian[(1, k)] - (e_p - e_m) / (2.0 * eps)).abs() < 1e-8, "deta/d{k} at ({a}, {b})");
            }
        }
        assert!(CircleSteps::linearize(0.8, 0.1).is_none(), "beyond the hemisphere");
    }

    #[test]
    fn solved_radii_meet_12_and_18() {
        for (h, eta) in [(0.4556, PI / 24.0), (0.2, -0.3), (1.5, 0.05)] {
            let (a, b) = solve_radii(h, eta, 1.0, FRAC_PI_2).unwrap();
            let step = circle_step(a, b, 1.0).unwrap();
            assert!((step.chord.norm() - h).abs() < 1e-13 && (step.eta - eta).abs() < 1e-13);
        }
        assert!(solve_radii(10.0, 0.1, 1.0, FRAC_PI_2).is_none(), "beyond the hemisphere limit");
        // Under a polar limit of 0.8 rad both radii stay below sin(0.4).
        let (a, b) = solve_radii(0.3, 0.05, 1.0, 0.8).unwrap();
        assert!(a <= 0.4_f64.sin() && b <= 0.4_f64.sin());
        assert!(solve_radii(1.0, 0.05, 1.0, 0.8).is_none(), "beyond the polar limit");
        // A non-positive or NaN limit admits no circle (a limit of -2 pi once made the scan's
        // nodes negative and the bisection endless).
        for limit in [0.0, -1.0, -2.0 * PI, -1e300, f64::NAN] {
            assert!(solve_radii(0.3, 0.05, 1.0, limit).is_none(), "{limit}");
        }
        assert!(solve_radii(f64::NAN, 0.05, 1.0, 0.8).is_none());
    }
    use crate::feasibility::checks::{uniform, LIMITS};
    use crate::feasibility::Verdict;

    #[test]
    fn every_admissible_circle_step_lies_in_the_image() {
        let mut u = uniform(11);
        for limit in LIMITS {
            let image = CircleSteps::image(limit);
            let top = (limit / 2.0).sin().min(FRAC_1_SQRT_2);
            for _ in 0..500 {
                let (a, b) = (top * u(), top * u());
                if !(circle_admissible_within(a, 1.0, limit) && circle_admissible_within(b, 1.0, limit)) {
                    continue;
                }
                let step = circle_step(a, b, 1.0).unwrap();
                assert_ne!(image.verdict(step.chord.norm(), step.eta), Verdict::Outside, "({a}, {b}) within {limit}");
            }
            // The range's ends are the steps at the segment's ends: b = 0, and a on the limit.
            let eta = 0.3 * image.eta_max();
            let (lo, hi) = image.range(eta).unwrap();
            let s = |r: f64| (1.0 - r * r).sqrt();
            // (11): s_b = s_a + eta / 2 pi.
            let b_of = |a: f64| (1.0 - (s(a) + eta / (2.0 * PI)).powi(2)).sqrt();
            let a_lo = (1.0 - (1.0 - eta / (2.0 * PI)).powi(2)).sqrt();
            let low = circle_step(a_lo, 0.0, 1.0).unwrap();
            assert!((low.chord.norm() - lo).abs() < 1e-12 && (low.eta - eta).abs() < 1e-12);
            let a_hi = top * (1.0 - 1e-15);
            let high = circle_step(a_hi, b_of(a_hi), 1.0).unwrap();
            assert!((high.chord.norm() - hi).abs() < 1e-9 && (high.eta - eta).abs() < 1e-9);
        }
    }
}
