//! The circle-based movement step in closed form, (6)-(11), and the solution of (12) and (18) for
//! the radii `(a, b)`.

use crate::curves::{circle_admissible, circle_admissible_within};
use nalgebra::{Rotation2, Vector2};
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};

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
    use crate::curves::{Circle, Heading, Method, MovementStep};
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
}
