//! A forward-mode dual number with two derivative directions, for Newton's Jacobian of a step
//! with respect to `(a, b)`. The same arithmetic as `num_dual::DualSVec64<2>`, with the
//! derivatives kept in a plain array (never absent), so that the integration kernel stays
//! branch-free and the compiler keeps both derivatives in one SIMD register.

use crate::kinematics::Real;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// `re + eps[0] d_0 + eps[1] d_1` with `d_i d_j = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual2 {
    pub re: f64,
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
        Self {
            re: self.re * o.re,
            eps: [self.eps[0] * o.re + self.re * o.eps[0], self.eps[1] * o.re + self.re * o.eps[1]],
        }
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
    fn max_abs(self) -> f64 {
        self.re.abs()
    }
}
