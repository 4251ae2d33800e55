//! The geometric half of a time-domain trajectory (Section III-A.3): the contact state of a whole
//! maneuver at any `phi` of any smooth piece, with the `phi`-derivatives `d^k u_ca / d phi^k`,
//! `k = 1..4`, that a time law `phi(t)` ([`crate::time_law`]) is chained with.
//!
//! A maneuver is `n` movement steps, each made of the smooth pieces of [`MovementStep::segments`];
//! piece `p` of the maneuver is segment `p % m` of step `p / m` (`m` segments a step). A piece is
//! also evaluated a little beyond its ends: a time law that stops at a junction with non-zero
//! acceleration carries the contact point past it along the same body curve and back.

use crate::budget::{self, TooLarge};
use crate::curves::{Segment, SmoothPiece};
use crate::families::{MovementStep, Piece};
use crate::integration::{roll, PhiGrid};
use crate::kinematics::{chart_coordinates, contact_rates, plane_velocity, ContactRates, HalfAngle, PlaneState};
use crate::planner::{segment_grids, verified_end, MAX_VERIFY_STEPS};
use crate::time_law::chain;
use num_dual::Dual3_64;
use rayon::prelude::*;

/// The contact state at one `phi` of a piece, and the plane path's `phi`-derivatives there.
#[derive(Clone, Copy, Debug)]
pub struct PathPoint {
    /// The plane state: contact point on the plane and `psi`.
    pub state: PlaneState<f64>,
    /// The contact point on the body, `c(phi)`.
    pub body: [f64; 3],
    /// The contact point's first chart coordinate (2) on the body.
    pub u_o: f64,
    /// The contact point's second chart coordinate (2) on the body.
    pub v_o: f64,
    /// `d^k u_ca / d phi^k` for `k = 1..4`.
    pub derivatives: [[f64; 2]; 4],
}

impl PathPoint {
    /// The point with its derivatives in time for a law `phi(t)` of `d^k phi / dt^k = rates[k - 1]`
    /// (Faa di Bruno).
    pub fn in_time(mut self, rates: [f64; 4]) -> Self {
        let d = self.derivatives;
        let axes = [0, 1].map(|c| chain([d[0][c], d[1][c], d[2][c], d[3][c]], rates));
        self.derivatives = std::array::from_fn(|k| [axes[0][k], axes[1][k]]);
        self
    }

    fn undefined() -> Self {
        let nan = f64::NAN;
        Self {
            state: PlaneState { u_a: nan, v_a: nan, psi: nan },
            body: [nan; 3],
            u_o: nan,
            v_o: nan,
            derivatives: [[nan; 2]; 4],
        }
    }
}

/// Plane states a [`Maneuver`] keeps per movement step, at most (and one more per segment): it
/// stores every `k`-th RK4 node and re-integrates between them, so that its memory does not grow
/// with the verification level.
pub const STORED_NODES: usize = 256;

/// Bytes of one stored plane state.
const NODE_BYTES: u128 = 24;

/// A maneuver integrated once by plain RK4 at the resolution that the planner's verification
/// settles on (the finest level if no two levels agree): its end state is within plain RK4's error
/// there (about 1e-10 R for the paper's plans) of the one the plan's residual was measured on.
/// Every `stride`-th node of each piece is kept (and its last); every other `phi` is reached by
/// RK4 from the nearest kept node, in steps no longer than the grid's.
pub struct Maneuver {
    radius: f64,
    /// RK4 steps per movement step.
    resolution: usize,
    /// Nodes `0, stride, 2 stride, ...` and the last of each piece are kept.
    stride: usize,
    segments: Vec<Segment<Piece>>,
    grids: Vec<PhiGrid>,
    /// `nodes[p][j]`: the plane state at node `min(j stride, steps)` of piece `p`.
    nodes: Vec<Vec<PlaneState<f64>>>,
}

impl Maneuver {
    /// Integrates `n` repetitions of `step`; refused before allocating if the kept nodes would
    /// not fit in memory.
    pub fn new(step: &MovementStep, n: usize) -> Result<Self, TooLarge> {
        let segments = step.segments();
        let kept = (STORED_NODES + segments.len()) as u128;
        budget::check("n", n as u128 * kept, NODE_BYTES)?;
        let resolution = verified_end(step, n, PlaneState::origin()).map_or(MAX_VERIFY_STEPS, |v| v.steps);
        let stride = resolution.div_ceil(STORED_NODES);
        let grids = segment_grids(&segments, resolution, 1);
        let mut nodes = Vec::with_capacity(n * segments.len());
        let mut state = PlaneState::origin();
        for _ in 0..n {
            for (seg, grid) in segments.iter().zip(&grids) {
                let last = grid.steps();
                let mut piece = Vec::with_capacity(last / stride + 2);
                state = roll(&seg.piece, grid, step.radius, state, |i, s| {
                    if i % stride == 0 || i == last {
                        piece.push(*s);
                    }
                });
                nodes.push(piece);
            }
        }
        Ok(Self { radius: step.radius, resolution, stride, segments, grids, nodes })
    }

    /// RK4 steps per movement step between the nodes.
    pub fn resolution(&self) -> usize {
        self.resolution
    }

    /// The number of smooth pieces, `n` times the segments of a step.
    pub fn pieces(&self) -> usize {
        self.nodes.len()
    }

    /// The plane states kept, over all pieces.
    pub fn stored_nodes(&self) -> usize {
        self.nodes.iter().map(Vec::len).sum()
    }

    /// Piece `piece` (below [`Maneuver::pieces`]) at its own parameter `phi` (`[0, length]` inside
    /// the piece; up to one length beyond either end, the piece's body curve continued). NaN where
    /// `phi` is not finite or farther out.
    pub fn at(&self, piece: usize, phi: f64) -> PathPoint {
        let m = self.segments.len();
        let (seg, grid) = (&self.segments[piece % m], &self.grids[piece % m]);
        if !(phi >= -seg.length && phi <= 2.0 * seg.length) {
            return PathPoint::undefined();
        }
        let h = grid.step();
        let kept = &self.nodes[piece];
        let j = (phi / (h * self.stride as f64)).round().clamp(0.0, (kept.len() - 1) as f64) as usize;
        let i = (j * self.stride).min(grid.steps());
        let gap = phi - grid.node(i);
        let state = if gap == 0.0 {
            kept[j]
        } else {
            // RK4 of (40)-(42) from the nearest kept node, in steps no longer than the grid's (a
            // gap of whole grid steps takes exactly those steps).
            let steps = (gap.abs() / h - 1e-9).ceil().max(1.0) as usize;
            roll(&seg.piece, &PhiGrid::new(grid.node(i), gap, steps), self.radius, kept[j], |_, _| {})
        };
        self.point(seg, phi, state)
    }

    /// The span of `phi` of piece `piece` (below [`Maneuver::pieces`]).
    pub fn length(&self, piece: usize) -> f64 {
        self.segments[piece % self.segments.len()].length
    }

    /// The plane path's `phi`-derivatives `d^k u_ca / d phi^k`, `k = 1..4`, of [`Maneuver::at`] at
    /// non-decreasing `phi` within `[0, length]` of one piece (other `phi` each by
    /// [`Maneuver::at`]). They depend on the state only through `psi`, and `psi`'s rate (42) on
    /// `phi` alone: `psi` is carried from the piece's start (and set at its end, a kept node)
    /// between consecutive `phi` by the integral of the quintic Hermite interpolant of its rate's
    /// jets, which each point evaluates anyway, in parts of at most 2.5 RK4 steps.
    pub fn jets(&self, piece: usize, phi: &[f64]) -> Vec<[[f64; 2]; 4]> {
        let m = self.segments.len();
        let (seg, grid) = (&self.segments[piece % m], &self.grids[piece % m]);
        let inside = phi.iter().all(|&f| (0.0..=seg.length).contains(&f));
        if !inside || !phi.windows(2).all(|w| w[0] <= w[1]) {
            return phi.iter().map(|&f| self.at(piece, f).derivatives).collect();
        }
        let longest = QUADRATURE_STEPS * grid.step();
        let kept = &self.nodes[piece];
        let end = grid.node(grid.steps());
        let mut psi = kept[0].psi;
        let mut reached = (0.0, self.rates(seg, 0.0));
        phi.iter()
            .map(|&f| {
                if f != reached.0 {
                    let rates = self.rates(seg, f);
                    if (f - end).abs() <= 4.0 * f64::EPSILON * seg.length {
                        psi = kept[kept.len() - 1].psi;
                    } else {
                        let (from, parts) = (reached.0, ((f - reached.0) / longest).ceil().max(1.0) as usize);
                        let (mut at, mut before) = reached;
                        for k in 1..=parts {
                            let next = if k == parts { f } else { from + (f - from) * k as f64 / parts as f64 };
                            let next_rates = if k == parts { rates } else { self.rates(seg, next) };
                            psi += psi_increment(&before.psi, &next_rates.psi, next - at);
                            (at, before) = (next, next_rates);
                        }
                    }
                    reached = (f, rates);
                }
                plane_jets(&reached.1, psi)
            })
            .collect()
    }

    /// (40)-(42) on a jet in `phi`, at `phi` of a segment: the jets of `d u_ca / d phi` at
    /// `psi = 0` and of `d psi / d phi`.
    fn rates(&self, seg: &Segment<Piece>, phi: f64) -> ContactRates<Dual3_64> {
        contact_rates(&seg.piece.evaluate(&HalfAngle::new(Dual3_64::new(phi, 1.0, 0.0, 0.0))), self.radius)
    }

    /// The path point at `phi` of a segment whose plane state there is `state`.
    fn point(&self, seg: &Segment<Piece>, phi: f64, state: PlaneState<f64>) -> PathPoint {
        let point = seg.piece.evaluate(&HalfAngle::new(Dual3_64::new(phi, 1.0, 0.0, 0.0)));
        let derivatives = plane_jets(&contact_rates(&point, self.radius), state.psi);
        let body = point.point.map(|c| c.re);
        let (u_o, v_o) = chart_coordinates(&body, self.radius);
        PathPoint { state, body, u_o, v_o, derivatives }
    }

    /// [`Maneuver::at`] at many `(piece, phi)`, in parallel, on a law `phi(t)` with
    /// `d^k phi / dt^k` the `rates[k - 1]` of each: the plane path's derivatives in time.
    pub fn at_many_in_time(&self, pieces: &[usize], phi: &[f64], rates: &[[f64; 4]]) -> Vec<PathPoint> {
        pieces.par_iter().zip(phi).zip(rates).map(|((&p, &f), &rates)| self.at(p, f).in_time(rates)).collect()
    }
}

/// The plane path's `phi`-derivatives `d^k u_ca / d phi^k`, `k = 1..4`, from the jets of (40)-(42)
/// at `psi = 0` and `psi` there: with `psi`'s own jet `(psi, psi', psi'', psi''')`,
/// `plane_velocity` is the jet `(u', u'', u''', u'''')` of the plane path.
fn plane_jets(rates: &ContactRates<Dual3_64>, psi: f64) -> [[f64; 2]; 4] {
    let psi = Dual3_64::new(psi, rates.psi.re, rates.psi.v1, rates.psi.v2);
    let [du, dv] = plane_velocity(&rates.plane, psi);
    [[du.re, dv.re], [du.v1, dv.v1], [du.v2, dv.v2], [du.v3, dv.v3]]
}

/// The change of `psi` over a step `h` of `phi`, from the jets `(psi', psi'', psi''', ...)` of
/// (42) at its two ends: the integral of the two-point Hermite quintic with their `psi'`,
/// `psi''` and `psi'''`, exact where `psi'` is of degree 5; its error is about
/// `h^7 psi^(7) / 100800`.
fn psi_increment(start: &Dual3_64, end: &Dual3_64, h: f64) -> f64 {
    h / 2.0 * (start.re + end.re) + h * h / 10.0 * (start.v1 - end.v1) + h * h * h / 120.0 * (start.v2 + end.v2)
}

/// The longest step of [`psi_increment`] along a maneuver integrated by RK4 in steps `h`, as a
/// multiple of `h`. RK4's error on `psi` is Simpson's rule's (`psi`'s rate does not depend on the
/// state), `h^4 psi^(5) / 2880` per unit of `phi`; the quintic's at a step `H` is
/// `H^6 psi^(7) / 100800`, smaller by `35 / ((H / h)^6 h^2 psi^(7) / psi^(5))`. The maneuver's
/// resolution keeps `h` small against the scale on which `psi'` varies, which near the chart's
/// pole is short: on a plan that passes 0.14 R from it, steps of `4 h` were off by `8e-9`
/// relative near the pole, steps of `2 h` by `1e-10`, and RK4 by `1.6e-9`.
const QUADRATURE_STEPS: f64 = 2.5;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::families::Method;
    use crate::planner::simulate;
    use std::f64::consts::PI;

    fn paper_steps() -> [MovementStep; 2] {
        // The paper's example (CONVENTIONS.md, reference values).
        [
            MovementStep { method: Method::Circles, a: 0.084617158673, b: 0.075050336796, radius: 0.2, theta: -1.640965303280 },
            MovementStep { method: Method::Viviani, a: 0.149498926496, b: 0.007168909945, radius: 0.2, theta: -0.149121459299 },
        ]
    }

    fn position(p: &PathPoint) -> [f64; 2] {
        [p.state.u_a, p.state.v_a]
    }

    #[test]
    fn nodes_are_the_simulated_maneuver() {
        for step in paper_steps() {
            let maneuver = Maneuver::new(&step, 4).unwrap();
            let sim = simulate(&step, 4, maneuver.resolution()).unwrap();
            let m = step.segments().len();
            for (j, &phi) in sim.phi.iter().enumerate().step_by(37) {
                // The node's step, segment and local phi, from the maneuver's phi.
                let k = ((phi / (4.0 * PI)).floor() as usize).min(3);
                let (seg, local) = step.locate(phi - 4.0 * PI * k as f64);
                let s = step.segments().iter().position(|x| x.start == seg.start).unwrap();
                let p = maneuver.at(k * m + s, local);
                let miss = (p.state.u_a - sim.u_a[j]).hypot(p.state.v_a - sim.v_a[j]);
                assert!(miss < 1e-13 && (p.state.psi - sim.psi[j]).abs() < 1e-13, "{:?} phi {phi}: {miss}", step.method);
                assert!((p.body[0] - sim.body[j][0]).abs() < 1e-15 && (p.u_o - sim.u_o[j]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn derivatives_agree_with_central_differences() {
        let delta = 1e-4;
        for step in paper_steps() {
            let maneuver = Maneuver::new(&step, 4).unwrap();
            for (piece, phi) in [(0, 0.3), (1, 2.9), (3, 5.1), (6, 1.234), (7, 0.01)] {
                let piece = piece % maneuver.pieces();
                let here = maneuver.at(piece, phi);
                let (ahead, behind) = (maneuver.at(piece, phi + delta), maneuver.at(piece, phi - delta));
                for k in 0..4 {
                    let (f, b) = if k == 0 {
                        (position(&ahead), position(&behind))
                    } else {
                        (ahead.derivatives[k - 1], behind.derivatives[k - 1])
                    };
                    let scale = here.derivatives[k][0].hypot(here.derivatives[k][1]).max(1e-3);
                    for c in 0..2 {
                        let difference = (f[c] - b[c]) / (2.0 * delta);
                        let error = (difference - here.derivatives[k][c]).abs() / scale;
                        assert!(error < 1e-6, "{:?} piece {piece} phi {phi} order {}: {error}", step.method, k + 1);
                    }
                }
            }
        }
    }

    #[test]
    fn jets_carry_psi_as_the_re_integration_does() {
        // Against Maneuver::at (psi by RK4 from the nearest kept node), to RK4's own error, on
        // the grids the fastest execution asks for (125 intervals a piece, 10 samples in one)
        // and on a coarse grid whose gaps the quadrature splits. On the plan that passes near
        // the chart's pole (of the test below), RK4 is off by up to 1.6e-9 relative near the
        // pole, where the quadrature agrees with one on a grid 64 times finer to 1e-10.
        let near_pole = MovementStep {
            method: Method::Circles,
            a: 0.13188906138527065,
            b: 0.13016846379805233,
            radius: 0.2,
            theta: -0.12276687956543597,
        };
        for (step, n) in [(paper_steps()[0], 4), (paper_steps()[1], 4), (near_pole, 2)] {
            let maneuver = Maneuver::new(&step, n).unwrap();
            for piece in 0..maneuver.pieces() {
                let length = maneuver.length(piece);
                for count in [125, 3] {
                    let mut phi: Vec<f64> = (0..=count).map(|j| length * j as f64 / count as f64).collect();
                    phi.extend((0..=10).map(|j| length * (0.5 + j as f64 / 1000.0)));
                    phi.sort_by(f64::total_cmp);
                    let jets = maneuver.jets(piece, &phi);
                    for (&f, jet) in phi.iter().zip(&jets) {
                        let exact = maneuver.at(piece, f).derivatives;
                        for k in 0..4 {
                            let scale = exact[k][0].hypot(exact[k][1]).max(exact[0][0].hypot(exact[0][1]));
                            let miss = (jet[k][0] - exact[k][0]).hypot(jet[k][1] - exact[k][1]) / scale;
                            assert!(miss < 5e-9, "{:?} piece {piece} phi {f} order {}: {miss}", step.method, k + 1);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_circle_continued_past_its_ends_stays_on_its_plane_circle() {
        // On the plane, body circle a (sigma = +1) is a circle of radius r(a) (6), turning left
        // from the heading theta at the origin; its centre is r(a) to the left of the start.
        let step = paper_steps()[0];
        let maneuver = Maneuver::new(&step, 1).unwrap();
        let r = step.a / (1.0 - (step.a / step.radius).powi(2)).sqrt();
        let centre = [-r * step.theta.sin(), r * step.theta.cos()];
        for i in 0..=40 {
            let phi = -0.5 + (2.0 * PI + 1.0) * i as f64 / 40.0;
            let p = maneuver.at(0, phi);
            let distance = (p.state.u_a - centre[0]).hypot(p.state.v_a - centre[1]);
            assert!((distance - r).abs() < 1e-10, "phi {phi}: {}", distance - r);
            // Speed a and curvature 1/r(a): |u'| = a, u'' = a^2 / r(a) towards the centre.
            let [d1, d2] = [p.derivatives[0], p.derivatives[1]];
            assert!((d1[0].hypot(d1[1]) - step.a).abs() < 1e-12);
            let inward = [(centre[0] - p.state.u_a) / distance, (centre[1] - p.state.v_a) / distance];
            assert!((d2[0] * inward[0] + d2[1] * inward[1] - step.a * step.a / r).abs() < 1e-9);
        }
    }

    #[test]
    fn the_end_is_the_verified_end() {
        for step in paper_steps() {
            let maneuver = Maneuver::new(&step, 4).unwrap();
            let verified = verified_end(&step, 4, PlaneState::origin()).unwrap();
            let last = maneuver.pieces() - 1;
            let length = step.segments().last().unwrap().length;
            let end = maneuver.at(last, length).state;
            let miss = (end.u_a - verified.end.u_a).hypot(end.v_a - verified.end.v_a) / step.radius;
            assert!(miss.max((end.psi - verified.end.psi).abs()) < 1e-9, "{end:?} {verified:?}");
            assert_eq!(maneuver.resolution(), verified.steps);
        }
    }

    #[test]
    fn a_plan_near_the_pole_keeps_a_bounded_number_of_nodes() {
        // The 64-step circle plan of tests/test_reliability.py (target (15, 14), psi 3): its
        // circles pass within 0.14 R of the chart's pole, and its verification needs finer levels than
        // the first (4096 RK4 steps a step or more).
        let step = MovementStep {
            method: Method::Circles,
            a: 0.13188906138527065,
            b: 0.13016846379805233,
            radius: 0.2,
            theta: -0.12276687956543597,
        };
        let maneuver = Maneuver::new(&step, 64).unwrap();
        assert!(maneuver.resolution() >= 1 << 12, "{}", maneuver.resolution());
        assert!(maneuver.stored_nodes() <= 64 * (STORED_NODES + 2 * 2), "{}", maneuver.stored_nodes());
        // Re-integration between the kept nodes reproduces every node of the full integration.
        let sim = simulate(&step, 1, maneuver.resolution()).unwrap();
        let (last, length) = (sim.u_a.len() - 1, step.segments()[1].length);
        let end = maneuver.at(1, length).state;
        assert!((end.u_a - sim.u_a[last]).abs() < 1e-13 && (end.psi - sim.psi[last]).abs() < 1e-13);
        let j = last / 2 * 37 / 100 + 1; // a node of circle a between two kept nodes
        let middle = maneuver.at(0, sim.phi[j]).state;
        assert!((middle.v_a - sim.v_a[j]).abs() < 1e-13 && (middle.psi - sim.psi[j]).abs() < 1e-13);
    }

    #[test]
    fn undefined_phi_gives_nan() {
        let maneuver = Maneuver::new(&paper_steps()[1], 2).unwrap();
        let p = maneuver.at(1, f64::NAN);
        assert!(p.state.u_a.is_nan() && p.derivatives[3][1].is_nan() && p.body[2].is_nan());
        // Far beyond the piece (re-integrating there would take ~1e300 steps).
        assert!(maneuver.at(0, 1e300).state.psi.is_nan() && maneuver.at(0, -4.0 * PI - 0.1).body[0].is_nan());
        assert!(maneuver.at(0, 8.0 * PI).state.psi.is_finite());
    }
}
