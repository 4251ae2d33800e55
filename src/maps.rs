//! Parameter-space maps (Fig. 9): one movement step's `h(a, b)` and `eta(a, b)` over many shapes
//! at once, in parallel across cores. Cells outside the admissible region are NaN.
//!
//! The Viviani map integrates the admissible cells in batches of [`Lanes`]: the same kernel as a
//! single step, on several cells in lock step so that the compiler emits SIMD code: four lanes,
//! compiled for AVX2 where the processor has it (found at run time), else for the SSE2 baseline.
//! Every lane is computed exactly as the scalar path computes it (no FMA contraction).

use crate::circles;
use crate::curves::viviani_admissible;
use crate::kinematics::{Lanes, PhiGrid};
use crate::kinematics::Scheme;
use crate::viviani::{integrate_step, step_grid};
use rayon::prelude::*;

/// `(h, eta)` per cell for `a[i], b[i]` by `cell(a, b)`, NaN where `cell` returns `None`.
fn sweep(a: &[f64], b: &[f64], cell: impl Fn(f64, f64) -> Option<(f64, f64)> + Sync) -> (Vec<f64>, Vec<f64>) {
    assert_eq!(a.len(), b.len(), "a and b must have the same length");
    a.par_iter()
        .zip(b.par_iter())
        .with_min_len(1024)
        .map(|(&a, &b)| cell(a, b).unwrap_or((f64::NAN, f64::NAN)))
        .unzip()
}

/// (10)-(11) for every cell: `h(a, b)` (a length) and `eta(a, b)` of a two-circle step.
pub fn circle_steps(a: &[f64], b: &[f64], radius: f64) -> (Vec<f64>, Vec<f64>) {
    sweep(a, b, |a, b| circles::circle_step(a, b, radius).map(|s| (s.chord.norm(), s.eta)))
}

/// `(h/R, eta)` of `L` cells given on the unit sphere, one kernel call on lanes.
#[inline(always)]
fn batch<const L: usize>(alpha: [f64; L], beta: [f64; L], grid: &PhiGrid, scheme: Scheme) -> ([f64; L], [f64; L]) {
    let step = integrate_step(Lanes(alpha), Lanes(beta), grid, scheme);
    (step.length().0, step.eta.0)
}

/// `(h/R, eta)` for each `(alpha, beta)` of `cells`, `L` at a time; a short last batch is padded
/// with copies of its first cell.
#[inline(always)]
fn run<const L: usize>(cells: &[(f64, f64)], out: &mut [(f64, f64)], grid: &PhiGrid, scheme: Scheme) {
    for (cells, out) in cells.chunks(L).zip(out.chunks_mut(L)) {
        let pick = |k: usize, f: fn(&(f64, f64)) -> f64| f(cells.get(k).unwrap_or(&cells[0]));
        let alpha = std::array::from_fn(|k| pick(k, |c| c.0));
        let beta = std::array::from_fn(|k| pick(k, |c| c.1));
        let (h, eta) = batch::<L>(alpha, beta, grid, scheme);
        for (k, o) in out.iter_mut().enumerate() {
            *o = (h[k], eta[k]);
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_avx2(cells: &[(f64, f64)], out: &mut [(f64, f64)], grid: &PhiGrid, scheme: Scheme) {
    run::<4>(cells, out, grid, scheme)
}

/// The lane path this processor runs best: four lanes in one AVX2 register where the processor
/// has AVX2 (AVX-512's eight lanes measured no faster here), else four lanes in two SSE2 registers.
fn run_best(cells: &[(f64, f64)], out: &mut [(f64, f64)], grid: &PhiGrid, scheme: Scheme) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the processor has AVX2 and FMA.
            return unsafe { run_avx2(cells, out, grid, scheme) };
        }
    }
    run::<4>(cells, out, grid, scheme)
}

/// `(h/R, eta)` of four cells on the unit sphere at once, on the widest lanes the processor has
/// up to four: the planner's finite-difference probes.
pub(crate) fn batch4(alpha: [f64; 4], beta: [f64; 4], grid: &PhiGrid, scheme: Scheme) -> ([f64; 4], [f64; 4]) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2,fma")]
        fn avx2(alpha: [f64; 4], beta: [f64; 4], grid: &PhiGrid, scheme: Scheme) -> ([f64; 4], [f64; 4]) {
            batch::<4>(alpha, beta, grid, scheme)
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the processor has AVX2 and FMA.
            return unsafe { avx2(alpha, beta, grid, scheme) };
        }
    }
    batch::<4>(alpha, beta, grid, scheme)
}

/// Cells per parallel task: enough batches to amortize scheduling, small enough to balance.
const TASK_CELLS: usize = 64;

/// `h(a, b)` (a length) and `eta(a, b)` of a Viviani step for every cell, by RK4 of (40)-(42)
/// with `steps` steps over `phi` in `[0, 4 pi]` (`scheme` says whether Richardson-extrapolated).
pub fn viviani_steps(a: &[f64], b: &[f64], radius: f64, steps: usize, scheme: Scheme) -> (Vec<f64>, Vec<f64>) {
    assert_eq!(a.len(), b.len(), "a and b must have the same length");
    let grid = step_grid(steps);
    let admissible: Vec<usize> = (0..a.len()).filter(|&i| viviani_admissible(a[i], b[i], radius)).collect();
    let cells: Vec<(f64, f64)> = admissible.iter().map(|&i| (a[i] / radius, b[i] / radius)).collect();
    let mut values = vec![(0.0, 0.0); cells.len()];
    cells
        .par_chunks(TASK_CELLS)
        .zip(values.par_chunks_mut(TASK_CELLS))
        .for_each(|(cells, out)| run_best(cells, out, &grid, scheme));
    let mut h = vec![f64::NAN; a.len()];
    let mut eta = vec![f64::NAN; a.len()];
    for (&i, &(length, turn)) in admissible.iter().zip(&values) {
        h[i] = length * radius;
        eta[i] = turn;
    }
    (h, eta)
}
