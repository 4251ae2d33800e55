//! The physical body of the paper's Fig. 1 (the model, in pinocchio's sense): a hemisphere of
//! radius `R` rolling on its spherical side, and a point load (the robot reduced to its centre of
//! mass) on its flat face. Checked once, immutable; the statics live here, the dynamics in
//! [`dynamics`](crate::dynamics) and [`feedforward`](crate::feedforward).
//!
//! Frames (CONVENTIONS.md, "The physical body"): the body frame is the frame of (2), with the
//! sphere's centre at its origin and the south pole at `(0, 0, -R)`; the flat face is the disc
//! `z = 0` of radius `face_radius`, and the load sits at `(x, y, h)` on it, `h = load_height`.
//!
//! Statics: the body rests with its contact point `c` under the total centre of mass. With the
//! body's centre of mass `g` and `D = -(m h + M g_z) > 0`, the total first moment
//! `M g + m (x, y, h)` is `s c` with `s = D / (-c_z) > 0`, so
//! `(x, y) = (s (c_x, c_y) - M (g_x, g_y)) / m`: for the solid hemisphere `g = (0, 0, -3R/8)`, the
//! conventions' `(x, y) = (3 M R / 8 - m h) / m (c_x, c_y) / (-c_z)`.

use nalgebra::{Matrix3, Vector3};
use std::fmt;

/// A body argument that is out of its domain: the argument's name and why.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyError {
    /// The argument, as the Python API names it.
    pub argument: &'static str,
    /// What is wrong with it.
    pub reason: String,
}

impl fmt::Display for BodyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.argument, self.reason)
    }
}

impl std::error::Error for BodyError {}

/// The description of a body, before it is checked by [`Hemisphere::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameters {
    /// The sphere's radius `R` \[m\].
    pub radius: f64,
    /// The hemisphere's mass `M` \[kg\].
    pub mass: f64,
    /// The point load's mass `m` \[kg\].
    pub load_mass: f64,
    /// The load's height `h >= 0` above the flat face \[m\].
    pub load_height: f64,
    /// The radius of the flat face that the load moves on; `None`: `R`.
    pub face_radius: Option<f64>,
    /// The Coulomb coefficient at the contact; `None`: no limit.
    pub friction: Option<f64>,
    /// The acceleration of gravity [m/s^2].
    pub gravity: f64,
    /// The body's centre of mass in the body frame; `None`: the solid hemisphere's `(0, 0, -3R/8)`.
    pub center_of_mass: Option<[f64; 3]>,
    /// The body's inertia about its centre of mass, in the body frame; `None`: the solid
    /// hemisphere's `diag(83/320, 83/320, 2/5) M R^2`.
    pub inertia: Option<[[f64; 3]; 3]>,
}

impl Parameters {
    /// A solid homogeneous hemisphere carrying a load on its face, under standard gravity.
    pub fn solid(radius: f64, mass: f64, load_mass: f64) -> Self {
        Self {
            radius,
            mass,
            load_mass,
            load_height: 0.0,
            face_radius: None,
            friction: None,
            gravity: 9.81,
            center_of_mass: None,
            inertia: None,
        }
    }
}

/// The checked body: every quantity finite, masses, radii and gravity positive, the inertia
/// symmetric positive definite, and the total centre of mass below the sphere's centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hemisphere {
    radius: f64,
    mass: f64,
    load_mass: f64,
    load_height: f64,
    face_radius: f64,
    friction: Option<f64>,
    gravity: f64,
    center_of_mass: Vector3<f64>,
    inertia: Matrix3<f64>,
}

fn positive(value: f64, argument: &'static str) -> Result<f64, BodyError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(BodyError { argument, reason: format!("must be a finite number > 0, not {value}") })
    }
}

impl Hemisphere {
    /// Checks `p` once.
    pub fn new(p: &Parameters) -> Result<Self, BodyError> {
        let radius = positive(p.radius, "radius")?;
        let mass = positive(p.mass, "mass")?;
        let load_mass = positive(p.load_mass, "load_mass")?;
        let gravity = positive(p.gravity, "gravity")?;
        let face_radius = positive(p.face_radius.unwrap_or(radius), "face_radius")?;
        let friction = p.friction.map(|f| positive(f, "friction")).transpose()?;
        let load_height = p.load_height;
        if !(load_height.is_finite() && load_height >= 0.0) {
            let reason = format!("must be a finite number >= 0, not {load_height}");
            return Err(BodyError { argument: "load_height", reason });
        }
        let center_of_mass = Vector3::from(p.center_of_mass.unwrap_or([0.0, 0.0, -3.0 * radius / 8.0]));
        if !center_of_mass.iter().all(|x| x.is_finite()) {
            return Err(BodyError { argument: "center_of_mass", reason: format!("must be finite, not {center_of_mass:?}") });
        }
        let solid = Matrix3::from_diagonal(&Vector3::new(83.0 / 320.0, 83.0 / 320.0, 0.4)) * (mass * radius * radius);
        if p.inertia.is_none() && !solid.diagonal().iter().all(|x| x.is_normal()) {
            // The solid hemisphere's inertia M R^2 diag(83/320, 83/320, 2/5) under- or overflows
            // (subnormal moments of inertia have lost their precision).
            let reason = format!(
                "gives a solid hemisphere's inertia mass * radius**2 = {:e} that is not a normal positive finite \
                 number (radius = {radius}); pass inertia",
                mass * radius * radius
            );
            return Err(BodyError { argument: "mass", reason });
        }
        let inertia = p.inertia.map_or(solid, |rows| Matrix3::from_fn(|i, j| rows[i][j]));
        let scale = inertia.abs().max();
        let symmetric = (inertia - inertia.transpose()).abs().max() <= 1e-12 * scale;
        if !(inertia.iter().all(|x| x.is_finite()) && symmetric && inertia.cholesky().is_some() && scale > 0.0) {
            let reason = format!("must be a finite symmetric positive definite 3x3 matrix, not {:?}", p.inertia);
            return Err(BodyError { argument: "inertia", reason });
        }
        let body = Self { radius, mass, load_mass, load_height, face_radius, friction, gravity, center_of_mass, inertia };
        let depth = body.moment_depth();
        if depth.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            let reason = format!(
                "the total centre of mass is not below the sphere's centre (load_mass * load_height = {} must be below \
                 -mass * center_of_mass[2] = {}): the body would be unstable",
                load_mass * load_height,
                -mass * center_of_mass.z
            );
            return Err(BodyError { argument: "load_height", reason });
        }
        if body.max_polar_angle().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            let reason = format!(
                "the load cannot balance the body's centre of mass off the axis even at the pole (load_mass * face_radius = \
                 {} must exceed mass * |(center_of_mass[0], center_of_mass[1])| = {})",
                load_mass * face_radius,
                mass * center_of_mass.x.hypot(center_of_mass.y)
            );
            return Err(BodyError { argument: "face_radius", reason });
        }
        Ok(body)
    }

    /// The sphere's radius `R`.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The hemisphere's mass `M`.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// The load's mass `m`.
    pub fn load_mass(&self) -> f64 {
        self.load_mass
    }

    /// `M + m`.
    pub fn total_mass(&self) -> f64 {
        self.mass + self.load_mass
    }

    /// The load's height `h` above the face.
    pub fn load_height(&self) -> f64 {
        self.load_height
    }

    /// The face's radius.
    pub fn face_radius(&self) -> f64 {
        self.face_radius
    }

    /// The Coulomb coefficient at the contact, if limited.
    pub fn friction(&self) -> Option<f64> {
        self.friction
    }

    /// The acceleration of gravity.
    pub fn gravity(&self) -> f64 {
        self.gravity
    }

    /// The body's centre of mass, body frame.
    pub fn center_of_mass(&self) -> Vector3<f64> {
        self.center_of_mass
    }

    /// The body's inertia about its centre of mass, body frame.
    pub fn inertia(&self) -> Matrix3<f64> {
        self.inertia
    }

    /// The load's point on the face in the body frame, `(x, y, h)`.
    pub fn load_point(&self, load: [f64; 2]) -> Vector3<f64> {
        Vector3::new(load[0], load[1], self.load_height)
    }

    /// `D = -(m h + M g_z)`: the depth of the total first moment below the centre, the same for
    /// every load position on the face (positive for a stable body).
    pub fn moment_depth(&self) -> f64 {
        -(self.load_mass * self.load_height + self.mass * self.center_of_mass.z)
    }

    /// The largest polar angle `P` of the contact point that the load holds in equilibrium from
    /// the face, in every direction: the load at the rim on the side away from the body's centre of
    /// mass, `tan P = (m rho - M |(g_x, g_y)|) / D` (module doc); for the solid hemisphere
    /// `tan P = m rho / (3 M R / 8 - m h)`.
    pub fn max_polar_angle(&self) -> f64 {
        let off_axis = self.mass * self.center_of_mass.x.hypot(self.center_of_mass.y);
        (self.load_mass * self.face_radius - off_axis).atan2(self.moment_depth())
    }

    /// The load position on the face that holds the contact point `c` (a body point of the lower
    /// hemisphere, `c_z < 0`) in equilibrium (module doc).
    pub fn equilibrium_load_at(&self, c: &Vector3<f64>) -> [f64; 2] {
        let s = self.moment_depth() / -c.z;
        let g = self.mass * self.center_of_mass;
        [(s * c.x - g.x) / self.load_mass, (s * c.y - g.y) / self.load_mass]
    }

    /// [`Hemisphere::equilibrium_load_at`] for the contact point `(u_o, v_o)` of the chart (2).
    pub fn equilibrium_load(&self, u_o: f64, v_o: f64) -> [f64; 2] {
        let (su, cu) = u_o.sin_cos();
        let (sv, cv) = v_o.sin_cos();
        self.equilibrium_load_at(&(self.radius * Vector3::new(-su * cv, sv, -cu * cv)))
    }

    /// The equilibrium load and its first two time derivatives along a motion of the contact
    /// point on the body, `jet = [c, dc/dt, d^2c/dt^2]`: the chain rule of
    /// [`Hemisphere::equilibrium_load_at`] with `s = D / (-c_z)`.
    pub fn equilibrium_load_jet(&self, jet: &[Vector3<f64>; 3]) -> [[f64; 2]; 3] {
        let [c, dc, ddc] = jet;
        let d = self.moment_depth();
        let s = -d / c.z;
        let ds = d * dc.z / (c.z * c.z);
        let dds = d * (ddc.z / (c.z * c.z) - 2.0 * dc.z * dc.z / (c.z * c.z * c.z));
        let m = self.load_mass;
        let position = self.equilibrium_load_at(c);
        let velocity = [(ds * c.x + s * dc.x) / m, (ds * c.y + s * dc.y) / m];
        let acceleration = [(dds * c.x + 2.0 * ds * dc.x + s * ddc.x) / m, (dds * c.y + 2.0 * ds * dc.y + s * ddc.y) / m];
        [position, velocity, acceleration]
    }

    /// Whether a load position lies on the face (its rim included).
    pub fn on_face(&self, load: [f64; 2]) -> bool {
        load[0].hypot(load[1]) <= self.face_radius
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_body() -> Hemisphere {
        Hemisphere::new(&Parameters::solid(0.2, 1.0, 1.0)).unwrap()
    }

    /// The total centre of mass `(M g + m (x, y, h)) / (M + m)`.
    fn total_center(body: &Hemisphere, load: [f64; 2]) -> Vector3<f64> {
        (body.mass() * body.center_of_mass() + body.load_mass() * body.load_point(load)) / body.total_mass()
    }

    #[test]
    fn the_polar_limit_is_its_closed_form_and_puts_the_load_on_the_rim() {
        for (m, h, rho) in [(1.0, 0.0, 0.2), (0.3, 0.05, 0.15), (2.5, 0.01, 0.2)] {
            let mut p = Parameters::solid(0.2, 1.0, m);
            (p.load_height, p.face_radius) = (h, Some(rho));
            let body = Hemisphere::new(&p).unwrap();
            let closed = (m * rho / (3.0 * 0.2 / 8.0 - m * h)).atan();
            assert!((body.max_polar_angle() - closed).abs() < 1e-15, "{m} {h} {rho}");
            // At that polar angle, in any direction, the equilibrium load is on the rim.
            for beta in [0.0, 1.0, 2.5, -2.0] {
                let angle = body.max_polar_angle();
                let c = 0.2 * Vector3::new(angle.sin() * f64::cos(beta), angle.sin() * f64::sin(beta), -angle.cos());
                let load = body.equilibrium_load_at(&c);
                assert!((load[0].hypot(load[1]) - rho).abs() < 1e-14, "{load:?}");
            }
        }
    }

    #[test]
    fn the_equilibrium_puts_the_total_centre_of_mass_on_the_contact_normal() {
        let mut p = Parameters::solid(0.3, 2.0, 0.7);
        (p.load_height, p.center_of_mass) = (0.04, Some([0.01, -0.02, -0.1]));
        for body in [paper_body(), Hemisphere::new(&p).unwrap()] {
            for (u, v) in [(0.0, 0.0), (0.3, -0.2), (-0.7, 0.5), (1.2, 0.1)] {
                let c = body.radius() * Vector3::new(-f64::sin(u) * f64::cos(v), f64::sin(v), -f64::cos(u) * f64::cos(v));
                let g = total_center(&body, body.equilibrium_load(u, v));
                // On the line through the centre and c, on c's side.
                assert!(g.cross(&c).norm() / c.norm() < 1e-15 && g.dot(&c) > 0.0, "{u} {v}: {g:?}");
            }
        }
    }

    #[test]
    fn the_load_jet_is_the_derivative_of_the_load() {
        let body = paper_body();
        // A body curve c(t) on the sphere, and its derivatives by hand.
        let c = |t: f64| 0.2 * Vector3::new(t.sin() * 0.5, (0.3 * t).sin() * 0.4, 0.0);
        let point = |t: f64| {
            let xy = c(t);
            Vector3::new(xy.x, xy.y, -(0.04 - xy.x * xy.x - xy.y * xy.y).sqrt())
        };
        let t = 0.7;
        let e = 1e-4;
        let (p0, p1, pm) = (point(t), point(t + e), point(t - e));
        let d1 = (p1 - pm) / (2.0 * e);
        let d2 = (p1 - 2.0 * p0 + pm) / (e * e);
        let jet = body.equilibrium_load_jet(&[p0, d1, d2]);
        let (l1, lm, l0) = (body.equilibrium_load_at(&p1), body.equilibrium_load_at(&pm), body.equilibrium_load_at(&p0));
        for k in 0..2 {
            assert!(((l1[k] - lm[k]) / (2.0 * e) - jet[1][k]).abs() < 1e-7);
            assert!(((l1[k] - 2.0 * l0[k] + lm[k]) / (e * e) - jet[2][k]).abs() < 1e-5);
        }
    }

    #[test]
    fn bad_bodies_name_their_argument() {
        let base = Parameters::solid(0.2, 1.0, 1.0);
        let cases: [(Parameters, &str); 11] = [
            (Parameters { radius: 0.0, ..base }, "radius"),
            (Parameters { mass: f64::NAN, ..base }, "mass"),
            (Parameters { load_mass: -1.0, ..base }, "load_mass"),
            (Parameters { gravity: f64::INFINITY, ..base }, "gravity"),
            (Parameters { friction: Some(0.0), ..base }, "friction"),
            (Parameters { face_radius: Some(-0.1), ..base }, "face_radius"),
            (Parameters { load_height: 0.08, ..base }, "load_height"), // m h > 3 M R / 8
            (Parameters { inertia: Some([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]), ..base }, "inertia"),
            (Parameters { center_of_mass: Some([0.3, 0.0, -0.075]), ..base }, "face_radius"),
            (Parameters { mass: 1e-320, ..base }, "mass"), // M R^2 = 4e-322 (subnormal)
            (Parameters { mass: 1e300, radius: 1e10, ..base }, "mass"), // M R^2 overflows
        ];
        for (p, argument) in cases {
            assert_eq!(Hemisphere::new(&p).unwrap_err().argument, argument, "{p:?}");
        }
    }
}
