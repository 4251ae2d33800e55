//! Parameter-space maps (Fig. 9): one movement step's `h(a, b)` and `eta(a, b)` over many shapes
//! at once, in parallel across cores. Cells outside the admissible region are NaN.
//!
//! The Viviani map integrates the admissible cells in batches of
//! [`Lanes`](crate::numbers::Lanes): the same kernel as a single step, on several cells in lock
//! step so that the compiler emits SIMD code ([`on_best_lanes`]). Every lane is computed exactly as
//! the scalar path computes it (no FMA contraction).

use crate::budget::{self, TooLarge};
use crate::circles;
use crate::curves::viviani_admissible;
use crate::integration::{on_best_lanes, LaneWork, PhiGrid, Scheme, LANES};
use crate::viviani::{lanes_step, step_grid};
use rayon::prelude::*;

/// `(h, eta)` per cell for `a[i], b[i]` by `cell(a, b)`, NaN where `cell` returns `None`.
fn sweep(a: &[f64], b: &[f64], cell: impl Fn(f64, f64) -> Option<(f64, f64)> + Sync) -> (Vec<f64>, Vec<f64>) {
    assert_eq!(a.len(), b.len(), "a and b must have the same length");
    a.par_iter().zip(b.par_iter()).with_min_len(1024).map(|(&a, &b)| cell(a, b).unwrap_or((f64::NAN, f64::NAN))).unzip()
}

/// (10)-(11) for every cell: `h(a, b)` (a length) and `eta(a, b)` of a two-circle step.
pub fn circle_steps(a: &[f64], b: &[f64], radius: f64) -> (Vec<f64>, Vec<f64>) {
    sweep(a, b, |a, b| circles::circle_step(a, b, radius).map(|s| (s.chord.norm(), s.eta)))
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
