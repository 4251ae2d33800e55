//! The image of the admissible region: for a step turn `eta`, the range of `h/R` that one
//! admissible movement step reaches, under a limit `P` on the polar angle of every body point.
//! It decides whether (12) and (18) have a solution before any Newton runs.
//!
//! For both methods the range is an interval `[h_lo(|eta|), h_hi(|eta|)]` (`h` is even in `eta`):
//! - circles, closed form: with `s = sqrt(1 - (a/R)^2)`, (11) fixes `s_b - s_a = eta / 2 pi`, and
//!   the limit reads `s >= cos(P/2)` ([`crate::curves::circle_max_polar_angle`]). Along that segment both chords
//!   (8) shrink as `s_a` grows while the cross term of (10) keeps the factor `cos(eta/2) > 0`, so
//!   `h` falls monotonically and the segment's ends are the range's ends.
//! - viviani, tabulated once: the limit reads `a - |b| >= R cos^2(P/2)`
//!   ([`crate::curves::viviani_max_polar_angle`]). For `b >= 0` the largest `h` at a given `eta` lies on the line
//!   `a - b = R cos^2(P/2)` (the upper edge, one per limit, cached), the smallest on the region's
//!   far boundary (the lower edge, shared by every limit: it ends at `a = R, b = 0`); `eta` rises
//!   along both. Each edge is a table of `(eta, h/R)`, read by cubic interpolation. The tests
//!   check this against a dense sample of the region.

use crate::circles::step_length;
use crate::curves::{viviani_admissible, Method};
use crate::integration::Scheme;
use crate::viviani::{batch4, step_grid};
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};
use std::sync::{Arc, OnceLock, RwLock};

/// What the image says of a requirement `(h/R, eta)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Inside the image by more than the tables' error: a solve finds the step.
    Inside,
    /// Within the tables' error of the image's boundary: only a solve can tell.
    Edge,
    /// Outside the image by more than the tables' error: no admissible step meets it.
    Outside,
}

/// RK4 steps of each edge's integrations (Romberg-combined with a half and a quarter of them).
const EDGE_STEPS: usize = 256;
/// Nodes along the upper edge and along the lower edge.
const UPPER_NODES: usize = 96;
const LOWER_NODES: usize = 192;
/// Relative and absolute width of the band around the boundary where the verdict is [`Verdict::Edge`]:
/// well above the edges' interpolation error (~1e-8) and integration error (~1e-11).
const BAND_REL: f64 = 1e-6;
const BAND_ABS: f64 = 1e-9;
/// Upper edges kept for the most recent limits.
const CACHED_LIMITS: usize = 16;

/// One edge of the image: `h/R` at nodes of increasing `eta >= 0`.
#[derive(Clone, Debug)]
pub struct Edge {
    eta: Vec<f64>,
    h: Vec<f64>,
}

impl Edge {
    /// The edge through the unit-sphere shapes `cells` (in order of increasing `eta`), plus
    /// `tail` points given directly.
    fn through(cells: &[(f64, f64)], tail: &[(f64, f64)]) -> Edge {
        let grid = step_grid(EDGE_STEPS);
        let mut edge = Edge { eta: Vec::new(), h: Vec::new() };
        for chunk in cells.chunks(4) {
            let pick = |k: usize| chunk[k.min(chunk.len() - 1)];
            let alpha = std::array::from_fn(|k| pick(k).0);
            let beta = std::array::from_fn(|k| pick(k).1);
            let (h, eta) = batch4(alpha, beta, &grid, Scheme::Romberg);
            edge.eta.extend_from_slice(&eta[..chunk.len()]);
            edge.h.extend_from_slice(&h[..chunk.len()]);
        }
        for &(eta, h) in tail {
            edge.eta.push(eta);
            edge.h.push(h);
        }
        edge
    }

    /// The largest `eta` of the edge.
    pub fn eta_max(&self) -> f64 {
        self.eta.last().copied().unwrap_or(0.0)
    }

    /// `h/R` at `eta` in `[0, eta_max]`, by the cubic through the four nearest nodes.
    pub fn h_at(&self, eta: f64) -> f64 {
        let n = self.eta.len();
        let i = self.eta.partition_point(|&e| e <= eta).clamp(1, n - 1) - 1;
        let first = i.saturating_sub(1).min(n - 4);
        let (x, y) = (&self.eta[first..first + 4], &self.h[first..first + 4]);
        (0..4)
            .map(|j| {
                let weight: f64 = (0..4).filter(|&k| k != j).map(|k| (eta - x[k]) / (x[j] - x[k])).product();
                weight * y[j]
            })
            .sum()
    }

    /// Whether `eta` rises strictly along the edge and every value is finite.
    pub fn is_monotone(&self) -> bool {
        self.h.iter().all(|h| h.is_finite()) && self.eta.windows(2).all(|w| w[0] < w[1])
    }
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
        Edge::through(&cells, &[]).prepend_origin()
    })
}

impl Edge {
    /// The same edge starting at `(eta, h) = (0, 0)`: the step of `(a, b) = (R, 0)` shrinks to the pole.
    fn prepend_origin(mut self) -> Edge {
        self.eta.insert(0, 0.0);
        self.h.insert(0, 0.0);
        self
    }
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
        Arc::new(Edge::through(&cells, &[]))
    } else {
        Arc::new(Edge { eta: Vec::new(), h: Vec::new() }) // no admissible step within the limit
    };
    let mut edges = EDGES.write().unwrap_or_else(|e| e.into_inner());
    if edges.len() >= CACHED_LIMITS {
        edges.remove(0);
    }
    edges.push((key, edge.clone()));
    edge
}

/// The image of a method's admissible region under a polar limit.
#[derive(Clone, Debug)]
pub enum Image {
    /// Two circles: the range of `h` follows in closed form from the least `s` that the limit allows.
    Circles {
        /// The least `s = sqrt(1 - (a/R)^2)`, `cos(P/2)`.
        floor: f64,
    },
    /// The Viviani curve: the range of `h` lies between two tabulated edges.
    Viviani {
        /// The largest `h` at each `eta`, on the line `a - b = R cos^2(P/2)` of the limit.
        upper: Arc<Edge>,
        /// The smallest `h` at each `eta`, on the region's far boundary (the same for every limit).
        lower: &'static Edge,
    },
}

impl Image {
    /// The image for `method` with every body point within `max_polar_angle` of the south pole
    /// (`pi / 2`: the lower hemisphere, the method's own region).
    pub fn new(method: Method, max_polar_angle: f64) -> Image {
        match method {
            Method::Circles => {
                let floor = if max_polar_angle >= FRAC_PI_2 { FRAC_1_SQRT_2 } else { (max_polar_angle / 2.0).cos() };
                Image::Circles { floor }
            }
            Method::Viviani => Image::Viviani { upper: upper_edge(max_polar_angle), lower: lower_edge() },
        }
    }

    /// The largest `|eta|` of a step.
    pub fn eta_max(&self) -> f64 {
        match self {
            Image::Circles { floor } => 2.0 * PI * (1.0 - floor),
            Image::Viviani { upper, .. } => upper.eta_max(),
        }
    }

    /// The largest `|eta|` that may still meet the image within its tables' error.
    pub fn eta_bound(&self) -> f64 {
        let eta_max = self.eta_max();
        eta_max + self.band(eta_max)
    }

    /// The half-width of the band around the boundary where the verdict is [`Verdict::Edge`].
    fn band(&self, x: f64) -> f64 {
        match self {
            Image::Circles { .. } => 1e-12 * (1.0 + x),
            Image::Viviani { .. } => BAND_REL * x + BAND_ABS,
        }
    }

    /// The largest `h/R` of a step (at `eta = 0`).
    pub fn h_max(&self) -> f64 {
        self.range(0.0).map_or(0.0, |(_, hi)| hi)
    }

    /// `[h_lo, h_hi]`, the `h/R` that steps turning by `eta` reach; `None` beyond `eta_max`.
    #[allow(clippy::neg_cmp_op_on_partial_ord, reason = "a NaN eta is beyond eta_max too: it has no range")]
    pub fn range(&self, eta: f64) -> Option<(f64, f64)> {
        let eta = eta.abs();
        if !(eta <= self.eta_max()) {
            return None;
        }
        match self {
            Image::Circles { floor } => {
                // s_b = s_a + eta / 2 pi; s_a runs from floor to 1 - eta / 2 pi (where b = 0).
                let shift = eta / (2.0 * PI);
                let radius = |s: f64| (1.0 - s * s).max(0.0).sqrt();
                let h = |s_a: f64| step_length(radius(s_a), radius(s_a + shift), 1.0);
                Some((h(1.0 - shift), h(*floor)))
            }
            Image::Viviani { upper, lower } => {
                if upper.eta.len() < 4 {
                    return None;
                }
                Some((lower.h_at(eta), upper.h_at(eta)))
            }
        }
    }

    /// Where `(h/R, eta)` lies with respect to the image.
    pub fn verdict(&self, h: f64, eta: f64) -> Verdict {
        let eta = eta.abs();
        let band = |x: f64| self.band(x);
        let (eta_max, h_max) = (self.eta_max(), self.h_max());
        if eta > self.eta_bound() || h > h_max + band(h_max) {
            return Verdict::Outside;
        }
        let Some((lo, hi)) = self.range(eta.min(eta_max)) else { return Verdict::Outside };
        if h > hi + band(hi) || h < lo - band(lo) {
            Verdict::Outside
        } else if eta < eta_max - band(eta_max) && h < hi - band(hi) && h > lo + band(lo) {
            Verdict::Inside
        } else {
            Verdict::Edge
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::circles::circle_step;
    use crate::curves::{circle_admissible_within, viviani_admissible_within};
    use crate::viviani::integrate_step;

    /// Deterministic uniform numbers in [0, 1).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    const LIMITS: [f64; 4] = [FRAC_PI_2, 1.3, 0.9, 0.5];

    #[test]
    fn edges_rise_in_eta() {
        assert!(lower_edge().is_monotone());
        for limit in LIMITS {
            let upper = upper_edge(limit);
            assert!(upper.is_monotone(), "limit {limit}");
            // The upper edge ends where the lower one passes: the corner of the region.
            let corner = upper.h[upper.h.len() - 1];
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
            let image = Image::new(Method::Viviani, limit);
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
    fn every_admissible_circle_step_lies_in_the_image() {
        let mut u = uniform(11);
        for limit in LIMITS {
            let image = Image::new(Method::Circles, limit);
            let top = (limit / 2.0).sin().min(FRAC_1_SQRT_2);
            for _ in 0..500 {
                let (a, b) = (top * u(), top * u());
                if !(circle_admissible_within(a, 1.0, limit) && circle_admissible_within(b, 1.0, limit)) {
                    continue;
                }
                let step = circle_step(a, b, 1.0).unwrap();
                assert_ne!(image.verdict(step.chord.norm(), step.eta), Verdict::Outside, "({a}, {b}) within {limit}");
            }
            // The range's ends are the steps at the segment's ends: b = 0, and a on the limit.
            let eta = 0.3 * image.eta_max();
            let (lo, hi) = image.range(eta).unwrap();
            let s = |r: f64| (1.0 - r * r).sqrt();
            // (11): s_b = s_a + eta / 2 pi.
            let b_of = |a: f64| (1.0 - (s(a) + eta / (2.0 * PI)).powi(2)).sqrt();
            let a_lo = (1.0 - (1.0 - eta / (2.0 * PI)).powi(2)).sqrt();
            let low = circle_step(a_lo, 0.0, 1.0).unwrap();
            assert!((low.chord.norm() - lo).abs() < 1e-12 && (low.eta - eta).abs() < 1e-12);
            let a_hi = top * (1.0 - 1e-15);
            let high = circle_step(a_hi, b_of(a_hi), 1.0).unwrap();
            assert!((high.chord.norm() - hi).abs() < 1e-9 && (high.eta - eta).abs() < 1e-9);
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
                assert!(crate::viviani::solve_shape(h * 1.001, eta, &grid, limit).is_none(), "{limit} {fraction}");
                assert!(crate::viviani::solve_shape(h * 0.999, eta, &grid, limit).is_some(), "{limit} {fraction}");
            }
        }
    }
}
