//! Parallel parking of the rolling body: `n` equal movement steps carry the contact point from
//! the origin (`psi = 0`) to a target with a desired `psi`. The n-step composition (13)-(17), the
//! step requirements (12) and (18), the heading `theta` (14), (19), and the re-simulation that
//! every plan is verified by.

use crate::budget::{self, TooLarge};
use crate::circles::{self, solve_radii};
use crate::curves::{Method, MovementStep, Segment};
use crate::integration::{roll, roll_levels_table, romberg, PhiGrid, StepTable};
use crate::kinematics::{chart_coordinates, BodyCurve, PlaneState};
use crate::viviani::{solve_shape, step_grid};
use nalgebra::{Rotation2, Vector2};
use rayon::prelude::*;
use std::f64::consts::{PI, TAU};
use std::fmt;
use std::sync::OnceLock;

/// Why no plan was returned.
#[derive(Clone, Debug, PartialEq)]
pub enum PlanError {
    /// An argument is out of its domain; `name` is the argument's name.
    InvalidArgument { name: &'static str, reason: String },
    /// No admissible movement step reaches the target with this `n`.
    Infeasible { n: usize, smallest_n: Option<usize>, detail: String },
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlanError::InvalidArgument { name, reason } => write!(f, "{name}: {reason}"),
            PlanError::Infeasible { n, smallest_n, detail } => {
                write!(f, "no admissible movement step reaches the target with n = {n} ({detail})")?;
                match smallest_n {
                    Some(m) => write!(f, "; the smallest n that reaches it is {m}"),
                    None => write!(f, "; no n up to {MAX_SEARCHED_N} reaches it"),
                }
            }
        }
    }
}

impl std::error::Error for PlanError {}

/// The largest `n` a request may ask for: verification integrates every one of the `n` steps.
pub const MAX_N: usize = 10_000;
/// The largest `n` tried when looking for the smallest `n` that reaches an infeasible target.
pub const MAX_SEARCHED_N: usize = 256;
/// No plan is returned whose re-simulated closure residual exceeds this.
pub const MAX_RESIDUAL: f64 = 1e-8;
/// RK4 steps per movement step in the Viviani solve, Richardson-extrapolated with RK4 on half as
/// many.
pub const SOLVE_STEPS: usize = 256;
/// Verification integrates the whole maneuver at `2 SOLVE_STEPS` and `SOLVE_STEPS` RK4 steps per
/// movement step (each level Richardson-extrapolated), doubling on until two levels agree within
/// [`VERIFY_AGREEMENT`] (times `R`, and in `psi`); the two combined give the residual. Circles near the hemisphere limit pass close to the chart's pole
/// `(0, +-R, 0)`, where (40)-(42) grow like `1 / cos v_o` and need the finer levels.
pub const VERIFY_AGREEMENT: f64 = 1e-10;
/// The finest verification level, RK4 steps per movement step.
pub const MAX_VERIFY_STEPS: usize = 1 << 17;

/// What the user asks for: reach `target` with relative angle `psi` in `n` equal steps.
#[derive(Clone, Copy, Debug)]
pub struct Request {
    pub method: Method,
    pub radius: f64,
    pub n: usize,
    pub target: [f64; 2],
    pub psi: f64,
}

/// A verified plan.
#[derive(Clone, Copy, Debug)]
pub struct Plan {
    pub request: Request,
    /// The movement step, repeated `n` times.
    pub step: MovementStep,
    /// `h(a, b)` (a length) and `eta(a, b)` of one step.
    pub h_step: f64,
    pub eta_step: f64,
    /// `max(|u_ca(end) - target| / R, |psi(end) - psi_des| mod 2 pi)` from re-simulation.
    pub residual: f64,
}

/// Wraps an angle to `(-pi, pi]`.
pub fn wrap_angle(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(TAU);
    if wrapped > PI { wrapped - TAU } else { wrapped }
}

/// (16)-(17): the sum `sum_{k<n} R_z(-k eta)` that turns one step's displacement into the n-step
/// displacement. Each step turns the heading by `-eta` (CONVENTIONS.md); the sum is a rotation by
/// `-(n-1) eta / 2` scaled by `sin(n eta/2) / sin(eta/2)` (the limit `n` at `eta = 0`).
pub fn composition(n: usize, eta: f64) -> (f64, Rotation2<f64>) {
    let half = eta / 2.0;
    let gain = if half.sin().abs() < 1e-12 {
        // sin(n x) / sin(x) near x = k pi, to second order.
        let k = (half / PI).round();
        let x = half - k * PI;
        let sign = if (k as i64 * (n as i64 - 1)) % 2 == 0 { 1.0 } else { -1.0 };
        sign * n as f64 * (1.0 - (n * n - 1) as f64 * x * x / 6.0)
    } else {
        (n as f64 * half).sin() / half.sin()
    };
    (gain, Rotation2::new(-(n as f64 - 1.0) * half))
}

/// One branch of (12) and (18): the step must turn `psi` by `eta = (psi_des + 2 pi k) / n` and
/// move the contact point by `h = h_des |sin(eta/2) / sin(n eta/2)|`.
#[derive(Clone, Copy, Debug)]
struct Requirement {
    eta: f64,
    h: f64,
}

/// The largest `|eta|` one step of the method can make.
fn eta_limit(method: Method) -> f64 {
    match method {
        // (11) with zeta in [sqrt(2) pi, 2 pi].
        Method::Circles => (2.0 - std::f64::consts::SQRT_2) * PI,
        // Generously above the largest |eta| of the admissible region (Fig. 9).
        Method::Viviani => 1.0,
    }
}

/// The branches of (12) worth trying, in order of increasing `|eta|`.
fn requirements(method: Method, n: usize, h_des: f64, psi_des: f64) -> Vec<Requirement> {
    let base = wrap_angle(psi_des);
    let limit = eta_limit(method);
    let reach = (limit * n as f64 / TAU).ceil() as i64 + 1;
    let mut out: Vec<Requirement> = (-reach..=reach)
        .map(|k| (base + TAU * k as f64) / n as f64)
        .filter(|eta| eta.abs() < limit)
        .filter_map(|eta| {
            // (18) is h_des / |gain|; its limit at psi_des = 0 is h_des / n. n eta = 2 pi m with
            // m != 0 makes it singular: n equal steps then close a polygon.
            let gain = composition(n, eta).0.abs();
            (gain > 1e-9).then(|| Requirement { eta, h: h_des / gain })
        })
        .collect();
    out.sort_by(|p, q| p.eta.abs().total_cmp(&q.eta.abs()));
    out
}

/// A step shape meeting a requirement: `(a, b)` and the step's displacement at `theta = 0`.
struct Shape {
    a: f64,
    b: f64,
    chord: Vector2<f64>,
    eta: f64,
}

fn solve_requirement(method: Method, radius: f64, req: Requirement, grid: &PhiGrid) -> Option<Shape> {
    match method {
        Method::Circles => {
            let (a, b) = solve_radii(req.h / radius, req.eta, 1.0)?;
            let step = circles::circle_step(a, b, 1.0)?;
            Some(Shape { a: a * radius, b: b * radius, chord: step.chord * radius, eta: step.eta })
        }
        Method::Viviani => {
            let sol = solve_shape(req.h / radius, req.eta, grid)?;
            Some(Shape {
                a: sol.shape[0] * radius,
                b: sol.shape[1] * radius,
                chord: sol.chord * radius,
                eta: sol.eta,
            })
        }
    }
}

pub fn validate(request: &Request) -> Result<(), PlanError> {
    let invalid = |name, reason: &str| Err(PlanError::InvalidArgument { name, reason: reason.into() });
    if !(request.radius.is_finite() && request.radius > 0.0) {
        return invalid("radius", "must be a finite number > 0");
    }
    if !(1..=MAX_N).contains(&request.n) {
        return invalid("n", &format!("must be an integer from 1 to {MAX_N}, not {}", request.n));
    }
    if !request.target.iter().all(|v| v.is_finite()) {
        return invalid("target", "must be two finite numbers");
    }
    if !request.psi.is_finite() {
        return invalid("psi", "must be a finite number");
    }
    Ok(())
}

/// Plans `request`: solves (12) and (18) on the branches of (12), sets `theta` from the direction
/// of the n-step displacement, and returns the first plan whose re-simulation closes within
/// [`MAX_RESIDUAL`].
pub fn plan(request: &Request) -> Result<Plan, PlanError> {
    validate(request)?;
    let h_des = Vector2::from(request.target).norm();
    if h_des == 0.0 {
        // (18) asks h(a, b) = 0 on every regular branch, and the singular ones (n eta = 2 pi m)
        // need psi_des = 0 mod 2 pi, where there is nothing to do.
        let detail = "a turn on the spot needs h(a, b) = 0, which no movement step has".to_string();
        return Err(PlanError::Infeasible { n: request.n, smallest_n: None, detail });
    }
    let grid = solve_grid();
    attempt(request, grid).ok_or_else(|| {
        let smallest_n = (request.n + 1..=MAX_SEARCHED_N)
            .into_par_iter()
            .find_first(|&n| attempt(&Request { n, ..*request }, grid).is_some());
        let detail = format!("h_des / R = {:.6}, psi_des = {:.6}", h_des / request.radius, wrap_angle(request.psi));
        PlanError::Infeasible { n: request.n, smallest_n, detail }
    })
}

fn attempt(request: &Request, grid: &PhiGrid) -> Option<Plan> {
    let target = Vector2::from(request.target);
    let h_des = target.norm();
    requirements(request.method, request.n, h_des, request.psi)
        .into_iter()
        .filter_map(|req| solve_requirement(request.method, request.radius, req, grid))
        .find_map(|shape| {
            let (gain, turn) = composition(request.n, shape.eta);
            let total = turn * shape.chord * gain; // d^(0), (16)
            // (14): theta turns d^(0) onto the target; atan2 keeps the sign that (19) loses.
            let theta = wrap_angle(target.y.atan2(target.x) - total.y.atan2(total.x));
            let step = MovementStep { method: request.method, a: shape.a, b: shape.b, radius: request.radius, theta };
            let residual = closure_residual(&verified_end(&step, request.n)?.end, request);
            let h_step = shape.chord.norm();
            (residual <= MAX_RESIDUAL).then_some(Plan { request: *request, step, h_step, eta_step: shape.eta, residual })
        })
}

/// `max(|u_ca(end) - target| / R, |psi(end) - psi_des| mod 2 pi)`.
pub fn closure_residual(end: &PlaneState<f64>, request: &Request) -> f64 {
    let miss = Vector2::new(end.u_a - request.target[0], end.v_a - request.target[1]).norm() / request.radius;
    miss.max(wrap_angle(end.psi - request.psi).abs())
}

/// The end of a maneuver as verification finds it, and the level that gave it.
#[derive(Clone, Copy, Debug)]
pub struct VerifiedEnd {
    pub end: PlaneState<f64>,
    /// RK4 steps per movement step.
    pub steps: usize,
}

/// The Viviani solve's RK4 grid, built once: its nodes' trigonometry is the same for every plan.
fn solve_grid() -> &'static PhiGrid {
    static GRID: OnceLock<PhiGrid> = OnceLock::new();
    GRID.get_or_init(|| step_grid(SOLVE_STEPS))
}

/// The planner's verification, as described at [`VERIFY_AGREEMENT`]: levels doubling until two
/// agree, each level Richardson-extrapolated. Level `N` is `(16 RK4(N) - RK4(N / 2)) / 15` over the whole maneuver, and the
/// end returned is the two agreeing levels combined by [`romberg`]; the first
/// comparison is of level `2 SOLVE_STEPS` (twice the solve's steps) with level `SOLVE_STEPS`, both
/// from one evaluation of the body curve's rates on the finer grid (RK4 at `N`, `N / 2` and
/// `N / 4` share their points). Every step of the maneuver is integrated: the `n` steps trace one
/// body curve, so its rates are evaluated once per level and the `n` steps then taken one after
/// another from the states they start at. `None` if no two levels up to [`MAX_VERIFY_STEPS`] agree.
pub fn verified_end(step: &MovementStep, n: usize) -> Option<VerifiedEnd> {
    let segments = step.segments();
    let mut steps = 2 * SOLVE_STEPS;
    while steps <= MAX_VERIFY_STEPS {
        let built;
        let grids = if steps == 2 * SOLVE_STEPS {
            first_verify_grids(step.method)
        } else {
            built = segment_grids(&segments, steps);
            &built
        };
        let tables: Vec<StepTable> = grids
            .iter()
            .zip(&segments)
            .map(|(grid, seg)| seg.piece.step_table(grid, step.radius, 3))
            .collect();
        let levels = (0..n).fold(StepTable::start(3), |levels, _| {
            tables.iter().fold(levels, |l, table| roll_levels_table(table, l))
        });
        let [fine, mid, coarse] = [0, 1, 2].map(|k| levels[k].state);
        let extrapolate = |f: PlaneState<f64>, c: PlaneState<f64>| PlaneState {
            u_a: f.u_a + (f.u_a - c.u_a) / 15.0,
            v_a: f.v_a + (f.v_a - c.v_a) / 15.0,
            psi: f.psi + (f.psi - c.psi) / 15.0,
        };
        let (level, previous) = (extrapolate(fine, mid), extrapolate(mid, coarse));
        let moved = Vector2::new(level.u_a - previous.u_a, level.v_a - previous.v_a).norm() / step.radius;
        if moved.max((level.psi - previous.psi).abs()) <= VERIFY_AGREEMENT {
            // The two agreeing levels, combined once more (as the solve's model is).
            return Some(VerifiedEnd { end: romberg(fine, mid, coarse), steps });
        }
        steps *= 2;
    }
    None
}

/// The grids of the first verification level of `method`, built once (the trigonometry of their
/// nodes is the same for every plan).
fn first_verify_grids(method: Method) -> &'static [PhiGrid] {
    static CIRCLES: OnceLock<Vec<PhiGrid>> = OnceLock::new();
    static VIVIANI: OnceLock<Vec<PhiGrid>> = OnceLock::new();
    let cell = match method {
        Method::Circles => &CIRCLES,
        Method::Viviani => &VIVIANI,
    };
    cell.get_or_init(|| {
        let probe = MovementStep { method, a: 0.0, b: 0.0, radius: 1.0, theta: 0.0 };
        segment_grids(&probe.segments(), 2 * SOLVE_STEPS)
    })
}

/// One RK4 grid per segment, `steps_per_step` shared among the segments by `phi` length.
pub(crate) fn segment_grids(segments: &[Segment], steps_per_step: usize) -> Vec<PhiGrid> {
    let steps = segment_steps(segments, steps_per_step);
    segments.iter().zip(steps).map(|(s, steps)| PhiGrid::new(0.0, s.length, steps)).collect()
}

/// The RK4 steps of each segment's grid in [`segment_grids`]: `steps_per_step` in all (rounded
/// where the segments end, so that odd counts are not rounded up twice), at least one a segment.
fn segment_steps(segments: &[Segment], steps_per_step: usize) -> Vec<usize> {
    let end = |s: &Segment| (steps_per_step as f64 * (s.start + s.length) / (4.0 * PI)).round() as usize;
    let start = |s: &Segment| (steps_per_step as f64 * s.start / (4.0 * PI)).round() as usize;
    segments.iter().map(|s| (end(s) - start(s)).max(1)).collect()
}

/// The whole maneuver sampled at every RK4 node: `phi` counts on across steps (`4 pi` a step).
#[derive(Clone, Debug, Default)]
pub struct Simulation {
    pub phi: Vec<f64>,
    pub body: Vec<[f64; 3]>,
    pub u_o: Vec<f64>,
    pub v_o: Vec<f64>,
    pub u_a: Vec<f64>,
    pub v_a: Vec<f64>,
    pub psi: Vec<f64>,
}

/// Bytes of one recorded node of a [`Simulation`]: `phi`, the body point, `u_o, v_o, u_a, v_a, psi`.
pub const SIMULATION_NODE_BYTES: u128 = 9 * 8;

/// Integrates (40)-(42) through `n` repetitions of `step`, `samples_per_step` RK4 steps per
/// movement step, recording every node; refused before allocating if the nodes would not fit in
/// memory.
pub fn simulate(step: &MovementStep, n: usize, samples_per_step: usize) -> Result<Simulation, TooLarge> {
    let segments = step.segments();
    let steps = segment_steps(&segments, samples_per_step);
    let nodes = steps.iter().map(|&s| s as u128).sum::<u128>() * n as u128 + 1;
    // The grids hold two half angles a step.
    budget::check("samples_per_step", nodes, SIMULATION_NODE_BYTES + 32)?;
    let grids = segment_grids(&segments, samples_per_step);
    let capacity = nodes as usize;
    let mut out = Simulation {
        phi: Vec::with_capacity(capacity),
        body: Vec::with_capacity(capacity),
        u_o: Vec::with_capacity(capacity),
        v_o: Vec::with_capacity(capacity),
        u_a: Vec::with_capacity(capacity),
        v_a: Vec::with_capacity(capacity),
        psi: Vec::with_capacity(capacity),
    };
    let mut state = PlaneState::origin();
    for k in 0..n {
        for (seg, grid) in segments.iter().zip(&grids) {
            let offset = 4.0 * PI * k as f64 + seg.start;
            let first = out.phi.is_empty();
            state = roll(&seg.piece, grid, step.radius, state, |i, s| {
                if i == 0 && !first {
                    return; // the segment's first node is the previous segment's last
                }
                let point = seg.piece.at(&grid.node_angle(i)).point;
                let (u_o, v_o) = chart_coordinates(&point, step.radius);
                out.phi.push(offset + grid.node(i));
                out.body.push(point);
                out.u_o.push(u_o);
                out.v_o.push(v_o);
                out.u_a.push(s.u_a);
                out.v_a.push(s.v_a);
                out.psi.push(s.psi);
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_example(method: Method) -> Request {
        Request { method, radius: 0.2, n: 4, target: [0.2, 0.3], psi: PI / 6.0 }
    }

    #[test]
    fn reference_values_of_the_paper_example() {
        // reference-values.json, from an adaptive 8th-order solver at rtol 1e-12.
        for (method, a, b, theta) in [
            (Method::Circles, 0.084617158673, 0.075050336796, -1.640965303280),
            (Method::Viviani, 0.149498926496, 0.007168909945, -0.149121459299),
        ] {
            let p = plan(&paper_example(method)).unwrap();
            assert!((p.step.a - a).abs() < 1e-8 && (p.step.b - b).abs() < 1e-8, "{p:?}");
            assert!((p.step.theta - theta).abs() < 1e-8, "{p:?}");
            assert!(p.residual < 1e-9, "{p:?}");
        }
    }

    #[test]
    fn composition_is_the_sum_of_turned_steps() {
        for (n, eta) in [(1, 0.3), (4, PI / 24.0), (7, -0.8), (5, 2.0 * PI / 5.0), (3, 0.0)] {
            let v = Vector2::new(0.3, -0.1);
            let sum: Vector2<f64> = (0..n).map(|k| Rotation2::new(-(k as f64) * eta) * v).sum();
            let (gain, turn) = composition(n, eta);
            assert!((turn * v * gain - sum).norm() < 1e-12, "n = {n}, eta = {eta}");
        }
    }

    #[test]
    fn a_turn_on_the_spot_is_infeasible_for_every_n() {
        let request = Request { target: [0.0, 0.0], psi: 1.0, ..paper_example(Method::Circles) };
        match plan(&request) {
            Err(PlanError::Infeasible { smallest_n: None, .. }) => {}
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_target_too_far_for_n_names_a_larger_n() {
        let request = Request { n: 1, ..paper_example(Method::Viviani) };
        match plan(&request) {
            Err(PlanError::Infeasible { smallest_n: Some(m), .. }) => {
                assert!(m > 1);
                assert!(plan(&Request { n: m, ..request }).is_ok());
                assert!(plan(&Request { n: m - 1, ..request }).is_err());
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn invalid_requests_name_the_argument() {
        let base = paper_example(Method::Viviani);
        for (request, name) in [
            (Request { radius: -1.0, ..base }, "radius"),
            (Request { radius: f64::NAN, ..base }, "radius"),
            (Request { n: 0, ..base }, "n"),
            (Request { n: MAX_N + 1, ..base }, "n"),
            (Request { n: usize::MAX, ..base }, "n"),
            (Request { target: [f64::INFINITY, 0.0], ..base }, "target"),
            (Request { psi: f64::NAN, ..base }, "psi"),
        ] {
            match plan(&request) {
                Err(PlanError::InvalidArgument { name: got, .. }) => assert_eq!(got, name),
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn a_simulation_has_n_times_samples_plus_one_nodes() {
        // An odd count is split between the two circles, not rounded up on both.
        for (method, samples) in [(Method::Circles, 3), (Method::Circles, 7), (Method::Viviani, 5)] {
            let step = MovementStep { method, a: 0.08, b: 0.07, radius: 0.2, theta: 0.3 };
            assert_eq!(simulate(&step, 4, samples).unwrap().phi.len(), 4 * samples + 1, "{method:?}");
        }
        let step = MovementStep { method: Method::Viviani, a: 0.15, b: 0.01, radius: 0.2, theta: 0.0 };
        assert_eq!(simulate(&step, 4, usize::MAX).unwrap_err().name, "samples_per_step");
    }

    #[test]
    fn angles_wrap_into_the_half_open_circle() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
        assert!((wrap_angle(7.0) - (7.0 - TAU)).abs() < 1e-15);
    }
}
