//! Contact states anywhere on the body, and the geodesic stages of a plan between two of them: the
//! contact point rolls along the great-circle arc between a body point and the south pole
//! (CONVENTIONS.md, "Contact states anywhere on the body"). Each stage is a body curve and its
//! closed form.
//!
//! # Derivation from (3)-(5)
//!
//! *The plane velocity.* With the chart's orthonormal frame `e_u = c_u / (R cos v_o)`,
//! `e_v = c_v / R` (right-handed with the outward normal: `e_u x e_v = c / R`), the body velocity
//! of the contact point has the components `(alpha, beta) = (R cos v_o u_o', R v_o')`, and (3)-(4)
//! read `u_ca' = R_z(-psi) (-alpha, beta)`: the plane speed is the body speed (no slipping), and
//! a body tangent at the angle `chi` from `e_u` moves the plane point at the angle `pi - chi - psi`.
//!
//! *Straight segments.* Along any curve, `e_u' . e_v = sin v_o u_o'` (`e_u = (-cos u_o, 0, sin u_o)`),
//! so a parallel-transported unit tangent turns against the chart frame as `chi' = -sin v_o u_o'`,
//! which by (5) is `-psi'`. A great circle's tangent is parallel-transported, so `chi + psi` and
//! with it the plane direction `pi - chi - psi` stay constant: a geodesic of arc angle `g` rolls
//! to a straight segment of length `R g`.
//!
//! *Its direction.* In polar coordinates about the south pole a body point is
//! `c = R (sin g cos l, sin g sin l, -cos g)`: polar angle `g = arccos(cos u_o cos v_o)` and azimuth
//! `l` with `sin g (cos l, sin l) = (-sin u_o cos v_o, sin v_o)` from (2). A meridian (`l` fixed)
//! leaves the pole along `(cos l, sin l, 0)`; at the pole `e_u = (-1, 0, 0)`, `e_v = (0, 1, 0)`, so
//! `(-alpha, beta) = (cos l, sin l)`, and the segment from the plane point of the pole end to that
//! of the point at polar angle `g` is `R g R_z(-psi_pole) (cos l, sin l)`, `psi_pole` the relative
//! angle at the pole. (Rolling the arc backwards retraces the segment: (3)-(5) have no drift.)
//!
//! *psi's change.* `psi + chi` is constant, so from the point to the pole `psi` changes by
//! `chi(point) - chi(pole)`. The tangent towards the pole is along `s - (s . p) p` (`s`, `p` the
//! unit pole and point), whose frame components are `(s . e_u, s . e_v) = (-sin u_o, -cos u_o sin v_o)`;
//! at the pole it arrives along `-(cos l, sin l, 0)`, components `~ (-sin u_o cos v_o, -sin v_o)`.
//! The angle between the two, by its half-angle tangent (both vectors have length `sin g`), is
//! `tan(dpsi / 2) = -tan(u_o / 2) tan(v_o / 2)`. So with the twist
//! `tau(u_o, v_o) = 2 atan(tan(u_o / 2) tan(v_o / 2))`, rolling from the pole to the point adds
//! `tau` to `psi`, and from the point to the pole subtracts it. `tau` is continuous on the chart
//! `|u_o|, |v_o| < pi / 2` and vanishes at the pole, so it is `psi`'s continuous change, not only
//! its value mod 2 pi (small arcs: `-u_o v_o / 2 = integral of sin v_o du_o` along the chord).
//!
//! # Plane translations and rotations
//!
//! The right-hand side of (3)-(5) depends on the plane state only through `R_z(-psi)`. So if a
//! body curve rolls the state from the origin (`psi = 0`) to `(q, psi_q)`, it rolls any state
//! `(p, psi_0)` to `(p + R_z(-psi_0) q, psi_0 + psi_q)`: [`PlaneState::after`]. The parking
//! stage that carries `(p, psi_0)` to `(p', psi')` is the paper's maneuver to the target
//! `R_z(psi_0) (p' - p)` with `psi_des = psi' - psi_0`: [`PlaneState::relative_to`].

use crate::integration::{roll_romberg, PhiGrid};
use crate::kinematics::{chart_coordinates, BodyCurve, CurvePoint, HalfAngle, PlaneState, Turn};
use crate::numbers::Real;
use std::f64::consts::FRAC_PI_2;

impl PlaneState<f64> {
    /// The state that a motion which rolls the origin (`psi = 0`) to `relative` rolls this state
    /// to: `(p + R_z(-psi_0) q, psi_0 + psi_q)` (module doc, "Plane translations and rotations").
    pub fn after(&self, relative: &PlaneState<f64>) -> PlaneState<f64> {
        let [du, dv] = Turn::of(self.psi).apply(&[relative.u_a, relative.v_a]);
        PlaneState { u_a: self.u_a + du, v_a: self.v_a + dv, psi: self.psi + relative.psi }
    }

    /// The inverse of [`PlaneState::after`]: the state `relative` with `from.after(&relative) == self`,
    /// `(R_z(psi_0) (p' - p), psi' - psi_0)`.
    pub fn relative_to(&self, from: &PlaneState<f64>) -> PlaneState<f64> {
        let [du, dv] = Turn::of(-from.psi).apply(&[self.u_a - from.u_a, self.v_a - from.v_a]);
        PlaneState { u_a: du, v_a: dv, psi: self.psi - from.psi }
    }
}

/// A full contact state `(u_o, v_o, u_a, v_a, psi)` of (3)-(5): the contact point in the chart (2)
/// of the body, the contact point on the plane, and the relative angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactState {
    /// The contact point's first chart coordinate (2) on the body.
    pub u_o: f64,
    /// The contact point's second chart coordinate (2) on the body.
    pub v_o: f64,
    /// The contact point on the plane, first coordinate.
    pub u_a: f64,
    /// The contact point on the plane, second coordinate.
    pub v_a: f64,
    /// The relative angle `psi`.
    pub psi: f64,
}

impl ContactState {
    /// The state with the contact point at the south pole.
    pub fn at_pole(plane: PlaneState<f64>) -> Self {
        Self { u_o: 0.0, v_o: 0.0, u_a: plane.u_a, v_a: plane.v_a, psi: plane.psi }
    }

    /// The state with the contact point at `body` (a point of the sphere of radius `radius`).
    pub fn at_body(body: &[f64; 3], radius: f64, plane: PlaneState<f64>) -> Self {
        let (u_o, v_o) = chart_coordinates(body, radius);
        Self { u_o, v_o, u_a: plane.u_a, v_a: plane.v_a, psi: plane.psi }
    }

    /// The plane state `(u_a, v_a, psi)`.
    pub fn plane(&self) -> PlaneState<f64> {
        PlaneState { u_a: self.u_a, v_a: self.v_a, psi: self.psi }
    }

    /// The contact point on the body, (2).
    pub fn body(&self, radius: f64) -> [f64; 3] {
        let (su, cu) = self.u_o.sin_cos();
        let (sv, cv) = self.v_o.sin_cos();
        [-radius * su * cv, radius * sv, -radius * cu * cv]
    }

    /// The contact point's polar angle from the south pole, `arccos(cos u_o cos v_o)`.
    pub fn polar_angle(&self) -> f64 {
        polar_angle(self.u_o, self.v_o)
    }

    /// Whether the contact point lies in the chart of the lower hemisphere, `|u_o|, |v_o| < pi / 2`
    /// (so that its polar angle is below `pi / 2`).
    pub fn in_chart(&self) -> bool {
        self.u_o.abs() < FRAC_PI_2 && self.v_o.abs() < FRAC_PI_2
    }
}

/// `arccos(cos u_o cos v_o)`, computed as the angle of `(sin g, cos g)` so that it keeps its
/// precision near the pole.
pub fn polar_angle(u_o: f64, v_o: f64) -> f64 {
    let sin = (u_o.sin() * v_o.cos()).hypot(v_o.sin());
    sin.atan2(u_o.cos() * v_o.cos())
}

/// `tau(u_o, v_o) = 2 atan(tan(u_o / 2) tan(v_o / 2))`: what rolling along the geodesic from the
/// pole to the point adds to `psi` (module doc).
pub fn twist(u_o: f64, v_o: f64) -> f64 {
    2.0 * ((0.5 * u_o).tan() * (0.5 * v_o).tan()).atan()
}

/// Which way a geodesic stage runs between its body point and the pole.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Way {
    /// From the body point to the pole.
    ToPole,
    /// From the pole to the body point.
    FromPole,
}

/// A geodesic stage: the great-circle arc between the body point `(u_o, v_o)` and the south pole,
/// run `way`, on a body of radius `radius`. Its parameter `phi` is the arc angle from the stage's
/// start, in `[0, polar_angle]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geodesic {
    /// The body point's first chart coordinate (2).
    pub u_o: f64,
    /// The body point's second chart coordinate (2).
    pub v_o: f64,
    /// Which way the stage runs.
    pub way: Way,
    /// Radius `R` of the body.
    pub radius: f64,
    /// The polar angle `g` of the body point and `(cos l, sin l)` of its azimuth (module doc).
    polar: f64,
    azimuth: [f64; 2],
}

impl Geodesic {
    /// The stage between `(u_o, v_o)` and the pole, or `None` when the point is the pole (a stage of
    /// zero length).
    pub fn new(u_o: f64, v_o: f64, way: Way, radius: f64) -> Option<Self> {
        let (x, y) = (-u_o.sin() * v_o.cos(), v_o.sin()); // sin g (cos l, sin l)
        let sin = x.hypot(y);
        // A stage shorter than this (in radians of arc) is of zero length: left out.
        (sin > 1e-12).then(|| Self { u_o, v_o, way, radius, polar: polar_angle(u_o, v_o), azimuth: [x / sin, y / sin] })
    }

    /// The same arc run the other way (rolling it retraces the plane segment: (3)-(5) have no drift).
    pub fn reversed(&self) -> Self {
        let way = match self.way {
            Way::ToPole => Way::FromPole,
            Way::FromPole => Way::ToPole,
        };
        Self { way, ..*self }
    }

    /// The arc angle of the stage, the polar angle of its body point.
    pub fn polar_angle(&self) -> f64 {
        self.polar
    }

    /// The stage's length, on the body and on the plane alike.
    pub fn length(&self) -> f64 {
        self.radius * self.polar
    }

    /// The polar angle of the stage's body point at its `phi`.
    fn polar_at(&self, phi: f64) -> f64 {
        match self.way {
            Way::ToPole => self.polar - phi,
            Way::FromPole => phi,
        }
    }

    /// The body point at polar angle `g` on the stage's meridian.
    fn meridian_point(&self, g: f64) -> [f64; 3] {
        let (sin, cos) = g.sin_cos();
        let [cl, sl] = self.azimuth;
        [self.radius * sin * cl, self.radius * sin * sl, -self.radius * cos]
    }

    /// The plane state where the stage is at the pole, given the state at the stage's start.
    fn pole_state(&self, start: PlaneState<f64>) -> PlaneState<f64> {
        match self.way {
            Way::FromPole => start,
            Way::ToPole => {
                let psi = start.psi - twist(self.u_o, self.v_o);
                let segment = self.segment(psi, self.polar);
                PlaneState { u_a: start.u_a - segment.u_a, v_a: start.v_a - segment.v_a, psi }
            }
        }
    }

    /// `(R g R_z(-psi_pole) (cos l, sin l), 0)`: the plane segment from the pole end to polar angle
    /// `g` (module doc), as a displacement.
    fn segment(&self, psi_pole: f64, g: f64) -> PlaneState<f64> {
        let [du, dv] = Turn::of(psi_pole).apply(&self.azimuth);
        let length = self.radius * g;
        PlaneState { u_a: length * du, v_a: length * dv, psi: 0.0 }
    }

    /// The contact state at the stage's `phi`, in closed form, given the plane state at its start.
    pub fn state_at(&self, start: PlaneState<f64>, phi: f64) -> ContactState {
        let pole = self.pole_state(start);
        let g = self.polar_at(phi);
        let body = self.meridian_point(g);
        let (u_o, v_o) = chart_coordinates(&body, self.radius);
        let segment = self.segment(pole.psi, g);
        let plane = PlaneState { u_a: pole.u_a + segment.u_a, v_a: pole.v_a + segment.v_a, psi: pole.psi + twist(u_o, v_o) };
        ContactState { u_o, v_o, u_a: plane.u_a, v_a: plane.v_a, psi: plane.psi }
    }

    /// The contact state at the stage's end, in closed form, given the plane state at its start;
    /// the body point is exactly the stage's end point.
    pub fn end(&self, start: PlaneState<f64>) -> ContactState {
        let pole = self.pole_state(start);
        match self.way {
            Way::ToPole => ContactState::at_pole(pole),
            Way::FromPole => {
                let segment = self.segment(pole.psi, self.polar);
                let psi = pole.psi + twist(self.u_o, self.v_o);
                ContactState { u_o: self.u_o, v_o: self.v_o, u_a: pole.u_a + segment.u_a, v_a: pole.v_a + segment.v_a, psi }
            }
        }
    }

    /// The stage's end found by integrating (40)-(42) along its curve: RK4 on `steps` (a multiple
    /// of 4) steps, on half and on a quarter as many, combined by Romberg.
    pub fn rolled_end(&self, start: PlaneState<f64>, steps: usize) -> PlaneState<f64> {
        roll_romberg(&self.curve(), &PhiGrid::new(0.0, self.polar, steps), self.radius, start)
    }

    /// The stage's body curve, `phi` in `[0, polar_angle]`.
    pub fn curve(&self) -> GeodesicCurve {
        GeodesicCurve { geodesic: *self }
    }
}

/// The body curve of a [`Geodesic`]: `c = R (sin g cos l, sin g sin l, -cos g)` with the polar angle
/// `g = phi` (from the pole) or `g = polar_angle - phi` (to the pole).
#[derive(Clone, Copy, Debug)]
pub struct GeodesicCurve {
    geodesic: Geodesic,
}

impl<T: Real> BodyCurve<T> for GeodesicCurve {
    #[inline(always)]
    fn at(&self, angle: &HalfAngle<T>) -> CurvePoint<T> {
        let g = &self.geodesic;
        let (sin, cos) = (angle.sin_full(), angle.cos_full());
        // sin g, cos g and dg/dphi.
        let (sin_g, cos_g, rate) = match g.way {
            Way::FromPole => (sin, cos, 1.0),
            Way::ToPole => {
                let (s0, c0) = g.polar.sin_cos();
                (cos * s0 - sin * c0, cos * c0 + sin * s0, -1.0)
            }
        };
        let [cl, sl] = g.azimuth;
        let r = g.radius;
        CurvePoint {
            point: [sin_g * (r * cl), sin_g * (r * sl), -(cos_g * r)],
            tangent: [cos_g * (r * cl * rate), cos_g * (r * sl * rate), sin_g * (r * rate)],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Points across the chart, near the pole and near the rim, in every quadrant.
    fn body_points() -> Vec<(f64, f64)> {
        let mut points =
            vec![(0.3, 0.2), (-0.7, 0.4), (1.2, -0.9), (-0.05, -1.3), (1e-4, 2e-4), (0.0, 0.8), (-0.9, 0.0), (1.45, 1.4)];
        points.extend((0..12).map(|k| {
            let a = 0.37 + 1.9 * k as f64;
            (1.4 * a.sin(), 1.3 * (1.7 * a).cos())
        }));
        points
    }

    fn starts() -> [PlaneState<f64>; 3] {
        [
            PlaneState { u_a: 0.0, v_a: 0.0, psi: 0.0 },
            PlaneState { u_a: 0.3, v_a: -1.2, psi: 2.1 },
            PlaneState { u_a: -5.0, v_a: 0.7, psi: -4.0 },
        ]
    }

    fn miss(a: &PlaneState<f64>, b: &ContactState, radius: f64) -> f64 {
        let plane = (a.u_a - b.u_a).hypot(a.v_a - b.v_a) / radius;
        plane.max((a.psi - b.psi).abs())
    }

    #[test]
    fn closed_form_ends_agree_with_integration() {
        for radius in [0.2, 1.0, 3.0] {
            for (u, v) in body_points() {
                for way in [Way::ToPole, Way::FromPole] {
                    let g = Geodesic::new(u, v, way, radius).unwrap();
                    for start in starts() {
                        let end = g.end(start);
                        let rolled = g.rolled_end(start, 4096);
                        assert!(miss(&rolled, &end, radius) < 1e-10, "({u}, {v}) {way:?} R {radius}: {rolled:?} vs {end:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn states_along_the_stage_agree_with_integration_and_lie_on_a_straight_segment() {
        let radius = 0.2;
        for (u, v) in body_points() {
            for way in [Way::ToPole, Way::FromPole] {
                let g = Geodesic::new(u, v, way, radius).unwrap();
                let start = starts()[1];
                let (first, last) = (g.state_at(start, 0.0), g.end(start));
                let chord = [last.u_a - first.u_a, last.v_a - first.v_a];
                // The plane segment has the stage's length.
                assert!((chord[0].hypot(chord[1]) - g.length()).abs() < 1e-14);
                for k in 1..8 {
                    let phi = g.polar_angle() * k as f64 / 8.0;
                    let closed = g.state_at(start, phi);
                    let rolled = roll_romberg(&g.curve(), &PhiGrid::new(0.0, phi, 4096), radius, start);
                    assert!(miss(&rolled, &closed, radius) < 1e-10, "({u}, {v}) {way:?} phi {phi}");
                    // On the chord, at arc length R phi from its start.
                    let along = [closed.u_a - first.u_a, closed.v_a - first.v_a];
                    let cross = (along[0] * chord[1] - along[1] * chord[0]) / g.length();
                    assert!(cross.abs() < 1e-14 && (along[0].hypot(along[1]) - radius * phi).abs() < 1e-14);
                    // The body point is the curve's.
                    let point = g.curve().at(&HalfAngle::new(phi)).point;
                    let body = closed.body(radius);
                    assert!((0..3).all(|i| (point[i] - body[i]).abs() < 1e-14));
                }
            }
        }
    }

    #[test]
    fn the_start_side_tangent_gives_the_same_direction() {
        // Leaving (u, v) towards the pole, the tangent has frame components
        // ~ (-sin u, -cos u sin v), so the plane moves along R_z(-psi_0) (sin u, -cos u sin v):
        // the start's side of the derivation, which the closed form reaches through tau.
        for (u, v) in body_points() {
            let g = Geodesic::new(u, v, Way::ToPole, 1.0).unwrap();
            let start = starts()[2];
            let end = g.end(start);
            let [du, dv] = Turn::of(start.psi).apply(&[u.sin(), -u.cos() * v.sin()]);
            let scale = g.length() / u.sin().hypot(u.cos() * v.sin());
            assert!((end.u_a - start.u_a - scale * du).abs() < 1e-13 && (end.v_a - start.v_a - scale * dv).abs() < 1e-13);
        }
    }

    #[test]
    fn out_and_back_restores_the_state() {
        for (u, v) in body_points() {
            let out = Geodesic::new(u, v, Way::ToPole, 0.7).unwrap();
            let back = out.reversed();
            let start = starts()[1];
            let there = out.end(start);
            let again = back.end(there.plane());
            assert!(miss(&start, &again, 0.7) < 1e-14 && (again.u_o - u).abs() < 1e-15 && (again.v_o - v).abs() < 1e-15);
        }
    }

    #[test]
    #[allow(clippy::approx_constant, reason = "1.5707 is a chart point near the corner, not pi / 2")]
    fn the_twist_is_psi_along_the_chart_axes_and_small_arcs() {
        // On the chart's axes u_o = 0 or v_o = 0, sin v_o du_o = 0 along the meridian: no twist.
        assert_eq!(twist(0.0, 1.1), 0.0);
        assert_eq!(twist(-0.8, 0.0), 0.0);
        // Near the pole, u v / 2 (and -u v / 2 = the integral of sin v du along the chord to it).
        let (u, v) = (1e-3, -2e-3);
        assert!((twist(u, v) - u * v / 2.0).abs() < 1e-12);
        // Odd in each coordinate, and below pi / 2 on the chart, which it nears at its corners.
        assert_eq!(twist(-0.4, 0.7), -twist(0.4, 0.7));
        assert!(twist(1.5, 1.5) < PI / 2.0 && (twist(1.5707, 1.5707) - PI / 2.0).abs() < 1e-3);
    }

    #[test]
    fn the_pole_is_a_stage_of_zero_length() {
        assert!(Geodesic::new(0.0, 0.0, Way::ToPole, 1.0).is_none());
        // Shorter than 1e-12 rad of arc: of zero length too; just past it, a stage.
        assert!(Geodesic::new(0.0, 1e-300, Way::FromPole, 1.0).is_none());
        assert!(Geodesic::new(0.0, 1e-11, Way::FromPole, 1.0).is_some());
    }

    #[test]
    fn polar_angles_and_body_points() {
        for (u, v) in body_points() {
            let s = ContactState { u_o: u, v_o: v, u_a: 0.0, v_a: 0.0, psi: 0.0 };
            assert!((s.polar_angle() - (u.cos() * v.cos()).acos()).abs() < 1e-12);
            let body = s.body(2.0);
            assert!(((body[0].powi(2) + body[1].powi(2) + body[2].powi(2)).sqrt() - 2.0).abs() < 1e-14);
            let (u2, v2) = chart_coordinates(&body, 2.0);
            assert!((u2 - u).abs() < 1e-14 && (v2 - v).abs() < 1e-14);
        }
    }
}
