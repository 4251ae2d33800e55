//! Contact kinematics of a sphere rolling on a plane: (3)-(5) of the paper, written along a body
//! curve `c(phi)` as (40)-(42), and their fixed-step RK4 integration.
//!
//! The contact point on the body is known from the curve, so only the plane state
//! `(u_a, v_a, psi)` is integrated. Everything here is generic over [`Real`], so that the same code
//! runs on plain `f64`, on dual numbers for Newton's Jacobian, and on jets for time derivatives.

use num_dual::DualNum;

/// A real number, or a dual number over `f64` carrying derivatives along.
pub trait Real: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Real for T {}

/// Sine and cosine of `phi / 2`, from which a body curve evaluates everything it needs of `phi`.
#[derive(Clone, Copy, Debug)]
pub struct HalfAngle<T> {
    pub sin: T,
    pub cos: T,
}

impl<T: Real> HalfAngle<T> {
    pub fn new(phi: T) -> Self {
        let (sin, cos) = (phi * 0.5).sin_cos();
        Self { sin, cos }
    }

    /// `sin(phi)`.
    pub fn sin_full(&self) -> T {
        self.sin * self.cos * 2.0
    }

    /// `cos(phi)`.
    pub fn cos_full(&self) -> T {
        -(self.sin * self.sin * 2.0) + 1.0
    }

    /// The same angle carried into another number type (constants have zero derivatives).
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
    pub point: [T; 3],
    pub tangent: [T; 3],
}

/// A closed or open curve on the sphere of the body frame, parameterized by `phi`.
pub trait BodyCurve<T> {
    fn at(&self, angle: &HalfAngle<T>) -> CurvePoint<T>;
}

/// The plane state: contact point `u_ca = (u_a, v_a)` and relative angle `psi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneState<T> {
    pub u_a: T,
    pub v_a: T,
    pub psi: T,
}

impl<T: Real> PlaneState<T> {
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
    pub plane: [T; 2],
    pub psi: T,
}

/// (40)-(42) with the Cartesian forms of `c_u` and `c_v`: with `rho = sqrt(x^2 + z^2) = R cos v_o`,
/// `c_u = (z, 0, -x)`, `c_v = (-x y / rho, rho, -z y / rho)` and `sin v_o = y / R`.
pub fn contact_rates<T: Real>(p: &CurvePoint<T>, radius: f64) -> ContactRates<T> {
    let [x, y, z] = p.point;
    let [dx, dy, dz] = p.tangent;
    let rho2 = x * x + z * z;
    let rho = rho2.sqrt();
    let cu_dot = z * dx - x * dz; // c_u . c_phi
    let cv_dot = (rho2 * dy - y * (x * dx + z * dz)) / rho; // c_v . c_phi
    ContactRates {
        // (40)-(41) at psi = 0: -c_u.c_phi / (R cos v_o) and c_v.c_phi / R.
        plane: [-(cu_dot / rho), cv_dot / radius],
        // (42): sin v_o / (R^2 cos^2 v_o) c_u.c_phi.
        psi: y * cu_dot / (rho2 * radius),
    }
}

/// (40)-(41): the plane velocity at relative angle `psi`, `R_z(-psi)` applied to `plane`.
pub fn plane_velocity<T: Real>(plane: &[T; 2], psi: T) -> [T; 2] {
    let (s, c) = psi.sin_cos();
    [c * plane[0] + s * plane[1], c * plane[1] - s * plane[0]]
}

/// The contact point's chart coordinates `(u_o, v_o)` of (2) for a body point.
pub fn chart_coordinates(point: &[f64; 3], radius: f64) -> (f64, f64) {
    let [x, y, z] = *point;
    ((-x).atan2(-z), (y / radius).clamp(-1.0, 1.0).asin())
}

/// The RK4 nodes of one smooth piece of a body curve: `steps` equal steps over
/// `phi` in `[start, start + length]`, with the sine and cosine of `phi / 2` at every node and
/// midpoint. These are the same for every curve, so a sweep over many curves builds them once.
#[derive(Clone, Debug)]
pub struct PhiGrid {
    start: f64,
    step: f64,
    /// `2 steps + 1` half angles: node 0, midpoint 0, node 1, ..., node `steps`.
    angles: Vec<HalfAngle<f64>>,
}

impl PhiGrid {
    pub fn new(start: f64, length: f64, steps: usize) -> Self {
        assert!(steps >= 1, "an RK4 grid needs at least one step");
        let step = length / steps as f64;
        let angles = (0..=2 * steps)
            .map(|i| HalfAngle::new(start + 0.5 * step * i as f64))
            .collect();
        Self { start, step, angles }
    }

    pub fn steps(&self) -> usize {
        (self.angles.len() - 1) / 2
    }

    pub fn step(&self) -> f64 {
        self.step
    }

    /// `phi` at node `i`.
    pub fn node(&self, i: usize) -> f64 {
        self.start + self.step * i as f64
    }

    /// The half angle at node `i` (`i` from 0 to `steps`).
    pub fn node_angle(&self, i: usize) -> HalfAngle<f64> {
        self.angles[2 * i]
    }
}

/// Integrates (40)-(42) along `curve` over `grid` by classical RK4, starting from `start`.
///
/// `observe(i, state)` is called at every node `i` from 0 to `grid.steps()`. Since `psi`'s rate
/// does not depend on the state, the second and third RK4 stages share one curve evaluation: each
/// step evaluates the curve at its midpoint and its end only.
pub fn roll<T: Real, C: BodyCurve<T>>(
    curve: &C,
    grid: &PhiGrid,
    radius: f64,
    start: PlaneState<T>,
    mut observe: impl FnMut(usize, &PlaneState<T>),
) -> PlaneState<T> {
    let h = grid.step;
    let rates_at = |j: usize| contact_rates(&curve.at(&grid.angles[j].lift()), radius);
    let mut state = start;
    let mut k_start = rates_at(0);
    observe(0, &state);
    for i in 0..grid.steps() {
        let k_mid = rates_at(2 * i + 1);
        let k_end = rates_at(2 * i + 2);
        let v1 = plane_velocity(&k_start.plane, state.psi);
        let v2 = plane_velocity(&k_mid.plane, state.psi + k_start.psi * (0.5 * h));
        let v3 = plane_velocity(&k_mid.plane, state.psi + k_mid.psi * (0.5 * h));
        let v4 = plane_velocity(&k_end.plane, state.psi + k_mid.psi * h);
        state.u_a += (v1[0] + (v2[0] + v3[0]) * 2.0 + v4[0]) * (h / 6.0);
        state.v_a += (v1[1] + (v2[1] + v3[1]) * 2.0 + v4[1]) * (h / 6.0);
        state.psi += (k_start.psi + k_mid.psi * 4.0 + k_end.psi) * (h / 6.0);
        k_start = k_end;
        observe(i + 1, &state);
    }
    state
}
