//! The step family of the generalized Viviani curve (33)-(34) with its admissible region
//! (35)-(37): `h(a, b)` and `eta(a, b)` by RK4 of (40)-(42) over `phi` in `[0, 4 pi]`, their
//! Jacobian by forward-mode differentiation of the integration itself, a damped Newton solve of
//! (12) and (18) for `(a, b)`, the maps of many shapes on SIMD lanes, and the image of the
//! admissible region.
//!
//! Everything is computed on the unit sphere in the normalized parameters `(a/R, b/R)`: `h/R` and
//! `eta` do not depend on `R`.
//!
//! The image, tabulated once: the limit `P` reads `a - |b| >= R cos^2(P/2)`
//! ([`viviani_max_polar_angle`]). For `b >= 0` the largest `h` at a given `eta` lies on the line
//! `a - b = R cos^2(P/2)` (the upper edge, one per limit, cached), the smallest on the region's far
//! boundary (the lower edge, shared by every limit: it ends at `a = R, b = 0`); `eta` rises along
//! both. Each edge is a table of `(eta, h/R)`, read by cubic interpolation. The tests check this
//! against a dense sample of the region.

use crate::budget::{self, TooLarge};
use crate::curves::{Heading, Segment, SmoothPiece};
use crate::family::{Shape, StepFamily, StepJacobian, SOLVE_STEPS};
use crate::feasibility::{Edge, Region};
use crate::integration::{on_best_lanes, roll_levels_table, roll_to_end, romberg, LaneWork, PhiGrid, Scheme, StepTable, LANES};
use crate::kinematics::{BodyCurve, CurvePoint, HalfAngle, PlaneState};
use crate::numbers::{Dual2, Lanes, Real};
use nalgebra::{Matrix2, Vector2};
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::{Arc, OnceLock, RwLock};

/// The family: one step is the whole figure eight (33) with `d(phi) = a - b sin(phi/2)`, `phi` in
/// `[0, 4 pi]`, one smooth piece.
#[derive(Clone, Copy, Debug)]
pub struct VivianiSteps;

impl StepFamily for VivianiSteps {
    const NAME: &'static str = "viviani";
    // One smooth closed curve, tangent to itself at the pole.
    const CORNERS: bool = false;
    // Fig. 9's window.
    const MAP_BOX: [[f64; 2]; 2] = [[0.5, 1.0], [-0.25, 0.25]];
    type Piece = Viviani<f64>;
    type Image = VivianiImage;

    fn segments(a: f64, b: f64, radius: f64, heading: Heading) -> impl Iterator<Item = Segment<Viviani<f64>>> {
        std::iter::once(Segment { start: 0.0, length: 4.0 * PI, piece: Viviani { a, b, radius, heading } })
    }

    fn admissible(a: f64, b: f64, radius: f64) -> bool {
        viviani_admissible(a, b, radius)
    }

    fn max_polar_angle(a: f64, b: f64, radius: f64) -> f64 {
        viviani_max_polar_angle(a, b, radius)
    }

    fn linearize(a: f64, b: f64) -> Option<StepJacobian> {
        if !viviani_admissible(a, b, 1.0) {
            return None;
        }
        let lin = linearize(Vector2::new(a, b), Vector2::zeros(), solve_grid());
        Some(StepJacobian { chord: lin.chord, eta: lin.residual[1], jacobian: lin.jacobian })
    }

    fn image(max_polar_angle: f64) -> VivianiImage {
        VivianiImage { upper: upper_edge(max_polar_angle), lower: lower_edge() }
    }

    fn solve(h: f64, eta: f64, max_polar_angle: f64) -> Option<Shape> {
        let sol = solve_shape(h, eta, solve_grid(), max_polar_angle)?;
        Some(Shape { a: sol.shape[0], b: sol.shape[1], chord: sol.chord, eta: sol.eta })
    }

    fn map(a: &[f64], b: &[f64], radius: f64, steps: usize, scheme: Scheme) -> Result<(Vec<f64>, Vec<f64>), TooLarge> {
        viviani_steps(a, b, radius, steps, scheme)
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

impl SmoothPiece for Viviani<f64> {
    #[inline(always)]
    fn evaluate<T: Real>(&self, angle: &HalfAngle<T>) -> CurvePoint<T> {
        Viviani { a: T::from(self.a), b: T::from(self.b), radius: self.radius, heading: self.heading }.at(angle)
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

/// The solve's RK4 grid, built once: its nodes' trigonometry is the same for every plan.
fn solve_grid() -> &'static PhiGrid {
    static GRID: OnceLock<PhiGrid> = OnceLock::new();
    GRID.get_or_init(|| step_grid(SOLVE_STEPS))
}

/// One Viviani movement step on the unit sphere: plane displacement at `theta = 0` and `eta`.
#[derive(Clone, Copy, Debug)]
pub struct VivianiStep<T> {
    /// The plane displacement of the step at `theta = 0`.
    pub chord: [T; 2],
    /// The step's turn `eta` of `psi`.
    pub eta: T,
}

impl<T: Real> VivianiStep<T> {
    /// `h(a, b) / R`.
    pub fn length(&self) -> T {
        (self.chord[0] * self.chord[0] + self.chord[1] * self.chord[1]).sqrt()
    }
}

/// The RK4 grid of one Viviani step, `phi` in `[0, 4 pi]`.
pub fn step_grid(steps: usize) -> PhiGrid {
    PhiGrid::new(0.0, 4.0 * PI, steps)
}

/// One step for normalized parameters `(alpha, beta) = (a/R, b/R)`, integrated on `grid` by
/// `scheme`. The caller checks admissibility. [`Scheme::Romberg`] is the planner's model of a
/// step: its chord is accurate to ~6e-12 at 256 steps over the admissible region (2e-10 for
/// [`Scheme::Extrapolated`]), whose `h^4` error term cancels.
#[inline(always)]
pub fn integrate_step<T: Real>(alpha: T, beta: T, grid: &PhiGrid, scheme: Scheme) -> VivianiStep<T> {
    let curve = Viviani { a: alpha, b: beta, radius: 1.0, heading: Heading::new(0.0) };
    let end = roll_to_end(&curve, grid, 1.0, PlaneState::origin(), scheme);
    VivianiStep { chord: [end.u_a, end.v_a], eta: end.psi }
}

/// `(h/R, eta)` of `L` cells given on the unit sphere, one kernel call on lanes.
#[inline(always)]
pub fn lanes_step<const L: usize>(alpha: [f64; L], beta: [f64; L], grid: &PhiGrid, scheme: Scheme) -> ([f64; L], [f64; L]) {
    let step = integrate_step(Lanes(alpha), Lanes(beta), grid, scheme);
    (step.length().0, step.eta.0)
}

/// `(h/R, eta)` of four cells on the unit sphere at once, compiled for the processor
/// ([`on_best_lanes`]): the planner's finite-difference probes.
pub(crate) fn batch4(alpha: [f64; 4], beta: [f64; 4], grid: &PhiGrid, scheme: Scheme) -> ([f64; 4], [f64; 4]) {
    struct Four<'a> {
        alpha: [f64; 4],
        beta: [f64; 4],
        grid: &'a PhiGrid,
        scheme: Scheme,
    }
    impl LaneWork for Four<'_> {
        type Output = ([f64; 4], [f64; 4]);
        #[inline(always)]
        fn run(self) -> Self::Output {
            lanes_step::<4>(self.alpha, self.beta, self.grid, self.scheme)
        }
    }
    on_best_lanes(Four { alpha, beta, grid, scheme })
}

/// The step, its residual against the goal `(h/R, eta)`, and the Jacobian of that residual with
/// respect to `(alpha, beta)`, from one integration on dual numbers.
pub(crate) struct Linearization {
    pub(crate) chord: Vector2<f64>,
    pub(crate) residual: Vector2<f64>,
    pub(crate) jacobian: Matrix2<f64>,
}

pub(crate) fn linearize(x: Vector2<f64>, goal: Vector2<f64>, grid: &PhiGrid) -> Linearization {
    let alpha = Dual2::variable(x[0], 0);
    let beta = Dual2::variable(x[1], 1);
    let step = integrate_step(alpha, beta, grid, Scheme::Romberg);
    let length = step.length();
    let (dh, de) = (length.eps, step.eta.eps);
    Linearization {
        chord: Vector2::new(step.chord[0].re, step.chord[1].re),
        residual: Vector2::new(length.re - goal[0], step.eta.re - goal[1]),
        jacobian: Matrix2::new(dh[0], dh[1], de[0], de[1]),
    }
}

/// A coarse table of the map `(alpha, beta) -> (h/R, eta)` over the admissible region, from which
/// Newton takes its starting point. Built once, on first use.
///
/// A uniform grid of the region, and small steps towards its corner `alpha = 1`, where the body
/// curve shrinks to the pole: with `alpha = 1 - t` the curve keeps within `acos(1 - 2 t)`, about
/// `2 sqrt(t)`, of the pole, so that a tight polar limit (or a tiny goal) leaves no node of the
/// uniform grid, whose last row (`t = 1 / 96`) reaches 0.204 rad.
struct StartTable {
    /// `(alpha, beta)`, `(h/R, eta)` and the largest polar angle of the step's body points.
    nodes: Vec<(Vector2<f64>, Vector2<f64>, f64)>,
    /// Spread of `h/R` and of `eta` over the table: the scales of the distance between goals.
    scale: Vector2<f64>,
}

const TABLE_SIDE: usize = 48;
const TABLE_STEPS: usize = 96;
/// Rows of small steps in the table, each at `2^(-1/2)` times the polar angle of the one before.
const SMALL_ROWS: usize = 28;

fn start_table() -> &'static StartTable {
    static TABLE: OnceLock<StartTable> = OnceLock::new();
    TABLE.get_or_init(|| {
        let grid = step_grid(TABLE_STEPS);
        let node = |alpha: f64, beta: f64| {
            viviani_admissible(alpha, beta, 1.0).then(|| {
                let step = integrate_step(alpha, beta, &grid, Scheme::Extrapolated);
                let polar = viviani_max_polar_angle(alpha, beta, 1.0);
                (Vector2::new(alpha, beta), Vector2::new(step.length(), step.eta), polar)
            })
        };
        let mut nodes = Vec::new();
        for i in 0..=TABLE_SIDE {
            for j in 0..=TABLE_SIDE {
                let alpha = 0.5 + 0.5 * i as f64 / TABLE_SIDE as f64;
                let beta = -0.25 + 0.5 * j as f64 / TABLE_SIDE as f64;
                nodes.extend(node(alpha, beta));
            }
        }
        // Small steps: curves within 0.2 rad 2^(-k/2) of the pole, down to about 1e-5 rad, with
        // |b| < 1 - a (35) spanned in eighths.
        for k in 1..=SMALL_ROWS {
            let t = (1.0 - (0.2 * 0.5_f64.powf(k as f64 / 2.0)).cos()) / 2.0;
            for j in -7..=7 {
                nodes.extend(node(1.0 - t, t * j as f64 / 8.0));
            }
        }
        let spread = |k: usize| {
            let values = nodes.iter().map(|(_, v, _)| v[k]);
            values.clone().fold(f64::MIN, f64::max) - values.fold(f64::MAX, f64::min)
        };
        let scale = Vector2::new(spread(0), spread(1));
        StartTable { nodes, scale }
    })
}

impl StartTable {
    /// The table node within `max_polar_angle` whose step is nearest the goal; `None` if no node
    /// is that close to the pole.
    fn nearest(&self, goal: Vector2<f64>, max_polar_angle: f64) -> Option<Vector2<f64>> {
        let inv = Vector2::new(1.0 / self.scale[0], 1.0 / self.scale[1]);
        let (g0, g1) = (goal[0] * inv[0], goal[1] * inv[1]);
        let mut best = (f64::INFINITY, None);
        for (x, v, polar) in &self.nodes {
            let (d0, d1) = (v[0] * inv[0] - g0, v[1] * inv[1] - g1);
            let d = d0 * d0 + d1 * d1;
            if d < best.0 && *polar <= max_polar_angle {
                best = (d, Some(*x));
            }
        }
        best.1
    }
}

/// A converged Viviani step.
#[derive(Clone, Copy, Debug)]
pub struct VivianiSolution {
    /// `(a/R, b/R)`.
    pub shape: Vector2<f64>,
    /// The step's displacement at `theta = 0`, on the unit sphere.
    pub chord: Vector2<f64>,
    /// The step's turn `eta`.
    pub eta: f64,
    /// The Newton iterations it took.
    pub iterations: usize,
}

/// Tolerance on both equations, `|h/R - goal|` and `|eta - goal|`.
pub const TOLERANCE: f64 = 1e-12;
const MAX_ITERATIONS: usize = 40;
/// Backtracking gives up below this step fraction.
const MIN_DAMPING: f64 = 1.0 / 4096.0;

/// RK4 steps of the approach phase of [`solve_shape`] (Richardson-extrapolated): Newton converges
/// on this coarse model first, so that the full model needs one Newton step and one check.
pub const APPROACH_STEPS: usize = 64;
/// Where the approach stops: well below the approach model's own error (~1e-8), above the
/// error of [`probe`]'s residual.
const APPROACH_TOLERANCE: f64 = 1e-10;
/// Simplified-Newton steps on the full model before falling back to Newton there.
const FINE_STEPS: usize = 3;

fn approach_grid() -> &'static PhiGrid {
    static GRID: OnceLock<PhiGrid> = OnceLock::new();
    GRID.get_or_init(|| step_grid(APPROACH_STEPS))
}

/// `(h/R, eta)` residual and chord at `x` on plain `f64`: a check that needs no Jacobian.
/// The curve's rates are evaluated on lanes of RK4 points ([`step_table`]).
fn evaluate(x: Vector2<f64>, goal: Vector2<f64>, grid: &PhiGrid) -> (Vector2<f64>, Vector2<f64>) {
    let curve = Viviani { a: x[0], b: x[1], radius: 1.0, heading: Heading::new(0.0) };
    let levels = roll_levels_table(&curve.step_table(grid, 1.0, 3), StepTable::start(3));
    let end = romberg(levels[0].state, levels[1].state, levels[2].state);
    let step = VivianiStep { chord: [end.u_a, end.v_a], eta: end.psi };
    (Vector2::new(step.length() - goal[0], step.eta - goal[1]), Vector2::new(step.chord[0], step.chord[1]))
}

/// Half-width of the central differences of [`probe`].
const PROBE_WIDTH: f64 = 2e-6;

/// The residual and Jacobian at `x` from the four points `x +- PROBE_WIDTH e_k`, integrated at
/// once on four lanes: the Jacobian by central differences (truncation error ~ width^2, rounding
/// ~ 1e-16 / width relative), the residual as the mean of the four (error ~ width^2). Cheaper than
/// one integration on dual numbers, and accurate enough to steer Newton; the solution itself is
/// checked on plain `f64`. The chord is not computed (zero).
pub(crate) fn probe(x: Vector2<f64>, goal: Vector2<f64>, grid: &PhiGrid) -> Linearization {
    let w = PROBE_WIDTH;
    let alpha = [x[0] + w, x[0] - w, x[0], x[0]];
    let beta = [x[1], x[1], x[1] + w, x[1] - w];
    let (h, eta) = batch4(alpha, beta, grid, Scheme::Extrapolated);
    let mean = |v: [f64; 4]| 0.25 * ((v[0] + v[1]) + (v[2] + v[3]));
    let slope = |v: [f64; 4], k: usize| (v[2 * k] - v[2 * k + 1]) / (2.0 * w);
    Linearization {
        chord: Vector2::zeros(),
        residual: Vector2::new(mean(h) - goal[0], mean(eta) - goal[1]),
        jacobian: Matrix2::new(slope(h, 0), slope(h, 1), slope(eta, 0), slope(eta, 1)),
    }
}

type Linearize = fn(Vector2<f64>, Vector2<f64>, &PhiGrid) -> Linearization;

/// Damped Newton on `grid` from `x` until both residuals are at most `tolerance`, keeping every
/// iterate admissible within `max_polar_angle`, linearizing by `linearize`. Returns the iterate, its linearization and the
/// number of Newton steps.
fn newton(
    mut x: Vector2<f64>,
    goal: Vector2<f64>,
    grid: &PhiGrid,
    tolerance: f64,
    linearize: Linearize,
    max_polar_angle: f64,
) -> Option<(Vector2<f64>, Linearization, usize)> {
    let mut lin = linearize(x, goal, grid);
    for iteration in 0..MAX_ITERATIONS {
        if lin.residual.amax() <= tolerance {
            return Some((x, lin, iteration));
        }
        let step = lin.jacobian.lu().solve(&(-lin.residual))?;
        // Backtrack until the iterate is admissible and the residual decreases.
        let mut damping = 1.0;
        loop {
            let trial = x + step * damping;
            if viviani_admissible_within(trial[0], trial[1], 1.0, max_polar_angle) {
                let next = linearize(trial, goal, grid);
                if next.residual.norm() < (1.0 - 1e-4 * damping) * lin.residual.norm() {
                    (x, lin) = (trial, next);
                    break;
                }
            }
            damping *= 0.5;
            if damping < MIN_DAMPING {
                return None; // blocked by the region's boundary: the goal lies beyond it
            }
        }
    }
    None
}

/// Solves (12) and (18), `h(a, b)/R = length` and `eta(a, b) = eta`, for the step on `grid`
/// ([`integrate_step`] by [`Scheme::Romberg`]: a multiple of 4 RK4 steps) to [`TOLERANCE`], keeping every iterate
/// inside the admissible region and within `max_polar_angle` of the south pole (`pi / 2`: no
/// further limit). `None` where Newton finds no solution; whether the goal lies in the image of
/// the region at all is decided beforehand by [`crate::feasibility`].
///
/// Damped Newton starts from the nearest node of the start table and first converges on the
/// coarse [`APPROACH_STEPS`] model; from there one Newton step on `grid` lands within the
/// tolerance, which a plain `f64` integration (no Jacobian) confirms. Where it does not, damped
/// Newton goes on on `grid`.
pub fn solve_shape(length: f64, eta: f64, grid: &PhiGrid, max_polar_angle: f64) -> Option<VivianiSolution> {
    let goal = Vector2::new(length, eta);
    let start = start_table().nearest(goal, max_polar_angle)?;
    let solution = |shape: Vector2<f64>, residual: Vector2<f64>, chord, iterations| VivianiSolution {
        shape,
        chord,
        eta: residual[1] + eta,
        iterations,
    };
    let mut iterations = 0;
    let mut x = start;
    if grid.steps() > APPROACH_STEPS {
        if let Some((near, _, approach)) = newton(start, goal, approach_grid(), APPROACH_TOLERANCE, probe, max_polar_angle) {
            iterations = approach;
            x = near;
            // Simplified Newton on the full model with the approach model's Jacobian from dual
            // numbers through its integration, which differs from the full one by the approach
            // model's discretization error: from a residual of that size, one step lands within
            // the tolerance.
            let lu = linearize(near, goal, approach_grid()).jacobian.lu();
            let (mut residual, mut chord) = evaluate(x, goal, grid);
            for _ in 0..FINE_STEPS {
                if residual.amax() <= TOLERANCE {
                    return Some(solution(x, residual, chord, iterations));
                }
                let Some(step) = lu.solve(&(-residual)) else { break };
                let trial = x + step;
                if !viviani_admissible_within(trial[0], trial[1], 1.0, max_polar_angle) {
                    break;
                }
                (x, iterations) = (trial, iterations + 1);
                (residual, chord) = evaluate(x, goal, grid);
            }
            if residual.amax() <= TOLERANCE {
                return Some(solution(x, residual, chord, iterations));
            }
        }
    }
    let (x, lin, more) = newton(x, goal, grid, TOLERANCE, linearize, max_polar_angle)?;
    Some(solution(x, lin.residual, lin.chord, iterations + more))
}

/// RK4 steps of each edge's integrations (Romberg-combined with a half and a quarter of them).
const EDGE_STEPS: usize = 256;
/// Nodes along the upper edge and along the lower edge.
const UPPER_NODES: usize = 96;
const LOWER_NODES: usize = 192;
/// Relative and absolute width of the band around the boundary where the verdict is [`Verdict::Edge`](crate::feasibility::Verdict::Edge):
/// well above the edges' interpolation error (~1e-8) and integration error (~1e-11).
const BAND_REL: f64 = 1e-6;
const BAND_ABS: f64 = 1e-9;
/// Upper edges kept for the most recent limits.
const CACHED_LIMITS: usize = 16;

/// The edge through the unit-sphere shapes `cells` (in order of increasing `eta`).
fn edge_through(cells: &[(f64, f64)]) -> Edge {
    let grid = step_grid(EDGE_STEPS);
    let (mut etas, mut hs) = (Vec::new(), Vec::new());
    for chunk in cells.chunks(4) {
        let pick = |k: usize| chunk[k.min(chunk.len() - 1)];
        let alpha = std::array::from_fn(|k| pick(k).0);
        let beta = std::array::from_fn(|k| pick(k).1);
        let (h, eta) = batch4(alpha, beta, &grid, Scheme::Romberg);
        etas.extend_from_slice(&eta[..chunk.len()]);
        hs.extend_from_slice(&h[..chunk.len()]);
    }
    Edge::new(etas, hs)
}

/// `cos^2(P/2)`: the least `a/R - |b|/R` of a Viviani step within polar angle `P`, never below
/// (35)'s open bound `1/2` (nudged inside it).
fn viviani_depth(max_polar_angle: f64) -> f64 {
    let depth = if max_polar_angle >= FRAC_PI_2 { 0.5 } else { (max_polar_angle / 2.0).cos().powi(2) };
    depth.max(0.5 + 1e-12)
}

/// The largest `b/R >= 0` with `(depth + b, b)` admissible, by bisection (0 if none is).
fn far_side(depth: f64) -> f64 {
    if !viviani_admissible(depth, 0.0, 1.0) {
        return 0.0;
    }
    let (mut inside, mut outside) = (0.0, (1.0 - depth) / 2.0); // (35): b < 1 - a
    for _ in 0..60 {
        let mid = 0.5 * (inside + outside);
        if viviani_admissible(depth + mid, mid, 1.0) {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    inside
}

/// The lower edge: the region's far boundary from the corner at `a - b = R/2` to `(R, 0)`.
fn lower_edge() -> &'static Edge {
    static EDGE: OnceLock<Edge> = OnceLock::new();
    EDGE.get_or_init(|| {
        let cells: Vec<(f64, f64)> = (0..LOWER_NODES)
            .rev()
            .map(|k| {
                let depth = viviani_depth(FRAC_PI_2).max(0.5 + 0.5 * k as f64 / LOWER_NODES as f64);
                let b = far_side(depth);
                (depth + b, b)
            })
            .filter(|&(_, b)| b > 0.0)
            .collect();
        edge_through(&cells).prepend_origin()
    })
}

/// The upper edge for a limit: the line `a - b = R cos^2(P/2)`, `b` from 0 to the far boundary.
fn upper_edge(max_polar_angle: f64) -> Arc<Edge> {
    static EDGES: RwLock<Vec<(u64, Arc<Edge>)>> = RwLock::new(Vec::new());
    let key = max_polar_angle.min(FRAC_PI_2).to_bits();
    if let Some((_, edge)) = EDGES.read().unwrap_or_else(|e| e.into_inner()).iter().find(|(k, _)| *k == key) {
        return edge.clone();
    }
    let depth = viviani_depth(max_polar_angle);
    let far = far_side(depth);
    let edge = if far > 0.0 {
        let cells: Vec<(f64, f64)> = (0..=UPPER_NODES)
            .map(|j| {
                let b = far * j as f64 / UPPER_NODES as f64;
                (depth + b, b)
            })
            .collect();
        Arc::new(edge_through(&cells))
    } else {
        Arc::new(Edge::default()) // no admissible step within the limit
    };
    let mut edges = EDGES.write().unwrap_or_else(|e| e.into_inner());
    if edges.len() >= CACHED_LIMITS {
        edges.remove(0);
    }
    edges.push((key, edge.clone()));
    edge
}

/// The image of the Viviani region under a polar limit: the range of `h` lies between two
/// tabulated edges.
#[derive(Clone, Debug)]
pub struct VivianiImage {
    /// The largest `h` at each `eta`, on the line `a - b = R cos^2(P/2)` of the limit.
    upper: Arc<Edge>,
    /// The smallest `h` at each `eta`, on the region's far boundary (the same for every limit).
    lower: &'static Edge,
}

impl Region for VivianiImage {
    fn eta_max(&self) -> f64 {
        self.upper.eta_max()
    }

    fn band(&self, x: f64) -> f64 {
        BAND_REL * x + BAND_ABS
    }

    fn range_within(&self, eta: f64) -> Option<(f64, f64)> {
        if self.upper.len() < 4 {
            return None;
        }
        Some((self.lower.h_at(eta), self.upper.h_at(eta)))
    }
}

/// `(h/R, eta)` for each `(alpha, beta)` of `cells`, [`LANES`] at a time; a short last batch is
/// padded with copies of its first cell.
struct MapCells<'a> {
    cells: &'a [(f64, f64)],
    out: &'a mut [(f64, f64)],
    grid: &'a PhiGrid,
    scheme: Scheme,
}

impl LaneWork for MapCells<'_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        for (cells, out) in self.cells.chunks(LANES).zip(self.out.chunks_mut(LANES)) {
            let pick = |k: usize, f: fn(&(f64, f64)) -> f64| f(cells.get(k).unwrap_or(&cells[0]));
            let alpha = std::array::from_fn(|k| pick(k, |c| c.0));
            let beta = std::array::from_fn(|k| pick(k, |c| c.1));
            let (h, eta) = lanes_step::<LANES>(alpha, beta, self.grid, self.scheme);
            for (k, o) in out.iter_mut().enumerate() {
                *o = (h[k], eta[k]);
            }
        }
    }
}

/// Cells per parallel task: enough batches to amortize scheduling, small enough to balance.
const TASK_CELLS: usize = 64;

/// `h(a, b)` (a length) and `eta(a, b)` of a Viviani step for every cell, by RK4 of (40)-(42)
/// with `steps` steps over `phi` in `[0, 4 pi]` (`scheme` says whether Richardson-extrapolated);
/// refused before allocating if the grid of `steps` would not fit in memory.
pub fn viviani_steps(a: &[f64], b: &[f64], radius: f64, steps: usize, scheme: Scheme) -> Result<(Vec<f64>, Vec<f64>), TooLarge> {
    assert_eq!(a.len(), b.len(), "a and b must have the same length");
    // Two half angles of 16 bytes a step.
    budget::check("steps", 2 * steps as u128 + 1, 16)?;
    let grid = step_grid(steps);
    let admissible: Vec<usize> = (0..a.len()).filter(|&i| viviani_admissible(a[i], b[i], radius)).collect();
    let cells: Vec<(f64, f64)> = admissible.iter().map(|&i| (a[i] / radius, b[i] / radius)).collect();
    let mut values = vec![(0.0, 0.0); cells.len()];
    cells
        .par_chunks(TASK_CELLS)
        .zip(values.par_chunks_mut(TASK_CELLS))
        .for_each(|(cells, out)| on_best_lanes(MapCells { cells, out, grid: &grid, scheme }));
    let mut h = vec![f64::NAN; a.len()];
    let mut eta = vec![f64::NAN; a.len()];
    for (&i, &(length, turn)) in admissible.iter().zip(&values) {
        h[i] = length * radius;
        eta[i] = turn;
    }
    Ok((h, eta))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// The three steps of CONVENTIONS.md, `R = 0.2`: `(a, b, h/R, eta)`.
    const STEPS: [(f64, f64, f64, f64); 3] = [
        (0.15, 0.01, 0.454309830316, 0.181379025506),
        (0.13, 0.005, 0.912216558246, 0.115282341299),
        (0.17, -0.008, 0.159185055965, -0.105446420217),
    ];

    fn step(a: f64, b: f64, steps: usize) -> VivianiStep<f64> {
        integrate_step(a / 0.2, b / 0.2, &step_grid(steps), Scheme::Rk4)
    }

    #[test]
    fn reference_steps() {
        for (a, b, h, eta) in STEPS {
            let s = step(a, b, 4000);
            assert!((s.length() - h).abs() < 1e-11, "h/R at ({a}, {b}): {}", s.length());
            assert!((s.eta - eta).abs() < 1e-11, "eta at ({a}, {b}): {}", s.eta);
        }
    }

    #[test]
    fn shift_is_even_and_phase_odd_in_b() {
        for (alpha, beta) in [(0.75, 0.05), (0.62, 0.1), (0.9, 0.04)] {
            let grid = step_grid(800);
            let plus: VivianiStep<f64> = integrate_step(alpha, beta, &grid, Scheme::Rk4);
            let minus: VivianiStep<f64> = integrate_step(alpha, -beta, &grid, Scheme::Rk4);
            assert!((plus.length() - minus.length()).abs() < 1e-13);
            assert!((plus.eta + minus.eta).abs() < 1e-13);
        }
    }

    #[test]
    fn rk4_converges_at_fourth_order() {
        // CONVENTIONS.md: at R = 0.2, (0.15, 0.01), h to about 2e-10 m with 200 steps, 2e-11 with 400.
        let (a, b, h_ref, _) = STEPS[0];
        let error = |steps| (step(a, b, steps).length() - h_ref).abs() * 0.2;
        let (e200, e400) = (error(200), error(400));
        assert!(e200 < 5e-10 && e400 < 5e-11, "{e200:e} {e400:e}");
        assert!((e200 / e400).log2() > 3.5, "order {}", (e200 / e400).log2());
    }

    #[test]
    fn the_linearized_step_is_the_solve_model_with_its_derivatives() {
        let grid = step_grid(SOLVE_STEPS);
        for (a, b) in [(0.7475, 0.0358), (0.65, -0.1), (0.85, 0.05)] {
            let lin = VivianiSteps::linearize(a, b).unwrap();
            let at = |a: f64, b: f64| integrate_step(a, b, &grid, Scheme::Romberg);
            let s = at(a, b);
            assert!((lin.chord[0] - s.chord[0]).abs().max((lin.chord[1] - s.chord[1]).abs()) < 1e-14);
            assert!((lin.eta - s.eta).abs() < 1e-14);
            let eps = 1e-6;
            for k in 0..2 {
                let (p, m) = if k == 0 { (at(a + eps, b), at(a - eps, b)) } else { (at(a, b + eps), at(a, b - eps)) };
                assert!((lin.jacobian[(0, k)] - (p.length() - m.length()) / (2.0 * eps)).abs() < 1e-7, "dh/d{k}");
                assert!((lin.jacobian[(1, k)] - (p.eta - m.eta) / (2.0 * eps)).abs() < 1e-7, "deta/d{k}");
            }
        }
        assert!(VivianiSteps::linearize(0.4, 0.0).is_none(), "outside (35)");
    }

    #[test]
    fn jacobian_of_the_integration_matches_finite_differences() {
        let grid = step_grid(400);
        let x = Vector2::new(0.7, 0.04);
        let lin = linearize(x, Vector2::zeros(), &grid);
        let eps = 1e-6;
        for k in 0..2 {
            let mut e = Vector2::zeros();
            e[k] = eps;
            let p: VivianiStep<f64> = integrate_step(x[0] + e[0], x[1] + e[1], &grid, Scheme::Rk4);
            let m: VivianiStep<f64> = integrate_step(x[0] - e[0], x[1] - e[1], &grid, Scheme::Rk4);
            let dh = (p.length() - m.length()) / (2.0 * eps);
            let de = (p.eta - m.eta) / (2.0 * eps);
            assert!((lin.jacobian[(0, k)] - dh).abs() < 1e-7 && (lin.jacobian[(1, k)] - de).abs() < 1e-7);
        }
    }

    #[test]
    fn newton_recovers_the_shape_of_a_step() {
        let grid = step_grid(SOLVE_STEPS_FOR_TESTS);
        for (alpha, beta) in [(0.6, 0.05), (0.75, -0.1), (0.92, 0.03), (0.7475, 0.0358)] {
            // The solve's model: RK4 on `grid`, half and a quarter of it, extrapolated.
            let s = integrate_step(alpha, beta, &grid, Scheme::Romberg);
            let sol = solve_shape(s.length(), s.eta, &grid, FRAC_PI_2).expect("reachable by construction");
            assert!((sol.shape - Vector2::new(alpha, beta)).amax() < 1e-9, "{:?}", sol.shape);
        }
        assert!(solve_shape(5.0, 0.0, &grid, FRAC_PI_2).is_none(), "far beyond the map");
        // Within a polar limit every iterate, and so the solution, keeps to it.
        let s = integrate_step(0.8, 0.05, &grid, Scheme::Romberg);
        let limit = viviani_max_polar_angle(0.8, 0.05, 1.0);
        let sol = solve_shape(s.length(), s.eta, &grid, limit + 0.01).expect("within the limit");
        assert!(viviani_max_polar_angle(sol.shape[0], sol.shape[1], 1.0) <= limit + 0.01);
        assert!(solve_shape(s.length(), s.eta, &grid, limit - 0.05).is_none(), "beyond the limit");
        // A goal too large to measure a distance to, or not a number (a radius of 1e-320 makes
        // h/R infinite): no shape, no panic.
        for (length, eta) in [(f64::INFINITY, 0.1), (1e200, 0.1), (0.4, f64::NAN), (f64::NAN, 1e300)] {
            assert!(solve_shape(length, eta, &grid, FRAC_PI_2).is_none(), "{length} {eta}");
        }
    }

    const SOLVE_STEPS_FOR_TESTS: usize = 256;
    use crate::feasibility::checks::{uniform, LIMITS};
    use crate::feasibility::Verdict;

    #[test]
    fn edges_rise_in_eta() {
        assert!(lower_edge().is_monotone());
        for limit in LIMITS {
            let upper = upper_edge(limit);
            assert!(upper.is_monotone(), "limit {limit}");
            // The upper edge ends where the lower one passes: the corner of the region.
            let corner = upper.last_h();
            assert!((lower_edge().h_at(upper.eta_max()) - corner).abs() < 1e-7 * (1.0 + corner), "limit {limit}");
        }
    }

    #[test]
    fn interpolation_between_nodes_is_within_the_band() {
        // Shapes half-way between the nodes of the upper edge, integrated on their own.
        let grid = step_grid(4 * EDGE_STEPS);
        for limit in [FRAC_PI_2, 1.0] {
            let (depth, far) = (viviani_depth(limit), far_side(viviani_depth(limit)));
            let upper = upper_edge(limit);
            for j in [0, 7, 40, UPPER_NODES - 1] {
                let b = far * (j as f64 + 0.5) / UPPER_NODES as f64;
                let step = integrate_step(depth + b, b, &grid, Scheme::Romberg);
                let error = (upper.h_at(step.eta) - step.length()).abs();
                assert!(error < 0.1 * BAND_REL * step.length(), "limit {limit}, node {j}: {error:e}");
            }
        }
    }

    #[test]
    fn every_admissible_viviani_step_lies_in_the_image() {
        let grid = step_grid(128);
        let mut u = uniform(7);
        for limit in LIMITS {
            let image = VivianiSteps::image(limit);
            let mut seen = 0;
            while seen < 300 {
                let (alpha, beta) = (0.5 + 0.5 * u(), -0.25 + 0.5 * u());
                if !viviani_admissible_within(alpha, beta, 1.0, limit) {
                    continue;
                }
                seen += 1;
                let step = integrate_step(alpha, beta, &grid, Scheme::Romberg);
                let verdict = image.verdict(step.length(), step.eta);
                assert_ne!(verdict, Verdict::Outside, "({alpha}, {beta}) within {limit}");
            }
        }
    }

    #[test]
    fn beyond_the_upper_edge_newton_finds_no_step() {
        // An independent check of the edge: Newton, started anywhere in the region, fails just
        // outside it and succeeds just inside.
        let grid = step_grid(256);
        for limit in [FRAC_PI_2, 1.0] {
            let upper = upper_edge(limit);
            for fraction in [0.2, 0.6] {
                let eta = fraction * upper.eta_max();
                let h = upper.h_at(eta);
                assert!(solve_shape(h * 1.001, eta, &grid, limit).is_none(), "{limit} {fraction}");
                assert!(solve_shape(h * 0.999, eta, &grid, limit).is_some(), "{limit} {fraction}");
            }
        }
    }
}
