//! The registry of step families: the one place that names them. [`Method`] tells the families
//! apart, [`Piece`] holds a smooth piece of any family's body curve and [`Image`] any family's
//! image of its admissible region; each delegates to the family's [`StepFamily`] in one `match`.
//! A [`MovementStep`] is a step of any family. Everything else is written once against these.
//!
//! A new family is one module implementing [`StepFamily`] and one line of the `registry!` below.

use crate::budget::TooLarge;
use crate::curves::{Heading, Segment, SmoothPiece};
use crate::family::{Shape, StepFamily, StepJacobian};
use crate::feasibility::Region;
use crate::integration::Scheme;
use crate::kinematics::{BodyCurve, CurvePoint, HalfAngle};
use crate::numbers::Real;

/// Declares the families: `Variant => family type`, each with its doc comment. Generates
/// [`Method`], [`Piece`] and [`Image`] and their delegation to the families.
macro_rules! registry {
    ($($(#[$doc:meta])* $variant:ident => $family:ty,)+) => {
        /// A step family, as the planner and the bindings name it (Python: by [`Method::name`]).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Method {
            $($(#[$doc])* $variant,)+
        }

        impl Method {
            /// Every family, in the order of registration.
            pub const ALL: &'static [Method] = &[$(Method::$variant,)+];

            /// The family's position in [`Method::ALL`].
            pub fn index(self) -> usize {
                self as usize
            }

            /// The family's name, as Python spells it.
            pub fn name(self) -> &'static str {
                match self {
                    $(Method::$variant => <$family as StepFamily>::NAME,)+
                }
            }

            /// [`StepFamily::MAP_BOX`].
            pub fn map_box(self) -> [[f64; 2]; 2] {
                match self {
                    $(Method::$variant => <$family as StepFamily>::MAP_BOX,)+
                }
            }

            /// [`StepFamily::CORNERS`].
            pub fn corners(self) -> bool {
                match self {
                    $(Method::$variant => <$family as StepFamily>::CORNERS,)+
                }
            }

            /// The smooth pieces of the step `(a, b)` turned by `heading`, in order of `phi`.
            pub fn segments(self, a: f64, b: f64, radius: f64, heading: Heading) -> Vec<Segment<Piece>> {
                match self {
                    $(Method::$variant => <$family as StepFamily>::segments(a, b, radius, heading)
                        .map(|s| s.map(Piece::$variant))
                        .collect(),)+
                }
            }

            /// [`StepFamily::admissible`].
            pub fn admissible(self, a: f64, b: f64, radius: f64) -> bool {
                match self {
                    $(Method::$variant => <$family as StepFamily>::admissible(a, b, radius),)+
                }
            }

            /// [`StepFamily::max_polar_angle`].
            pub fn max_polar_angle(self, a: f64, b: f64, radius: f64) -> f64 {
                match self {
                    $(Method::$variant => <$family as StepFamily>::max_polar_angle(a, b, radius),)+
                }
            }

            /// [`StepFamily::linearize`].
            pub fn linearize(self, a: f64, b: f64) -> Option<StepJacobian> {
                match self {
                    $(Method::$variant => <$family as StepFamily>::linearize(a, b),)+
                }
            }

            /// [`StepFamily::image`].
            pub fn image(self, max_polar_angle: f64) -> Image {
                match self {
                    $(Method::$variant => Image::$variant(<$family as StepFamily>::image(max_polar_angle)),)+
                }
            }

            /// [`StepFamily::solve`].
            pub fn solve(self, h: f64, eta: f64, max_polar_angle: f64) -> Option<Shape> {
                match self {
                    $(Method::$variant => <$family as StepFamily>::solve(h, eta, max_polar_angle),)+
                }
            }

            /// [`StepFamily::map`].
            pub fn map(self, a: &[f64], b: &[f64], radius: f64, steps: usize, scheme: Scheme) -> Result<(Vec<f64>, Vec<f64>), TooLarge> {
                match self {
                    $(Method::$variant => <$family as StepFamily>::map(a, b, radius, steps, scheme),)+
                }
            }
        }

        /// A smooth piece of a movement step of any family.
        #[derive(Clone, Copy, Debug)]
        pub enum Piece {
            $($(#[$doc])* $variant(<$family as StepFamily>::Piece),)+
        }

        impl SmoothPiece for Piece {
            #[inline(always)]
            fn evaluate<T: Real>(&self, angle: &HalfAngle<T>) -> CurvePoint<T> {
                match self {
                    $(Piece::$variant(p) => p.evaluate(angle),)+
                }
            }
        }

        /// The image of any family's admissible region under a polar limit.
        #[derive(Clone, Debug)]
        pub enum Image {
            $($(#[$doc])* $variant(<$family as StepFamily>::Image),)+
        }

        impl Region for Image {
            fn eta_max(&self) -> f64 {
                match self {
                    $(Image::$variant(i) => i.eta_max(),)+
                }
            }

            fn band(&self, x: f64) -> f64 {
                match self {
                    $(Image::$variant(i) => i.band(x),)+
                }
            }

            fn range_within(&self, eta: f64) -> Option<(f64, f64)> {
                match self {
                    $(Image::$variant(i) => i.range_within(eta),)+
                }
            }

            fn h_max(&self) -> f64 {
                match self {
                    $(Image::$variant(i) => i.h_max(),)+
                }
            }
        }
    };
}

registry! {
    /// Two circles through the south pole, of radii `a` and `b` (6)-(11).
    Circles => crate::circles::CircleSteps,
    /// The generalized Viviani curve (33)-(34).
    Viviani => crate::viviani::VivianiSteps,
    /// The isosceles geodesic triangle with its apex at the south pole (ref. 17 of the paper).
    Triangle => crate::triangle::TriangleSteps,
    /// The geodesic rectangle with one vertex at the south pole (refs. 18 and 19 of the paper).
    Rectangle => crate::rectangle::RectangleSteps,
}

impl Method {
    /// The family of a name (see [`Method::name`]), or `None` for any other string.
    pub fn parse(name: &str) -> Option<Self> {
        Method::ALL.iter().copied().find(|m| m.name() == name)
    }

    /// The names of every family, quoted, for a message: `'a', 'b' or 'c'`.
    pub fn names() -> String {
        let quoted: Vec<String> = Method::ALL.iter().map(|m| format!("'{}'", m.name())).collect();
        match quoted.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        }
    }
}

impl Image {
    /// The image for `method` with every body point within `max_polar_angle` of the south pole
    /// (`pi / 2`: the lower hemisphere, the method's own region).
    pub fn new(method: Method, max_polar_angle: f64) -> Image {
        method.image(max_polar_angle)
    }
}

impl BodyCurve<f64> for Piece {
    #[inline(always)]
    fn at(&self, angle: &HalfAngle<f64>) -> CurvePoint<f64> {
        self.evaluate(angle)
    }
}

/// One movement step drawn on the body: the shape `(a, b)` of `method` turned by `theta`.
/// Every family is parameterized by `phi` in `[0, 4 pi]`, split into the smooth pieces of
/// [`MovementStep::segments`].
#[derive(Clone, Copy, Debug)]
pub struct MovementStep {
    /// How the step is drawn.
    pub method: Method,
    /// The family's first shape parameter.
    pub a: f64,
    /// The family's second shape parameter.
    pub b: f64,
    /// Radius `R` of the body.
    pub radius: f64,
    /// The heading of the step on the body, the angle of the first tangent line (14).
    pub theta: f64,
}

impl MovementStep {
    /// The smooth pieces of the step, in order; each is integrated on its own so that RK4 never
    /// steps across a junction of two pieces (a jump of speed or of direction).
    pub fn segments(&self) -> Vec<Segment<Piece>> {
        self.method.segments(self.a, self.b, self.radius, Heading::new(self.theta))
    }

    /// The segment holding the step's `phi` (in `[0, 4 pi]`) and the segment's own parameter there.
    pub fn locate(&self, phi: f64) -> (Segment<Piece>, f64) {
        let segments = self.segments();
        let last = *segments.last().expect("a step has at least one segment");
        let segment = segments.into_iter().find(|s| phi < s.start + s.length).unwrap_or(last);
        (segment, phi - segment.start)
    }

    /// The body point of the step at its `phi`.
    pub fn point(&self, phi: f64) -> [f64; 3] {
        let (segment, local) = self.locate(phi);
        segment.piece.at(&HalfAngle::new(local)).point
    }

    /// The largest polar angle (from the south pole) of a body point of the step.
    pub fn max_polar_angle(&self) -> f64 {
        self.method.max_polar_angle(self.a, self.b, self.radius)
    }

    /// Whether the shape lies in the region where the method is defined.
    pub fn admissible(&self) -> bool {
        self.method.admissible(self.a, self.b, self.radius)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_registered_family_is_found_by_its_name_and_index() {
        for (k, &method) in Method::ALL.iter().enumerate() {
            assert_eq!(method.index(), k);
            assert_eq!(Method::parse(method.name()), Some(method));
            assert!(Method::names().contains(&format!("'{}'", method.name())));
        }
        let names: std::collections::HashSet<_> = Method::ALL.iter().map(|m| m.name()).collect();
        assert_eq!(names.len(), Method::ALL.len(), "names are unique");
        assert_eq!(Method::parse("spiral"), None);
    }

    #[test]
    fn a_step_of_any_family_is_pieces_that_tile_its_phi() {
        // Each family's segments, for a shape of its own solve, run from 0 to 4 pi without a gap.
        for &method in Method::ALL {
            let image = method.image(std::f64::consts::FRAC_PI_2);
            let eta = 0.3 * image.eta_max();
            let (lo, hi) = image.range(eta).expect("a range inside eta_max");
            let shape = method.solve(0.5 * (lo + hi), eta, std::f64::consts::FRAC_PI_2).expect("inside the image");
            let step = MovementStep { method, a: 0.2 * shape.a, b: 0.2 * shape.b, radius: 0.2, theta: 0.4 };
            assert!(step.admissible(), "{method:?}");
            let segments = step.segments();
            assert_eq!(segments[0].start, 0.0, "{method:?}");
            for pair in segments.windows(2) {
                assert!((pair[0].start + pair[0].length - pair[1].start).abs() < 1e-15, "{method:?}");
            }
            let last = segments.last().unwrap();
            assert!((last.start + last.length - 4.0 * std::f64::consts::PI).abs() < 1e-14, "{method:?}");
            // The shape's polar extent is the largest polar angle of its body points, sampled
            // densely and at the junctions of its pieces (a polygon's farthest points are vertices).
            let farthest = (0..=4000)
                .map(|i| 4.0 * std::f64::consts::PI * i as f64 / 4000.0)
                .chain(segments.iter().map(|s| s.start))
                .map(|phi| (-step.point(phi)[2] / 0.2).clamp(-1.0, 1.0).acos())
                .fold(0.0, f64::max);
            assert!(farthest <= step.max_polar_angle() + 1e-12 && farthest > step.max_polar_angle() - 1e-4, "{method:?}");
        }
    }
}
