//! The number types the integration kernel runs on: the [`Real`] arithmetic it needs, plain `f64`
//! and dual numbers of `num-dual` (through [`Real`]'s blanket implementation), [`Lanes`] of several
//! `f64` cells computed in lock step (SIMD), and [`Dual2`], a branch-free dual number with two
//! derivative directions for Newton's Jacobian.

use num_dual::DualNum;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// The arithmetic the integration kernel needs: a real number, a dual number over `f64` carrying
/// derivatives along, or a batch of independent `f64` lanes.
pub trait Real:
    Copy
    + From<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
{
    /// Zero, with zero derivatives.
    fn zero() -> Self {
        Self::from(0.0)
    }
    /// The square root.
    fn sqrt(self) -> Self;
    /// The sine and the cosine.
    fn sin_cos(self) -> (Self, Self);
    /// The arc tangent, in `(-pi / 2, pi / 2)`.
    fn atan(self) -> Self;
    /// The largest magnitude of the real part(s): a bound that picks a code path for all lanes.
    fn max_abs(self) -> f64;
}

impl<T: DualNum<Primitive = f64> + Copy> Real for T {
    #[inline(always)]
    fn sqrt(self) -> Self {
        DualNum::sqrt(&self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        DualNum::sin_cos(&self)
    }
    #[inline(always)]
    fn atan(self) -> Self {
        DualNum::atan(&self)
    }
    #[inline(always)]
    fn max_abs(self) -> f64 {
        self.re().abs()
    }
}

/// `L` independent `f64` values computed in lock step, so that LLVM turns the kernel into SIMD
/// code: every operation is lane-wise, and the rounding of each lane is that of plain `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct Lanes<const L: usize>(pub [f64; L]);

/// The most lanes [`Lanes`] supports: the lane operations are written out for this many.
pub const MAX_LANES: usize = 8;

/// `[f(0), f(1), ..., f(L - 1)]`, written out lane by lane with constant indices (a loop would
/// keep the lanes in memory through the compiler's early passes, and the SIMD code with them).
/// No loop for lanes past [`MAX_LANES`] either: even a loop that never runs is one more loop for
/// each of LLVM's loop passes to visit, at a cost that grows with the whole kernel, and a kernel
/// has one lane operation per arithmetic operation (thousands: it took minutes to compile).
#[inline(always)]
fn lanes_from<const L: usize>(f: impl Fn(usize) -> f64) -> [f64; L] {
    const { assert!(L <= MAX_LANES, "Lanes supports up to MAX_LANES lanes") };
    let mut r = [0.0; L];
    macro_rules! fill {
        ($($i:literal)*) => {$( if $i < L { r[$i] = f($i); } )*};
    }
    fill!(0 1 2 3 4 5 6 7);
    r
}

/// Calls `f(0)`, ..., `f(L - 1)` with constant indices, for the reasons `lanes_from` gives.
#[inline(always)]
pub fn each_lane<const L: usize>(mut f: impl FnMut(usize)) {
    const { assert!(L <= MAX_LANES, "Lanes supports up to MAX_LANES lanes") };
    macro_rules! call {
        ($($i:literal)*) => {$( if $i < L { f($i); } )*};
    }
    call!(0 1 2 3 4 5 6 7);
}

impl<const L: usize> Lanes<L> {
    /// The lanes from `f(lane)`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> f64) -> Self {
        Lanes(lanes_from(f))
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let a = self.0;
        Lanes(lanes_from(|i| f(a[i])))
    }
    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.0, other.0);
        Lanes(lanes_from(|i| f(a[i], b[i])))
    }
}

impl<const L: usize> From<f64> for Lanes<L> {
    #[inline(always)]
    fn from(x: f64) -> Self {
        Lanes::from_fn(|_| x) // not `[x; L]`, which rustc emits as a loop
    }
}

macro_rules! lane_ops {
    ($($trait:ident $method:ident $op:tt),*) => {$(
        impl<const L: usize> $trait for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self { self.zip(other, |x, y| x $op y) }
        }
        impl<const L: usize> $trait<f64> for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: f64) -> Self { self.map(|x| x $op other) }
        }
    )*};
}
lane_ops!(Add add +, Sub sub -, Mul mul *, Div div /);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|x| -x)
    }
}

impl<const L: usize> AddAssign for Lanes<L> {
    #[inline(always)]
    fn add_assign(&mut self, other: Self) {
        *self = *self + other;
    }
}

impl<const L: usize> Real for Lanes<L> {
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        (self.map(f64::sin), self.map(f64::cos))
    }
    #[inline(always)]
    fn atan(self) -> Self {
        self.map(f64::atan)
    }
    #[inline(always)]
    fn max_abs(self) -> f64 {
        let mut m = 0.0_f64;
        each_lane::<L>(|i| m = m.max(self.0[i].abs()));
        m
    }
}

/// A forward-mode dual number with two derivative directions, for Newton's Jacobian of a step
/// with respect to `(a, b)`: `re + eps[0] d_0 + eps[1] d_1` with `d_i d_j = 0`. The same arithmetic
/// as `num_dual::DualSVec64<2>`, with the derivatives kept in a plain array (never absent), so that
/// the integration kernel stays branch-free and the compiler keeps both derivatives in one SIMD
/// register.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual2 {
    /// The value.
    pub re: f64,
    /// The derivatives along the two directions.
    pub eps: [f64; 2],
}

impl Dual2 {
    /// The variable `x` of direction `k`: value `x`, derivative 1 along `k`.
    pub fn variable(x: f64, k: usize) -> Self {
        let mut eps = [0.0; 2];
        eps[k] = 1.0;
        Self { re: x, eps }
    }

    /// `f(re)` with derivative `f'(re)` by the chain rule.
    #[inline(always)]
    fn chain(self, f: f64, df: f64) -> Self {
        Self { re: f, eps: [self.eps[0] * df, self.eps[1] * df] }
    }
}

impl From<f64> for Dual2 {
    #[inline(always)]
    fn from(re: f64) -> Self {
        Self { re, eps: [0.0; 2] }
    }
}

impl Add for Dual2 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self { re: self.re + o.re, eps: [self.eps[0] + o.eps[0], self.eps[1] + o.eps[1]] }
    }
}

impl Sub for Dual2 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self { re: self.re - o.re, eps: [self.eps[0] - o.eps[0], self.eps[1] - o.eps[1]] }
    }
}

impl Mul for Dual2 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self { re: self.re * o.re, eps: [self.eps[0] * o.re + self.re * o.eps[0], self.eps[1] * o.re + self.re * o.eps[1]] }
    }
}

impl Div for Dual2 {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.re;
        let re = self.re * inv;
        Self { re, eps: [(self.eps[0] - re * o.eps[0]) * inv, (self.eps[1] - re * o.eps[1]) * inv] }
    }
}

impl Neg for Dual2 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self { re: -self.re, eps: [-self.eps[0], -self.eps[1]] }
    }
}

impl Add<f64> for Dual2 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: f64) -> Self {
        Self { re: self.re + o, eps: self.eps }
    }
}

impl Sub<f64> for Dual2 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: f64) -> Self {
        Self { re: self.re - o, eps: self.eps }
    }
}

impl Mul<f64> for Dual2 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        Self { re: self.re * o, eps: [self.eps[0] * o, self.eps[1] * o] }
    }
}

impl Div<f64> for Dual2 {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: f64) -> Self {
        Self { re: self.re / o, eps: [self.eps[0] / o, self.eps[1] / o] }
    }
}

impl AddAssign for Dual2 {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl Real for Dual2 {
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.re.sqrt();
        self.chain(s, 0.5 / s)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
    #[inline(always)]
    fn atan(self) -> Self {
        self.chain(self.re.atan(), 1.0 / (1.0 + self.re * self.re))
    }
    #[inline(always)]
    fn max_abs(self) -> f64 {
        self.re.abs()
    }
}
