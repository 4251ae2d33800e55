//! The geodesic-rectangle movement step (the literature's geodesic quadrilaterals, refs. 18 and 19 of
//! the paper) in closed form, and the solution of (12) and (18) for its shape `(a, b)`.
//!
//! The rectangle has one vertex at the south pole, four great-circle sides, opposite sides equal
//! (arcs `a` and `|b|`) and four equal angles `A`, with `cos A = -tan(a / 2) tan(|b| / 2)`
//! (CONVENTIONS.md, "Geodesic polygon steps"), so `A > pi / 2`. The first side leaves the pole at
//! the heading `theta`; the last arrives from the vertex at arc `|b|` and heading
//! `theta + sign(b) A`; the sides are traversed `a, b, a, b` from the pole, and the sign of `b` is the
//! sense (`b > 0`: counter-clockwise seen from inside, left turns). The motion stops at each vertex.
//! Everything is on the unit sphere ([`crate::polygon`]).
//!
//! # Closed forms
//!
//! With `t = tan(a / 2)`, `u = tan(|b| / 2)` and `p = t u = -cos A`:
//!
//! *The turn* (Gauss-Bonnet): `Omega = 4 A - 2 pi = 4 asin(p)` (as `A = pi / 2 + asin(p)`), and
//! `eta = s Omega`, `s = sign b`. For small sides, `Omega ~ a |b|`, the flat area.
//!
//! *Development* ([`crate::polygon`], "Development from (3)-(5)"): sides `a, |b|, a, |b|`, each
//! followed by the left turn (for `s = +1`) `e = pi - A`, `cos e = p`. At `theta = 0` the sides run
//! at the headings `0, s e, 2 s e, 3 s e`; the two sides `a` sum to `2 p a (cos e, s sin e)`, the two
//! sides `|b|` to `2 p |b| (cos 2e, s sin 2e)`, so
//! `P0 P1 / R = 2 p (a p + |b| (2 p^2 - 1), s sqrt(1 - p^2) (a + 2 p |b|))` and
//! `h / R = 2 p sqrt(a^2 + b^2 + 2 p a |b|)`. A mirror image (`a` and `|b|` swapped) has the same
//! `h` and `eta`.
//!
//! *The heading change*: the four turns sum to `4 s e = 2 pi s - eta`: the next step's first side
//! runs at `theta - eta` (mod `2 pi`).
//!
//! # Admissible region and polar extent
//!
//! The vertex opposite the pole is farthest from it: in the triangle of the pole, the vertex at `a`
//! and it, the angle `A > pi / 2` at the vertex at `a` is the largest, and the largest side lies
//! opposite it. By the law of cosines with `cos A = -p`, that diagonal `d` has
//! `sin^2(d / 2) = (t^2 + u^2 + 2 p^2) / (1 + t^2 + u^2 + p^2)`. The region inside the lower hemisphere
//! (`d < pi / 2`) is `t^2 + u^2 + 3 p^2 < 1` (which keeps `a, |b| < pi / 2`), and a polar limit `P`
//! reads `sin^2(d / 2) <= sin^2(P / 2)`.
//!
//! # The solve
//!
//! (12) fixes `p = sin(|eta| / 4)`, so the shape lies on the hyperbola `t u = p`; with
//! `t = sqrt(p) e^(r / 2)`, `u = sqrt(p) e^(-r / 2)`, `t^2 + u^2 = 2 p cosh r`, and the polar limit
//! `sigma = sin^2(P / 2)` reads `2 p cosh r <= (sigma (1 + p^2) - 2 p^2) / (1 - sigma)`: an interval
//! `|r| <= r_max`, empty beyond `p = sigma / (2 - sigma)` (`1 / 3` for the hemisphere, the largest
//! square: `|eta| < 4 asin(1 / 3)`). (18) is then one equation in `r >= 0` (`a >= |b|`, the mirror
//! image of `r < 0`), on which `h` grows monotonically (checked densely by the tests) from the
//! square's to that at `r_max`, the range at this `eta`: its root, bisected to adjacent doubles,
//! is unique. At `r = 0` the map
//! `(a, b) -> (h, eta)` is singular (the two mirror images meet): near the square the shape is
//! determined only to about the square root of rounding.

use crate::polygon::{
    linearize, polar_limit, pole_point, polygon_family, required_turn, sense, solve_on, turn_left, walk, Development,
    GeodesicPolygon, LengthRange, Linearization, NoSolution, PolygonSolution, PolygonStep, SolveCurve, Trig,
};
use std::f64::consts::{FRAC_PI_2, PI};

polygon_family! {
    /// The family (`method="rectangle"`): on the body of radius `R`, the plan's `a` and `b` are the
    /// sides' arc lengths, `R` times the angles `a` and `b` of the module doc (`b` signed by the
    /// sense). The step's `phi` runs along the four sides in proportion to their length
    /// ([`PolygonFamily`](crate::polygon::PolygonFamily)). The ranges are closed forms, evaluated
    /// to rounding: a narrow band.
    RectangleSteps = "rectangle", band 1e-10, map_box [[0.0, FRAC_PI_2], [-FRAC_PI_2, FRAC_PI_2]],
    [rectangle_polygon, rectangle_admissible, rectangle_max_polar_angle, rectangle_step, rectangle_linearization,
     rectangle_length_range, rectangle_max_turn, solve_rectangle]
}

/// `tan(a / 2)`, `tan(|b| / 2)` of a shape, `None` unless `0 < a, |b| < pi / 2`.
fn half_tangents(a: f64, b: f64) -> Option<(f64, f64)> {
    (a > 0.0 && a < FRAC_PI_2 && b != 0.0 && b.abs() < FRAC_PI_2).then(|| ((0.5 * a).tan(), (0.5 * b.abs()).tan()))
}

/// Inside the lower hemisphere: `0 < a`, `b != 0` and `t^2 + u^2 + 3 t^2 u^2 < 1` (module doc;
/// false for NaN).
pub fn rectangle_admissible(a: f64, b: f64) -> bool {
    half_tangents(a, b).is_some_and(|(t, u)| t * t + u * u + 3.0 * (t * u).powi(2) < 1.0)
}

/// The largest polar angle of a point of the rectangle, the diagonal `d` from the pole to the
/// opposite vertex (module doc); NaN outside `0 < a, |b| < pi / 2`.
pub fn rectangle_max_polar_angle(a: f64, b: f64) -> f64 {
    half_tangents(a, b).map_or(f64::NAN, |(t, u)| {
        let (squares, p2) = (t * t + u * u, (t * u).powi(2));
        2.0 * ((squares + 2.0 * p2) / (1.0 + squares + p2)).sqrt().asin()
    })
}

/// Admissible, and every point within `max_polar_angle` of the south pole.
pub fn rectangle_admissible_within(a: f64, b: f64, max_polar_angle: f64) -> bool {
    rectangle_admissible(a, b) && rectangle_max_polar_angle(a, b) <= max_polar_angle
}

/// The rectangle's angle `A`, from `cos A = -tan(a / 2) tan(|b| / 2)`: `pi / 2 + asin(t u)`.
pub fn rectangle_angle(a: f64, b: f64) -> f64 {
    FRAC_PI_2 + ((0.5 * a).tan() * (0.5 * b.abs()).tan()).asin()
}

/// The closed form of the step at `(a, b)` (module doc), on any [`Trig`] number; no admissibility
/// check ([`rectangle_step`] checks).
pub fn rectangle_shape<T: Trig>(a: T, b: T) -> PolygonStep<T> {
    let s = sense(b.re());
    let abs_b = b * s;
    let p = (a * 0.5).tan() * (abs_b * 0.5).tan(); // -cos A
    let root = (-(p * p) + 1.0).sqrt(); // sin A
    let chord = [p * 2.0 * (a * p + abs_b * (p * p * 2.0 - 1.0)), p * 2.0 * s * root * (a + p * abs_b * 2.0)];
    PolygonStep { chord, eta: p.asin() * 4.0 * s }
}

/// One rectangle step, `None` unless [`rectangle_admissible`].
pub fn rectangle_step(a: f64, b: f64) -> Option<PolygonStep<f64>> {
    rectangle_admissible(a, b).then(|| rectangle_shape(a, b))
}

/// The step and the Jacobian of `(h/R, eta)` in `(a, b)`, by dual numbers through the closed form;
/// `None` unless [`rectangle_admissible`].
pub fn rectangle_linearization(a: f64, b: f64) -> Option<Linearization> {
    rectangle_admissible(a, b).then(|| linearize(rectangle_shape, a, b))
}

/// The development of the step on the plane: sides `a, |b|, a, |b|`, each followed by the turn
/// `s (pi - A)`; `None` unless [`rectangle_admissible`].
pub fn rectangle_development(a: f64, b: f64) -> Option<Development> {
    rectangle_admissible(a, b).then(|| {
        let turn = sense(b) * (PI - rectangle_angle(a, b));
        Development { sides: vec![a, b.abs(), a, b.abs()], turns: vec![turn; 4] }
    })
}

/// The body curve of the step at heading `theta`: the pole, the vertex at `(a, theta)`, the
/// opposite vertex (reached from it by turning `s (pi - A)` and walking `|b|`), and the vertex at
/// `(|b|, theta + s A)`; `None` unless [`rectangle_admissible`] and `theta` is finite.
pub fn rectangle_polygon(a: f64, b: f64, theta: f64) -> Option<GeodesicPolygon> {
    if !(rectangle_admissible(a, b) && theta.is_finite()) {
        return None;
    }
    let (s, angle) = (sense(b), rectangle_angle(a, b));
    let pole = [0.0, 0.0, -1.0];
    let (first, arriving) = walk(&pole, &[theta.cos(), theta.sin(), 0.0], a);
    let (opposite, _) = walk(&first, &turn_left(&first, &arriving, s * (PI - angle)), b.abs());
    Some(GeodesicPolygon { vertices: vec![pole, first, opposite, pole_point(b.abs(), theta + s * angle)] })
}

/// The supremum of `|eta|` over the rectangles within `max_polar_angle` of the south pole:
/// `4 asin(sigma / (2 - sigma))`, `sigma = sin^2(P / 2)` (module doc; `4 asin(1 / 3)` in the
/// hemisphere); 0 for a limit that admits none.
pub fn rectangle_max_turn(max_polar_angle: f64) -> f64 {
    polar_limit(max_polar_angle).map_or(0.0, |(limit, _)| {
        let sigma = (0.5 * limit).sin().powi(2);
        4.0 * (sigma / (2.0 - sigma)).asin()
    })
}

/// The curve of (12) at one `eta` in the shape plane, parameterized by `r` in `[0, r_max]`, with the
/// range of `h/R` along it (module doc, "The solve").
fn solve_curve(eta: f64, max_polar_angle: f64) -> Result<SolveCurve<impl Fn(f64) -> (f64, f64)>, NoSolution> {
    let (omega, limit, open) = required_turn(eta, max_polar_angle)?;
    let most = rectangle_max_turn(max_polar_angle);
    if omega > most || (open && omega == most) {
        return Err(NoSolution::TurnTooLarge { eta: omega, most });
    }
    let sigma = (0.5 * limit).sin().powi(2);
    let p = (0.25 * omega).sin();
    let bound = (sigma * (1.0 + p * p) - 2.0 * p * p) / (1.0 - sigma); // of t^2 + u^2
    let r_max = (bound / (2.0 * p)).max(1.0).acosh();
    let s = sense(eta);
    // The shape at r: t = sqrt(p) e^(r / 2), u = p / t.
    let shape_of = move |r: f64| {
        let t = p.sqrt() * (0.5 * r).exp();
        (2.0 * t.atan(), s * 2.0 * (p / t).atan())
    };
    let mut curve = SolveCurve {
        interval: (0.0, r_max),
        rising: true,
        range: LengthRange { lo: 0.0, hi: 0.0, lo_open: false, hi_open: open },
        limit,
        shape_of,
        step: rectangle_shape,
        admissible_within: rectangle_admissible_within,
    };
    // h grows from the square's at r = 0 to r_max (module doc).
    (curve.range.lo, curve.range.hi) = (curve.h_of(0.0), curve.h_of(r_max));
    Ok(curve)
}

/// The range of `h/R` of the rectangles with the turn `eta` within `max_polar_angle` of the south
/// pole (`pi / 2` or more: the hemisphere, whose upper end is open), or why there is none.
pub fn rectangle_length_range(eta: f64, max_polar_angle: f64) -> Result<LengthRange, NoSolution> {
    solve_curve(eta, max_polar_angle).map(|curve| curve.range)
}

/// Solves (12) and (18), `h(a, b) / R = length` and `eta(a, b) = eta`, for an admissible rectangle
/// within `max_polar_angle` of the south pole (`pi / 2` or more: the hemisphere), by the reduction
/// of the module doc; of the two mirror images the one with `a >= |b|`, and `b` takes the sign of
/// `eta`. Where no admissible rectangle meets the requirement, the reason.
pub fn solve_rectangle(length: f64, eta: f64, max_polar_angle: f64) -> Result<PolygonSolution, NoSolution> {
    solve_on(length, eta, || solve_curve(eta, max_polar_angle))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::polygon::checks::{angle_gap, fuzz_config, number, spread, Family};
    use crate::polygon::{polar_angle_of, Arc};
    use proptest::prelude::*;

    const RECTANGLES: Family = Family {
        name: "rectangle",
        step: rectangle_step,
        shape: rectangle_shape,
        linearization: rectangle_linearization,
        development: rectangle_development,
        polygon: rectangle_polygon,
        admissible_within: rectangle_admissible_within,
        solve: solve_rectangle,
    };

    /// A spread of admissible shapes, both senses, near the region's edge too.
    fn shapes() -> Vec<(f64, f64)> {
        let mut out =
            vec![(0.3, 0.8), (1.2, -0.2), (0.05, 0.3), (0.6, 0.6), (0.9, -0.55), (0.01, -0.01), (1.45, 0.02), (0.7, 0.7)];
        let mut k = 0;
        while out.len() < 40 {
            let a = 0.01 + 1.5 * spread(k, 0.13);
            let b = (0.01 + 1.5 * spread(k, 0.41)) * if k % 2 == 0 { 1.0 } else { -1.0 };
            if rectangle_admissible(a, b) {
                out.push((a, b));
            }
            k += 1;
        }
        assert!(out.iter().all(|&(a, b)| rectangle_admissible(a, b)));
        out
    }

    #[test]
    fn the_polygon_is_a_rectangle() {
        for (a, b) in shapes() {
            let theta = 0.3 - 2.0 * a;
            let polygon = rectangle_polygon(a, b, theta).unwrap();
            let arcs = polygon.arcs().unwrap();
            let lengths: Vec<f64> = arcs.iter().map(|arc| arc.angle).collect();
            let expected = [a, b.abs(), a, b.abs()];
            assert!((0..4).all(|i| (lengths[i] - expected[i]).abs() < 1e-12), "({a}, {b}): {lengths:?}");
            let angle = rectangle_angle(a, b);
            assert!(polygon.interior_angles().iter().all(|x| (x - angle).abs() < 1e-12), "({a}, {b})");
            assert_eq!(polygon.sense(), b.signum());
            // The first side leaves at theta; the last arrives from the heading theta + s A.
            let first = polygon.vertices[1];
            assert!(angle_gap(first[1].atan2(first[0]), theta).abs() < 1e-14);
            // Walking the third side with the same turn reaches the fourth vertex: it closes.
            let third = Arc::between(&polygon.vertices[1], &polygon.vertices[2]).unwrap();
            let (at, arriving) = walk(&third.from, &third.direction, third.angle);
            let (end, _) = walk(&at, &turn_left(&at, &arriving, b.signum() * (PI - angle)), a);
            assert!((0..3).all(|k| (end[k] - polygon.vertices[3][k]).abs() < 1e-12), "({a}, {b})");
        }
    }

    #[test]
    fn closed_forms_agree_with_rk4_of_3_to_5() {
        RECTANGLES.closed_forms_agree_with_rk4(&shapes(), 0.29);
    }

    #[test]
    fn closed_form_is_the_development_and_eta_is_the_enclosed_solid_angle() {
        RECTANGLES.closed_form_is_the_development_and_gauss_bonnet(
            &shapes(),
            -0.8,
            |_| 1e-14,
            |(a, b), step| {
                let h = 2.0
                    * (0.5 * a).tan()
                    * (0.5 * b.abs()).tan()
                    * (a * a + b * b + 2.0 * a * b.abs() * -rectangle_angle(a, b).cos()).sqrt();
                assert!((step.length() - h).abs() < 1e-14);
                assert!((step.eta - b.signum() * (4.0 * rectangle_angle(a, b) - 2.0 * PI)).abs() < 1e-14);
                // Mirror images: same h and eta.
                let mirror = rectangle_step(b.abs(), b.signum() * a).unwrap();
                assert!((mirror.length() - step.length()).abs() < 1e-15 && (mirror.eta - step.eta).abs() < 1e-15);
            },
        );
    }

    #[test]
    fn the_polar_extent_is_the_densely_sampled_one() {
        for (a, b) in shapes() {
            let polygon = rectangle_polygon(a, b, 2.1).unwrap();
            let sampled = (0..=40_000)
                .map(|i| polar_angle_of(&polygon.point(polygon.perimeter() * i as f64 / 40_000.0)))
                .fold(0.0, f64::max);
            let extent = rectangle_max_polar_angle(a, b);
            assert!(
                (extent - sampled).abs() < 1e-12 && (extent - polar_angle_of(&polygon.vertices[2])).abs() < 1e-12,
                "({a}, {b})"
            );
            assert!(extent < FRAC_PI_2);
        }
        // On the region's boundary the far vertex is on the equator.
        let t: f64 = 0.4;
        let u = ((1.0 - t * t) / (1.0 + 3.0 * t * t)).sqrt();
        assert!((rectangle_max_polar_angle(2.0 * t.atan(), 2.0 * u.atan()) - FRAC_PI_2).abs() < 1e-14);
    }

    #[test]
    fn the_jacobian_matches_central_differences() {
        for (a, b) in shapes().into_iter().filter(|(a, b)| a.min(b.abs()) > 0.02) {
            let Some(lin) = rectangle_linearization(a, b) else { continue };
            RECTANGLES.jacobian_matches_central_differences(&lin, rectangle_step, (a, b));
        }
    }

    #[test]
    fn h_grows_along_the_solve_curve() {
        for omega in [1e-4_f64, 0.05, 0.4, 1.0, 1.35] {
            let p = (0.25 * omega).sin();
            let r_max = ((1.0 - 3.0 * p * p) / (2.0 * p)).acosh();
            let mut last = 0.0;
            for i in 0..2000 {
                let r: f64 = r_max * i as f64 / 2000.0;
                let t = p.sqrt() * (0.5 * r).exp();
                let (a, b) = (2.0 * t.atan(), 2.0 * (p / t).atan());
                let step = rectangle_shape(a, b);
                assert!((step.eta - omega).abs() < 1e-13 * (1.0 + omega));
                assert!(step.length() >= last, "omega {omega} r {r}");
                last = step.length();
            }
        }
    }

    #[test]
    fn the_solve_recovers_shapes_from_their_steps() {
        let (mut worst, mut worst_residual) = (0.0_f64, 0.0_f64);
        let mut k = 0;
        let mut tried = 0;
        while tried < 400 {
            k += 1;
            let a = 1e-3 + 1.5 * spread(k, 0.6);
            let b = (1e-3 + 1.5 * spread(k, 0.05)) * if k % 3 == 0 { -1.0 } else { 1.0 };
            let Some(step) = rectangle_step(a, b) else { continue };
            tried += 1;
            let extent = rectangle_max_polar_angle(a, b);
            let limit = if k % 4 == 0 { extent + 0.01 } else { FRAC_PI_2 };
            let sol = solve_rectangle(step.length(), step.eta, limit).unwrap_or_else(|e| panic!("({a}, {b}): {e}"));
            let residual = (sol.step.length() - step.length()).abs().max((sol.step.eta - step.eta).abs());
            assert!(residual < 1e-13, "({a}, {b}): {residual:e}");
            // The mirror image with a >= |b|; near the square the shape is ill-conditioned (module doc).
            let (ea, eb) = (a.max(b.abs()), b.signum() * a.min(b.abs()));
            let error = (sol.a - ea).abs().max((sol.b - eb).abs());
            let conditioning = 1e-9 + 1e-7 / (ea - eb.abs()).max(1e-12).sqrt();
            assert!(error < conditioning.min(1e-5), "({a}, {b}) -> ({}, {}): {error:e}", sol.a, sol.b);
            assert!(rectangle_max_polar_angle(sol.a, sol.b) <= limit);
            if (ea - eb.abs()).abs() > 0.01 {
                worst = worst.max(error);
            }
            worst_residual = worst_residual.max(residual);
        }
        eprintln!("rectangle round trip: worst shape error {worst:e} (a - |b| > 0.01), worst residual {worst_residual:e}");
    }

    #[test]
    fn the_solve_reports_why_there_is_no_rectangle() {
        let bad = [(f64::NAN, 0.1, 1.0), (0.1, f64::NEG_INFINITY, 1.0), (0.1, 0.2, f64::NAN), (0.1, 0.2, -1.0)];
        let (h, eta) = RECTANGLES.refuses((0.8, 0.4), &bad);
        let most = 4.0 * (1.0_f64 / 3.0).asin();
        for eta in [most, -most, 1.5, 7.0, -100.0] {
            assert!(matches!(solve_rectangle(h, eta, FRAC_PI_2), Err(NoSolution::TurnTooLarge { .. })), "{eta}");
        }
        assert!(solve_rectangle(h, most - 1e-6, FRAC_PI_2).is_err_and(|e| matches!(e, NoSolution::LengthOutOfRange { .. })));
        let extent = rectangle_max_polar_angle(0.8, 0.4);
        assert!(solve_rectangle(h, eta, extent - 0.02).is_err() && solve_rectangle(h, eta, extent + 1e-9).is_ok());
    }

    #[test]
    fn the_length_range_is_the_image_of_the_region() {
        for (k, (a, b)) in shapes().into_iter().enumerate() {
            let step = rectangle_step(a, b).unwrap();
            let extent = rectangle_max_polar_angle(a, b);
            let limit = if k % 2 == 0 { FRAC_PI_2 } else { extent + 0.05 * spread(k, 0.3) };
            let range = rectangle_length_range(step.eta, limit).unwrap();
            RECTANGLES.range_is_the_image(&range, &step, limit, [range.lo, range.hi - 1e-6 * (range.hi - range.lo)], (a, b));
        }
        assert!((rectangle_max_turn(FRAC_PI_2) - 4.0 * (1.0_f64 / 3.0).asin()).abs() < 1e-15);
        assert_eq!(rectangle_max_turn(-1.0), 0.0);
    }

    #[test]
    fn n_equal_steps_reach_less_than_1_82_r_sin_half_psi_des() {
        // By (16)-(18) n steps reach |d| / R = (h/R) |sin(psi_des / 2) / sin(eta / 2)|; the
        // supremum of h/R / sin(eta / 2) over the hemisphere's rectangles, measured, is 1.8137.
        let most = rectangle_max_turn(FRAC_PI_2);
        let mut sup = 0.0_f64;
        for i in 1..4000 {
            let omega = most * i as f64 / 4000.0;
            let range = rectangle_length_range(omega, FRAC_PI_2).unwrap();
            sup = sup.max(range.hi / (0.5 * omega).sin());
        }
        eprintln!("rectangle: sup of h/R / sin(eta / 2) = {sup}");
        assert!(sup > 1.81 && sup < 1.82);
        // The paper's example lies beyond it: 1.80 > 1.82 sin(pi / 12) = 0.47.
        RECTANGLES.misses_the_papers_example_and_reaches(0.3);
    }

    #[test]
    fn maneuvers_planned_by_12_to_19_land_on_their_targets() {
        let targets =
            [([0.03, 0.02], PI / 6.0, 0.2), ([-0.2, 0.5], 2.0, 1.0), ([0.9, -0.2], -1.0, 3.0), ([0.01, 0.02], 0.3, 0.2)];
        RECTANGLES.lands_on_targets(&targets);
        // A rectangle cannot turn without moving: at each eta, h/R is at least the square's, so a
        // target this near with this turn needs more than 32 steps.
        assert!(RECTANGLES.plan([0.001, 0.002], 0.3, 0.2).is_none());
    }

    #[test]
    fn the_admissible_region() {
        assert!(rectangle_admissible(0.5, 0.5) && rectangle_admissible(0.5, -0.5) && rectangle_admissible(1.0, 1.0));
        assert!(!rectangle_admissible(1.1, 1.1), "a square of 1.1 rad reaches beyond the equator");
        for (a, b) in
            [(0.0, 0.3), (0.3, 0.0), (FRAC_PI_2, 0.01), (0.01, -FRAC_PI_2), (f64::NAN, 0.3), (0.3, f64::INFINITY), (-0.2, 0.3)]
        {
            assert!(!rectangle_admissible(a, b) && rectangle_step(a, b).is_none(), "({a}, {b})");
        }
        let extent = rectangle_max_polar_angle(0.5, 0.3);
        assert!(rectangle_admissible_within(0.5, 0.3, extent) && !rectangle_admissible_within(0.5, 0.3, extent - 1e-9));
    }

    proptest! {
        #![proptest_config(fuzz_config(600))]

        #[test]
        fn rectangles_never_panic(a in number(), b in number(), theta in number(), length in number(), eta in number(), limit in number()) {
            RECTANGLES.never_panics((a, b, theta), length, eta, limit)?;
            let _ = (rectangle_max_polar_angle(a, b), rectangle_angle(a, b));
        }
    }
}
