//! The geodesic-triangle movement step (the literature's spherical triangles, ref. 17 of the paper) in
//! closed form, and the solution of (12) and (18) for its shape `(a, b)`.
//!
//! The triangle is isosceles with its apex at the south pole: its legs are arcs of polar angle `a`,
//! the first leaving the pole at the heading `theta`, the second's far vertex at the heading
//! `theta + b`, `0 < |b| < pi`; the sign of `b` is the sense (`b > 0`: counter-clockwise seen from
//! inside, left turns). The motion runs out along the first leg to `V1`, across the base to `V2` and
//! back along the second leg, stopping at each vertex. Everything is on the unit sphere
//! ([`crate::polygon`]).
//!
//! # Closed forms
//!
//! The arc from the apex to the base's midpoint `M` splits the triangle into two right triangles
//! with the hypotenuse `a`, the angle `beta = |b| / 2` at the apex, the half base `x = c / 2` and
//! the base angle `B`. Napier's rules give
//! - the base: `sin x = sin a sin beta`;
//! - the base angle: `tan B = cot beta / cos a`, i.e. `(cos B, sin B) ~ (cos a sin beta, cos beta)`,
//!   and `cos B = tan x / tan a`; for `a < pi / 2`, `0 < B < pi / 2`.
//!
//! *Development* ([`crate::polygon`], "Development from (3)-(5)"): sides `a`, `c`, `a` with the
//! left turns (for `s = sign b = +1`) `pi - B`, `pi - B` and, at the pole into the next step,
//! `pi - |b|`. At `theta = 0` the sides run at the headings `0`, `s (pi - B)` and `-2 s B`, so
//! `P0 P1 / R = a (1, 0) + c (-cos B, s sin B) + a (cos 2B, -s sin 2B)`
//! `= (c - 2 a cos B) (-cos B, s sin B)`: the step moves along the base's plane direction, by
//! what the base exceeds the legs' projections onto it. The factor vanishes for a flat triangle
//! (the development closes) and is positive on the sphere. With `cos B = tan x / tan a`,
//! `2 a cos B - c = 2 (a (tan x - x) - x (tan a - a)) / tan a`, which keeps its relative precision
//! for small triangles, where `h ~ a^3`.
//!
//! *The turn* (Gauss-Bonnet): `Omega = |b| + 2 B - pi`, and `eta = s Omega`. The same area from two
//! sides `a` and the angle `|b|` between them, `tan(Omega / 2) = T sin|b| / (1 + T cos|b|)` with
//! `T = tan^2(a / 2)`, does not cancel for small triangles; it is the form used.
//!
//! *The heading change*: the turns sum to `s (3 pi - 2 B - |b|) = 2 pi s - eta`, so the next step's
//! first leg runs at `theta - eta` (mod `2 pi`), as for the paper's steps.
//!
//! # Admissible region and polar extent
//!
//! Every point of the triangle has a polar angle of at most `a` (the base's points are nearer the
//! pole than its ends: [`crate::polygon`], "The polar extent"), so the region is `0 < a < pi / 2`,
//! `0 < |b| < pi`, and `a <= max_polar_angle` under a limit.
//!
//! # The solve
//!
//! Solving the area formula for `T` at a given `Omega = |eta|`:
//! `tan^2(a / 2) = sin(Omega / 2) / sin(|b| - Omega / 2)`, which keeps `a < pi / 2` for
//! `Omega < |b| < pi`. (12) so fixes `a` as a function of `|b|`, and (18) becomes one equation in
//! `|b|`; on it `h` falls monotonically (checked densely by the tests), so its root, bisected to
//! adjacent doubles, is unique. In the hemisphere both ends of `Omega < |b| < pi` are degenerate
//! (`a -> pi / 2`), and `h` tends there to limits: at `|b| -> Omega` the legs reach the equator and
//! the base runs along it, `c -> Omega`, `B -> pi / 2`, so `h/R -> Omega`; at `|b| -> pi`,
//! `cos B -> cos(Omega / 2)` and `c -> pi`, so `h/R -> pi (1 - cos(Omega / 2)) = 2 pi sin^2(Omega / 4)`.
//! The range at `Omega` is the open interval between the two. Near its lower end the shape
//! approaches the corner `a = pi / 2`, `|b| = pi` of the region, where `eta` is discontinuous (the
//! degenerate triangle there encloses anything from 0 to `pi`): within ~1e-4 of the range's span
//! of it (1e-3 at `|eta| = 3`) the nearest shape in doubles misses `eta` by more than
//! [`TOLERANCE`](crate::polygon::TOLERANCE), and the solve says so ([`NoSolution::Unresolved`]). A polar limit `P` reads
//! `T <= tan^2(P / 2)`, that is `sin(|b| - Omega / 2) >= sin(Omega / 2) / tan^2(P / 2)`: a closed
//! interval of `|b|` with regular ends (`a = P` at both), empty beyond
//! `Omega = 2 asin(tan^2(P / 2))` (`pi` for the hemisphere).

use crate::polygon::{
    linearize, polar_limit, pole_point, polygon_family, required_turn, sense, solve_on, tan_minus_angle, Development,
    GeodesicPolygon, LengthRange, Linearization, NoSolution, PolygonSolution, PolygonStep, SolveCurve, Trig,
};
use std::f64::consts::{FRAC_PI_2, PI};

polygon_family! {
    /// The family (`method="triangle"`): on the body of radius `R`, the plan's `a` is `R` times the
    /// legs' polar angle and its `b` is `R` times the heading of `V2` from `V1` (so `a / R` and
    /// `b / R` are the angles of the module doc). The step's `phi` runs along the legs and the base
    /// in proportion to their length ([`PolygonFamily`](crate::polygon::PolygonFamily)). The
    /// image's band is wide: the solve leaves a sliver of the range's lower end unresolved (module doc, "The solve"), within ~1e-4
    /// of its span (1e-3 at `|eta| = 3`).
    TriangleSteps = "triangle", band 1e-3, map_box [[0.0, FRAC_PI_2], [-PI, PI]],
    [triangle_polygon, triangle_admissible, triangle_max_polar_angle, triangle_step, triangle_linearization,
     triangle_length_range, triangle_max_turn, solve_triangle]
}

/// `0 < a < pi / 2` and `0 < |b| < pi`: a triangle inside the lower hemisphere (false for NaN).
pub fn triangle_admissible(a: f64, b: f64) -> bool {
    a > 0.0 && a < FRAC_PI_2 && b != 0.0 && b.abs() < PI
}

/// The largest polar angle of a point of the triangle, its legs' `a` ([`crate::polygon`], "The
/// polar extent").
pub fn triangle_max_polar_angle(a: f64, _b: f64) -> f64 {
    a
}

/// Admissible, and every point within `max_polar_angle` of the south pole.
pub fn triangle_admissible_within(a: f64, b: f64, max_polar_angle: f64) -> bool {
    triangle_admissible(a, b) && triangle_max_polar_angle(a, b) <= max_polar_angle
}

/// The base `c`, the arc from `V1` to `V2`: `sin(c / 2) = sin a sin(|b| / 2)`.
pub fn base_length(a: f64, b: f64) -> f64 {
    2.0 * (a.sin() * (0.5 * b.abs()).sin()).asin()
}

/// The base angle `B` at `V1` and `V2`: `tan B = cot(|b| / 2) / cos a`.
pub fn base_angle(a: f64, b: f64) -> f64 {
    let (sin_beta, cos_beta) = (0.5 * b.abs()).sin_cos();
    cos_beta.atan2(a.cos() * sin_beta)
}

/// Below this leg `a` the factor `2 a cos B - c` is computed from `tan x - x` and `tan a - a`
/// (module doc); above it directly, as `asin` near 1 would make `tan x` inaccurate.
const SMALL_LEGS: f64 = 0.5;

/// The closed form of the step at `(a, b)` (module doc), on any [`Trig`] number; no admissibility
/// check ([`triangle_step`] checks).
pub fn triangle_shape<T: Trig>(a: T, b: T) -> PolygonStep<T> {
    let s = sense(b.re());
    let abs_b = b * s;
    let (sin_a, cos_a) = a.sin_cos();
    let (sin_beta, cos_beta) = (abs_b * 0.5).sin_cos();
    let x = (sin_a * sin_beta).asin(); // half the base
    let n = (cos_a * sin_beta * cos_a * sin_beta + cos_beta * cos_beta).sqrt();
    let (cos_b, sin_b) = (cos_a * sin_beta / n, cos_beta / n); // of the base angle B
                                                               // 2 a cos B - c; for small legs in the form that does not cancel (module doc).
    let factor = if a.re() < SMALL_LEGS {
        (a * tan_minus_angle(x) - x * tan_minus_angle(a)) * 2.0 / (sin_a / cos_a)
    } else {
        (a * cos_b - x) * 2.0
    };
    let (sh, ch) = (a * 0.5).sin_cos();
    let t = sh * sh / (ch * ch); // tan^2(a / 2)
    let (sin_ab, cos_ab) = abs_b.sin_cos();
    let omega = (t * sin_ab).atan2(t * cos_ab + 1.0) * 2.0;
    PolygonStep { chord: [factor * cos_b, -(factor * sin_b * s)], eta: omega * s }
}

/// One triangle step, `None` unless [`triangle_admissible`].
pub fn triangle_step(a: f64, b: f64) -> Option<PolygonStep<f64>> {
    triangle_admissible(a, b).then(|| triangle_shape(a, b))
}

/// The step and the Jacobian of `(h/R, eta)` in `(a, b)`, by dual numbers through the closed form;
/// `None` unless [`triangle_admissible`].
pub fn triangle_linearization(a: f64, b: f64) -> Option<Linearization> {
    triangle_admissible(a, b).then(|| linearize(triangle_shape, a, b))
}

/// The development of the step on the plane: sides `a`, `c`, `a`, turns `s (pi - B)`, `s (pi - B)`,
/// `s (pi - |b|)`; `None` unless [`triangle_admissible`].
pub fn triangle_development(a: f64, b: f64) -> Option<Development> {
    triangle_admissible(a, b).then(|| {
        let (s, big_b) = (sense(b), base_angle(a, b));
        Development { sides: vec![a, base_length(a, b), a], turns: vec![s * (PI - big_b), s * (PI - big_b), s * (PI - b.abs())] }
    })
}

/// The body curve of the step at heading `theta`: the pole, `V1` at `(a, theta)` and `V2` at
/// `(a, theta + b)`; `None` unless [`triangle_admissible`] and `theta` is finite.
pub fn triangle_polygon(a: f64, b: f64, theta: f64) -> Option<GeodesicPolygon> {
    (triangle_admissible(a, b) && theta.is_finite())
        .then(|| GeodesicPolygon { vertices: vec![[0.0, 0.0, -1.0], pole_point(a, theta), pole_point(a, theta + b)] })
}

/// The supremum of `|eta|` over the triangles within `max_polar_angle` of the south pole: `pi` in
/// the hemisphere, else `2 asin(tan^2(P / 2))` (module doc); 0 for a limit that admits none.
pub fn triangle_max_turn(max_polar_angle: f64) -> f64 {
    match polar_limit(max_polar_angle) {
        Ok((_, true)) => PI,
        Ok((limit, false)) => 2.0 * (0.5 * limit).tan().powi(2).min(1.0).asin(),
        Err(_) => 0.0,
    }
}

/// The curve of (12) at one `eta` in the shape plane, parameterized by `|b|` in `[lo, hi]`, with
/// the range of `h/R` along it (module doc, "The solve").
fn solve_curve(eta: f64, max_polar_angle: f64) -> Result<SolveCurve<impl Fn(f64) -> (f64, f64)>, NoSolution> {
    let (omega, limit, open) = required_turn(eta, max_polar_angle)?;
    let t_max = (0.5 * limit).tan().powi(2);
    let most = triangle_max_turn(max_polar_angle);
    let q = (0.5 * omega).sin() / t_max; // sin(|b| - Omega / 2) >= q
    if omega >= most || q > 1.0 {
        return Err(NoSolution::TurnTooLarge { eta: omega, most });
    }
    let arm = q.asin(); // Omega / 2 in the hemisphere
    let (lo, hi) = (0.5 * omega + arm, (PI + 0.5 * omega - arm).min(PI));
    let s = sense(eta);
    // (12): tan^2(a / 2) = sin(Omega / 2) / sin(|b| - Omega / 2).
    let shape_of = move |abs_b: f64| (2.0 * ((0.5 * omega).sin() / (abs_b - 0.5 * omega).sin()).sqrt().atan(), s * abs_b);
    let mut curve = SolveCurve {
        interval: (lo, hi),
        rising: false,
        range: LengthRange { lo: 0.0, hi: 0.0, lo_open: open, hi_open: open },
        limit,
        shape_of,
        step: triangle_shape,
        admissible_within: triangle_admissible_within,
    };
    // h falls from |b| = lo to hi; in the hemisphere both ends are degenerate (a = pi / 2), with
    // the limits Omega and 2 pi sin^2(Omega / 4) (module doc).
    let (h_lo, h_hi) = if open { (omega, 2.0 * PI * (0.25 * omega).sin().powi(2)) } else { (curve.h_of(lo), curve.h_of(hi)) };
    curve.range.lo = h_hi;
    curve.range.hi = h_lo;
    Ok(curve)
}

/// The range of `h/R` of the triangles with the turn `eta` within `max_polar_angle` of the south
/// pole (`pi / 2` or more: the hemisphere, whose ends are open), or why there is none.
pub fn triangle_length_range(eta: f64, max_polar_angle: f64) -> Result<LengthRange, NoSolution> {
    solve_curve(eta, max_polar_angle).map(|curve| curve.range)
}

/// Solves (12) and (18), `h(a, b) / R = length` and `eta(a, b) = eta`, for an admissible triangle
/// within `max_polar_angle` of the south pole (`pi / 2` or more: the hemisphere), by the reduction
/// of the module doc; `b` takes the sign of `eta`. Where no admissible triangle meets the
/// requirement, the reason.
pub fn solve_triangle(length: f64, eta: f64, max_polar_angle: f64) -> Result<PolygonSolution, NoSolution> {
    solve_on(length, eta, || solve_curve(eta, max_polar_angle))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::polygon::checks::{fuzz_config, number, spread, Family};
    use proptest::prelude::*;

    const TRIANGLES: Family = Family {
        name: "triangle",
        step: triangle_step,
        shape: triangle_shape,
        linearization: triangle_linearization,
        development: triangle_development,
        polygon: triangle_polygon,
        admissible_within: triangle_admissible_within,
        solve: solve_triangle,
    };

    /// A spread of shapes over the region, both senses, near its edges too.
    fn shapes() -> Vec<(f64, f64)> {
        let mut out =
            vec![(0.3, 0.8), (1.2, -2.5), (0.05, 0.3), (1.5, 3.0), (0.7, -0.05), (1.0, 1.6), (0.01, -0.01), (1.55, -1.0)];
        out.extend((0..24).map(|k| {
            let a = 0.02 + 1.5 * spread(k, 0.1);
            let b = (0.02 + 3.1 * spread(k, 0.37)).min(3.12) * if k % 2 == 0 { 1.0 } else { -1.0 };
            (a, b)
        }));
        out
    }

    #[test]
    fn closed_forms_agree_with_rk4_of_3_to_5() {
        TRIANGLES.closed_forms_agree_with_rk4(&shapes(), 0.71);
    }

    #[test]
    fn closed_form_is_the_development_and_eta_is_the_enclosed_solid_angle() {
        let chord_tolerance = |step: &PolygonStep<f64>| 1e-14 + 1e-12 * step.length().max(1e-300);
        TRIANGLES.closed_form_is_the_development_and_gauss_bonnet(&shapes(), 0.4, chord_tolerance, |(a, b), step| {
            assert_eq!(step.eta.signum(), b.signum());
            // The two forms of the area agree, and so do the two of cos B.
            let omega = b.abs() + 2.0 * base_angle(a, b) - PI;
            assert!((omega - step.eta.abs()).abs() < 1e-13);
            let cos_b = (0.5 * base_length(a, b)).tan() / a.tan();
            assert!((cos_b - base_angle(a, b).cos()).abs() < 1e-12);
            // Both senses: mirror images with the same length.
            let mirror = triangle_step(a, -b).unwrap();
            assert!((mirror.length() - step.length()).abs() < 1e-15 && mirror.eta == -step.eta);
        });
    }

    #[test]
    fn small_triangles_keep_their_relative_precision() {
        // h ~ a^3, the difference of two lengths ~ a: the scaling law at tiny sizes.
        let ratio = |a: f64| triangle_step(a, 0.9).unwrap().length() / a.powi(3);
        let (r1, r2) = (ratio(1e-3), ratio(1e-6));
        // The flat limit: 2 a cos B - c -> (2 / 3) x (x^2 - a^2), x = a sin(b / 2).
        let (sin, cos) = 0.45_f64.sin_cos();
        let flat = 2.0 / 3.0 * sin * cos * cos;
        assert!((r1 - flat).abs() < 1e-5 * flat && (r2 - flat).abs() < 1e-10 * flat, "{r1} {r2} {flat}");
        assert!(triangle_step(1e-6, 0.9).unwrap().chord[0] < 0.0, "along the base, back towards the pole's side");
    }

    #[test]
    fn the_polar_extent_is_the_densely_sampled_one() {
        for (a, b) in shapes() {
            let polygon = triangle_polygon(a, b, 1.1).unwrap();
            let sampled = polygon
                .arcs()
                .unwrap()
                .iter()
                .flat_map(|arc| (0..=10_000).map(|i| crate::polygon::polar_angle_of(&arc.point(arc.angle * i as f64 / 10_000.0))))
                .fold(0.0, f64::max);
            let extent = triangle_max_polar_angle(a, b);
            assert!((extent - sampled).abs() < 1e-12 && (extent - polygon.max_polar_angle()).abs() < 1e-15, "({a}, {b})");
        }
    }

    #[test]
    fn the_jacobian_matches_central_differences() {
        for (a, b) in shapes().into_iter().filter(|(a, b)| *a > 0.05 && *a < 1.5 && b.abs() > 0.05 && b.abs() < 3.05) {
            let lin = triangle_linearization(a, b).unwrap();
            TRIANGLES.jacobian_matches_central_differences(&lin, |a, b| Some(triangle_step(a, b).unwrap()), (a, b));
            assert!((lin.step.length() - triangle_step(a, b).unwrap().length()).abs() < 1e-15);
        }
    }

    #[test]
    fn h_falls_along_the_solve_curve() {
        // The uniqueness claim of the module doc: at a fixed eta, h falls as |b| grows, between the
        // limits Omega and 2 pi sin^2(Omega / 4) of the degenerate ends.
        for omega in [1e-4_f64, 0.05, 0.4, 1.3, 2.5, 3.1] {
            let a_of = |abs_b: f64| 2.0 * ((0.5 * omega).sin() / (abs_b - 0.5 * omega).sin()).sqrt().atan();
            let mut last = f64::INFINITY;
            for i in 1..2000 {
                let abs_b = omega + (PI - omega) * i as f64 / 2000.0;
                let step = triangle_shape(a_of(abs_b), abs_b);
                assert!((step.eta - omega).abs() < 1e-10 * (1.0 + omega), "omega {omega} |b| {abs_b}: {}", step.eta);
                assert!(step.length() < last, "omega {omega} |b| {abs_b}");
                last = step.length();
            }
            let near = |abs_b: f64| triangle_shape(a_of(abs_b), abs_b).length();
            let (h_lo, h_hi) = (near(omega + 1e-9), near(PI - 1e-9));
            assert!((h_lo - omega).abs() < 1e-6 && (h_hi - 2.0 * PI * (0.25 * omega).sin().powi(2)).abs() < 1e-6, "{omega}");
        }
    }

    #[test]
    fn the_solve_recovers_shapes_from_their_steps() {
        let mut worst = 0.0_f64;
        for k in 0..400 {
            let a = 1e-3 + 1.55 * spread(k, 0.2);
            let b = (1e-3 + 3.13 * spread(k, 0.55)) * if k % 3 == 0 { -1.0 } else { 1.0 };
            let step = triangle_step(a, b).unwrap();
            let limit = if k % 4 == 0 { a + 0.01 } else { FRAC_PI_2 };
            let sol = solve_triangle(step.length(), step.eta, limit).unwrap_or_else(|e| panic!("({a}, {b}): {e}"));
            assert!((sol.a - a).abs() < 1e-9 && (sol.b - b).abs() < 1e-9, "({a}, {b}) -> ({}, {})", sol.a, sol.b);
            let residual = (sol.step.length() - step.length()).abs().max((sol.step.eta - step.eta).abs());
            assert!(residual < 1e-13, "({a}, {b}): {residual:e}");
            assert!(sol.a <= limit);
            worst = worst.max((sol.a - a).abs()).max((sol.b - b).abs());
        }
        eprintln!("triangle round trip: worst shape error {worst:e}");
    }

    #[test]
    fn the_solve_reports_why_there_is_no_triangle() {
        // No turn, too long and too short at this eta, and requirements that are not numbers.
        let bad = [(f64::NAN, 0.1, 1.0), (0.1, f64::INFINITY, 1.0), (0.1, 0.2, f64::NAN), (0.1, 0.2, -1.0), (0.1, 0.2, 0.0)];
        let (h, eta) = TRIANGLES.refuses((0.8, 1.0), &bad);
        assert!(matches!(solve_triangle(h, 3.2, FRAC_PI_2), Err(NoSolution::TurnTooLarge { .. })));
        assert!(matches!(solve_triangle(h, -PI, FRAC_PI_2), Err(NoSolution::TurnTooLarge { .. })));
        // Under a limit below a, this eta needs a larger triangle... or is beyond the limit's area.
        assert!(solve_triangle(h, eta, 0.75).is_err());
        assert!(solve_triangle(h, eta, 0.81).is_ok());
        assert!(matches!(solve_triangle(h, 2.0, 0.5), Err(NoSolution::TurnTooLarge { .. })));
        assert!(solve_triangle(0.1, 0.2, f64::INFINITY).is_ok_and(|s| s.a < FRAC_PI_2));
    }

    #[test]
    fn the_length_range_is_the_image_of_the_region() {
        for (k, (a, b)) in shapes().into_iter().enumerate() {
            let step = triangle_step(a, b).unwrap();
            let limit = if k % 2 == 0 { FRAC_PI_2 } else { a + 0.05 * spread(k, 0.3) };
            let range = triangle_length_range(step.eta, limit).unwrap();
            // Just inside both ends a solve succeeds, just outside it fails. (Nearer the lower end
            // in the hemisphere than ~1e-4 of the span, 1e-3 at |eta| = 3, the shape that doubles
            // can hold misses eta by more than the tolerance: Unresolved; module doc.)
            let span = range.hi - range.lo;
            let near = if range.lo_open { 1e-3 } else { 1e-9 };
            TRIANGLES.range_is_the_image(&range, &step, limit, [range.lo + near * span, range.hi - near * span], (a, b));
        }
        assert_eq!(triangle_max_turn(FRAC_PI_2), PI);
        assert!((triangle_max_turn(1.0) - 2.0 * 0.5_f64.tan().powi(2).asin()).abs() < 1e-15);
        assert_eq!(triangle_max_turn(f64::NAN), 0.0);
    }

    #[test]
    fn n_equal_steps_reach_less_than_pi_r_sin_half_psi_des() {
        // h/R < |eta| at every eta (the range's supremum), so by (16)-(18) n steps reach at most
        // |d| / R = (h/R) |sin(psi_des / 2) / sin(eta / 2)| < pi |sin(psi_des / 2)|.
        let mut sup = 0.0_f64;
        for i in 1..4000 {
            let omega = PI * i as f64 / 4000.0;
            let range = triangle_length_range(omega, FRAC_PI_2).unwrap();
            assert!(range.hi <= omega && range.hi_open);
            sup = sup.max(range.hi / (0.5 * omega).sin());
        }
        assert!(sup < PI);
        // The paper's example (R = 0.2, target (0.2, 0.3), psi_des = pi / 6) lies beyond it:
        // 1.80 > pi sin(pi / 12) = 0.81. No n and no branch has a triangle; a target within the
        // bound is reached on some branch.
        assert!(0.2_f64.hypot(0.3) / 0.2 > PI * (PI / 12.0).sin());
        TRIANGLES.misses_the_papers_example_and_reaches(0.5);
    }

    #[test]
    fn maneuvers_planned_by_12_to_19_land_on_their_targets() {
        let targets =
            [([0.05, 0.03], PI / 6.0, 0.2), ([-0.4, 0.9], 2.0, 1.0), ([1.0, -0.2], -1.0, 3.0), ([0.001, 0.002], 0.3, 0.2)];
        TRIANGLES.lands_on_targets(&targets);
    }

    #[test]
    fn the_admissible_region() {
        assert!(triangle_admissible(0.5, 1.0) && triangle_admissible(0.5, -3.1));
        for (a, b) in
            [(0.0, 1.0), (FRAC_PI_2, 1.0), (0.5, 0.0), (0.5, PI), (0.5, -PI), (f64::NAN, 1.0), (0.5, f64::NAN), (-0.1, 1.0)]
        {
            assert!(!triangle_admissible(a, b) && triangle_step(a, b).is_none(), "({a}, {b})");
        }
        assert!(triangle_admissible_within(0.5, 1.0, 0.5) && !triangle_admissible_within(0.5, 1.0, 0.49));
        assert!(!triangle_admissible_within(0.5, 1.0, f64::NAN));
    }

    proptest! {
        #![proptest_config(fuzz_config(600))]

        #[test]
        fn triangles_never_panic(a in number(), b in number(), theta in number(), length in number(), eta in number(), limit in number()) {
            TRIANGLES.never_panics((a, b, theta), length, eta, limit)?;
            let _ = (triangle_max_polar_angle(a, b), base_length(a, b), base_angle(a, b));
        }
    }
}
