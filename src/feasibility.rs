//! The image of the admissible region: for a step turn `eta`, the range of `h/R` that one
//! admissible movement step reaches, under a limit `P` on the polar angle of every body point.
//! It decides whether (12) and (18) have a solution before any solve runs.
//!
//! Every family's range is an interval `[h_lo(|eta|), h_hi(|eta|)]` (`h` is even in `eta`) up to
//! the family's largest `|eta|`; how a family finds it (in closed form, or between tabulated
//! [`Edge`]s) is the family's own ([`Region`], implemented in each family module). The verdicts
//! on a requirement, with the band around the boundary where only a solve can tell, are written
//! here once.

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

/// The image of a family's admissible region under a polar limit: the range of `h/R` at each
/// `|eta|`, and the error of that range.
pub trait Region {
    /// The largest `|eta|` of a step.
    fn eta_max(&self) -> f64;

    /// The half-width of the band around the boundary at a value `x` (an `eta` or an `h/R`) where
    /// the verdict is [`Verdict::Edge`]: above the error of the image's range.
    fn band(&self, x: f64) -> f64;

    /// `[h_lo, h_hi]` at `eta` in `[0, eta_max]`; `None` if the image has no range there.
    fn range_within(&self, eta: f64) -> Option<(f64, f64)>;

    /// The largest `|eta|` that may still meet the image within its tables' error.
    fn eta_bound(&self) -> f64 {
        let eta_max = self.eta_max();
        eta_max + self.band(eta_max)
    }

    /// The largest `h/R` of a step (at `eta = 0`).
    fn h_max(&self) -> f64 {
        self.range(0.0).map_or(0.0, |(_, hi)| hi)
    }

    /// `[h_lo, h_hi]`, the `h/R` that steps turning by `eta` reach; `None` beyond `eta_max`.
    #[allow(clippy::neg_cmp_op_on_partial_ord, reason = "a NaN eta is beyond eta_max too: it has no range")]
    fn range(&self, eta: f64) -> Option<(f64, f64)> {
        let eta = eta.abs();
        if !(eta <= self.eta_max()) {
            return None;
        }
        self.range_within(eta)
    }

    /// Where `(h/R, eta)` lies with respect to the image.
    fn verdict(&self, h: f64, eta: f64) -> Verdict {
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

/// One tabulated edge of an image: `h/R` at nodes of increasing `eta >= 0`, read by cubic
/// interpolation.
#[derive(Clone, Debug, Default)]
pub struct Edge {
    eta: Vec<f64>,
    h: Vec<f64>,
}

impl Edge {
    /// The edge through the nodes `(eta[i], h[i])` (of increasing `eta`).
    pub fn new(eta: Vec<f64>, h: Vec<f64>) -> Edge {
        assert_eq!(eta.len(), h.len(), "an edge has an h for every eta");
        Edge { eta, h }
    }

    /// The number of nodes.
    pub fn len(&self) -> usize {
        self.eta.len()
    }

    /// Whether the edge has no node.
    pub fn is_empty(&self) -> bool {
        self.eta.is_empty()
    }

    /// The `h/R` of the last node (0 for an empty edge).
    pub fn last_h(&self) -> f64 {
        self.h.last().copied().unwrap_or(0.0)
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

    /// The same edge starting at `(eta, h) = (0, 0)`: a step that shrinks to the pole.
    pub fn prepend_origin(mut self) -> Edge {
        self.eta.insert(0, 0.0);
        self.h.insert(0, 0.0);
        self
    }
}

/// What the families' tests of their images share.
#[cfg(test)]
pub(crate) mod checks {
    use std::f64::consts::FRAC_PI_2;

    /// Deterministic uniform numbers in [0, 1) (xorshift).
    pub(crate) fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Polar limits the images are tested under, the hemisphere first.
    pub(crate) const LIMITS: [f64; 4] = [FRAC_PI_2, 1.3, 0.9, 0.5];
}
