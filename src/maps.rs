//! Parameter-space maps (Fig. 9): one movement step's `h(a, b)` and `eta(a, b)` over many shapes
//! at once, in parallel across cores. Cells outside the admissible region are NaN.

use crate::circles;
use crate::viviani::{integrate_step, step_grid};
use crate::curves::viviani_admissible;
use rayon::prelude::*;

/// `(h, eta)` per cell for `a[i], b[i]` by `cell(a, b)`, NaN where `cell` returns `None`.
fn sweep(a: &[f64], b: &[f64], cell: impl Fn(f64, f64) -> Option<(f64, f64)> + Sync) -> (Vec<f64>, Vec<f64>) {
    assert_eq!(a.len(), b.len(), "a and b must have the same length");
    a.par_iter()
        .zip(b.par_iter())
        .with_min_len(64)
        .map(|(&a, &b)| cell(a, b).unwrap_or((f64::NAN, f64::NAN)))
        .unzip()
}

/// (10)-(11) for every cell: `h(a, b)` (a length) and `eta(a, b)` of a two-circle step.
pub fn circle_steps(a: &[f64], b: &[f64], radius: f64) -> (Vec<f64>, Vec<f64>) {
    sweep(a, b, |a, b| circles::circle_step(a, b, radius).map(|s| (s.chord.norm(), s.eta)))
}

/// `h(a, b)` (a length) and `eta(a, b)` of a Viviani step for every cell, by RK4 of (40)-(42)
/// with `steps` steps over `phi` in `[0, 4 pi]`.
pub fn viviani_steps(a: &[f64], b: &[f64], radius: f64, steps: usize) -> (Vec<f64>, Vec<f64>) {
    let grid = step_grid(steps);
    sweep(a, b, |a, b| {
        viviani_admissible(a, b, radius).then(|| {
            let step = integrate_step(a / radius, b / radius, &grid);
            (step.length() * radius, step.eta)
        })
    })
}
