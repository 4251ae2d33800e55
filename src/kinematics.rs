//! Contact kinematics of a sphere rolling on a plane: (2)-(5) of the paper, written along a body
//! curve `c(phi)` as (40)-(42). The science only: how it is integrated is in
//! [`integration`](crate::integration).
//!
//! The contact point on the body is known from the curve, so only the plane state
//! `(u_a, v_a, psi)` evolves. Everything here is generic over [`Real`], so that the same code
//! runs on plain `f64`, on dual numbers for Newton's Jacobian, on jets for time derivatives, and on
//! [`Lanes`](crate::numbers::Lanes) of several cells at once for the maps.

use crate::numbers::Real;

/// Sine and cosine of `phi / 2`, from which a body curve evaluates everything it needs of `phi`.
#[derive(Clone, Copy, Debug)]
pub struct HalfAngle<T> {
    /// `sin(phi / 2)`.
    pub sin: T,
    /// `cos(phi / 2)`.
    pub cos: T,
}

impl<T: Real> HalfAngle<T> {
    /// The half angle of `phi`.
    pub fn new(phi: T) -> Self {
        let (sin, cos) = (phi * 0.5).sin_cos();
        Self { sin, cos }
    }

    /// `phi` itself, for `phi` in `(-2 pi, 2 pi)`: `4 atan(sin(phi / 2) / (1 + cos(phi / 2)))`, the
    /// tangent half-angle formula applied to `phi / 2`.
    #[inline(always)]
    pub fn phi(&self) -> T {
        (self.sin / (self.cos + 1.0)).atan() * 4.0
    }

    /// `sin(phi)`.
    #[inline(always)]
    pub fn sin_full(&self) -> T {
        self.sin * self.cos * 2.0
    }

    /// `cos(phi)`.
    #[inline(always)]
    pub fn cos_full(&self) -> T {
        -(self.sin * self.sin * 2.0) + 1.0
    }

    /// The same angle carried into another number type (constants have zero derivatives).
    #[inline(always)]
    pub fn lift<U: Real>(self) -> HalfAngle<U>
    where
        T: Into<f64>,
    {
        HalfAngle { sin: U::from(self.sin.into()), cos: U::from(self.cos.into()) }
    }
}

/// A body point `c` and its derivative `c_phi` along the curve.
#[derive(Clone, Copy, Debug)]
pub struct CurvePoint<T> {
    /// The body point `c(phi)`.
    pub point: [T; 3],
    /// Its derivative `c_phi`.
    pub tangent: [T; 3],
}

/// A closed or open curve on the sphere of the body frame, parameterized by `phi`.
pub trait BodyCurve<T> {
    /// The point and its tangent at the `phi` whose half angle is `angle`.
    fn at(&self, angle: &HalfAngle<T>) -> CurvePoint<T>;
}

/// The plane state: contact point `u_ca = (u_a, v_a)` and relative angle `psi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneState<T> {
    /// The contact point on the plane, first coordinate.
    pub u_a: T,
    /// The contact point on the plane, second coordinate.
    pub v_a: T,
    /// The relative angle `psi`.
    pub psi: T,
}

impl<T: Real> PlaneState<T> {
    /// The start of every maneuver: the origin with `psi = 0`.
    pub fn origin() -> Self {
        Self { u_a: T::zero(), v_a: T::zero(), psi: T::zero() }
    }
}

/// The right-hand side of (40)-(42) at one body point.
///
/// `plane` is the plane velocity `d u_ca / d phi` that the point would have at `psi = 0`; at any
/// `psi` the velocity is `R_z(-psi) plane` (see [`plane_velocity`]). `psi` is `d psi / d phi`,
/// which does not depend on the plane state.
#[derive(Clone, Copy, Debug)]
pub struct ContactRates<T> {
    /// `d u_ca / d phi` at `psi = 0`, (40)-(41).
    pub plane: [T; 2],
    /// `d psi / d phi`, (42).
    pub psi: T,
}

/// (40)-(42) with the Cartesian forms of `c_u` and `c_v`: with `rho = sqrt(x^2 + z^2) = R cos v_o`,
/// `c_u = (z, 0, -x)`, `c_v = (-x y / rho, rho, -z y / rho)` and `sin v_o = y / R`.
#[inline(always)]
pub fn contact_rates<T: Real>(p: &CurvePoint<T>, radius: f64) -> ContactRates<T> {
    let [x, y, z] = p.point;
    let [dx, dy, dz] = p.tangent;
    let rho2 = x * x + z * z;
    let inv_rho = T::from(1.0) / rho2.sqrt(); // the one division of the point
    let cu_dot = z * dx - x * dz; // c_u . c_phi
    let cv_dot = (rho2 * dy - y * (x * dx + z * dz)) * inv_rho; // c_v . c_phi
    let inv_radius = 1.0 / radius;
    ContactRates {
        // (40)-(41) at psi = 0: -c_u.c_phi / (R cos v_o) and c_v.c_phi / R.
        plane: [-(cu_dot * inv_rho), cv_dot * inv_radius],
        // (42): sin v_o / (R^2 cos^2 v_o) c_u.c_phi.
        psi: y * cu_dot * (inv_rho * inv_rho) * inv_radius,
    }
}

/// (40)-(41): the plane velocity at relative angle `psi`, `R_z(-psi)` applied to `plane`.
pub fn plane_velocity<T: Real>(plane: &[T; 2], psi: T) -> [T; 2] {
    Turn::of(psi).apply(plane)
}

/// A rotation by an angle `psi`, kept as its cosine and sine (a unit complex number), so that the
/// RK4 stages can turn it on by small angles without evaluating `sin` and `cos` of `psi` itself.
#[derive(Clone, Copy, Debug)]
pub struct Turn<T> {
    /// The cosine of the angle.
    pub cos: T,
    /// The sine of the angle.
    pub sin: T,
}

/// Small angles up to this magnitude are turned by [`Turn::small`]'s polynomials; larger ones (an
/// RK4 step far coarser than any the crate uses) by `sin_cos`.
pub const SMALL_ANGLE: f64 = 0.125;

impl<T: Real> Turn<T> {
    /// The rotation by 0.
    pub fn identity() -> Self {
        Self { cos: T::from(1.0), sin: T::zero() }
    }

    /// The rotation by `angle`.
    pub fn of(angle: T) -> Self {
        let (sin, cos) = angle.sin_cos();
        Self { cos, sin }
    }

    /// The rotation by a small `angle`: Taylor polynomials of degree 9 (sine) and 10 (cosine),
    /// whose truncation error is below 3e-18 for `|angle| <= SMALL_ANGLE`, far below rounding.
    #[inline(always)]
    pub fn small(angle: T) -> Self {
        if angle.max_abs() > SMALL_ANGLE {
            return Self::of(angle);
        }
        let x = angle * angle;
        let sin = angle + angle * x * ((((x * (1.0 / 362_880.0) - 1.0 / 5040.0) * x + 1.0 / 120.0) * x) - 1.0 / 6.0);
        let cos = (((((x * (-1.0 / 3_628_800.0) + 1.0 / 40_320.0) * x - 1.0 / 720.0) * x + 1.0 / 24.0) * x - 0.5) * x) + 1.0;
        Self { cos, sin }
    }

    /// This rotation followed by `other`: the angles add.
    #[inline(always)]
    pub fn then(self, other: Self) -> Self {
        Self { cos: self.cos * other.cos - self.sin * other.sin, sin: self.sin * other.cos + self.cos * other.sin }
    }

    /// `R_z(-psi) v` for this rotation's `psi`: (40)-(41) from the velocity at `psi = 0`.
    #[inline(always)]
    pub fn apply(&self, v: &[T; 2]) -> [T; 2] {
        [self.cos * v[0] + self.sin * v[1], self.cos * v[1] - self.sin * v[0]]
    }
}

/// The contact point's chart coordinates `(u_o, v_o)` of (2) for a body point.
pub fn chart_coordinates(point: &[f64; 3], radius: f64) -> (f64, f64) {
    let [x, y, z] = *point;
    ((-x).atan2(-z), (y / radius).clamp(-1.0, 1.0).asin())
}
