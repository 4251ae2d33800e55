//! The dynamic feedforward: the load path on the face for which the dynamics of
//! [`dynamics`](crate::dynamics) follow a planned motion exactly, by stable inversion.
//!
//! Given the body's motion (orientation, angular velocity and acceleration) on a time grid, the
//! load `p(t)` must make the horizontal moment residual of [`inverse_dynamics`] vanish at every
//! instant: two equations of second order in `p`, quadratic in `(p, p', p'')`. Like the cart-table
//! model of walking robots, they are unstable both ways in time: at rest at the pole they read
//! `l x'' = g x` (the same for `y`), `l = R + h`, with solutions `exp(+-sqrt(g / l) t)`. The bounded
//! solution is the one that starts moving the load before the body moves and settles it after the
//! body stops, with tails that decay like `exp(-sqrt(g / l) |t|)` towards the equilibrium loads of
//! the start and end rests.
//!
//! So the equations are solved as one boundary-value problem over a span extended by `K` grid
//! steps of rest before and after the motion: eighth-order central differences for `p'` and
//! `p''` (the load held at its rest equilibria beyond the span's ends), Newton's method on the
//! residuals of all nodes at once, each step a banded linear solve (bandwidth 9: four neighbours
//! a side, two coordinates a node) by Gaussian elimination with partial pivoting. The Jacobian of
//! a node's residual by `p`, `p'` and `p''` is exact from central differences, the residual being
//! quadratic. `K` is chosen from the decay rate at the rests, and doubled until the solution at
//! the span's ends is within [`TAIL`] of the equilibrium.

use crate::body::Hemisphere;
use crate::budget::{self, TooLarge};
use crate::dynamics::{inverse_dynamics, Load, Motion, Reaction};
use nalgebra::{Matrix2, Vector3};
use std::fmt;

/// The tails are cut where the load is within `TAIL R` of its rest equilibrium.
pub const TAIL: f64 = 1e-9;

/// Neighbours a side of the eighth-order central differences.
const HALF_WIDTH: usize = 4;

/// Eighth-order central differences, offsets `-4..=4`: first derivative (times `h`) and second
/// derivative (times `h^2`).
const FIRST: [f64; 9] = [1.0 / 280.0, -4.0 / 105.0, 0.2, -0.8, 0.0, 0.8, -0.2, 4.0 / 105.0, -1.0 / 280.0];
const SECOND: [f64; 9] = [-1.0 / 560.0, 8.0 / 315.0, -0.2, 1.6, -205.0 / 72.0, 1.6, -0.2, 8.0 / 315.0, -1.0 / 560.0];

/// Newton's iterations at most, and its stop: a correction below `CONVERGED R` everywhere.
const MAX_ITERATIONS: usize = 40;
const CONVERGED: f64 = 1e-12;

/// On a fine step the `c / step^2` blocks amplify rounding, and the corrections stall at a floor
/// above `CONVERGED`: Newton stops once `STALL` iterations have not improved on the smallest
/// correction, and keeps the iterate if that floor is below `ROUNDING_FLOOR R`.
const STALL: usize = 3;
const ROUNDING_FLOOR: f64 = 1e-6;

/// Bytes a grid node needs (the band of its two rows and the node's vectors).
const NODE_BYTES: u128 = 2 * (2 * 9 + 9 + 1) * 8 + 256;

/// Why a feedforward cannot be executed by the body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// The load would leave the face.
    Face,
    /// The normal force would fall to 0 or below.
    LiftOff,
    /// The friction ratio would exceed the body's friction coefficient.
    Slip,
}

impl Limit {
    /// The limit's name, as the Python API reports it.
    pub fn name(&self) -> &'static str {
        match self {
            Limit::Face => "face",
            Limit::LiftOff => "lift-off",
            Limit::Slip => "slip",
        }
    }
}

/// A feedforward that cannot be had.
#[derive(Clone, Debug, PartialEq)]
pub enum FeedforwardError {
    /// The needed load breaks a limit first at `time` (the trajectory's time).
    Limit {
        /// Which limit.
        limit: Limit,
        /// When.
        time: f64,
    },
    /// Newton's method did not converge: the largest correction left.
    NoConvergence {
        /// The last correction's largest magnitude, in units of `R`.
        correction: f64,
    },
    /// An argument out of its domain.
    InvalidArgument {
        /// The argument's name.
        argument: &'static str,
        /// Why.
        reason: String,
    },
    /// The grid would not fit in memory.
    TooLarge(TooLarge),
}

impl fmt::Display for FeedforwardError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Limit { limit: Limit::Face, time } => write!(f, "at t = {time:.6} s the load would have to leave the face"),
            Self::Limit { limit: Limit::LiftOff, time } => write!(f, "at t = {time:.6} s the body would lift off the plane"),
            Self::Limit { limit: Limit::Slip, time } => write!(f, "at t = {time:.6} s the contact would slip"),
            Self::NoConvergence { correction } => {
                write!(f, "the feedforward does not converge (last Newton correction {correction:.3e} R): the motion is too fast for the load")
            }
            Self::InvalidArgument { argument, reason } => write!(f, "{argument}: {reason}"),
            Self::TooLarge(e) => write!(f, "{e}"),
        }
    }
}

/// The load path on the grid `t_i = t0 + i step`, with the body's reactions.
#[derive(Clone, Debug, PartialEq)]
pub struct Feedforward {
    /// The first node's time, before 0.
    pub t0: f64,
    /// The grid step.
    pub step: f64,
    /// The load at each node: position, and its central-difference derivatives.
    pub loads: Vec<Load>,
    /// The contact force and torsional torque at each node.
    pub reactions: Vec<Reaction>,
    /// The largest moment residual left, relative to `m g R`.
    pub residual: f64,
    /// The largest distance of the load from its rest equilibrium at the span's two ends, in `R`.
    pub tail: f64,
    /// Newton's iterations of the last solve.
    pub iterations: usize,
}

/// A band matrix of `n` rows, `lower` sub- and `upper` superdiagonals, with room for the fill of
/// partial pivoting: row `i` keeps columns `i - lower ..= i + upper + lower`.
struct Band {
    n: usize,
    lower: usize,
    width: usize,
    data: Vec<f64>,
}

impl Band {
    fn new(n: usize, lower: usize, upper: usize) -> Self {
        let width = 2 * lower + upper + 1;
        Self { n, lower, width, data: vec![0.0; n * width] }
    }

    fn index(&self, i: usize, j: usize) -> usize {
        i * self.width + (j + self.lower - i)
    }

    fn add(&mut self, i: usize, j: usize, value: f64) {
        let k = self.index(i, j);
        self.data[k] += value;
    }

    /// Solves `A x = b` in place of `b` (`A` is destroyed); `false` if a pivot is 0.
    fn solve(&mut self, b: &mut [f64]) -> bool {
        let (n, lower) = (self.n, self.lower);
        let reach = self.width - lower - 1; // upper + lower: the last column a pivot row touches
        for k in 0..n {
            let last_row = (k + lower).min(n - 1);
            let last_col = (k + reach).min(n - 1);
            let pivot =
                (k..=last_row).max_by(|&a, &c| self.data[self.index(a, k)].abs().total_cmp(&self.data[self.index(c, k)].abs()));
            let Some(p) = pivot else { return false };
            if self.data[self.index(p, k)] == 0.0 || !self.data[self.index(p, k)].is_finite() {
                return false;
            }
            if p != k {
                for j in k..=last_col {
                    let (a, c) = (self.index(k, j), self.index(p, j));
                    self.data.swap(a, c);
                }
                b.swap(k, p);
            }
            let diagonal = self.data[self.index(k, k)];
            for r in k + 1..=last_row {
                let factor = self.data[self.index(r, k)] / diagonal;
                if factor == 0.0 {
                    continue;
                }
                for j in k..=last_col {
                    let value = self.data[self.index(k, j)];
                    let at = self.index(r, j);
                    self.data[at] -= factor * value;
                }
                b[r] -= factor * b[k];
            }
        }
        for k in (0..n).rev() {
            let last_col = (k + reach).min(n - 1);
            let sum: f64 = (k + 1..=last_col).map(|j| self.data[self.index(k, j)] * b[j]).sum();
            b[k] = (b[k] - sum) / self.data[self.index(k, k)];
        }
        true
    }
}

/// The equilibrium load at a motion's orientation.
fn equilibrium(body: &Hemisphere, motion: &Motion) -> [f64; 2] {
    let c = motion.orientation.transpose() * Vector3::new(0.0, 0.0, -body.radius());
    body.equilibrium_load_at(&c)
}

/// The moment residual's partial derivatives by `p`, `p'` and `p''` at a node: exact central
/// differences of a quadratic, with steps of `R` (in each one's units).
fn partials(body: &Hemisphere, motion: &Motion, load: &Load) -> [Matrix2<f64>; 3] {
    let delta = body.radius();
    let residual = |l: &Load| inverse_dynamics(body, motion, l).residual;
    std::array::from_fn(|order| {
        let mut columns = [[0.0; 2]; 2];
        for (k, column) in columns.iter_mut().enumerate() {
            let shifted = |sign: f64| {
                let mut l = *load;
                match order {
                    0 => l.position[k] += sign * delta,
                    1 => l.velocity[k] += sign * delta,
                    _ => l.acceleration[k] += sign * delta,
                }
                residual(&l)
            };
            let (ahead, behind) = (shifted(1.0), shifted(-1.0));
            *column = [(ahead[0] - behind[0]) / (2.0 * delta), (ahead[1] - behind[1]) / (2.0 * delta)];
        }
        Matrix2::new(columns[0][0], columns[1][0], columns[0][1], columns[1][1])
    })
}

/// The decay rate `lambda` of the load's tails at rest in a motion's orientation: with the
/// residual `A dp + C dp''` linearized about the equilibrium, `exp(lambda t) v` solves it where
/// `lambda^2` is an eigenvalue of `-C^{-1} A` (`g / (R + h)` at the pole). The smaller positive
/// one; NaN if none is real and positive.
pub fn tail_rate(body: &Hemisphere, motion: &Motion) -> f64 {
    let rest = Motion::at_rest(motion.orientation);
    let [a, _, c] = partials(body, &rest, &Load::still(equilibrium(body, &rest)));
    let Some(inverse) = c.try_inverse() else { return f64::NAN };
    let m = -(inverse * a);
    let (half, det) = (0.5 * m.trace(), m.determinant());
    let disc = half * half - det;
    if disc < 0.0 {
        return f64::NAN;
    }
    let low = half - disc.sqrt();
    let rate = if low > 0.0 { low } else { half + disc.sqrt() };
    if rate > 0.0 {
        rate.sqrt()
    } else {
        f64::NAN
    }
}

/// The loads of the grid from the node positions, with the rests' equilibria beyond both ends.
fn loads_of(positions: &[[f64; 2]], ends: [[f64; 2]; 2], step: f64) -> Vec<Load> {
    let n = positions.len() as isize;
    let at = |j: isize| {
        if j < 0 {
            ends[0]
        } else if j >= n {
            ends[1]
        } else {
            positions[j as usize]
        }
    };
    (0..n)
        .map(|i| {
            let mut load = Load::still(at(i));
            for (k, (first, second)) in FIRST.iter().zip(&SECOND).enumerate() {
                let p = at(i + k as isize - HALF_WIDTH as isize);
                for (c, value) in p.iter().enumerate() {
                    load.velocity[c] += first * value / step;
                    load.acceleration[c] += second * value / (step * step);
                }
            }
            load
        })
        .collect()
}

/// Newton's method on the grid of `motions`; the last iterate, its iterations, its last
/// correction (in `R`) and whether it converged (to `CONVERGED`, or to the rounding floor).
fn solve(body: &Hemisphere, motions: &[Motion], step: f64) -> (Vec<[f64; 2]>, usize, f64, bool) {
    let n = motions.len();
    let ends = [equilibrium(body, &motions[0]), equilibrium(body, &motions[n - 1])];
    let mut positions: Vec<[f64; 2]> = motions.iter().map(|m| equilibrium(body, m)).collect();
    let bandwidth = 2 * HALF_WIDTH + 1;
    let (mut correction, mut smallest, mut smallest_at) = (f64::INFINITY, f64::INFINITY, 0);
    for iteration in 1..=MAX_ITERATIONS {
        let loads = loads_of(&positions, ends, step);
        let mut band = Band::new(2 * n, bandwidth, bandwidth);
        let mut rhs = vec![0.0; 2 * n];
        for i in 0..n {
            let residual = inverse_dynamics(body, &motions[i], &loads[i]).residual;
            rhs[2 * i..2 * i + 2].copy_from_slice(&residual);
            let [a, b, c] = partials(body, &motions[i], &loads[i]);
            for k in 0..=2 * HALF_WIDTH {
                let Some(j) = (i + k).checked_sub(HALF_WIDTH).filter(|&j| j < n) else { continue };
                let mut block = b * (FIRST[k] / step) + c * (SECOND[k] / (step * step));
                if j == i {
                    block += a;
                }
                for (r, col) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                    band.add(2 * i + r, 2 * j + col, block[(r, col)]);
                }
            }
        }
        if !band.solve(&mut rhs) {
            return (positions, iteration, f64::INFINITY, false);
        }
        correction = rhs.iter().fold(0.0f64, |m, x| m.max(x.abs())) / body.radius();
        if !correction.is_finite() {
            return (positions, iteration, f64::INFINITY, false);
        }
        for (p, d) in positions.iter_mut().zip(rhs.chunks_exact(2)) {
            p[0] -= d[0];
            p[1] -= d[1];
        }
        if correction < smallest {
            (smallest, smallest_at) = (correction, iteration);
        }
        if correction <= CONVERGED {
            return (positions, iteration, correction, true);
        }
        if iteration - smallest_at >= STALL {
            return (positions, iteration, correction, smallest <= ROUNDING_FLOOR);
        }
    }
    (positions, MAX_ITERATIONS, correction, false)
}

/// The feedforward of `motions`, the body's motion at `t_i = i step` from `t = 0` (at rest) to the
/// last node (at rest): padded with rests before and after, solved, and checked against the
/// face, lift-off and the friction limit.
pub fn feedforward(body: &Hemisphere, step: f64, motions: &[Motion]) -> Result<Feedforward, FeedforwardError> {
    if !(step.is_finite() && step > 0.0) {
        return Err(FeedforwardError::InvalidArgument { argument: "step", reason: format!("must be > 0, not {step}") });
    }
    let (Some(first), Some(last)) = (motions.first(), motions.last()) else {
        return Err(FeedforwardError::InvalidArgument { argument: "motions", reason: "is empty".into() });
    };
    let finite = |m: &Motion| {
        m.orientation.iter().chain(m.angular_velocity.iter()).chain(m.angular_acceleration.iter()).all(|x| x.is_finite())
    };
    if !motions.iter().all(finite) {
        return Err(FeedforwardError::InvalidArgument { argument: "motions", reason: "must be finite".into() });
    }
    let (start, end) = (Motion::at_rest(first.orientation), Motion::at_rest(last.orientation));
    let rate = tail_rate(body, &start).min(tail_rate(body, &end));
    if rate.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        let reason = "the load's equation has no decaying tails at the rests".into();
        return Err(FeedforwardError::InvalidArgument { argument: "motions", reason });
    }
    // The tails start within 2 face radii of the equilibrium and decay like exp(-rate |t|): the
    // pad that bound needs, or 16 motions' length, is the most. The first solve bounds the start
    // by a face no wider than the body, and the pad doubles while the tails are not cut.
    let pad_for = |scale: f64| ((scale / (0.1 * TAIL)).ln() / (rate * step)).ceil().max(HALF_WIDTH as f64);
    let most = pad_for(2.0 * body.face_radius() / body.radius()).max(16.0 * motions.len() as f64);
    let mut pad = pad_for(2.0 * body.face_radius().min(body.radius()) / body.radius());
    loop {
        let k = pad as usize;
        let nodes = motions.len() as u128 + 2 * k as u128;
        budget::check("duration", nodes, NODE_BYTES).map_err(FeedforwardError::TooLarge)?;
        let grid: Vec<Motion> =
            std::iter::repeat_n(start, k).chain(motions.iter().copied()).chain(std::iter::repeat_n(end, k)).collect();
        let (positions, iterations, correction, converged) = solve(body, &grid, step);
        let t0 = -(k as f64) * step;
        let off_face = positions.iter().position(|p| !body.on_face(*p));
        if !converged {
            return Err(match off_face {
                Some(i) => FeedforwardError::Limit { limit: Limit::Face, time: t0 + i as f64 * step },
                None => FeedforwardError::NoConvergence { correction },
            });
        }
        let ends = [equilibrium(body, &start), equilibrium(body, &end)];
        let away = |p: [f64; 2], e: [f64; 2]| (p[0] - e[0]).hypot(p[1] - e[1]) / body.radius();
        let tail = away(positions[0], ends[0]).max(away(positions[positions.len() - 1], ends[1]));
        if tail > TAIL && pad < most {
            pad *= 2.0;
            continue;
        }
        let loads = loads_of(&positions, ends, step);
        let reactions: Vec<Reaction> = grid.iter().zip(&loads).map(|(m, l)| inverse_dynamics(body, m, l)).collect();
        let limit = body.friction().unwrap_or(f64::INFINITY);
        for (i, (load, reaction)) in loads.iter().zip(&reactions).enumerate() {
            let broken = if !body.on_face(load.position) {
                Some(Limit::Face)
            } else if reaction.normal() <= 0.0 {
                Some(Limit::LiftOff)
            } else if reaction.friction_ratio() > limit {
                Some(Limit::Slip)
            } else {
                None
            };
            if let Some(limit) = broken {
                return Err(FeedforwardError::Limit { limit, time: t0 + i as f64 * step });
            }
        }
        let weight = body.load_mass() * body.gravity() * body.radius();
        let residual = reactions.iter().flat_map(|r| r.residual).fold(0.0f64, |m, x| m.max(x.abs())) / weight;
        return Ok(Feedforward { t0, step, loads, reactions, residual, tail, iterations });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::Parameters;
    use crate::dynamics::{roll_dynamics, Start};
    use crate::geodesic::ContactState;

    fn paper_body() -> Hemisphere {
        Hemisphere::new(&Parameters::solid(0.2, 1.0, 1.0)).unwrap()
    }

    /// A smooth rest-to-rest roll along x by `distance` over `duration`: the minimum-jerk law.
    fn roll_along_x(distance: f64, duration: f64, t: f64, radius: f64) -> Motion {
        let tau = (t / duration).clamp(0.0, 1.0);
        let s = distance * tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau);
        let v = distance * 30.0 * tau * tau * (1.0 - tau).powi(2) / duration;
        let a = distance * 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (duration * duration);
        // Rolling along x without spin keeps v_o = psi = 0, with u_o = -s / R.
        let state = ContactState { u_o: -s / radius, v_o: 0.0, u_a: s, v_a: 0.0, psi: 0.0 };
        Motion::of_plane_path(&state, [v, 0.0], [a, 0.0], radius)
    }

    #[test]
    fn the_tail_rate_at_the_pole_is_the_inverted_pendulum_s() {
        let mut p = Parameters::solid(0.2, 1.0, 0.5);
        p.load_height = 0.03;
        let body = Hemisphere::new(&p).unwrap();
        let rate = tail_rate(&body, &Motion::at_rest(nalgebra::Matrix3::identity()));
        assert!((rate - (9.81f64 / 0.23).sqrt()).abs() < 1e-12, "{rate}");
    }

    #[test]
    fn the_band_solve_agrees_with_a_dense_one() {
        let n = 30;
        let mut band = Band::new(n, 3, 2);
        let mut dense = nalgebra::DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            for j in i.saturating_sub(3)..(i + 3).min(n) {
                // Zero diagonal in places: only pivoting solves it.
                let value = if i == j && i % 4 == 0 { 0.0 } else { ((i * 7 + j * 3) % 11) as f64 - 5.0 };
                band.add(i, j, value);
                dense[(i, j)] = value;
            }
        }
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut x = b.clone();
        assert!(band.solve(&mut x));
        let expected = dense.lu().solve(&nalgebra::DVector::from_vec(b)).unwrap();
        assert!((nalgebra::DVector::from_vec(x) - expected).amax() < 1e-10);
    }

    /// The feedforward of a roll of `R` along x in 3 s on the paper's body at `step`, executed:
    /// its nodes are the half-steps of an RK4 of twice the grid's step. Asserts that the execution
    /// ends at the roll's end within 1e-6 (`R` and radians).
    fn executed_roll(step: f64) -> (Feedforward, crate::dynamics::DynamicSimulation) {
        let body = paper_body();
        let r = body.radius();
        let (distance, duration) = (0.2, 3.0);
        let nodes = (duration / step).round() as usize;
        let motions: Vec<Motion> = (0..=nodes).map(|i| roll_along_x(distance, duration, i as f64 * step, r)).collect();
        let ff = feedforward(&body, step, &motions).unwrap();
        let start =
            Start { state: ContactState { u_o: 0.0, v_o: 0.0, u_a: 0.0, v_a: 0.0, psi: 0.0 }, angular_velocity: [0.0; 2] };
        let sim = roll_dynamics(&body, &start, ff.t0, 2.0 * step, &ff.loads);
        let end = sim.states.last().unwrap();
        let miss = [(end.u_a - distance) / r, end.v_a / r, end.u_o + distance / r, end.v_o, end.psi];
        assert!(miss.iter().all(|x| x.abs() < 1e-6), "{miss:?}");
        (ff, sim)
    }

    #[test]
    fn the_feedforward_executed_follows_the_motion() {
        let step = 1e-3;
        let (ff, sim) = executed_roll(step);
        assert!(ff.t0 < -1.0 && ff.tail <= TAIL && ff.residual < 1e-9, "{} {} {}", ff.t0, ff.tail, ff.residual);
        // The load leads: before the body moves it is ahead (+x), where its weight's moment will
        // start the roll, held there by its own acceleration.
        let before = ff.loads[((-0.3 - ff.t0) / step).round() as usize];
        assert!(before.position[0] > 1e-4 && before.acceleration[0] > 0.0, "{before:?}");
        // Still at the start until the body should move.
        let early = &sim.states[((-0.3 - ff.t0) / (2.0 * step)).round() as usize];
        assert!(early.u_a.abs() < 1e-7 * paper_body().radius(), "{early:?}");
    }

    #[test]
    fn on_a_fine_step_newton_stops_at_its_rounding_floor_and_the_result_executes() {
        // At 0.2 ms the c / step^2 blocks put the corrections' rounding floor above CONVERGED:
        // Newton used to iterate on noise to its limit and refuse the motion.
        let (ff, _) = executed_roll(2e-4);
        assert!(ff.iterations < MAX_ITERATIONS, "{}", ff.iterations);
    }

    #[test]
    fn a_face_far_wider_than_the_body_does_not_widen_the_tails_a_motion_needs() {
        // The tails' bound grows with the face's radius; the load of this roll keeps near the
        // centre, so the span and the loads are those of the body's own face.
        let body = paper_body();
        let wide = Hemisphere::new(&Parameters { face_radius: Some(1e200), ..Parameters::solid(0.2, 1.0, 1.0) }).unwrap();
        let step = 1e-3;
        let motions: Vec<Motion> = (0..=3000).map(|i| roll_along_x(0.2, 3.0, i as f64 * step, body.radius())).collect();
        let (own, wider) = (feedforward(&body, step, &motions).unwrap(), feedforward(&wide, step, &motions).unwrap());
        assert_eq!((own.t0, own.loads.len()), (wider.t0, wider.loads.len()));
        assert_eq!(own.loads, wider.loads);
    }

    #[test]
    fn a_motion_the_body_cannot_make_is_refused_with_its_time_and_reason() {
        let r = 0.2;
        let step = 2e-3;
        let roll = |duration: f64| -> Vec<Motion> {
            (0..=(duration / step).round() as usize).map(|i| roll_along_x(0.2, duration, i as f64 * step, r)).collect()
        };
        // A roll of R in 0.25 s (peak acceleration 5.77 R / T^2 = 18 m/s^2) lifts the body off.
        match feedforward(&paper_body(), step, &roll(0.25)) {
            Err(FeedforwardError::Limit { limit: Limit::LiftOff, time }) => assert!(time > 0.0 && time < 0.25, "{time}"),
            other => panic!("{:?}", other.map(|ff| ff.t0)),
        }
        // On a face of radius 0.05 the load cannot hold a polar angle of 1 rad even at rest.
        let mut p = Parameters::solid(0.2, 1.0, 1.0);
        p.face_radius = Some(0.05);
        match feedforward(&Hemisphere::new(&p).unwrap(), step, &roll(2.0)) {
            Err(FeedforwardError::Limit { limit: Limit::Face, time }) => assert!(time > 0.0 && time < 2.0, "{time}"),
            other => panic!("{:?}", other.map(|ff| ff.t0)),
        }
        // With friction 0.01 the tangential force of a 2 s roll is too much.
        let mut p = Parameters::solid(0.2, 1.0, 1.0);
        p.friction = Some(0.01);
        match feedforward(&Hemisphere::new(&p).unwrap(), step, &roll(2.0)) {
            Err(FeedforwardError::Limit { limit: Limit::Slip, time }) => assert!(time > -1.0 && time < 2.0, "{time}"),
            other => panic!("{:?}", other.map(|ff| ff.t0)),
        }
    }
}
