//! Parallel parking of the rolling body: `n` equal movement steps carry the contact point from
//! the origin (`psi = 0`) to a target with a desired `psi`. The n-step composition (13)-(17), the
//! step requirements (12) and (18), the heading `theta` (14), (19), and the re-simulation that
//! every plan is verified by; the choice of `n`, the reachable sets of `n` steps, many plans at
//! once, and plans between any two contact states, the paper's maneuver between two geodesic
//! stages (footnote 1).

use crate::budget::{self, TooLarge};
use crate::curves::{Segment, SmoothPiece};
use crate::families::{Image, Method, MovementStep};
use crate::feasibility::{Region, Verdict};
use crate::geodesic::{ContactState, Geodesic, Way};
use crate::integration::{roll, roll_levels_table, romberg, PhiGrid, Rk4, StepTable};
use crate::kinematics::{chart_coordinates, BodyCurve, HalfAngle, PlaneState};
use nalgebra::{Rotation2, Vector2};
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::fmt;
use std::sync::OnceLock;

/// Why no plan was returned.
#[derive(Clone, Debug, PartialEq)]
pub enum PlanError {
    /// An argument is out of its domain; `name` is the argument's name.
    InvalidArgument {
        /// The argument's name.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A turn on the spot: the target is the origin and `psi_des != 0 mod 2 pi`. (18) then asks
    /// `h(a, b) = 0`, which no movement step has, for every `n`.
    TurnOnTheSpot {
        /// The requested `psi_des`.
        psi: f64,
    },
    /// No admissible movement step reaches the target with `n` steps (with `Steps::Auto`: with
    /// any `n` up to [`MAX_SEARCHED_N`]); `smallest_n` is the smallest `n` that does, if any.
    Infeasible {
        /// The steps the request asked for.
        n: Steps,
        /// The smallest `n` up to [`MAX_SEARCHED_N`] that reaches the target, if any.
        smallest_n: Option<usize>,
        /// Why: which condition of (12) or (18) fails.
        detail: String,
    },
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlanError::InvalidArgument { name, reason } => write!(f, "{name}: {reason}"),
            PlanError::TurnOnTheSpot { psi } => write!(
                f,
                "a turn on the spot (target at the origin, psi_des = {psi:.6} != 0 mod 2 pi) needs \
                 h(a, b) = 0, which no movement step has: no n up to {MAX_SEARCHED_N} reaches it"
            ),
            PlanError::Infeasible { n, smallest_n, detail } => {
                match n {
                    Steps::Given(n) => write!(f, "no admissible movement step reaches the target with n = {n} ({detail})")?,
                    Steps::Auto => write!(f, "no admissible movement step reaches the target ({detail})")?,
                }
                match smallest_n {
                    Some(m) => write!(f, "; the smallest n that reaches it is {m}"),
                    None => write!(f, "; no n up to {MAX_SEARCHED_N} reaches it"),
                }
            }
        }
    }
}

impl PlanError {
    /// A few words for a table of many plans.
    pub fn short(&self) -> String {
        match self {
            PlanError::InvalidArgument { name, .. } => format!("invalid {name}"),
            PlanError::TurnOnTheSpot { .. } => "turn on the spot".into(),
            PlanError::Infeasible { smallest_n: Some(m), .. } => format!("needs n = {m}"),
            PlanError::Infeasible { smallest_n: None, .. } => format!("no n up to {MAX_SEARCHED_N}"),
        }
    }
}

impl std::error::Error for PlanError {}

/// The largest `n` a request may ask for: verification integrates every one of the `n` steps.
pub const MAX_N: usize = 10_000;
/// The radii a request may have: (40)-(42) take the squares of body coordinates (up to `R^2`),
/// which must neither overflow nor underflow (with a margin of `1e8` each way).
pub const RADIUS_RANGE: (f64, f64) = (1e-150, 1e150);
/// The largest `n` that `Steps::Auto` tries, and that an infeasible request is searched up to
/// for the smallest `n` that reaches its target.
pub const MAX_SEARCHED_N: usize = 256;
/// No plan is returned whose re-simulated closure residual exceeds this.
pub const MAX_RESIDUAL: f64 = 1e-8;
pub use crate::family::SOLVE_STEPS;
/// Verification integrates the whole maneuver at `2 SOLVE_STEPS` and `SOLVE_STEPS` RK4 steps per
/// movement step (each level Richardson-extrapolated), doubling on until two levels agree within
/// [`VERIFY_AGREEMENT`] (times `R`, and in `psi`); the two combined give the residual. Circles near the hemisphere limit pass close to the chart's pole
/// `(0, +-R, 0)`, where (40)-(42) grow like `1 / cos v_o` and need the finer levels.
pub const VERIFY_AGREEMENT: f64 = 1e-10;
/// The finest verification level, RK4 steps per movement step.
pub const MAX_VERIFY_STEPS: usize = 1 << 17;

/// How many equal movement steps a plan takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Steps {
    /// Exactly this many steps, `1..=MAX_N`.
    Given(usize),
    /// The smallest `n` in `1..=MAX_SEARCHED_N` for which an admissible step reaches the target.
    Auto,
}

/// What the user asks for: reach `target` with relative angle `psi` in `n` equal steps, every
/// body point of every step within `max_polar_angle` of the south pole (in `(0, pi/2]`; `pi/2`
/// is the method's own region on the lower hemisphere).
#[derive(Clone, Copy, Debug)]
pub struct Request {
    /// How the steps are drawn on the body.
    pub method: Method,
    /// Radius `R` of the body.
    pub radius: f64,
    /// The number of steps.
    pub n: Steps,
    /// The desired contact point on the plane; the maneuver starts at the origin.
    pub target: [f64; 2],
    /// The desired relative angle `psi_des`.
    pub psi: f64,
    /// The contact-area limit: the largest polar angle of a body point, in `(0, pi/2]`.
    pub max_polar_angle: f64,
}

impl Request {
    /// `n` given steps on the method's whole region.
    pub fn new(method: Method, radius: f64, n: usize, target: [f64; 2], psi: f64) -> Request {
        Request { method, radius, n: Steps::Given(n), target, psi, max_polar_angle: FRAC_PI_2 }
    }
}

/// A verified plan.
#[derive(Clone, Copy, Debug)]
pub struct Plan {
    /// What was asked for.
    pub request: Request,
    /// The number of steps (the request's, or the smallest that works); 0 for the empty plan
    /// of a request that asks for no motion.
    pub n: usize,
    /// The movement step, repeated `n` times (NaN shape in the empty plan).
    pub step: MovementStep,
    /// The largest polar angle of the step's body points (0 in the empty plan).
    pub max_polar_angle_reached: f64,
    /// `h(a, b)` (a length) of one step.
    pub h_step: f64,
    /// `eta(a, b)` of one step.
    pub eta_step: f64,
    /// `max(|u_ca(end) - target| / R, |psi(end) - psi_des| mod 2 pi)` from re-simulation.
    pub residual: f64,
}

/// Wraps an angle to `(-pi, pi]`.
pub fn wrap_angle(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(TAU);
    if wrapped > PI {
        wrapped - TAU
    } else {
        wrapped
    }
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

/// The branches of (12) that meet the image's range of `eta`, in order of increasing `|eta|`.
fn requirements(image: &Image, n: usize, h_des: f64, psi_des: f64) -> Vec<Requirement> {
    let base = wrap_angle(psi_des);
    let limit = image.eta_bound();
    let reach = (limit * n as f64 / TAU).ceil() as i64 + 1;
    let mut out: Vec<Requirement> = (-reach..=reach)
        .map(|k| (base + TAU * k as f64) / n as f64)
        .filter(|eta| eta.abs() <= limit)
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

/// The reachable set of `n` steps, branch by branch: for `psi_des` and a branch `k` of (12),
/// `eta = (psi_des + 2 pi k) / n`, and (18) turns the image's `[h_lo(eta), h_hi(eta)]` into the
/// range of `h_des / R`, `|sin(n eta/2) / sin(eta/2)| [h_lo, h_hi]`. Returns the branches `k`
/// and, per branch, the range at each `psi` (NaN where the branch's `eta` is beyond the image).
pub fn reachable_bounds(image: &Image, n: usize, psis: &[f64]) -> (Vec<i64>, Vec<Vec<[f64; 2]>>) {
    let reach = (image.eta_bound() * n as f64 / TAU).ceil() as i64 + 1;
    let branches: Vec<i64> = (-reach..=reach).collect();
    let bounds = branches
        .iter()
        .map(|&k| {
            psis.iter()
                .map(|&psi| {
                    let eta = (wrap_angle(psi) + TAU * k as f64) / n as f64;
                    let gain = composition(n, eta).0.abs();
                    image.range(eta).map_or([f64::NAN; 2], |(lo, hi)| [gain * lo, gain * hi])
                })
                .collect()
        })
        .collect();
    (branches, bounds)
}

/// Whether `n` steps reach `(h_des / R, psi_des)` by the image (on its boundary: yes).
pub fn reachable(image: &Image, n: usize, h_des: f64, psi_des: f64) -> bool {
    if h_des == 0.0 {
        return wrap_angle(psi_des) == 0.0;
    }
    requirements(image, n, h_des, psi_des)
        .into_iter()
        .any(|req| image.range(req.eta).is_some_and(|(lo, hi)| (lo..=hi).contains(&req.h)))
}

/// A step shape meeting a requirement: `(a, b)` and the step's displacement at `theta = 0`.
struct Shape {
    a: f64,
    b: f64,
    chord: Vector2<f64>,
    eta: f64,
}

/// The family's solve on the unit sphere ([`crate::family::StepFamily::solve`]), scaled to the
/// request's radius.
fn solve_requirement(request: &Request, req: Requirement) -> Option<Shape> {
    let radius = request.radius;
    let unit = request.method.solve(req.h / radius, req.eta, request.max_polar_angle)?;
    Some(Shape { a: unit.a * radius, b: unit.b * radius, chord: unit.chord * radius, eta: unit.eta })
}

/// Checks that every field of `request` is in its domain; the error names the field.
pub fn validate(request: &Request) -> Result<(), PlanError> {
    let invalid = |name, reason: &str| Err(PlanError::InvalidArgument { name, reason: reason.into() });
    if !(request.radius.is_finite() && request.radius > 0.0) {
        return invalid("radius", "must be a finite number > 0");
    }
    let (smallest, largest) = RADIUS_RANGE;
    if !(smallest..=largest).contains(&request.radius) {
        return invalid("radius", &format!("must lie in [{smallest:e}, {largest:e}], not {:e}", request.radius));
    }
    if let Steps::Given(n) = request.n {
        if !(1..=MAX_N).contains(&n) {
            return invalid("n", &format!("must be an integer from 1 to {MAX_N}, not {n}"));
        }
    }
    if !request.target.iter().all(|v| v.is_finite()) {
        return invalid("target", "must be two finite numbers");
    }
    if !request.psi.is_finite() {
        return invalid("psi", "must be a finite number");
    }
    if !(request.max_polar_angle > 0.0 && request.max_polar_angle <= FRAC_PI_2) {
        return invalid("max_polar_angle", "must be a number in (0, pi/2]");
    }
    Ok(())
}

/// Plans `request`: solves (12) and (18) on the branches of (12), sets `theta` from the direction
/// of the n-step displacement, and returns the first plan whose re-simulation closes within
/// [`MAX_RESIDUAL`]. A branch is solved only where the image of the admissible region
/// ([`Image`]) says a step may meet it; an infeasible request is told from the image alone (a
/// solve runs only within the image's error of its boundary), with the smallest `n` that works.
/// The target at the origin with `psi_des = 0 mod 2 pi` gives the empty plan, and so does a
/// target whose `h_des / R` underflows (below the smallest normal number; its residual is that).
pub fn plan(request: &Request) -> Result<Plan, PlanError> {
    validate(request)?;
    let h_des = Vector2::from(request.target).norm();
    if h_des / request.radius < f64::MIN_POSITIVE {
        // The origin, to the planner's arithmetic in units of R: h_des / R underflows.
        // (18) asks h(a, b) = 0 on every regular branch, and the singular ones (n eta = 2 pi m)
        // need psi_des = 0 mod 2 pi, where there is nothing to do.
        return if wrap_angle(request.psi) == 0.0 {
            Ok(Plan { residual: h_des / request.radius, ..Plan::empty(request) })
        } else {
            Err(PlanError::TurnOnTheSpot { psi: wrap_angle(request.psi) })
        };
    }
    let image = Image::new(request.method, request.max_polar_angle);
    let found = match request.n {
        Steps::Given(n) => attempt(request, n, &image),
        Steps::Auto => fewest_steps(request, h_des, &image).find_map(|n| attempt(request, n, &image)),
    };
    found.ok_or_else(|| {
        let given = match request.n {
            Steps::Given(n) => Some(n),
            Steps::Auto => None,
        };
        let smallest_n =
            fewest_steps(request, h_des, &image).filter(|&m| Some(m) != given).find(|&m| reaches(request, m, &image));
        let r = request.radius;
        let mut detail = format!("h_des / R = {:.6}, psi_des = {:.6}", h_des / r, wrap_angle(request.psi));
        if request.max_polar_angle < FRAC_PI_2 {
            detail += &format!(", max_polar_angle = {:.6}", request.max_polar_angle);
        }
        if smallest_n.is_none() {
            detail += &format!("; one step moves at most h / R = {:.6}", image.h_max());
        }
        PlanError::Infeasible { n: request.n, smallest_n, detail }
    })
}

/// The `n` worth trying, in increasing order: `n` steps move the contact point by at most
/// `n h_max`.
fn fewest_steps(request: &Request, h_des: f64, image: &Image) -> impl Iterator<Item = usize> {
    let reach = image.h_max() * request.radius * (1.0 + 1e-6);
    let first = if reach > 0.0 { ((h_des / reach).floor() as usize).max(1) } else { MAX_SEARCHED_N + 1 };
    first..=MAX_SEARCHED_N
}

/// Whether `n` steps reach the target, by the image alone where it is sure, else by a solve
/// (without the re-simulation).
fn reaches(request: &Request, n: usize, image: &Image) -> bool {
    let h_des = Vector2::from(request.target).norm();
    requirements(image, n, h_des, request.psi).into_iter().any(|req| match image.verdict(req.h / request.radius, req.eta) {
        Verdict::Inside => true,
        Verdict::Edge => solve_requirement(request, req).is_some(),
        Verdict::Outside => false,
    })
}

fn attempt(request: &Request, n: usize, image: &Image) -> Option<Plan> {
    let target = Vector2::from(request.target);
    let h_des = target.norm();
    requirements(image, n, h_des, request.psi)
        .into_iter()
        .filter(|req| image.verdict(req.h / request.radius, req.eta) != Verdict::Outside)
        .filter_map(|req| solve_requirement(request, req))
        .find_map(|shape| {
            let (gain, turn) = composition(n, shape.eta);
            let total = turn * shape.chord * gain; // d^(0), (16)
                                                   // (14): theta turns d^(0) onto the target; atan2 keeps the sign that (19) loses.
            let theta = wrap_angle(target.y.atan2(target.x) - total.y.atan2(total.x));
            let step = MovementStep { method: request.method, a: shape.a, b: shape.b, radius: request.radius, theta };
            let residual = closure_residual(&verified_end(&step, n, PlaneState::origin())?.end, request);
            let h_step = shape.chord.norm();
            (residual <= MAX_RESIDUAL).then_some(Plan {
                request: *request,
                n,
                step,
                max_polar_angle_reached: step.max_polar_angle(),
                h_step,
                eta_step: shape.eta,
                residual,
            })
        })
}

impl Plan {
    /// No motion: the request's target is the origin and its `psi_des` is 0 mod 2 pi.
    fn empty(request: &Request) -> Plan {
        let step = MovementStep { method: request.method, a: f64::NAN, b: f64::NAN, radius: request.radius, theta: f64::NAN };
        Plan { request: *request, n: 0, step, max_polar_angle_reached: 0.0, h_step: f64::NAN, eta_step: f64::NAN, residual: 0.0 }
    }
}

/// Plans every request, in parallel over the requests; each row's outcome is its own.
pub fn plan_many(requests: &[Request]) -> Vec<Result<Plan, PlanError>> {
    requests.par_iter().map(plan).collect()
}

/// `max(|u_ca(end) - target| / R, |psi(end) - psi_des| mod 2 pi)`.
pub fn closure_residual(end: &PlaneState<f64>, request: &Request) -> f64 {
    let miss = Vector2::new(end.u_a - request.target[0], end.v_a - request.target[1]).norm() / request.radius;
    // psi_des wrapped first: a huge one (1e272) would swallow end.psi in the difference.
    miss.max(wrap_angle(end.psi - wrap_angle(request.psi)).abs())
}

/// The end of a maneuver as verification finds it, and the level that gave it.
#[derive(Clone, Copy, Debug)]
pub struct VerifiedEnd {
    /// The plane state at the maneuver's end.
    pub end: PlaneState<f64>,
    /// RK4 steps per movement step.
    pub steps: usize,
}

/// The planner's verification, as described at [`VERIFY_AGREEMENT`]: levels doubling until two
/// agree, each level Richardson-extrapolated. Level `N` is `(16 RK4(N) - RK4(N / 2)) / 15` over the whole maneuver, and the
/// end returned is the two agreeing levels combined by [`romberg`]; the first
/// comparison is of level `2 SOLVE_STEPS` (twice the solve's steps) with level `SOLVE_STEPS`, both
/// from one evaluation of the body curve's rates on the finer grid (RK4 at `N`, `N / 2` and
/// `N / 4` share their points). Every step of the maneuver is integrated: the `n` steps trace one
/// body curve, so its rates are evaluated once per level and the `n` steps then taken one after
/// another from the states they start at, the first from `start`. `None` if no two levels up to
/// [`MAX_VERIFY_STEPS`] agree, found as soon as the levels stop converging (a gap that is not
/// finite, or two levels in a row no closer than the closest so far): levels at their rounding
/// floor, or at a target that underflows, never agree, and running them to the last level took a
/// minute.
pub fn verified_end(step: &MovementStep, n: usize, start: PlaneState<f64>) -> Option<VerifiedEnd> {
    let segments = step.segments();
    let (mut steps, mut convergence) = (2 * SOLVE_STEPS, Convergence::default());
    while steps <= MAX_VERIFY_STEPS {
        let built;
        let cached = if steps == 2 * SOLVE_STEPS { first_verify_grids(step.method, &segments) } else { None };
        let grids = match cached {
            Some(grids) => grids,
            None => {
                built = segment_grids(&segments, steps, VERIFY_MULTIPLE);
                &built
            }
        };
        let tables: Vec<StepTable> =
            grids.iter().zip(&segments).map(|(grid, seg)| seg.piece.step_table(grid, step.radius, 3)).collect();
        let levels =
            (0..n).fold(vec![Rk4::new(start); 3], |levels, _| tables.iter().fold(levels, |l, table| roll_levels_table(table, l)));
        let [fine, mid, coarse] = [0, 1, 2].map(|k| levels[k].state);
        let extrapolate = |f: PlaneState<f64>, c: PlaneState<f64>| PlaneState {
            u_a: f.u_a + (f.u_a - c.u_a) / 15.0,
            v_a: f.v_a + (f.v_a - c.v_a) / 15.0,
            psi: f.psi + (f.psi - c.psi) / 15.0,
        };
        let (level, previous) = (extrapolate(fine, mid), extrapolate(mid, coarse));
        let gap = level_gap(&level, &previous, step.radius);
        if gap <= VERIFY_AGREEMENT {
            // The two agreeing levels, combined once more (as the solve's model is).
            return Some(VerifiedEnd { end: romberg(fine, mid, coarse), steps });
        }
        if convergence.stopped(gap) {
            return None;
        }
        steps *= 2;
    }
    None
}

/// Whether a verification's levels still converge: they stop at a gap that is not finite, or when
/// [`STALLED_LEVELS`] levels in a row came no closer than the closest gap so far. One level is not
/// enough: near the chart's poles (a circle touching the equator) the first levels are not yet in
/// RK4's asymptotic range, and a gap may grow once before it shrinks.
#[derive(Debug)]
struct Convergence {
    closest: f64,
    stalled: usize,
}

/// Levels in a row that may come no closer before a verification stops.
const STALLED_LEVELS: usize = 2;

impl Default for Convergence {
    fn default() -> Self {
        Self { closest: f64::INFINITY, stalled: 0 }
    }
}

impl Convergence {
    fn stopped(&mut self, gap: f64) -> bool {
        if gap.is_nan() {
            return true;
        }
        if gap < self.closest {
            (self.closest, self.stalled) = (gap, 0);
        } else {
            self.stalled += 1;
        }
        self.stalled >= STALLED_LEVELS
    }
}

/// How far two verification levels lie apart: `max(|u_ca - u_ca'| / R, |psi - psi'|)`, NaN where
/// either is not finite.
fn level_gap(level: &PlaneState<f64>, previous: &PlaneState<f64>, radius: f64) -> f64 {
    let moved = Vector2::new(level.u_a - previous.u_a, level.v_a - previous.v_a).norm() / radius;
    let turned = (level.psi - previous.psi).abs();
    if moved.is_finite() && turned.is_finite() {
        moved.max(turned)
    } else {
        f64::NAN
    }
}

/// The segments' spans of `phi`, `(start, length)` each.
type Layout = Vec<(f64, f64)>;

/// The grids of the first verification level of `method`'s steps, built once for the first step
/// seen (the trigonometry of their nodes is the same for every plan), and the grids for
/// `segments` if they have that step's layout of `phi` (`None` for a family whose segments'
/// spans depend on the shape, when they differ).
fn first_verify_grids<P>(method: Method, segments: &[Segment<P>]) -> Option<&'static [PhiGrid]> {
    static CELLS: [OnceLock<(Layout, Vec<PhiGrid>)>; Method::ALL.len()] = [const { OnceLock::new() }; Method::ALL.len()];
    let layout = segments.iter().map(|s| (s.start, s.length));
    let (cached, grids) = CELLS[method.index()]
        .get_or_init(|| (layout.clone().collect(), segment_grids(segments, 2 * SOLVE_STEPS, VERIFY_MULTIPLE)));
    cached.iter().copied().eq(layout).then_some(grids.as_slice())
}

/// The multiple of RK4 steps each segment's grid of a verification level has: its three levels
/// (RK4 with the grid's steps, half and a quarter as many) take whole steps.
const VERIFY_MULTIPLE: usize = 4;

/// One RK4 grid per segment, `steps_per_step` shared among the segments by `phi` length, each a
/// `multiple` of steps.
pub(crate) fn segment_grids<P>(segments: &[Segment<P>], steps_per_step: usize, multiple: usize) -> Vec<PhiGrid> {
    let steps = segment_steps(segments, steps_per_step, multiple);
    segments.iter().zip(steps).map(|(s, steps)| PhiGrid::new(0.0, s.length, steps)).collect()
}

/// The RK4 steps of each segment's grid in [`segment_grids`]: `steps_per_step` in all (rounded
/// where the segments end to a `multiple`, so that odd counts are not rounded up twice), at least
/// one `multiple` a segment (taken from the longest while it has more, so that the sum holds).
fn segment_steps<P>(segments: &[Segment<P>], steps_per_step: usize, multiple: usize) -> Vec<usize> {
    let at = |phi: f64| multiple * (steps_per_step as f64 * phi / (4.0 * PI * multiple as f64)).round() as usize;
    let mut steps: Vec<usize> = segments.iter().map(|s| at(s.start + s.length) - at(s.start)).collect();
    // A segment too short for a step of its own takes one from the longest, while that has more.
    while let Some(empty) = steps.iter().position(|&s| s == 0) {
        let longest = (0..steps.len()).max_by_key(|&k| steps[k]).expect("a segment");
        if steps[longest] > multiple {
            steps[longest] -= multiple;
        }
        steps[empty] = multiple;
    }
    steps
}

/// A maneuver sampled at every RK4 node. `stage` numbers the stages of a composite plan (0 for
/// a plan's movement steps); `phi` is the stage's own parameter: for movement steps it counts on
/// across the steps (`4 pi` a step), for a geodesic it is the arc angle from the stage's start.
#[derive(Clone, Debug, Default)]
pub struct Simulation {
    /// The stage of each sample.
    pub stage: Vec<usize>,
    /// The stage's own parameter at each sample.
    pub phi: Vec<f64>,
    /// The contact point on the body.
    pub body: Vec<[f64; 3]>,
    /// Its first chart coordinate (2).
    pub u_o: Vec<f64>,
    /// Its second chart coordinate (2).
    pub v_o: Vec<f64>,
    /// The contact point on the plane, first coordinate.
    pub u_a: Vec<f64>,
    /// The contact point on the plane, second coordinate.
    pub v_a: Vec<f64>,
    /// The relative angle.
    pub psi: Vec<f64>,
}

impl Simulation {
    fn record(&mut self, stage: usize, phi: f64, point: [f64; 3], radius: f64, s: &PlaneState<f64>) {
        let (u_o, v_o) = chart_coordinates(&point, radius);
        self.stage.push(stage);
        self.phi.push(phi);
        self.body.push(point);
        self.u_o.push(u_o);
        self.v_o.push(v_o);
        self.u_a.push(s.u_a);
        self.v_a.push(s.v_a);
        self.psi.push(s.psi);
    }
}

/// Bytes of one recorded node of a [`Simulation`]: the stage, `phi`, the body point, `u_o, v_o,
/// u_a, v_a, psi`.
pub const SIMULATION_NODE_BYTES: u128 = 10 * 8;

/// Integrates (40)-(42) through `n` repetitions of `step` from the origin, `samples_per_step` RK4
/// steps per movement step, recording every node; refused before allocating if the nodes would
/// not fit in memory.
pub fn simulate(step: &MovementStep, n: usize, samples_per_step: usize) -> Result<Simulation, TooLarge> {
    simulate_motions(&ContactState::at_pole(PlaneState::origin()), &[Motion::Steps(*step, n)], samples_per_step)
}

/// Integrates (40)-(42) through `motions` in order from `start`, each starting where the one
/// before ended: `samples_per_step` RK4 steps per movement step and per geodesic stage. Every
/// node is recorded; each stage begins with its first node (the last of the stage before).
/// Refused before allocating if the nodes would not fit in memory.
pub fn simulate_motions(start: &ContactState, motions: &[Motion], samples_per_step: usize) -> Result<Simulation, TooLarge> {
    let nodes = 1 + motions
        .iter()
        .map(|motion| match motion {
            Motion::Steps(_, 0) => 0,
            Motion::Steps(step, n) => {
                segment_steps(&step.segments(), samples_per_step, 1).iter().map(|&s| s as u128).sum::<u128>() * *n as u128
            }
            Motion::Geodesic(_) => samples_per_step as u128,
        })
        .sum::<u128>();
    // The grids hold two half angles a step.
    budget::check("samples_per_step", nodes, SIMULATION_NODE_BYTES + 32)?;
    let capacity = nodes as usize;
    let mut out = Simulation {
        stage: Vec::with_capacity(capacity),
        phi: Vec::with_capacity(capacity),
        body: Vec::with_capacity(capacity),
        u_o: Vec::with_capacity(capacity),
        v_o: Vec::with_capacity(capacity),
        u_a: Vec::with_capacity(capacity),
        v_a: Vec::with_capacity(capacity),
        psi: Vec::with_capacity(capacity),
    };
    let mut state = start.plane();
    for (stage, motion) in motions.iter().enumerate() {
        match motion {
            Motion::Steps(_, 0) => {}
            Motion::Steps(step, n) => {
                let segments = step.segments();
                let grids = segment_grids(&segments, samples_per_step, 1);
                for k in 0..*n {
                    for (j, (seg, grid)) in segments.iter().zip(&grids).enumerate() {
                        let offset = 4.0 * PI * k as f64 + seg.start;
                        let first = k == 0 && j == 0;
                        state = roll(&seg.piece, grid, step.radius, state, |i, s| {
                            if i == 0 && !first {
                                return; // the segment's first node is the previous segment's last
                            }
                            let point = seg.piece.at(&grid.node_angle(i)).point;
                            out.record(stage, offset + grid.node(i), point, step.radius, s);
                        });
                    }
                }
            }
            Motion::Geodesic(g) => {
                let (curve, grid) = (g.curve(), PhiGrid::new(0.0, g.polar_angle(), samples_per_step));
                state = roll(&curve, &grid, g.radius, state, |i, s| {
                    out.record(stage, grid.node(i), curve.at(&grid.node_angle(i)).point, g.radius, s);
                });
            }
        }
    }
    Ok(out)
}

/// What the user asks for: a plan from the contact state `start` to the contact state `goal`,
/// the parking stage in `n` equal steps of `method`.
#[derive(Clone, Copy, Debug)]
pub struct BetweenRequest {
    /// How the parking stage's steps are drawn.
    pub method: Method,
    /// Radius `R` of the body.
    pub radius: f64,
    /// The parking stage's number of steps.
    pub n: Steps,
    /// The contact state the plan starts from.
    pub start: ContactState,
    /// The contact state it ends in.
    pub goal: ContactState,
    /// `start` and `goal` must lie within this polar angle of the south pole (in `(0, pi/2]`), and
    /// so must every body point of the parking stage.
    pub max_polar_angle: f64,
}

/// One stage's motion on the body: a geodesic, or `n` repetitions of a movement step.
#[derive(Clone, Copy, Debug)]
pub enum Motion {
    /// A geodesic stage.
    Geodesic(Geodesic),
    /// `n` repetitions of a movement step.
    Steps(MovementStep, usize),
}

/// A verified plan between two contact states: the geodesic from the start's contact point to the
/// pole, the paper's parking maneuver, the geodesic from the pole to the goal's contact point. A
/// stage of zero length is `None`.
#[derive(Clone, Copy, Debug)]
pub struct CompositePlan {
    /// What was asked for.
    pub request: BetweenRequest,
    /// The geodesic from the start's contact point to the pole.
    pub first: Option<Geodesic>,
    /// The parking stage as the paper's plan from the origin: it starts at the first stage's end
    /// state `(p, psi_0)`, which turns its path by `R_z(-psi_0)` and moves it by `p`.
    pub parking: Option<Plan>,
    /// The geodesic from the pole to the goal's contact point.
    pub last: Option<Geodesic>,
    /// The end-to-end re-simulation against all five goal coordinates:
    /// `max(|u_ca - goal| / R, |u_o - goal|, |v_o - goal|, |psi - psi_goal| mod 2 pi)`.
    pub residual: f64,
}

impl CompositePlan {
    /// The planned contact state at the start of every stage and at the end (one more than the
    /// stages), from the closed forms and the parking plan's request; `psi` runs on continuously,
    /// so the end's may differ from the goal's by a multiple of 2 pi.
    pub fn junctions(&self) -> Vec<ContactState> {
        let mut states = vec![self.request.start];
        let mut state = self.request.start;
        if let Some(g) = self.first {
            state = g.end(state.plane());
            states.push(state);
        }
        if let Some(p) = self.parking {
            // psi_des on the branch of (12) that the steps take: n eta = psi_des + 2 pi k.
            let turns = ((p.n as f64 * p.eta_step - p.request.psi) / TAU).round();
            let psi = p.request.psi + TAU * turns;
            let moved = PlaneState { u_a: p.request.target[0], v_a: p.request.target[1], psi };
            state = ContactState::at_pole(state.plane().after(&moved));
            states.push(state);
        }
        if let Some(g) = self.last {
            states.push(g.end(state.plane()));
        }
        states
    }

    /// The stages' motions, in order.
    pub fn motions(&self) -> Vec<Motion> {
        let parking = self.parking.map(|p| Motion::Steps(p.step, p.n));
        [self.first.map(Motion::Geodesic), parking, self.last.map(Motion::Geodesic)].into_iter().flatten().collect()
    }
}

/// A parking stage whose target is within this distance of the origin (times `R`) and whose
/// `psi_des` is within this angle of 0 (mod 2 pi) is left out: four orders below
/// [`MAX_RESIDUAL`], and measured by the residual all the same.
pub const ZERO_STAGE: f64 = 1e-12;

fn validate_between(request: &BetweenRequest) -> Result<(), PlanError> {
    let invalid = |name, reason: String| Err(PlanError::InvalidArgument { name, reason });
    let limit = request.max_polar_angle;
    if !(limit > 0.0 && limit <= FRAC_PI_2) {
        return invalid("max_polar_angle", format!("must lie in (0, pi/2], not {limit}"));
    }
    for (name, state) in [("start", &request.start), ("goal", &request.goal)] {
        let s = state;
        if ![s.u_o, s.v_o, s.u_a, s.v_a, s.psi].iter().all(|v| v.is_finite()) {
            return invalid(name, "must be five finite numbers (u_o, v_o, u_a, v_a, psi)".into());
        }
        if !s.in_chart() {
            return invalid(
                name,
                format!("the contact point (u_o, v_o) = ({}, {}) must lie in the chart of the lower hemisphere, |u_o|, |v_o| < pi/2 (polar angle arccos(cos u_o cos v_o) < pi/2)", s.u_o, s.v_o),
            );
        }
        if s.polar_angle() > limit {
            return invalid(
                name,
                format!("the contact point's polar angle {:.6} exceeds max_polar_angle = {limit:.6}", s.polar_angle()),
            );
        }
    }
    validate(&Request {
        method: request.method,
        radius: request.radius,
        n: request.n,
        target: [0.0; 2],
        psi: 0.0,
        max_polar_angle: limit,
    })?;
    let (start, goal) = (&request.start, &request.goal);
    let distance = (goal.u_a - start.u_a).hypot(goal.v_a - start.v_a) / request.radius;
    if !distance.is_finite() {
        return invalid("goal", format!("its distance from start over radius overflows ({distance})"));
    }
    Ok(())
}

/// Plans `request`: the geodesic from the start's contact point to the pole and the one from the
/// pole to the goal's are closed forms ([`Geodesic::end`]); the parking stage between them is
/// [`plan`] for the target and `psi_des` that carry the first stage's end state to the state that
/// the last stage starts from (by the plane symmetry, [`PlaneState::relative_to`]). The whole is
/// then re-simulated stage after stage for its residual.
pub fn plan_between(request: &BetweenRequest) -> Result<CompositePlan, PlanError> {
    validate_between(request)?;
    let (start, goal, radius) = (request.start, request.goal, request.radius);
    let first = Geodesic::new(start.u_o, start.v_o, Way::ToPole, radius);
    let last = Geodesic::new(goal.u_o, goal.v_o, Way::FromPole, radius);
    let from = first.map_or(start.plane(), |g| g.end(start.plane()).plane());
    // The last stage run backwards from the goal: the state it must start from at the pole.
    let to = last.map_or(goal.plane(), |g| g.reversed().end(goal.plane()).plane());
    let relative = to.relative_to(&from);
    let target = [relative.u_a, relative.v_a];
    let trivial = target[0].hypot(target[1]) / radius <= ZERO_STAGE && wrap_angle(relative.psi).abs() <= ZERO_STAGE;
    let parking = if trivial {
        None
    } else {
        let parking = Request {
            method: request.method,
            radius,
            n: request.n,
            target,
            psi: relative.psi,
            max_polar_angle: request.max_polar_angle,
        };
        let stage = |detail: String| {
            format!("the parking stage to ({:.6}, {:.6}) with psi_des = {:.6}: {detail}", target[0], target[1], relative.psi)
        };
        let found = plan(&parking).map_err(|e| match e {
            PlanError::Infeasible { n, smallest_n, detail } => PlanError::Infeasible { n, smallest_n, detail: stage(detail) },
            PlanError::TurnOnTheSpot { .. } => {
                PlanError::Infeasible { n: request.n, smallest_n: None, detail: stage(e.to_string()) }
            }
            other => other,
        })?;
        Some(found)
    };
    let mut composite = CompositePlan { request: *request, first, parking, last, residual: f64::NAN };
    let end = verified_motions_end(&start, &composite.motions()).ok_or_else(|| PlanError::Infeasible {
        n: request.n,
        smallest_n: None,
        detail: "the re-simulation of the stages did not settle".into(),
    })?;
    composite.residual = between_residual(&end, &goal, radius);
    if composite.residual > MAX_RESIDUAL {
        let detail = format!("the re-simulated stages miss the goal by {:.1e}", composite.residual);
        return Err(PlanError::Infeasible { n: request.n, smallest_n: None, detail });
    }
    Ok(composite)
}

/// `max(|u_ca - goal| / R, |u_o - goal|, |v_o - goal|, |psi - psi_goal| mod 2 pi)`.
pub fn between_residual(end: &ContactState, goal: &ContactState, radius: f64) -> f64 {
    let plane = (end.u_a - goal.u_a).hypot(end.v_a - goal.v_a) / radius;
    plane.max((end.u_o - goal.u_o).abs()).max((end.v_o - goal.v_o).abs()).max(wrap_angle(end.psi - goal.psi).abs())
}

/// RK4 steps of the first verification level of a geodesic stage.
const GEODESIC_STEPS: usize = 256;

/// A geodesic stage's end by integration: Romberg-combined RK4 levels, doubled until two agree
/// within [`VERIFY_AGREEMENT`] (times `R`, and in `psi`), up to [`MAX_VERIFY_STEPS`], stopped
/// as [`verified_end`] is.
fn verified_geodesic_end(g: &Geodesic, start: PlaneState<f64>) -> Option<PlaneState<f64>> {
    let mut previous = g.rolled_end(start, GEODESIC_STEPS);
    let (mut steps, mut convergence) = (2 * GEODESIC_STEPS, Convergence::default());
    while steps <= MAX_VERIFY_STEPS {
        let level = g.rolled_end(start, steps);
        let gap = level_gap(&level, &previous, g.radius);
        if gap <= VERIFY_AGREEMENT {
            return Some(level);
        }
        if convergence.stopped(gap) {
            return None;
        }
        previous = level;
        steps *= 2;
    }
    None
}

/// The end of `motions` from `start` by integration, each stage from where the one before ended
/// (movement steps by [`verified_end`], geodesics by Romberg-combined RK4); the contact point is
/// the last curve's end point. `None` if a stage's integration does not settle.
pub fn verified_motions_end(start: &ContactState, motions: &[Motion]) -> Option<ContactState> {
    motions.iter().try_fold(*start, |state, motion| match motion {
        Motion::Steps(step, n) => {
            let end = verified_end(step, *n, state.plane())?.end;
            Some(ContactState::at_body(&step.point(4.0 * PI), step.radius, end))
        }
        Motion::Geodesic(g) => {
            let end = verified_geodesic_end(g, state.plane())?;
            let point = g.curve().at(&HalfAngle::new(g.polar_angle())).point;
            Some(ContactState::at_body(&point, g.radius, end))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_example(method: Method) -> Request {
        Request::new(method, 0.2, 4, [0.2, 0.3], PI / 6.0)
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
        for n in [Steps::Given(3), Steps::Auto] {
            let request = Request { target: [0.0, 0.0], psi: 1.0, n, ..paper_example(Method::Circles) };
            assert!(matches!(plan(&request), Err(PlanError::TurnOnTheSpot { .. })));
        }
    }

    #[test]
    fn no_motion_is_the_empty_plan() {
        for psi in [0.0, TAU, -2.0 * TAU] {
            let request = Request { target: [0.0, 0.0], psi, n: Steps::Auto, ..paper_example(Method::Viviani) };
            let p = plan(&request).unwrap();
            assert_eq!((p.n, p.residual), (0, 0.0));
            assert!(p.step.a.is_nan() && p.h_step.is_nan());
        }
    }

    #[test]
    fn a_target_too_far_for_n_names_a_larger_n() {
        for &method in Method::ALL {
            // h_des / R = 5.6: beyond one step of the paper's methods (at most 3.2 R and 2.1 R);
            // a polygon's n steps never reach it, but 0.15 m is beyond one triangle step (h < |eta| R)
            // and 0.09 m beyond one rectangle step (h < 0.8 R |eta|).
            let far = [[1.0, 0.5], [0.12, 0.09], [0.072, 0.054]].into_iter().find_map(|target| {
                let request = Request { n: Steps::Given(1), target, ..paper_example(method) };
                match plan(&request) {
                    Err(PlanError::Infeasible { smallest_n: Some(m), .. }) => Some((request, m)),
                    _ => None,
                }
            });
            let (request, m) = far.unwrap_or_else(|| panic!("{method:?}: no target beyond one step names a larger n"));
            assert!(m > 1);
            assert_eq!(plan(&Request { n: Steps::Auto, ..request }).unwrap().n, m);
            assert!(plan(&Request { n: Steps::Given(m), ..request }).is_ok());
            assert!(plan(&Request { n: Steps::Given(m - 1), ..request }).is_err());
        }
    }

    #[test]
    fn beyond_every_n_the_error_says_so() {
        // 750 R is more than 256 steps of at most ~2.03 R each.
        let request = Request { target: [150.0, 0.0], n: Steps::Auto, ..paper_example(Method::Viviani) };
        match plan(&request) {
            Err(e @ PlanError::Infeasible { smallest_n: None, .. }) => assert!(e.to_string().contains("at most")),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_polar_limit_holds_for_every_step() {
        // A polygon's n equal steps under a tighter limit reach only targets of a smaller h_des /
        // |psi_des| (its h / |eta| falls with the polar extent): nearer targets, milder limits.
        let cases = [
            (Method::Circles, [0.2, 0.3], 0.8),
            (Method::Viviani, [0.2, 0.3], 0.8),
            (Method::Triangle, [0.01, 0.015], 0.8),
            (Method::Rectangle, [0.04, 0.06], 0.95),
        ];
        for (method, target, tighter) in cases {
            let example = Request { target, ..paper_example(method) };
            let free = plan(&example).unwrap();
            let limit = tighter * free.max_polar_angle_reached;
            let request = Request { max_polar_angle: limit, n: Steps::Auto, ..example };
            let p = plan(&request).unwrap();
            assert!(p.max_polar_angle_reached <= limit && p.n > 4, "{method:?}: {p:?}");
            // The curve's largest polar angle, from the body points.
            let farthest = (0..=4000)
                .map(|i| 4.0 * PI * i as f64 / 4000.0)
                .chain(p.step.segments().iter().map(|s| s.start)) // a polygon's vertices
                .map(|phi| (-p.step.point(phi)[2] / p.step.radius).clamp(-1.0, 1.0).acos())
                .fold(0.0, f64::max);
            assert!(farthest <= p.max_polar_angle_reached + 1e-12 && farthest > p.max_polar_angle_reached - 1e-6);
            assert!(plan(&Request { n: Steps::Given(p.n - 1), ..request }).is_err());
        }
    }

    #[test]
    fn a_huge_psi_des_plans_as_its_wrapped_angle() {
        // Found by the fuzz suite's time bound: at psi_des = -1.2e272 every solve's closure
        // residual lost end.psi in the difference, so every n up to 256 was refused (5 s).
        let request = Request {
            method: Method::Circles,
            radius: 0.8506939640468606,
            n: Steps::Auto,
            target: [0.0, 0.6625699617401349],
            psi: -1.2199923124263707e272,
            max_polar_angle: 0.7111128900829945,
        };
        let (huge, wrapped) = (plan(&request).unwrap(), plan(&Request { psi: wrap_angle(request.psi), ..request }).unwrap());
        assert_eq!(huge.n, wrapped.n);
        let (h, w) = (huge.step, wrapped.step);
        assert!((h.a - w.a).abs().max((h.b - w.b).abs()).max((h.theta - w.theta).abs()) < 1e-12, "{h:?} {w:?}");
        assert!(huge.residual <= MAX_RESIDUAL);
    }

    #[test]
    fn a_verification_stops_when_its_levels_stall_or_are_not_finite() {
        let stops = |gaps: &[f64]| {
            let mut convergence = Convergence::default();
            gaps.iter().position(|&gap| convergence.stopped(gap))
        };
        assert_eq!(stops(&[1e-3, 2e-3, 1e-4, 1e-6]), None); // one level further apart: not yet
        assert_eq!(stops(&[1e-3, 2e-3, 1e-3, 1e-4]), Some(2)); // two in a row no closer than 1e-3
        assert_eq!(stops(&[1e-3, f64::NAN]), Some(1));
        assert_eq!(stops(&[1e-3, 1e-3, 1e-4, 1e-4, 1e-5]), None); // stalls, each followed by progress
    }

    #[test]
    fn requests_whose_scaled_quantities_underflow_or_overflow_are_answered_at_once() {
        // Once 67 s: at R = f64::MAX every body coordinate's square overflows, no two verification
        // levels agreed, and every n up to 256 ran its verification to the last level.
        let request = Request {
            method: Method::Circles,
            radius: f64::MAX,
            n: Steps::Auto,
            target: [0.89, 0.17],
            psi: -0.0,
            max_polar_angle: 0.71,
        };
        let clock = std::time::Instant::now();
        let answer = plan(&request);
        assert!(clock.elapsed() < std::time::Duration::from_millis(10), "{:?}", clock.elapsed());
        match answer {
            Err(e @ PlanError::InvalidArgument { name: "radius", .. }) => assert!(e.to_string().contains("1e150"), "{e}"),
            other => panic!("{other:?}"),
        }
        // h_des / R below the smallest normal number is the origin to the planner: the empty plan
        // with that residual, or a turn on the spot.
        let tiny = Request { radius: 1e150, target: [0.89e-159, 0.17e-159], max_polar_angle: FRAC_PI_2, ..request };
        let p = plan(&tiny).unwrap();
        assert!(p.n == 0 && p.residual > 0.0 && p.residual < f64::MIN_POSITIVE, "{p:?}");
        assert!(matches!(plan(&Request { psi: 0.5, ..tiny }), Err(PlanError::TurnOnTheSpot { .. })));
        // A verification whose levels are not finite stops at its first level.
        let step = MovementStep { method: Method::Circles, a: 0.3 * f64::MAX, b: 0.2 * f64::MAX, radius: f64::MAX, theta: 0.0 };
        let clock = std::time::Instant::now();
        assert!(verified_end(&step, 16, PlaneState::origin()).is_none()); // 0.5 s to the last level
        assert!(clock.elapsed() < std::time::Duration::from_millis(100), "{:?}", clock.elapsed());
    }

    #[test]
    fn invalid_requests_name_the_argument() {
        let base = paper_example(Method::Viviani);
        for (request, name) in [
            (Request { radius: -1.0, ..base }, "radius"),
            (Request { radius: f64::NAN, ..base }, "radius"),
            (Request { radius: 2.0 * RADIUS_RANGE.1, ..base }, "radius"),
            (Request { radius: 0.5 * RADIUS_RANGE.0, ..base }, "radius"),
            (Request { n: Steps::Given(0), ..base }, "n"),
            (Request { n: Steps::Given(MAX_N + 1), ..base }, "n"),
            (Request { n: Steps::Given(usize::MAX), ..base }, "n"),
            (Request { max_polar_angle: 0.0, ..base }, "max_polar_angle"),
            (Request { max_polar_angle: 2.0, ..base }, "max_polar_angle"),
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
    fn a_maneuver_from_any_plane_state_is_the_one_from_the_origin_moved_and_turned() {
        // The plane symmetry of (3)-(5), checked by integrating from (p, psi_0) itself.
        let p = plan(&paper_example(Method::Viviani)).unwrap();
        let local = verified_end(&p.step, 4, PlaneState::origin()).unwrap().end;
        for start in [PlaneState { u_a: 0.3, v_a: -0.2, psi: 1.1 }, PlaneState { u_a: -2.0, v_a: 5.0, psi: -2.9 }] {
            let rolled = verified_end(&p.step, 4, start).unwrap().end;
            let moved = start.after(&local);
            let miss = (rolled.u_a - moved.u_a).hypot(rolled.v_a - moved.v_a).max((rolled.psi - moved.psi).abs());
            assert!(miss < 1e-13, "{rolled:?} vs {moved:?}");
            let back = moved.relative_to(&start);
            assert!((back.u_a - local.u_a).abs() < 1e-15 && (back.psi - local.psi).abs() < 1e-15);
        }
    }

    fn between(method: Method, start: ContactState, goal: ContactState) -> BetweenRequest {
        BetweenRequest { method, radius: 0.2, n: Steps::Auto, start, goal, max_polar_angle: FRAC_PI_2 }
    }

    #[test]
    fn plans_between_states_reach_the_goal_by_re_simulation() {
        let start = ContactState { u_o: 0.4, v_o: -0.3, u_a: 0.05, v_a: -0.1, psi: 0.7 };
        let far = ContactState { u_o: -0.2, v_o: 0.5, u_a: 0.25, v_a: 0.2, psi: -1.0 };
        for &method in Method::ALL {
            // A goal nearer the start where n equal polygon steps do not reach the far one.
            let near = ContactState { u_a: 0.08, v_a: -0.02, ..far };
            let goal = if plan_between(&between(method, start, far)).is_ok() { far } else { near };
            let composite = plan_between(&between(method, start, goal)).unwrap();
            assert!(composite.first.is_some() && composite.parking.is_some() && composite.last.is_some());
            assert!(composite.residual < 1e-9, "{composite:?}");
            // The simulation of the stages ends at the goal, and each stage starts where the last ended.
            let sim = simulate_motions(&start, &composite.motions(), 2048).unwrap();
            let last = sim.phi.len() - 1;
            let end = ContactState {
                u_o: sim.u_o[last],
                v_o: sim.v_o[last],
                u_a: sim.u_a[last],
                v_a: sim.v_a[last],
                psi: sim.psi[last],
            };
            assert!(between_residual(&end, &goal, 0.2) < 1e-8, "{end:?}");
            // The planned junctions are where the simulation passes from stage to stage.
            let junctions = composite.junctions();
            for (junction, k) in junctions[1..3].iter().zip(1..) {
                let j = sim.stage.iter().position(|&s| s == k).unwrap();
                let at = ContactState { u_o: sim.u_o[j], v_o: sim.v_o[j], u_a: sim.u_a[j], v_a: sim.v_a[j], psi: sim.psi[j] };
                assert!(between_residual(&at, junction, 0.2) < 1e-8, "junction {k}: {at:?} vs {junction:?}");
            }
        }
    }

    #[test]
    fn out_and_back_leaves_the_parking_stage_out() {
        let start = ContactState { u_o: 0.4, v_o: -0.3, u_a: 0.05, v_a: -0.1, psi: 0.7 };
        let composite = plan_between(&between(Method::Viviani, start, start)).unwrap();
        assert!(composite.parking.is_none() && composite.first.is_some() && composite.last.is_some());
        assert!(composite.residual < 1e-12, "{composite:?}");
        let pole = ContactState { u_o: 0.0, v_o: 0.0, ..start };
        let still = plan_between(&between(Method::Viviani, pole, pole)).unwrap();
        assert!(still.motions().is_empty() && still.residual == 0.0);
    }

    #[test]
    fn states_outside_the_chart_or_the_limit_name_the_argument() {
        let inside = ContactState { u_o: 0.4, v_o: -0.3, u_a: 0.0, v_a: 0.0, psi: 0.0 };
        let outside = ContactState { u_o: 1.6, ..inside };
        for (request, name) in [
            (between(Method::Viviani, outside, inside), "start"),
            (between(Method::Viviani, inside, ContactState { v_o: f64::NAN, ..inside }), "goal"),
            (BetweenRequest { max_polar_angle: 0.3, ..between(Method::Viviani, inside, inside) }, "start"),
            (BetweenRequest { max_polar_angle: 2.0, ..between(Method::Viviani, inside, inside) }, "max_polar_angle"),
        ] {
            match plan_between(&request) {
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
