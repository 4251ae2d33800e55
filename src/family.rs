//! A step family: one way of drawing a movement step on the body, with its two shape parameters
//! `(a, b)` and the heading `theta`. Everything the planner, the maps, the reachable sets, the
//! trajectories and the execution need of a family is one [`StepFamily`]; each family is one
//! module that implements it ([`crate::circles`], [`crate::viviani`]), and the registry
//! ([`crate::families`]) is the one place that names them.
//!
//! Adding a family is one new module implementing [`StepFamily`] and one line in the registry.

use crate::budget::TooLarge;
use crate::curves::{Heading, Segment, SmoothPiece};
use crate::feasibility::Region;
use crate::integration::Scheme;
use nalgebra::{Matrix2, Vector2};
use rayon::prelude::*;

/// RK4 steps per movement step of a solve's model where a family integrates its step (Viviani:
/// Richardson-extrapolated with RK4 on half as many); verification starts at twice as many.
pub const SOLVE_STEPS: usize = 256;

/// A step shape meeting a requirement, on the unit sphere: `(a/R, b/R)`, the step's displacement
/// at `theta = 0` and its turn `eta`.
#[derive(Clone, Copy, Debug)]
pub struct Shape {
    /// `a/R`.
    pub a: f64,
    /// `b/R`.
    pub b: f64,
    /// The step's plane displacement at `theta = 0`, over `R`; its length is `h(a, b)/R`.
    pub chord: Vector2<f64>,
    /// The step's turn `eta(a, b)` of `psi`.
    pub eta: f64,
}

/// One step on the unit sphere with the Jacobian of `(h/R, eta)` with respect to `(a/R, b/R)`:
/// what a Newton solve of (12) and (18) needs.
#[derive(Clone, Copy, Debug)]
pub struct StepJacobian {
    /// The step's plane displacement at `theta = 0`, over `R`; its length is `h(a, b)/R`.
    pub chord: Vector2<f64>,
    /// The step's turn `eta(a, b)` of `psi`.
    pub eta: f64,
    /// `d(h/R, eta) / d(a/R, b/R)`: row 0 is `h/R`, row 1 `eta`; column 0 is `a/R`, column 1 `b/R`.
    pub jacobian: Matrix2<f64>,
}

/// One way of drawing a movement step on the body. Its methods take the shape `(a, b)` as lengths
/// on a body of radius `radius` unless they say "unit sphere".
///
/// A step is parameterized by `phi` in `[0, 4 pi]`, split into the smooth pieces of
/// [`StepFamily::segments`]; RK4 never steps across a junction of two pieces.
pub trait StepFamily {
    /// The family's name, as Python spells it (`method="..."`).
    const NAME: &'static str;

    /// Whether the body curve has a corner at every junction of two pieces, and of two steps: the
    /// motion must stop there, and only time laws at rest at every junction apply.
    const CORNERS: bool;

    /// The box `[[a_lo, a_hi], [b_lo, b_hi]]` of `(a/R, b/R)` that a step map of the family covers.
    const MAP_BOX: [[f64; 2]; 2];

    /// A smooth piece of the family's body curve.
    type Piece: SmoothPiece;

    /// The image of the family's admissible region under a polar limit.
    type Image: Region + Clone + std::fmt::Debug + Send + Sync;

    /// The smooth pieces of the step `(a, b)` turned by `heading`, in order of `phi`, covering
    /// `[0, 4 pi]`.
    fn segments(a: f64, b: f64, radius: f64, heading: Heading) -> impl Iterator<Item = Segment<Self::Piece>>;

    /// Whether the shape lies in the region where the family is defined (on the lower
    /// hemisphere, a well-defined step).
    fn admissible(a: f64, b: f64, radius: f64) -> bool;

    /// The largest polar angle (from the south pole) of a body point of the step: its polar
    /// extent, which the contact-area limit `max_polar_angle` bounds.
    fn max_polar_angle(a: f64, b: f64, radius: f64) -> f64;

    /// `h/R` and `eta` of the step `(a/R, b/R)` on the unit sphere with their Jacobian, on the
    /// model the family's solve uses; `None` outside the admissible region.
    fn linearize(a: f64, b: f64) -> Option<StepJacobian>;

    /// The image of the admissible region with every body point within `max_polar_angle` of the
    /// south pole (`pi / 2`: the lower hemisphere, the family's own region).
    fn image(max_polar_angle: f64) -> Self::Image;

    /// Solves (12) and (18) on the unit sphere, `h(a, b)/R = h` and `eta(a, b) = eta`, for an
    /// admissible shape within `max_polar_angle`; `None` where the solve finds none.
    fn solve(h: f64, eta: f64, max_polar_angle: f64) -> Option<Shape>;

    /// `h(a, b)` (a length) and `eta(a, b)` for every cell `(a[i], b[i])`, NaN outside the
    /// admissible region; a family that integrates its step does so with `steps` RK4 steps by
    /// `scheme` (a closed form ignores both). Refused before allocating if the work would not fit
    /// in memory. `a` and `b` have the same length.
    fn map(a: &[f64], b: &[f64], radius: f64, steps: usize, scheme: Scheme) -> Result<(Vec<f64>, Vec<f64>), TooLarge>;
}

/// `(h, eta)` per cell for `a[i], b[i]` by `cell(a, b)`, in parallel, NaN where `cell` returns
/// `None`: a map of a family whose step is a closed form.
pub fn sweep(a: &[f64], b: &[f64], cell: impl Fn(f64, f64) -> Option<(f64, f64)> + Sync) -> (Vec<f64>, Vec<f64>) {
    assert_eq!(a.len(), b.len(), "a and b must have the same length");
    a.par_iter().zip(b.par_iter()).with_min_len(1024).map(|(&a, &b)| cell(a, b).unwrap_or((f64::NAN, f64::NAN))).unzip()
}
