//! Property tests over the core's public functions with arbitrary numbers: nothing panics (inside
//! each function's documented domain of indices and lengths), every plan returned closes within
//! [`MAX_RESIDUAL`] under a second, independent re-simulation (plain RK4 at a fine fixed
//! resolution), outputs too large for memory are refused, and no call takes more than a second
//! ([`CALL_BOUND`]). Budgets are fixed for CI: `cases` per test and a minute per case.

use crate::budget;
use crate::circles::{circle_step, circle_steps, solve_radii};
use crate::families::{Method, MovementStep};
use crate::integration::{roll, PhiGrid, Scheme};
use crate::kinematics::PlaneState;
use crate::planner::{closure_residual, composition, plan, simulate, wrap_angle, Request, Steps, MAX_RESIDUAL};
use crate::trajectory::Maneuver;
use crate::viviani::{solve_shape, step_grid, viviani_steps};
use nalgebra::Vector2;
use proptest::prelude::*;
use proptest::test_runner::{RngSeed, TestCaseError};
use std::f64::consts::PI;
use std::time::{Duration, Instant};

/// Any `f64`, with the awkward ones often: zeros, subnormals, huge, infinite, NaN.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -1.0..1.0f64,
        2 => proptest::num::f64::ANY,
        1 => prop::sample::select(vec![0.0, -0.0, 5e-324, 1e-320, 1e-300, 1e300, f64::MAX, f64::MIN_POSITIVE,
                                       f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 0.2, PI / 6.0]),
    ]
}

/// A count: small ones, and ones far too large.
fn count() -> impl Strategy<Value = usize> {
    prop_oneof![4 => 0..9usize, 1 => prop::sample::select(vec![1 << 20, 1 << 40, usize::MAX / 2, usize::MAX])]
}

/// The size of an output: small ones, and ones too large for any memory, which the budget refuses
/// (sizes in between are valid and only slow: a fixed budget of cases leaves them out).
fn size() -> impl Strategy<Value = usize> {
    prop_oneof![4 => 0..9usize, 1 => prop::sample::select(vec![1 << 40, usize::MAX / 2, usize::MAX])]
}

fn method() -> impl Strategy<Value = Method> {
    prop::sample::select(Method::ALL.to_vec())
}

/// `cases` cases, each in a subprocess given at most a minute: a case that hangs fails with its
/// input (once a polar limit of -2 pi made `solve_radii` loop forever and CI time out). The cases
/// are drawn from a fixed seed, as the Python fuzzers are derandomized, so that CI runs the same
/// budget every time; `PROPTEST_RNG_SEED` picks other cases for a search by hand.
fn config(cases: u32) -> ProptestConfig {
    let defaults = ProptestConfig::default();
    let rng_seed = match defaults.rng_seed {
        RngSeed::Random => RngSeed::Fixed(20_261_215),
        chosen => chosen,
    };
    ProptestConfig { cases, timeout: 60_000, failure_persistence: None, rng_seed, ..defaults }
}

/// The time bound of every call: no call of an entry point, whatever its input, takes longer than
/// this beyond what its output needs (a case's outputs here are small: at most a few thousand
/// values).
const CALL_BOUND: Duration = Duration::from_secs(1);

/// `call()`, failing the case if it takes longer than [`CALL_BOUND`].
fn timed<T>(what: &str, call: impl FnOnce() -> T) -> Result<T, TestCaseError> {
    let clock = Instant::now();
    let out = call();
    let spent = clock.elapsed();
    prop_assert!(spent <= CALL_BOUND, "{what} took {spent:?}");
    Ok(out)
}

/// The maneuver's end by plain RK4, at 8192 steps a movement step and doubling until two
/// resolutions agree to 1e-9 (RK4's error then is about a fifteenth of that): near the rim
/// (3)-(5) grow like `1 / cos` of the polar angle, and how many steps a plan needs there depends
/// on its whole path (a triangle plan 1.2e-3 rad from the rim: 2.3e-7 at 8192 steps; another
/// 1.2e-2 rad from it: 1.7e-7 at 8192, 6.7e-10 at 32768).
fn independent_end(p: &crate::planner::Plan) -> PlaneState<f64> {
    let mut steps = 8192;
    let mut end = rk4_end(&p.step, p.n, steps);
    loop {
        steps *= 2;
        let finer = rk4_end(&p.step, p.n, steps);
        let moved = (Vector2::new(finer.u_a - end.u_a, finer.v_a - end.v_a).norm() / p.step.radius)
            .max(wrap_angle(finer.psi - end.psi).abs());
        if moved <= 1e-9 || steps >= 8192 << 6 {
            return finer;
        }
        end = finer;
    }
}

/// The maneuver's end by plain RK4 at `steps` per movement step: shares nothing with the planner's
/// verification but the kinematics.
fn rk4_end(step: &MovementStep, n: usize, steps: usize) -> PlaneState<f64> {
    let segments = step.segments();
    let mut state = PlaneState::origin();
    for _ in 0..n {
        for seg in &segments {
            let grid = PhiGrid::new(0.0, seg.length, ((steps as f64 * seg.length / (4.0 * PI)).round() as usize).max(1));
            state = roll(&seg.piece, &grid, step.radius, state, |_, _| {});
        }
    }
    state
}

proptest! {
    #![proptest_config(config(160))]

    #[test]
    fn plans_never_panic_and_close(method in method(), radius in number(), n in count(), auto in any::<bool>(),
                                   x in number(), y in number(), psi in number(), limit in number()) {
        let steps = if auto { Steps::Auto } else { Steps::Given(n) };
        let request = Request { method, radius, n: steps, target: [x, y], psi, max_polar_angle: limit };
        if let Ok(p) = timed("plan", || plan(&request))? {
            prop_assert!(p.residual <= MAX_RESIDUAL, "{p:?}");
            let end = independent_end(&p);
            prop_assert!(closure_residual(&end, &request) <= 1e-7, "{p:?}: {end:?}");
        }
    }

    #[test]
    fn plans_from_the_paper_neighbourhood_close(method in method(), x in 0.05..0.35f64, y in -0.35..0.35f64,
                                                psi in -3.2..3.2f64, n in 2..7usize) {
        let request = Request::new(method, 0.2, n, [x, y], psi);
        if let Ok(p) = timed("plan", || plan(&request))? {
            prop_assert!(p.residual <= MAX_RESIDUAL);
            prop_assert!(closure_residual(&independent_end(&p), &request) <= 1e-7, "{p:?}");
        }
    }
}

proptest! {
    #![proptest_config(config(400))]

    #[test]
    fn steps_and_maps_never_panic(a in number(), b in number(), theta in number(), radius in number(),
                                  n in count(), samples in size(), steps in size()) {
        let step = MovementStep { method: Method::Viviani, a, b, radius, theta };
        for &method in Method::ALL {
            let step = MovementStep { method, ..step };
            match timed("simulate", || simulate(&step, n.min(4), samples))? {
                Ok(sim) => prop_assert_eq!(sim.phi.len(), sim.psi.len()),
                Err(e) => prop_assert!(e.name == "samples_per_step" && e.bytes > e.available as u128),
            }
            let _ = step.point(a);
            let _ = step.admissible();
        }
        let _ = circle_step(a, b, radius);
        let _ = timed("solve_radii", || solve_radii(a, b, radius, theta))?;
        let _ = timed("solve_shape", || solve_shape(a, b, &step_grid(64), theta))?;
        let _ = composition(n.clamp(1, 1 << 20), a);
        prop_assert!(wrap_angle(a).is_nan() || wrap_angle(a).abs() <= PI);
        let (h, eta) = circle_steps(&[a, b], &[b, a], radius);
        prop_assert!(h.len() == 2 && eta.len() == 2);
        // Extrapolation takes an even count (the bindings check it); a huge one is refused by the budget.
        let steps = steps.max(1).saturating_mul(2);
        match timed("viviani_steps", || viviani_steps(&[a, 0.15], &[b, 0.01], radius, steps, Scheme::Extrapolated))? {
            Ok((h, _)) => prop_assert!(h[0].is_nan() || h[0] >= 0.0),
            Err(e) => prop_assert!(e.name == "steps"),
        }
    }

    #[test]
    fn maneuvers_never_panic(method in method(), a in number(), b in number(), theta in number(),
                             n in 0..3usize, piece in 0..8usize, phi in number()) {
        let step = MovementStep { method, a, b, radius: 0.2, theta };
        let maneuver = Maneuver::new(&step, n).unwrap();
        if maneuver.pieces() > 0 {
            let p = maneuver.at(piece % maneuver.pieces(), phi);
            prop_assert!(phi.abs() <= 8.0 * PI || p.state.u_a.is_nan());
        }
        prop_assert!(maneuver.stored_nodes() <= n * (crate::trajectory::STORED_NODES + 2 * step.segments().len()));
    }

    #[test]
    fn fastest_executions_never_panic(length in number(), vx in number(), vy in number(),
                                                            speed in number(), acceleration in number(),
                                                            jerk in number(), given in any::<[bool; 3]>(),
                                                            boxed in any::<bool>(), intervals in size()) {
        let pick = |on: bool, v: f64| on.then_some(v);
        let norm = if boxed { crate::topp::Norm::Box } else { crate::topp::Norm::Euclidean };
        let Ok(limits) = crate::topp::Limits::new(pick(given[0], speed), pick(given[1], acceleration), pick(given[2], jerk), norm) else {
            return Ok(());
        };
        // The bindings refuse a line that is not finite and non-zero, as they do a plan's.
        if !(length > 0.0 && length.is_finite() && vx.is_finite() && vy.is_finite() && [vx, vy] != [0.0; 2]) {
            return Ok(());
        }
        let line = crate::topp::Line { length, velocity: [vx, vy] };
        let constraints = limits.constraints();
        if let Ok(profile) = timed("fastest_under", || crate::topp::fastest_under(&line, &constraints, intervals))? {
            // (Its limits are kept to MAX_EXCESS, or it is refused: the core checks that itself.)
            prop_assert!(profile.duration() > 0.0, "{profile:?}");
        }
    }

    #[test]
    fn time_laws_never_panic(timing in prop::sample::select(crate::time_law::Timing::ALL.to_vec()),
                             lengths in prop::collection::vec(number(), 0..6), duration in number(),
                             t in number(), value in number()) {
        use crate::time_law::TimeLaw;
        match TimeLaw::of(timing, &lengths, duration) {
            Ok(law) => {
                let piece = law.piece(t);
                prop_assert!(piece < law.len());
                // (Beyond its pieces a polynomial may overflow; inside, the law's value is finite.)
                let at = law.derivatives(t, piece);
                prop_assert!(!(0.0..=duration).contains(&t) || at[0].is_finite(), "{at:?}");
                let when = timed("time_of", || law.time_of(value))?;
                prop_assert!(value.is_nan() || (when >= 0.0 && when <= duration), "{when}");
            }
            Err(e) => prop_assert!(e.name == "lengths" || e.name == "duration", "{e}"),
        }
    }

    #[test]
    fn budgets_never_panic(elements in any::<u128>(), bytes in any::<u128>()) {
        if let Err(e) = budget::check("x", elements, bytes) {
            prop_assert!(e.bytes > e.available as u128);
        }
    }

    #[test]
    fn bodies_and_their_dynamics_never_panic(radius in number(), mass in number(), load_mass in number(), h in number(),
                                             face in number(), x in number(), y in number(), step in number(),
                                             n in 0..6usize) {
        let p = crate::body::Parameters { load_height: h, face_radius: Some(face), ..crate::body::Parameters::solid(radius, mass, load_mass) };
        let Ok(body) = crate::body::Hemisphere::new(&p) else { return Ok(()) };
        // pi / 2 where the load's moment dwarfs the depth (the planners' domain is (0, pi / 2]).
        prop_assert!(body.max_polar_angle() > 0.0 && body.max_polar_angle() <= 0.5 * PI);
        let start = crate::dynamics::Start { state: crate::geodesic::ContactState { u_o: x, v_o: y, u_a: 0.0, v_a: 0.0, psi: 0.0 }, angular_velocity: [y, x] };
        let loads = vec![crate::dynamics::Load::still([x, y]); 2 * n + 1];
        let sim = crate::dynamics::roll_dynamics(&body, &start, 0.0, step, &loads);
        prop_assert!(sim.t.len() == n + 1);
        let q = crate::dynamics::orientation(&start.state, body.radius());
        let motions = vec![crate::dynamics::Motion::at_rest(q); n];
        let _ = crate::feedforward::feedforward(&body, step, &motions);
    }
}

/// The input on which the Rust fuzz failed CI at stop 24: a triangle plan 1.2e-2 rad from the rim that plain RK4
/// at 8192 steps a step put 1.7e-7 from its target, above the check's 1e-7.
#[test]
fn a_plan_near_the_rim_closes_under_the_refined_independent_check() {
    let request = Request::new(Method::Triangle, 0.2, 3, [0.16600213502411684, -0.21273350221550125], -1.2397945295996926);
    let p = plan(&request).unwrap();
    assert!(closure_residual(&rk4_end(&p.step, p.n, 8192), &request) > 1e-7);
    assert!(closure_residual(&independent_end(&p), &request) <= 1e-9);
}
