//! Tests of the numerical tricks that make the core fast: each against the plain computation it
//! replaces.

use crate::curves::{Heading, LanePiece, SmoothPiece};
use crate::families::{Method, MovementStep};
use crate::integration::{
    roll, roll_extrapolated, roll_levels_table, roll_pair, roll_pair_table, roll_romberg, romberg, step_table, PhiGrid, RollPair,
    Scheme, StepTable,
};
use crate::kinematics::{contact_rates, plane_velocity, BodyCurve, HalfAngle, PlaneState, Turn, SMALL_ANGLE};
use crate::numbers::{Dual2, Lanes};
use crate::planner::{closure_residual, plan, Request, SOLVE_STEPS};
use crate::viviani::{integrate_step, linearize, probe, solve_shape, step_grid, viviani_admissible, viviani_steps, Viviani};
use nalgebra::Vector2;
use num_dual::DualSVec64;
use std::f64::consts::PI;

fn viviani(a: f64, b: f64) -> Viviani<f64> {
    Viviani { a, b, radius: 1.0, heading: Heading::new(0.0) }
}

/// Classical RK4 of (40)-(42) written out as before the kernel was restructured: every stage's
/// rotation from `sin_cos` of its own `psi`.
fn rk4_reference<C: BodyCurve<f64>>(curve: &C, grid: &PhiGrid, radius: f64, start: PlaneState<f64>) -> PlaneState<f64> {
    let h = grid.step();
    let rates = |phi: f64| contact_rates(&curve.at(&HalfAngle::new(phi)), radius);
    let mut s = start;
    for i in 0..grid.steps() {
        let phi = grid.node(i);
        let (k1, k2, k4) = (rates(phi), rates(phi + 0.5 * h), rates(phi + h));
        let v1 = plane_velocity(&k1.plane, s.psi);
        let v2 = plane_velocity(&k2.plane, s.psi + k1.psi * 0.5 * h);
        let v3 = plane_velocity(&k2.plane, s.psi + k2.psi * 0.5 * h);
        let v4 = plane_velocity(&k4.plane, s.psi + k2.psi * h);
        s.u_a += (v1[0] + 2.0 * (v2[0] + v3[0]) + v4[0]) * h / 6.0;
        s.v_a += (v1[1] + 2.0 * (v2[1] + v3[1]) + v4[1]) * h / 6.0;
        s.psi += (k1.psi + 4.0 * k2.psi + k4.psi) * h / 6.0;
    }
    s
}

fn max_diff(p: &PlaneState<f64>, q: &PlaneState<f64>) -> f64 {
    (p.u_a - q.u_a).abs().max((p.v_a - q.v_a).abs()).max((p.psi - q.psi).abs())
}

#[test]
fn small_turn_matches_sin_cos() {
    let mut worst: f64 = 0.0;
    for i in -4000..=4000 {
        let angle = SMALL_ANGLE * i as f64 / 4000.0;
        let t = Turn::small(angle);
        let (s, c) = angle.sin_cos();
        worst = worst.max((t.sin - s).abs()).max((t.cos - c).abs());
    }
    assert!(worst <= 1e-15, "small-angle polynomials off sin_cos by {worst:e}");
    // Beyond SMALL_ANGLE the rotation is sin_cos itself.
    for angle in [0.13_f64, -0.5, 2.0, 40.0] {
        let t = Turn::small(angle);
        assert_eq!((t.sin, t.cos), angle.sin_cos());
    }
}

#[test]
fn turn_chain_tracks_psi() {
    // A rotation turned on 10^4 times by small angles stays on the unit circle and at the sum.
    let mut t = Turn::<f64>::identity();
    let mut psi = 0.0;
    for i in 0..10_000 {
        let d = 0.03 * ((i as f64) * 0.37).sin();
        t = t.then(Turn::small(d));
        psi += d;
    }
    let (s, c) = psi.sin_cos();
    assert!((t.sin - s).abs() < 1e-13 && (t.cos - c).abs() < 1e-13);
}

#[test]
fn kernel_is_classical_rk4() {
    // The increments-from-psi = 0 formulation with small turns is RK4 as written out, also from a
    // state with psi != 0, on a Viviani curve and on a turned circle.
    let grid = PhiGrid::new(0.0, 4.0 * PI, 200);
    let start = PlaneState { u_a: 0.1, v_a: -0.2, psi: 1.3 };
    let curve = viviani(0.75, 0.05);
    let d = max_diff(&roll(&curve, &grid, 1.0, start, |_, _| {}), &rk4_reference(&curve, &grid, 1.0, start));
    assert!(d < 1e-14, "viviani: {d:e}");
    let circle = MovementStep { method: Method::Circles, a: 0.08, b: 0.07, radius: 0.2, theta: -1.6 }.segments()[0].piece;
    let grid = PhiGrid::new(0.0, 2.0 * PI, 100);
    let d = max_diff(&roll(&circle, &grid, 0.2, start, |_, _| {}), &rk4_reference(&circle, &grid, 0.2, start));
    assert!(d < 1e-14, "circle: {d:e}");
}

#[test]
fn richardson_pair_is_two_rk4_runs() {
    let curve = viviani(0.7, -0.04);
    let fine = step_grid(128);
    let coarse = step_grid(64);
    let pair = roll_pair(&curve, &fine, 1.0, RollPair::new(PlaneState::origin()));
    let f = rk4_reference(&curve, &fine, 1.0, PlaneState::origin());
    let c = rk4_reference(&curve, &coarse, 1.0, PlaneState::origin());
    assert!(max_diff(&pair.fine.state, &f) < 1e-14);
    assert!(max_diff(&pair.coarse.state, &c) < 1e-14);
    let x = roll_extrapolated(&curve, &fine, 1.0, PlaneState::origin());
    assert!((x.u_a - (16.0 * f.u_a - c.u_a) / 15.0).abs() < 1e-14);
}

#[test]
fn extrapolation_reaches_reference_values() {
    // CONVENTIONS.md's steps at R = 0.2, given to 12 digits.
    for (a, b, h, eta) in [
        (0.15_f64, 0.01_f64, 0.454309830316_f64, 0.181379025506_f64),
        (0.13, 0.005, 0.912216558246, 0.115282341299),
        (0.17, -0.008, 0.159185055965, -0.105446420217),
    ] {
        let step = integrate_step(a / 0.2, b / 0.2, &step_grid(SOLVE_STEPS), Scheme::Extrapolated);
        assert!((step.length() - h).abs() < 1e-11 && (step.eta - eta).abs() < 1e-11, "{a} {b}");
        // And 128 steps extrapolated (the map's) stay well within the map's 1e-9.
        let x = integrate_step(a / 0.2, b / 0.2, &step_grid(128), Scheme::Extrapolated);
        let (dh, de) = ((x.length() - h).abs(), (x.eta - eta).abs());
        assert!(dh < 5e-10 && de < 1e-11, "{a} {b}: {dh:e} {de:e}");
    }
}

#[test]
fn lanes_equal_the_scalar_path() {
    let cells = [(0.75, 0.05), (0.7, -0.04), (0.62, 0.1), (0.9, -0.02), (0.8, 0.0), (0.66, -0.12), (0.7475, 0.0358)];
    let grid = step_grid(96);
    let four = |k: usize| cells[k.min(cells.len() - 1)];
    let alpha = Lanes::<4>(std::array::from_fn(|k| four(k).0));
    let beta = Lanes::<4>(std::array::from_fn(|k| four(k).1));
    let (lanes, lanes_x) =
        (integrate_step(alpha, beta, &grid, Scheme::Rk4), integrate_step(alpha, beta, &grid, Scheme::Extrapolated));
    for k in 0..4 {
        let (a, b) = four(k);
        let (s, x) = (integrate_step(a, b, &grid, Scheme::Rk4), integrate_step(a, b, &grid, Scheme::Extrapolated));
        assert_eq!((lanes.chord[0].0[k], lanes.chord[1].0[k], lanes.eta.0[k]), (s.chord[0], s.chord[1], s.eta));
        assert_eq!((lanes_x.chord[0].0[k], lanes_x.chord[1].0[k], lanes_x.eta.0[k]), (x.chord[0], x.chord[1], x.eta));
    }
    // The map, on whatever lane path this processor takes, cell by cell equals the scalar path;
    // NaN exactly outside the admissible region.
    let (mut a, mut b) = (vec![], vec![]);
    for i in 0..23 {
        for j in 0..23 {
            a.push(0.2 * (0.48 + 0.54 * i as f64 / 22.0));
            b.push(0.2 * (-0.27 + 0.54 * j as f64 / 22.0));
        }
    }
    for (scheme, steps) in [(Scheme::Rk4, 50), (Scheme::Extrapolated, 64)] {
        let (h, eta) = viviani_steps(&a, &b, 0.2, steps, scheme).unwrap();
        let grid = step_grid(steps);
        for i in 0..a.len() {
            if viviani_admissible(a[i], b[i], 0.2) {
                let s = integrate_step(a[i] / 0.2, b[i] / 0.2, &grid, scheme);
                assert_eq!((h[i], eta[i]), (s.length() * 0.2, s.eta), "cell {i}");
            } else {
                assert!(h[i].is_nan() && eta[i].is_nan(), "cell {i}");
            }
        }
    }
}

#[test]
fn step_table_equals_rolling_the_curve() {
    let step = MovementStep { method: Method::Viviani, a: 0.15, b: 0.007, radius: 0.2, theta: -0.15 };
    let piece = step.segments()[0].piece;
    let grid = step_grid(256);
    let start = RollPair::new(PlaneState { u_a: 0.01, v_a: 0.02, psi: 0.4 });
    let direct = roll_pair(&piece, &grid, 0.2, start);
    for table in [piece.step_table(&grid, 0.2, 2), step_table::<1, _>(&LanePiece(&piece), &grid, 0.2, 3)] {
        let tabled = roll_pair_table(&table, start);
        assert!(max_diff(&direct.fine.state, &tabled.fine.state) < 1e-15);
        assert!(max_diff(&direct.coarse.state, &tabled.coarse.state) < 1e-15);
    }
}

#[test]
fn dual2_matches_num_dual() {
    let grid = step_grid(64);
    let (x, y) = (0.7475, 0.0358);
    let ours = integrate_step(Dual2::variable(x, 0), Dual2::variable(y, 1), &grid, Scheme::Extrapolated);
    let theirs = integrate_step(
        DualSVec64::<2>::from_re(x).derivative(0),
        DualSVec64::<2>::from_re(y).derivative(1),
        &grid,
        Scheme::Extrapolated,
    );
    let e = theirs.eta.eps.unwrap_generic(nalgebra::U2, nalgebra::U1);
    assert!((ours.eta.re - theirs.eta.re).abs() < 1e-15);
    assert!((ours.eta.eps[0] - e[0]).abs() < 1e-12 && (ours.eta.eps[1] - e[1]).abs() < 1e-12);
    let l = theirs.length();
    let dl = l.eps.unwrap_generic(nalgebra::U2, nalgebra::U1);
    let ol = ours.length();
    assert!((ol.eps[0] - dl[0]).abs() < 1e-12 && (ol.eps[1] - dl[1]).abs() < 1e-12);
}

#[test]
fn probe_jacobian_matches_the_dual_one() {
    let grid = step_grid(64);
    let goal = Vector2::new(0.4, 0.1);
    for x in [Vector2::new(0.7475, 0.0358), Vector2::new(0.65, -0.1), Vector2::new(0.85, 0.05)] {
        // The probe's model (RK4 on the grid and on half of it, extrapolated) on dual numbers.
        let p = probe(x, goal, &grid);
        let d = integrate_step(Dual2::variable(x[0], 0), Dual2::variable(x[1], 1), &grid, Scheme::Extrapolated);
        let (h, eta) = (d.length(), d.eta);
        assert!((p.residual[0] - (h.re - goal[0])).abs() < 1e-10 && (p.residual[1] - (eta.re - goal[1])).abs() < 1e-10);
        let jacobian = nalgebra::Matrix2::new(h.eps[0], h.eps[1], eta.eps[0], eta.eps[1]);
        assert!((p.jacobian - jacobian).amax() < 1e-8 * jacobian.amax(), "{x:?}");
        // And the full model's dual Jacobian (three levels) is close to it.
        let full = linearize(x, goal, &grid);
        assert!((full.jacobian - jacobian).amax() < 1e-5 * jacobian.amax());
    }
}

#[test]
fn solve_shape_solves_across_the_region() {
    // Goals taken from the map itself, including near the edges of the admissible region, are
    // solved to the tolerance on the solve's own model.
    let grid = step_grid(SOLVE_STEPS);
    let mut solved = 0;
    for i in 0..12 {
        for j in 0..12 {
            let (a, b) = (0.52 + 0.46 * i as f64 / 11.0, -0.24 + 0.48 * j as f64 / 11.0);
            if !viviani_admissible(a, b, 1.0) {
                continue;
            }
            let step = integrate_step(a, b, &grid, Scheme::Romberg);
            let sol = solve_shape(step.length(), step.eta, &grid, std::f64::consts::FRAC_PI_2)
                .expect("a goal from the image is reachable");
            let check = integrate_step(sol.shape[0], sol.shape[1], &grid, Scheme::Romberg);
            assert!((check.length() - step.length()).abs() <= 1e-12 && (check.eta - step.eta).abs() <= 1e-12);
            solved += 1;
        }
    }
    assert!(solved > 30);
}

#[test]
fn paper_plans_meet_the_perf_accuracy() {
    let request = |method| Request::new(method, 0.2, 4, [0.2, 0.3], PI / 6.0);
    let v = plan(&request(Method::Viviani)).unwrap();
    assert!(v.residual <= 1e-10, "viviani residual {:e}", v.residual);
    assert!((v.step.a - 0.149498926496).abs() < 1e-8);
    assert!((v.step.b - 0.007168909945).abs() < 1e-8);
    assert!((v.step.theta + 0.149121459299).abs() < 1e-8);
    let c = plan(&request(Method::Circles)).unwrap();
    assert!(c.residual <= 1e-10, "circles residual {:e}", c.residual);
    assert!((c.step.a - 0.084617158673).abs() < 1e-8 && (c.step.b - 0.075050336796).abs() < 1e-8);
    assert!((c.step.theta + 1.640965303280).abs() < 1e-8);
    // The verification is a re-simulation: plain RK4 at many steps, step by step, agrees.
    let grid = step_grid(4096);
    let piece = v.step.segments()[0].piece;
    let end = (0..4).fold(PlaneState::origin(), |s, _| roll(&piece, &grid, 0.2, s, |_, _| {}));
    assert!((closure_residual(&end, &v.request) - v.residual).abs() < 1e-11);
}

#[test]
fn romberg_cancels_the_h5_term() {
    // Near the region's edge the chord's h^5 term dominates the extrapolated error.
    let (a, b) = (0.6695, 0.1588);
    let reference = integrate_step(a, b, &step_grid(16384), Scheme::Rk4);
    let miss = |s: crate::viviani::VivianiStep<f64>| {
        (s.chord[0] - reference.chord[0]).abs().max((s.chord[1] - reference.chord[1]).abs())
    };
    let grid = step_grid(256);
    let (two, three) =
        (miss(integrate_step(a, b, &grid, Scheme::Extrapolated)), miss(integrate_step(a, b, &grid, Scheme::Romberg)));
    assert!(three < 2e-11 && three < two / 5.0, "two levels {two:e}, three {three:e}");
    // The tabled three levels (the solve's f64 check) are the same integration.
    let piece = MovementStep { method: Method::Viviani, a, b, radius: 1.0, theta: 0.0 }.segments()[0].piece;
    let levels = roll_levels_table(&piece.step_table(&grid, 1.0, 3), StepTable::start(3));
    let tabled = romberg(levels[0].state, levels[1].state, levels[2].state);
    let direct = roll_romberg(&piece, &grid, 1.0, PlaneState::origin());
    assert!(max_diff(&tabled, &direct) < 1e-15);
}
