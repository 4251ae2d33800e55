//! The generalized Viviani movement step: `h(a, b)` and `eta(a, b)` by RK4 of (40)-(42) over
//! `phi` in `[0, 4 pi]`, their Jacobian by forward-mode differentiation of the integration itself,
//! and a damped Newton solve of (12) and (18) for `(a, b)`.
//!
//! Everything is computed on the unit sphere in the normalized parameters `(a/R, b/R)`: `h/R` and
//! `eta` do not depend on `R`.

use crate::curves::{viviani_admissible, viviani_admissible_within, viviani_max_polar_angle, Heading, Piece, Viviani};
use crate::integration::{on_best_lanes, roll_levels_table, roll_to_end, romberg, LaneWork, PhiGrid, Scheme, StepTable};
use crate::kinematics::PlaneState;
use crate::numbers::{Dual2, Lanes, Real};
use nalgebra::{Matrix2, Vector2};
use std::f64::consts::PI;
use std::sync::OnceLock;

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
    let curve = Piece::Viviani(Viviani { a: x[0], b: x[1], radius: 1.0, heading: Heading::new(0.0) });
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
}
