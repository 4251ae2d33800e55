//! Parameter-space maps (Fig. 9): one movement step's `h(a, b)` and `eta(a, b)` over many shapes
//! at once, in parallel across cores, by the family's own map ([`StepFamily::map`]). Cells
//! outside the admissible region are NaN.
//!
//! A family that integrates its step maps its admissible cells in batches of
//! [`Lanes`](crate::numbers::Lanes): the same kernel as a single step, on several cells in lock
//! step so that the compiler emits SIMD code ([`on_best_lanes`](crate::integration::on_best_lanes)).
//! Every lane is computed exactly as the scalar path computes it (no FMA contraction).
//!
//! [`StepFamily::map`]: crate::family::StepFamily::map

use crate::budget::TooLarge;
use crate::families::Method;
use crate::integration::Scheme;

/// `h(a, b)` (a length) and `eta(a, b)` of one step of `method` for every cell `(a[i], b[i])`;
/// a family that integrates its step takes `steps` RK4 steps over `phi` in `[0, 4 pi]` (`scheme`
/// says whether Richardson-extrapolated). Refused before allocating if the work would not fit in
/// memory.
pub fn steps(
    method: Method,
    a: &[f64],
    b: &[f64],
    radius: f64,
    steps: usize,
    scheme: Scheme,
) -> Result<(Vec<f64>, Vec<f64>), TooLarge> {
    assert_eq!(a.len(), b.len(), "a and b must have the same length");
    method.map(a, b, radius, steps, scheme)
}
