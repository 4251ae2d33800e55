//! The generalized Viviani movement step: `h(a, b)` and `eta(a, b)` by RK4 of (40)-(42) over
//! `phi` in `[0, 4 pi]`, their Jacobian by forward-mode differentiation of the integration itself,
//! and a damped Newton solve of (12) and (18) for `(a, b)`.
//!
//! Everything is computed on the unit sphere in the normalized parameters `(a/R, b/R)`: `h/R` and
//! `eta` do not depend on `R`.

use crate::curves::{viviani_admissible, Heading, Viviani};
use crate::kinematics::{roll, PhiGrid, PlaneState, Real};
use nalgebra::{Matrix2, Vector2};
use num_dual::DualSVec64;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// One Viviani movement step on the unit sphere: plane displacement at `theta = 0` and `eta`.
#[derive(Clone, Copy, Debug)]
pub struct VivianiStep<T> {
    pub chord: [T; 2],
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

/// One step for normalized parameters `(alpha, beta) = (a/R, b/R)`, integrated on `grid`.
/// The caller checks admissibility.
pub fn integrate_step<T: Real>(alpha: T, beta: T, grid: &PhiGrid) -> VivianiStep<T> {
    let curve = Viviani { a: alpha, b: beta, radius: 1.0, heading: Heading::new(0.0) };
    let end = roll(&curve, grid, 1.0, PlaneState::origin(), |_, _| {});
    VivianiStep { chord: [end.u_a, end.v_a], eta: end.psi }
}

type Dual2 = DualSVec64<2>;

/// The step, its residual against the goal `(h/R, eta)`, and the Jacobian of that residual with
/// respect to `(alpha, beta)`, from one integration on dual numbers.
struct Linearization {
    chord: Vector2<f64>,
    residual: Vector2<f64>,
    jacobian: Matrix2<f64>,
}

fn linearize(x: Vector2<f64>, goal: Vector2<f64>, grid: &PhiGrid) -> Linearization {
    let alpha = Dual2::from_re(x[0]).derivative(0);
    let beta = Dual2::from_re(x[1]).derivative(1);
    let step = integrate_step(alpha, beta, grid);
    let length = step.length();
    let gradient = |v: &Dual2| v.eps.clone().unwrap_generic(nalgebra::U2, nalgebra::U1);
    let (dh, de) = (gradient(&length), gradient(&step.eta));
    Linearization {
        chord: Vector2::new(step.chord[0].re, step.chord[1].re),
        residual: Vector2::new(length.re - goal[0], step.eta.re - goal[1]),
        jacobian: Matrix2::new(dh[0], dh[1], de[0], de[1]),
    }
}

/// A coarse table of the map `(alpha, beta) -> (h/R, eta)` over the admissible region, from which
/// Newton takes its starting point. Built once, on first use.
struct StartTable {
    nodes: Vec<(Vector2<f64>, Vector2<f64>)>,
    /// Spread of `h/R` and of `eta` over the table: the scales of the distance between goals.
    scale: Vector2<f64>,
}

const TABLE_SIDE: usize = 48;
const TABLE_STEPS: usize = 96;

fn start_table() -> &'static StartTable {
    static TABLE: OnceLock<StartTable> = OnceLock::new();
    TABLE.get_or_init(|| {
        let grid = step_grid(TABLE_STEPS);
        let mut nodes = Vec::new();
        for i in 0..=TABLE_SIDE {
            for j in 0..=TABLE_SIDE {
                let alpha = 0.5 + 0.5 * i as f64 / TABLE_SIDE as f64;
                let beta = -0.25 + 0.5 * j as f64 / TABLE_SIDE as f64;
                if viviani_admissible(alpha, beta, 1.0) {
                    let step = integrate_step(alpha, beta, &grid);
                    nodes.push((Vector2::new(alpha, beta), Vector2::new(step.length(), step.eta)));
                }
            }
        }
        let spread = |k: usize| {
            let values = nodes.iter().map(|(_, v)| v[k]);
            values.clone().fold(f64::MIN, f64::max) - values.fold(f64::MAX, f64::min)
        };
        let scale = Vector2::new(spread(0), spread(1));
        StartTable { nodes, scale }
    })
}

impl StartTable {
    /// The admissible table node whose step is nearest the goal, and that scaled distance.
    fn nearest(&self, goal: Vector2<f64>) -> (Vector2<f64>, f64) {
        self.nodes
            .iter()
            .map(|(x, v)| (*x, (v - goal).component_div(&self.scale).norm()))
            .min_by(|p, q| p.1.total_cmp(&q.1))
            .expect("the admissible region holds table nodes")
    }

    /// Whether a goal lies so far outside the sampled image that no admissible step can reach it.
    /// Generous: four table spacings in the scaled distance.
    fn clearly_outside(&self, goal: Vector2<f64>) -> bool {
        self.nearest(goal).1 > 4.0 / TABLE_SIDE as f64
    }
}

/// A converged Viviani step.
#[derive(Clone, Copy, Debug)]
pub struct VivianiSolution {
    /// `(a/R, b/R)`.
    pub shape: Vector2<f64>,
    /// The step's displacement at `theta = 0`, on the unit sphere.
    pub chord: Vector2<f64>,
    pub eta: f64,
    pub iterations: usize,
}

/// Tolerance on both equations, `|h/R - goal|` and `|eta - goal|`.
pub const TOLERANCE: f64 = 1e-12;
const MAX_ITERATIONS: usize = 40;
/// Backtracking gives up below this step fraction.
const MIN_DAMPING: f64 = 1.0 / 4096.0;

/// Solves (12) and (18), `h(a, b)/R = length` and `eta(a, b) = eta`, by damped Newton from the
/// nearest node of the start table, keeping every iterate inside the admissible region.
/// `None` where the goal is outside the image of the admissible region.
pub fn solve_shape(length: f64, eta: f64, grid: &PhiGrid) -> Option<VivianiSolution> {
    let goal = Vector2::new(length, eta);
    let table = start_table();
    if table.clearly_outside(goal) {
        return None;
    }
    let mut x = table.nearest(goal).0;
    let mut lin = linearize(x, goal, grid);
    for iteration in 0..MAX_ITERATIONS {
        if lin.residual.amax() <= TOLERANCE {
            return Some(VivianiSolution {
                shape: x,
                chord: lin.chord,
                eta: lin.residual[1] + eta,
                iterations: iteration,
            });
        }
        let step = lin.jacobian.lu().solve(&(-lin.residual))?;
        // Backtrack until the iterate is admissible and the residual decreases.
        let mut damping = 1.0;
        loop {
            let trial = x + step * damping;
            if viviani_admissible(trial[0], trial[1], 1.0) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The three steps of CONVENTIONS.md, `R = 0.2`: `(a, b, h/R, eta)`.
    const STEPS: [(f64, f64, f64, f64); 3] = [
        (0.15, 0.01, 0.454309830316, 0.181379025506),
        (0.13, 0.005, 0.912216558246, 0.115282341299),
        (0.17, -0.008, 0.159185055965, -0.105446420217),
    ];

    fn step(a: f64, b: f64, steps: usize) -> VivianiStep<f64> {
        integrate_step(a / 0.2, b / 0.2, &step_grid(steps))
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
            let plus: VivianiStep<f64> = integrate_step(alpha, beta, &grid);
            let minus: VivianiStep<f64> = integrate_step(alpha, -beta, &grid);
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
            let p: VivianiStep<f64> = integrate_step(x[0] + e[0], x[1] + e[1], &grid);
            let m: VivianiStep<f64> = integrate_step(x[0] - e[0], x[1] - e[1], &grid);
            let dh = (p.length() - m.length()) / (2.0 * eps);
            let de = (p.eta - m.eta) / (2.0 * eps);
            assert!((lin.jacobian[(0, k)] - dh).abs() < 1e-7 && (lin.jacobian[(1, k)] - de).abs() < 1e-7);
        }
    }

    #[test]
    fn newton_recovers_the_shape_of_a_step() {
        let grid = step_grid(SOLVE_STEPS_FOR_TESTS);
        for (alpha, beta) in [(0.6, 0.05), (0.75, -0.1), (0.92, 0.03), (0.7475, 0.0358)] {
            let s = integrate_step(alpha, beta, &grid);
            let sol = solve_shape(s.length(), s.eta, &grid).expect("reachable by construction");
            assert!((sol.shape - Vector2::new(alpha, beta)).amax() < 1e-9, "{:?}", sol.shape);
        }
        assert!(solve_shape(5.0, 0.0, &grid).is_none(), "far beyond the map");
    }

    const SOLVE_STEPS_FOR_TESTS: usize = 256;
}
