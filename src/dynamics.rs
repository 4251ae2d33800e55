//! The equations of motion of the hemisphere of [`body`](crate::body) rolling on the horizontal
//! plane with its load driven along a path on the face, and their integration by RK4 (the
//! forward dynamics); the inverse dynamics at an instant, which [`feedforward`](crate::feedforward)
//! and time-optimal timing use.
//!
//! Model: the sphere rolls without slipping and without spinning about the vertical, which is what
//! (3)-(5) assume (torsional friction holds the spin; its torque is an output). The world frame is
//! the plane's, `z` up; the body's orientation `Q` maps body vectors (frame of (2)) to world ones,
//! and at the pole with `psi = 0` it is the identity (CONVENTIONS.md). The centre `O` is at height
//! `R` above the contact point `P`, so rolling gives `v_O = omega x R z` and `a_O = alpha x R z`
//! with `omega_z = alpha_z = 0`, and a body point `r` accelerates with
//! `alpha x (r - P) + omega x (omega x (r - O))`.
//!
//! Angular momentum about the (fixed) point that coincides with `P`, where the contact force has
//! no moment, with `rho_i = r_i - P` for the body's centre of mass `G` (mass `M`) and the load `L`
//! (mass `m`, at body point `p = (x, y, h)`, moving on the face with `p'`, `p''`):
//!
//! `M rho_G x (a_G - g) + m rho_L x (a_L - g) + I_w alpha + omega x I_w omega = tau_z z`,
//!
//! `a_G = alpha x rho_G + omega x (omega x Q g_b)`,
//! `a_L = alpha x rho_L + omega x (omega x Q p) + 2 omega x Q p' + Q p''`,
//!
//! with `I_w = Q I Q^T`. Its horizontal components are linear in `(alpha_x, alpha_y)`, with the
//! horizontal block of the inertia about `P` as matrix: a 2x2 system. Its vertical component is
//! the torsional torque `tau_z` that keeps the spin 0. The contact force is the rate of the linear
//! momentum, `F = M (a_G - g) + m (a_L - g)`: `F_z` is the normal force. For the inverse dynamics,
//! the horizontal components with a given `alpha` are the residual that a consistent motion makes
//! 0.

use crate::body::Hemisphere;
use crate::geodesic::ContactState;
use crate::kinematics::chart_coordinates;
use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

/// The body's orientation at a contact state: `Q = W B^T`, with `B = (e_u, e_v, n)` the unit
/// frame of the chart (2) at the contact point (`e_u = c_u / (R cos v_o)`, `e_v = c_v / R`,
/// `n = c / R`) and `W` where (40)-(41) put it in the world, `Q e_u = (-cos psi, sin psi, 0)`,
/// `Q e_v = (sin psi, cos psi, 0)`, `Q n = (0, 0, -1)`. Defined on the chart (polar angle below
/// `pi / 2`).
pub fn orientation(state: &ContactState, radius: f64) -> Matrix3<f64> {
    let [x, y, z] = state.body(radius);
    let rho = x.hypot(z);
    let e_u = Vector3::new(z, 0.0, -x) / rho;
    let e_v = Vector3::new(-x * y / rho, rho, -z * y / rho) / radius;
    let n = Vector3::new(x, y, z) / radius;
    let (s, c) = state.psi.sin_cos();
    let w = Matrix3::from_columns(&[Vector3::new(-c, s, 0.0), Vector3::new(s, c, 0.0), Vector3::new(0.0, 0.0, -1.0)]);
    w * Matrix3::from_columns(&[e_u, e_v, n]).transpose()
}

/// The contact state of a body at orientation `q` whose centre is above `center`: the inverse of
/// [`orientation`], with `psi` taken within `pi` of `psi_near` (so that it runs on continuously).
pub fn contact_state(q: &Matrix3<f64>, center: [f64; 2], radius: f64, psi_near: f64) -> ContactState {
    let c = q.transpose() * Vector3::new(0.0, 0.0, -radius);
    let (u_o, v_o) = chart_coordinates(&[c.x, c.y, c.z], radius);
    let e_u = q * Vector3::new(c.z, 0.0, -c.x);
    let psi = e_u.y.atan2(-e_u.x);
    let psi = psi + 2.0 * PI * ((psi_near - psi) / (2.0 * PI)).round();
    ContactState { u_o, v_o, u_a: center[0], v_a: center[1], psi }
}

/// The rolling body's motion at an instant: orientation, and the angular velocity and acceleration
/// in the world frame (vertical components 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// `Q`, body to world.
    pub orientation: Matrix3<f64>,
    /// `omega`, world frame.
    pub angular_velocity: Vector3<f64>,
    /// `alpha = d omega / dt`, world frame.
    pub angular_acceleration: Vector3<f64>,
}

impl Motion {
    /// At rest in orientation `q`.
    pub fn at_rest(q: Matrix3<f64>) -> Self {
        Self { orientation: q, angular_velocity: Vector3::zeros(), angular_acceleration: Vector3::zeros() }
    }

    /// The motion of a plane path at an instant: the contact state, and the contact point's
    /// velocity and acceleration on the plane (which the centre shares). Rolling without spin,
    /// `v_O = omega x R z`: `omega = (-v_y, v_x, 0) / R`, and `alpha` likewise.
    pub fn of_plane_path(state: &ContactState, velocity: [f64; 2], acceleration: [f64; 2], radius: f64) -> Self {
        Self {
            orientation: orientation(state, radius),
            angular_velocity: Vector3::new(-velocity[1], velocity[0], 0.0) / radius,
            angular_acceleration: Vector3::new(-acceleration[1], acceleration[0], 0.0) / radius,
        }
    }
}

/// The contact point on the body and its first two time derivatives, `[c, c', c'']`, from the
/// contact state and the plane path's velocity and acceleration: `Q c = -R z` at all times gives
/// `Q c' = v_O` and `Q c'' = a_O - omega x v_O`, with `omega` of [`Motion::of_plane_path`].
pub fn contact_jet(state: &ContactState, velocity: [f64; 2], acceleration: [f64; 2], radius: f64) -> [Vector3<f64>; 3] {
    let motion = Motion::of_plane_path(state, velocity, acceleration, radius);
    let v = Vector3::new(velocity[0], velocity[1], 0.0);
    let a = Vector3::new(acceleration[0], acceleration[1], 0.0);
    let back = motion.orientation.transpose();
    [Vector3::from(state.body(radius)), back * v, back * (a - motion.angular_velocity.cross(&v))]
}

/// The load on the face at an instant: its `(x, y)` in the body frame, and their time derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Load {
    /// `(x, y)` on the face.
    pub position: [f64; 2],
    /// `(x', y')`.
    pub velocity: [f64; 2],
    /// `(x'', y'')`.
    pub acceleration: [f64; 2],
}

impl Load {
    /// Held still at `position`.
    pub fn still(position: [f64; 2]) -> Self {
        Self { position, ..Self::default() }
    }
}

/// What the plane exerts on the body at the contact, and what is left of the moment balance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reaction {
    /// The contact force on the body, world frame: `force.z` is the normal force.
    pub force: Vector3<f64>,
    /// The torsional torque about the vertical that keeps the spin 0.
    pub torsion: f64,
    /// The horizontal components of the moment balance about the contact point (module doc): 0
    /// for a motion the load produces.
    pub residual: [f64; 2],
}

impl Reaction {
    /// The normal force `F_n = F_z`.
    pub fn normal(&self) -> f64 {
        self.force.z
    }

    /// The tangential force's magnitude `|F_t|`.
    pub fn tangential(&self) -> f64 {
        self.force.x.hypot(self.force.y)
    }

    /// `|F_t| / F_n`, NaN where `F_n <= 0` (the body lifts off).
    pub fn friction_ratio(&self) -> f64 {
        if self.normal() > 0.0 {
            self.tangential() / self.normal()
        } else {
            f64::NAN
        }
    }
}

/// The terms of the balances at one instant that do not depend on `alpha` (module doc).
struct Balance {
    rho_g: Vector3<f64>,
    rho_l: Vector3<f64>,
    /// `omega x (omega x Q g_b)`.
    centripetal_g: Vector3<f64>,
    /// `omega x (omega x Q p) + 2 omega x Q p' + Q p''`.
    relative_l: Vector3<f64>,
    inertia: Matrix3<f64>,
    omega: Vector3<f64>,
    gravity: Vector3<f64>,
    mass: f64,
    load_mass: f64,
}

impl Balance {
    fn new(body: &Hemisphere, q: &Matrix3<f64>, omega: &Vector3<f64>, load: &Load) -> Self {
        let up = Vector3::new(0.0, 0.0, body.radius());
        let q_g = q * body.center_of_mass();
        let q_l = q * body.load_point(load.position);
        let v_rel = q * Vector3::new(load.velocity[0], load.velocity[1], 0.0);
        let a_rel = q * Vector3::new(load.acceleration[0], load.acceleration[1], 0.0);
        Self {
            rho_g: up + q_g,
            rho_l: up + q_l,
            centripetal_g: omega.cross(&omega.cross(&q_g)),
            relative_l: omega.cross(&omega.cross(&q_l)) + 2.0 * omega.cross(&v_rel) + a_rel,
            inertia: q * body.inertia() * q.transpose(),
            omega: *omega,
            gravity: Vector3::new(0.0, 0.0, -body.gravity()),
            mass: body.mass(),
            load_mass: body.load_mass(),
        }
    }

    /// `(a_G - g, a_L - g)` at `alpha`.
    fn accelerations(&self, alpha: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let a_g = alpha.cross(&self.rho_g) + self.centripetal_g - self.gravity;
        let a_l = alpha.cross(&self.rho_l) + self.relative_l - self.gravity;
        (a_g, a_l)
    }

    /// The left side of the moment balance about the contact point, at `alpha`.
    fn moment(&self, alpha: &Vector3<f64>) -> Vector3<f64> {
        let (a_g, a_l) = self.accelerations(alpha);
        self.mass * self.rho_g.cross(&a_g)
            + self.load_mass * self.rho_l.cross(&a_l)
            + self.inertia * alpha
            + self.omega.cross(&(self.inertia * self.omega))
    }

    /// The contact force, at `alpha`.
    fn force(&self, alpha: &Vector3<f64>) -> Vector3<f64> {
        let (a_g, a_l) = self.accelerations(alpha);
        self.mass * a_g + self.load_mass * a_l
    }
}

/// The inverse dynamics at an instant: the contact force, the torsional torque and the moment
/// residual of the body's motion with the load's (module doc).
pub fn inverse_dynamics(body: &Hemisphere, motion: &Motion, load: &Load) -> Reaction {
    let balance = Balance::new(body, &motion.orientation, &motion.angular_velocity, load);
    let moment = balance.moment(&motion.angular_acceleration);
    Reaction { force: balance.force(&motion.angular_acceleration), torsion: moment.z, residual: [moment.x, moment.y] }
}

/// The forward dynamics at an instant: the angular acceleration `(alpha_x, alpha_y, 0)` that makes
/// the moment residual 0, from the 2x2 system (module doc), whose columns are the moment's change
/// with `alpha_x` and `alpha_y` (it is affine in `alpha`).
pub fn angular_acceleration(body: &Hemisphere, q: &Matrix3<f64>, omega: &Vector3<f64>, load: &Load) -> Vector3<f64> {
    let balance = Balance::new(body, q, omega, load);
    let free = balance.moment(&Vector3::zeros());
    let x = balance.moment(&Vector3::x()) - free;
    let y = balance.moment(&Vector3::y()) - free;
    let det = x.x * y.y - y.x * x.y;
    Vector3::new((-free.x * y.y + y.x * free.y) / det, (-x.x * free.y + free.x * x.y) / det, 0.0)
}

/// The mechanical energy, kinetic and potential (the plane at height 0).
pub fn energy(body: &Hemisphere, q: &Matrix3<f64>, omega: &Vector3<f64>, load: &Load) -> f64 {
    let up = Vector3::new(0.0, 0.0, body.radius());
    let rho_g = up + q * body.center_of_mass();
    let rho_l = up + q * body.load_point(load.position);
    let v_g = omega.cross(&rho_g);
    let v_l = omega.cross(&rho_l) + q * Vector3::new(load.velocity[0], load.velocity[1], 0.0);
    let kinetic = 0.5 * (body.mass() * v_g.norm_squared() + body.load_mass() * v_l.norm_squared())
        + 0.5 * omega.dot(&(q * body.inertia() * q.transpose() * omega));
    kinetic + body.gravity() * (body.mass() * rho_g.z + body.load_mass() * rho_l.z)
}

/// The amplitude of the rocking that the energy allows with the load held at `load.position`: the
/// largest tilt `theta` of the total centre of mass from straight below the centre, from
/// `E - E_min = M_t g d (1 - cos theta)`, `d` the total centre of mass's distance from the centre
/// (exact for rocking in a vertical plane, an upper bound otherwise). `pi` if the energy would
/// roll the body over.
pub fn rocking_amplitude(body: &Hemisphere, q: &Matrix3<f64>, omega: &Vector3<f64>, load: &Load) -> f64 {
    let moment = body.mass() * body.center_of_mass() + body.load_mass() * body.load_point(load.position);
    let depth = moment.norm(); // M_t d
    let lowest = body.gravity() * (body.total_mass() * body.radius() - depth);
    let excess = (energy(body, q, omega, load) - lowest).max(0.0);
    (1.0 - excess / (body.gravity() * depth)).max(-1.0).acos()
}

/// Where a simulation starts: a contact state, and the angular velocity `(omega_x, omega_y)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Start {
    /// The contact state.
    pub state: ContactState,
    /// The horizontal angular velocity, world frame.
    pub angular_velocity: [f64; 2],
}

/// A simulated motion, sampled at `t_i = t0 + i step`.
#[derive(Clone, Debug, PartialEq)]
pub struct DynamicSimulation {
    /// The times.
    pub t: Vec<f64>,
    /// The contact state at each time.
    pub states: Vec<ContactState>,
    /// The horizontal angular velocity `(omega_x, omega_y)`, world frame (its vertical component
    /// is 0 by the model).
    pub angular_velocity: Vec<[f64; 2]>,
    /// The contact force and torsional torque at each time (residual 0).
    pub reactions: Vec<Reaction>,
    /// The times when the normal force falls to 0 or below (each onset).
    pub lift_off: Vec<f64>,
    /// The times when the friction ratio exceeds the body's friction coefficient (each onset).
    pub slip: Vec<f64>,
    /// The time the contact point reached the rim (polar angle `pi / 2`): the model ends there, and
    /// every later sample is NaN.
    pub rim: Option<f64>,
    /// The amplitude of the rocking left at the last sample, with the load held still there
    /// ([`rocking_amplitude`]); NaN past the rim.
    pub rocking: f64,
}

/// The integrated state: centre `(x, y)`, quaternion of `Q` `(w, i, j, k)`, `(omega_x, omega_y)`.
type State = [f64; 8];

fn attitude(s: &State) -> Matrix3<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(s[2], s[3], s[4], s[5])).to_rotation_matrix().into_inner()
}

/// The state's rate: `v_O = omega x R z`, `dq/dt = (0, omega) q / 2`, `alpha` of the 2x2 system.
fn rate(body: &Hemisphere, s: &State, load: &Load) -> State {
    let omega = Vector3::new(s[6], s[7], 0.0);
    let alpha = angular_acceleration(body, &attitude(s), &omega, load);
    let dq = Quaternion::new(0.0, omega.x, omega.y, 0.0) * Quaternion::new(s[2], s[3], s[4], s[5]) * 0.5;
    let r = body.radius();
    [r * omega.y, -r * omega.x, dq.w, dq.i, dq.j, dq.k, alpha.x, alpha.y]
}

fn advanced(s: &State, k: &State, h: f64) -> State {
    std::array::from_fn(|i| s[i] + h * k[i])
}

/// Integrates the equations of motion by RK4 with step `step` from `start` at time `t0`.
/// `loads[j]` is the load at `t0 + j step / 2` (nodes and midpoints, so that every RK4 stage has
/// its load without interpolation): `(loads.len() - 1) / 2` steps are taken. The simulation stops
/// if the contact point reaches the rim.
pub fn roll_dynamics(body: &Hemisphere, start: &Start, t0: f64, step: f64, loads: &[Load]) -> DynamicSimulation {
    let steps = loads.len().saturating_sub(1) / 2;
    let r = body.radius();
    let q0 = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(orientation(&start.state, r)));
    let q0 = q0.into_inner();
    let mut s: State =
        [start.state.u_a, start.state.v_a, q0.w, q0.i, q0.j, q0.k, start.angular_velocity[0], start.angular_velocity[1]];
    let mut out = DynamicSimulation {
        t: Vec::with_capacity(steps + 1),
        states: Vec::with_capacity(steps + 1),
        angular_velocity: Vec::with_capacity(steps + 1),
        reactions: Vec::with_capacity(steps + 1),
        lift_off: Vec::new(),
        slip: Vec::new(),
        rim: None,
        rocking: f64::NAN,
    };
    let mut psi = start.state.psi;
    for i in 0..=steps {
        let t = t0 + i as f64 * step;
        let q = attitude(&s);
        let state = contact_state(&q, [s[0], s[1]], r, psi);
        if out.rim.is_none() && state.polar_angle() >= 0.5 * PI {
            out.rim = Some(t);
        }
        let load = loads.get(2 * i).copied().unwrap_or_default();
        let omega = Vector3::new(s[6], s[7], 0.0);
        let motion = Motion { orientation: q, angular_velocity: omega, angular_acceleration: Vector3::zeros() };
        let motion = Motion { angular_acceleration: angular_acceleration(body, &q, &omega, &load), ..motion };
        let reaction = inverse_dynamics(body, &motion, &load);
        if out.rim.is_some() {
            let nan = f64::NAN;
            out.states.push(ContactState { u_o: nan, v_o: nan, u_a: nan, v_a: nan, psi: nan });
            out.angular_velocity.push([nan; 2]);
            out.reactions.push(Reaction { force: Vector3::repeat(nan), torsion: nan, residual: [nan; 2] });
        } else {
            psi = state.psi;
            out.states.push(state);
            out.angular_velocity.push([s[6], s[7]]);
            out.reactions.push(reaction);
        }
        out.t.push(t);
        if i == steps && out.rim.is_none() {
            out.rocking = rocking_amplitude(body, &q, &omega, &Load::still(load.position));
        }
        if i == steps || out.rim.is_some() {
            continue;
        }
        let (here, middle, next) = (&loads[2 * i], &loads[2 * i + 1], &loads[2 * i + 2]);
        let k1 = rate(body, &s, here);
        let k2 = rate(body, &advanced(&s, &k1, 0.5 * step), middle);
        let k3 = rate(body, &advanced(&s, &k2, 0.5 * step), middle);
        let k4 = rate(body, &advanced(&s, &k3, step), next);
        s = std::array::from_fn(|j| s[j] + step / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]));
        let norm = (s[2] * s[2] + s[3] * s[3] + s[4] * s[4] + s[5] * s[5]).sqrt();
        s[2..6].iter_mut().for_each(|x| *x /= norm);
    }
    let limit = body.friction().unwrap_or(f64::INFINITY);
    let mut lifted = false;
    let mut slipping = false;
    for (t, reaction) in out.t.iter().zip(&out.reactions) {
        let lift = reaction.normal() <= 0.0;
        let slip = reaction.friction_ratio() > limit;
        if lift && !lifted {
            out.lift_off.push(*t);
        }
        if slip && !slipping {
            out.slip.push(*t);
        }
        (lifted, slipping) = (lift, slip);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::Parameters;
    use crate::kinematics::{contact_rates, plane_velocity, CurvePoint};

    fn paper_body() -> Hemisphere {
        Hemisphere::new(&Parameters::solid(0.2, 1.0, 1.0)).unwrap()
    }

    fn still(load: [f64; 2], samples: usize) -> Vec<Load> {
        vec![Load::still(load); samples]
    }

    fn at_rest(state: ContactState) -> Start {
        Start { state, angular_velocity: [0.0; 2] }
    }

    /// A load moving on the face, with its exact derivatives, slower than the rocking (3.3 rad/s).
    fn moving_load(t: f64) -> Load {
        let (a, b, f, g) = (0.01, 0.006, 1.3, 0.7);
        Load {
            position: [a * (f * t).sin(), b * (1.0 - (g * t).cos())],
            velocity: [f * a * (f * t).cos(), g * b * (g * t).sin()],
            acceleration: [-f * f * a * (f * t).sin(), g * g * b * (g * t).cos()],
        }
    }

    fn moving(step: f64, steps: usize) -> Vec<Load> {
        (0..=2 * steps).map(|j| moving_load(j as f64 * 0.5 * step)).collect()
    }

    fn energy_at(body: &Hemisphere, sim: &DynamicSimulation, i: usize, load: &Load) -> f64 {
        let q = orientation(&sim.states[i], body.radius());
        let [wx, wy] = sim.angular_velocity[i];
        energy(body, &q, &Vector3::new(wx, wy, 0.0), load)
    }

    #[test]
    fn the_orientation_is_the_identity_at_the_pole_and_inverts() {
        let r = 0.2;
        let pole = ContactState { u_o: 0.0, v_o: 0.0, u_a: 0.0, v_a: 0.0, psi: 0.0 };
        assert!((orientation(&pole, r) - Matrix3::identity()).abs().max() < 1e-16);
        let state = ContactState { u_o: 0.4, v_o: -0.3, u_a: 0.1, v_a: 0.2, psi: 7.0 };
        let q = orientation(&state, r);
        assert!((q * q.transpose() - Matrix3::identity()).abs().max() < 1e-15 && (q.determinant() - 1.0).abs() < 1e-15);
        let c = state.body(r);
        assert!((q * Vector3::from(c) - Vector3::new(0.0, 0.0, -r)).norm() < 1e-16);
        let back = contact_state(&q, [0.1, 0.2], r, 6.5);
        for (x, y) in [(back.u_o, state.u_o), (back.v_o, state.v_o), (back.psi, state.psi)] {
            assert!((x - y).abs() < 1e-14, "{back:?}");
        }
    }

    #[test]
    fn small_rocking_has_the_closed_form_frequency() {
        // The load fixed off the centre along x: the body rests tilted, with the total centre of
        // mass G_t (distance d below the centre) above the contact, and rocks in the xz-plane about
        // the contact line, along y: omega^2 = M_t g d / (I_yy about G_t + M_t (R - d)^2).
        let body = paper_body();
        let load = [0.05, 0.0];
        let (mass, m, r) = (body.mass(), body.load_mass(), body.radius());
        let g_b = body.center_of_mass();
        let p = body.load_point(load);
        let center = (mass * g_b + m * p) / body.total_mass();
        let d = center.norm();
        let arm = |x: Vector3<f64>| (x - center).x.powi(2) + (x - center).z.powi(2);
        let inertia = body.inertia()[(1, 1)] + mass * arm(g_b) + m * arm(p) + body.total_mass() * (r - d).powi(2);
        let expected = (body.total_mass() * body.gravity() * d / inertia).sqrt();
        // The equilibrium contact point is along G_t from the centre; v_o = 0 keeps it in the plane.
        let u_eq = (-center.x).atan2(-center.z);
        let amplitude = 1e-4;
        let start = at_rest(ContactState { u_o: u_eq + amplitude, v_o: 0.0, u_a: 0.0, v_a: 0.0, psi: 0.0 });
        let step = 1e-3;
        let steps = 20_000;
        let sim = roll_dynamics(&body, &start, 0.0, step, &still(load, 2 * steps + 1));
        let offset: Vec<f64> = sim.states.iter().map(|s| s.u_o - u_eq).collect();
        let crossings: Vec<f64> = (1..offset.len())
            .filter(|&i| offset[i - 1] < 0.0 && offset[i] >= 0.0)
            .map(|i| sim.t[i - 1] + step * offset[i - 1] / (offset[i - 1] - offset[i]))
            .collect();
        let periods = (crossings.len() - 1) as f64;
        let measured = 2.0 * PI * periods / (crossings[crossings.len() - 1] - crossings[0]);
        assert!(periods >= 8.0 && ((measured - expected) / expected).abs() < 1e-6, "{measured} {expected}");
        assert!(sim.states.iter().all(|s| s.v_o.abs() < 1e-15), "left the vertical plane");
    }

    #[test]
    fn energy_is_conserved_with_the_load_fixed() {
        let body = paper_body();
        let load = Load::still([0.04, -0.03]);
        let start =
            Start { state: ContactState { u_o: -0.3, v_o: -0.4, u_a: 0.0, v_a: 0.0, psi: 0.2 }, angular_velocity: [0.5, -0.8] };
        let step = 5e-4;
        let steps = 40_000; // 20 s
        let sim = roll_dynamics(&body, &start, 0.0, step, &vec![load; 2 * steps + 1]);
        let e0 = energy_at(&body, &sim, 0, &load);
        // Relative to the energy above the lowest state (so that the potential's zero does not
        // flatter the figure).
        let moment = body.mass() * body.center_of_mass() + body.load_mass() * body.load_point(load.position);
        let lowest = body.gravity() * (body.total_mass() * body.radius() - moment.norm());
        let drift = (0..=steps).step_by(100).map(|i| (energy_at(&body, &sim, i, &load) - e0).abs()).fold(0.0, |m, x| {
            if x > m || x.is_nan() {
                x
            } else {
                m
            }
        });
        assert!(drift / (e0 - lowest) < 1e-9, "{drift} of {}", e0 - lowest);
        let weight = body.load_mass() * body.gravity() * body.radius();
        assert!(sim.rim.is_none() && sim.lift_off.is_empty());
        assert!(sim.reactions.iter().all(|r| r.residual.iter().all(|x| x.abs() < 1e-12 * weight)));
    }

    #[test]
    fn the_drive_does_the_work() {
        // dE/dt = F . Q p', with F = m (a_L - g) the force the body exerts on the load (the drive
        // moves the load relative to the body); integrated by Simpson's rule over the half-steps.
        let body = paper_body();
        let step = 1e-3;
        let steps = 4000;
        let loads = moving(step, steps);
        let start = at_rest(ContactState { u_o: 0.0, v_o: 0.0, u_a: 0.0, v_a: 0.0, psi: 0.0 });
        let sim = roll_dynamics(&body, &start, 0.0, step, &loads);
        // The power at a node, from the simulated state at that node.
        let power = |i: usize| {
            let load = &loads[2 * i];
            let q = orientation(&sim.states[i], body.radius());
            let [wx, wy] = sim.angular_velocity[i];
            let omega = Vector3::new(wx, wy, 0.0);
            let alpha = angular_acceleration(&body, &q, &omega, load);
            let q_l = q * body.load_point(load.position);
            let v_rel = q * Vector3::new(load.velocity[0], load.velocity[1], 0.0);
            let a_rel = q * Vector3::new(load.acceleration[0], load.acceleration[1], 0.0);
            let rho = Vector3::new(0.0, 0.0, body.radius()) + q_l;
            let a_l = alpha.cross(&rho) + omega.cross(&omega.cross(&q_l)) + 2.0 * omega.cross(&v_rel) + a_rel;
            body.load_mass() * (a_l + Vector3::new(0.0, 0.0, body.gravity())).dot(&v_rel)
        };
        let mut work = 0.0;
        for i in (0..steps).step_by(2) {
            work += 2.0 * step / 6.0 * (power(i) + 4.0 * power(i + 1) + power(i + 2));
        }
        let change = energy_at(&body, &sim, steps, &loads[2 * steps]) - energy_at(&body, &sim, 0, &loads[0]);
        assert!(work.abs() > 1e-4 && (change - work).abs() < 1e-9 * work.abs(), "{change} {work}");
    }

    #[test]
    fn the_contact_state_obeys_the_kinematics_without_spin() {
        // (40)-(42) of the kinematics module along the simulated body curve, with c_phi the body
        // point's time derivative (central differences of the simulated states), and the spin
        // about the vertical from the orientations' central differences.
        let body = paper_body();
        let r = body.radius();
        let step = 1e-3;
        let steps = 3000;
        let start = at_rest(ContactState { u_o: 0.1, v_o: -0.05, u_a: 0.3, v_a: -0.1, psi: 1.0 });
        let sim = roll_dynamics(&body, &start, 0.0, step, &moving(step, steps));
        let mut largest = [0.0f64; 4];
        for i in (1..steps).step_by(7) {
            let (behind, here, ahead) = (&sim.states[i - 1], &sim.states[i], &sim.states[i + 1]);
            let c = here.body(r);
            let (cb, ca) = (behind.body(r), ahead.body(r));
            let tangent: [f64; 3] = std::array::from_fn(|k| (ca[k] - cb[k]) / (2.0 * step));
            let rates = contact_rates(&CurvePoint { point: c, tangent }, r);
            let [du, dv] = plane_velocity(&rates.plane, here.psi);
            let velocity = [(ahead.u_a - behind.u_a) / (2.0 * step), (ahead.v_a - behind.v_a) / (2.0 * step)];
            let dpsi = (ahead.psi - behind.psi) / (2.0 * step);
            let (qb, qa) = (orientation(behind, r), orientation(ahead, r));
            let spin = ((qa - qb) / (2.0 * step) * orientation(here, r).transpose())[(1, 0)];
            let speed = velocity[0].hypot(velocity[1]).max(1e-3);
            let errors =
                [(du - velocity[0]).abs() / speed, (dv - velocity[1]).abs() / speed, (rates.psi - dpsi).abs(), spin.abs()];
            for k in 0..4 {
                largest[k] = largest[k].max(errors[k]);
            }
        }
        // Central differences at 1 ms: errors of order (omega h)^2, omega ~ 3 rad/s.
        assert!(largest.iter().all(|&e| e < 1e-5), "{largest:?}");
        assert!(sim.states[steps].u_a != start.state.u_a, "the body did not move");
    }

    #[test]
    fn the_inverse_dynamics_of_a_simulated_motion_has_no_residual() {
        // The simulated body's motion, with alpha from the next sample's angular velocity (central
        // differences), fed back to the inverse dynamics: the moment residual vanishes to the
        // differences' error, relative to the gravity moment m g R.
        let body = paper_body();
        let step = 1e-3;
        let loads = moving(step, 2000);
        let start = at_rest(ContactState { u_o: 0.0, v_o: 0.0, u_a: 0.0, v_a: 0.0, psi: 0.0 });
        let sim = roll_dynamics(&body, &start, 0.0, step, &loads);
        for i in (1..2000).step_by(97) {
            let [a, b] = [sim.angular_velocity[i - 1], sim.angular_velocity[i + 1]];
            let [wx, wy] = sim.angular_velocity[i];
            let motion = Motion {
                orientation: orientation(&sim.states[i], body.radius()),
                angular_velocity: Vector3::new(wx, wy, 0.0),
                angular_acceleration: Vector3::new(b[0] - a[0], b[1] - a[1], 0.0) / (2.0 * step),
            };
            let reaction = inverse_dynamics(&body, &motion, &loads[2 * i]);
            let scale = body.load_mass() * body.gravity() * body.radius();
            assert!(reaction.residual.iter().all(|x| x.abs() < 1e-5 * scale), "{i}: {:?}", reaction.residual);
            // At rest-like motions the normal force carries the weight.
            assert!((reaction.normal() / (body.total_mass() * body.gravity()) - 1.0).abs() < 0.2);
        }
    }

    #[test]
    fn a_load_far_off_the_centre_rolls_the_body_to_the_rim() {
        let mut p = Parameters::solid(0.2, 1.0, 1.0);
        p.face_radius = Some(1.0);
        let body = Hemisphere::new(&p).unwrap();
        let start = at_rest(ContactState { u_o: 0.0, v_o: 0.0, u_a: 0.0, v_a: 0.0, psi: 0.0 });
        let sim = roll_dynamics(&body, &start, 0.0, 1e-3, &still([0.9, 0.0], 8001));
        let rim = sim.rim.expect("reached the rim");
        assert!(rim > 0.0 && sim.states.last().unwrap().u_o.is_nan());
    }
}
