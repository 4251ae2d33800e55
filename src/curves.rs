//! What every body curve of a movement step shares, whatever its family: the heading `theta` that
//! turns it about the body `z` axis, its smooth pieces ([`SmoothPiece`]) and where each lies in the
//! step's `phi` ([`Segment`]), and the step tables of a piece on SIMD lanes.
//!
//! Every curve starts at the south pole `p0 = (0, 0, -R)` and is turned about the body `z` axis by
//! the heading `theta` (CONVENTIONS.md: "The body curve of a plan"). The curves themselves live in
//! the family modules (see [`crate::family`]).

use crate::integration::{best_step_table, PhiGrid, StepTable};
use crate::kinematics::{BodyCurve, CurvePoint, HalfAngle};
use crate::numbers::{Lanes, Real};

/// A rotation about the body `z` axis by `theta`.
#[derive(Clone, Copy, Debug)]
pub struct Heading {
    cos: f64,
    sin: f64,
}

impl Heading {
    /// The rotation by `theta`.
    pub fn new(theta: f64) -> Self {
        let (sin, cos) = theta.sin_cos();
        Self { cos, sin }
    }

    #[inline(always)]
    fn apply<T: Real>(&self, v: [T; 3]) -> [T; 3] {
        [v[0] * self.cos - v[1] * self.sin, v[0] * self.sin + v[1] * self.cos, v[2]]
    }

    /// The point and tangent of a curve drawn at `theta = 0`, turned by the heading.
    #[inline(always)]
    pub fn turn<T: Real>(&self, p: CurvePoint<T>) -> CurvePoint<T> {
        if self.sin == 0.0 && self.cos == 1.0 {
            return p; // theta = 0, as in every map: skip the multiplications by 1 and 0
        }
        CurvePoint { point: self.apply(p.point), tangent: self.apply(p.tangent) }
    }
}

/// A smooth piece of a movement step's body curve, with `f64` parameters, evaluated on any number
/// type: plain `f64`, dual numbers and jets, and [`Lanes`] of several points at once.
pub trait SmoothPiece: Copy + std::fmt::Debug + Send + Sync {
    /// The point and its tangent at the piece's own `phi` whose half angle is `angle`.
    fn evaluate<T: Real>(&self, angle: &HalfAngle<T>) -> CurvePoint<T>;

    /// The step table of this piece on `grid` with `levels` levels, [`LANES`](crate::integration::LANES)
    /// points at a time ([`best_step_table`]).
    fn step_table(&self, grid: &PhiGrid, radius: f64, levels: usize) -> StepTable {
        best_step_table::<LanePiece<'_, Self>>(&LanePiece(self), grid, radius, levels)
    }
}

/// A piece evaluated on [`Lanes`] of several points at once (a wrapper, so that rolling a piece on
/// `f64` needs no type annotation).
#[derive(Clone, Copy, Debug)]
pub struct LanePiece<'a, P>(pub &'a P);

impl<const L: usize, P: SmoothPiece> BodyCurve<Lanes<L>> for LanePiece<'_, P> {
    #[inline(always)]
    fn at(&self, angle: &HalfAngle<Lanes<L>>) -> CurvePoint<Lanes<L>> {
        self.0.evaluate(angle)
    }
}

/// A smooth piece and where it lies in the step's `phi`.
#[derive(Clone, Copy, Debug)]
pub struct Segment<P> {
    /// The `phi` of the step where the piece starts.
    pub start: f64,
    /// The piece's span of `phi`.
    pub length: f64,
    /// The curve, parameterized by its own `phi` from 0.
    pub piece: P,
}

impl<P> Segment<P> {
    /// The same segment with its piece mapped by `f` (into the registry's piece of any family).
    #[inline(always)]
    pub fn map<Q>(self, f: impl FnOnce(P) -> Q) -> Segment<Q> {
        Segment { start: self.start, length: self.length, piece: f(self.piece) }
    }
}
