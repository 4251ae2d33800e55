//! Time laws (Section III-A.3): how a trajectory runs its path variable `x` in time, rest to rest,
//! through given values at given knots, piece by piece. `x` is the plane path's arc length over
//! the arcs of a circle plan or the sides of a polygon, or the maneuver's `phi` of a Viviani plan;
//! module `trajectory` gives the geometry that a law is chained with.
//!
//! The laws of [`Timing`], on pieces of lengths `L_i` sharing a duration:
//! - `Cubic`, (24)-(25): a C2 cubic spline at rest at both ends, which passes the knots moving;
//! - `Quintic`, (25) and (29): a quintic on every piece, at rest at every knot, with the
//!   acceleration and the jerk continuous there and zero acceleration at both ends;
//! - `Rest`: minimum jerk `10 tau^3 - 15 tau^4 + 6 tau^5` on every piece, which (26) asks for
//!   when the motion must stop at every knot;
//! - `Smooth`: the C-infinity step [`smooth_step`] on every piece: every derivative vanishes at
//!   the knots.
//!
//! A piece is a polynomial of `tau = (t - t_i) / T_i` (`T_i` the piece's duration), or the smooth
//! step. The fastest trajectory's law (module `topp`) is one of cubic pieces.

use std::fmt;

/// The highest degree of a piece's polynomial.
pub const DEGREE: usize = 5;

/// The derivative orders a law evaluates: `x` and `d^k x / dt^k` for `k = 1..4`.
pub const ORDERS: usize = 5;

/// Within this distance of its ends the smooth step is 0 or 1 with every derivative 0 to the
/// last bit: `exp(-1/tau)` underflows there.
const FLAT: f64 = 1e-3;

/// A time law a trajectory may ask for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Timing {
    /// The paper's cubic, (24)-(25).
    Cubic,
    /// The paper's quintic, (25) and (29).
    Quintic,
    /// Minimum jerk on every piece.
    Rest,
    /// The smooth step on every piece.
    Smooth,
}

impl Timing {
    /// Every law, in the order Python lists them.
    pub const ALL: [Timing; 4] = [Timing::Cubic, Timing::Quintic, Timing::Rest, Timing::Smooth];

    /// The law's name, as Python spells it.
    pub fn name(self) -> &'static str {
        match self {
            Timing::Cubic => "cubic",
            Timing::Quintic => "quintic",
            Timing::Rest => "rest",
            Timing::Smooth => "smooth",
        }
    }

    /// The law named `name`, if any.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// The pieces of a law: polynomials in `tau` (coefficients of `tau^0 .. tau^5`), or the smooth
/// step from each value to the next.
#[derive(Clone, Debug, PartialEq)]
pub enum Pieces {
    /// Per piece, the coefficients of `tau^0 .. tau^5`.
    Polynomials(Vec<[f64; DEGREE + 1]>),
    /// The smooth step on every piece.
    SmoothSteps,
}

/// A rest-to-rest law `x(t)` through `values` at `knots`.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeLaw {
    /// The times where one piece ends and the next begins, from the start to the end; strictly
    /// increasing.
    pub knots: Vec<f64>,
    /// `x` at each knot.
    pub values: Vec<f64>,
    /// One per interval between two knots.
    pub pieces: Pieces,
}

/// An argument a law cannot be built from, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct InvalidLaw {
    /// The argument, as Python names it.
    pub name: &'static str,
    /// What it must be.
    pub reason: String,
}

impl fmt::Display for InvalidLaw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.name, self.reason)
    }
}

impl std::error::Error for InvalidLaw {}

fn invalid(name: &'static str, reason: impl Into<String>) -> InvalidLaw {
    InvalidLaw { name, reason: reason.into() }
}

/// `d^order / d tau^order` of `sum c_j tau^j`.
fn polynomial(c: &[f64; DEGREE + 1], tau: f64, order: usize) -> f64 {
    (order..=DEGREE).rev().fold(0.0, |acc, j| {
        let falling: f64 = (j - order + 1..=j).map(|f| f as f64).product();
        acc * tau + c[j] * falling
    })
}

/// Faa di Bruno's formula: derivatives 1..4 of `f(g(t))` from `f1..f4` (at `g(t)`) and `g1..g4`.
pub fn chain(f: [f64; 4], g: [f64; 4]) -> [f64; 4] {
    let ([f1, f2, f3, f4], [g1, g2, g3, g4]) = (f, g);
    [
        f1 * g1,
        f2 * g1 * g1 + f1 * g2,
        f3 * g1.powi(3) + 3.0 * f2 * g1 * g2 + f1 * g3,
        f4 * g1.powi(4) + 6.0 * f3 * g1 * g1 * g2 + f2 * (3.0 * g2 * g2 + 4.0 * g1 * g3) + f1 * g4,
    ]
}

/// The C-infinity step `sigma(tau) = 1 / (1 + exp(1/tau - 1/(1 - tau)))` and its derivatives
/// `d^k sigma / d tau^k`, `k = 1..4`: 0 before `(0, 1)` and 1 after, not analytic at 0 and 1,
/// where every derivative vanishes. The derivatives are the logistic function's, chained with
/// those of `x = 1/(1 - tau) - 1/tau`. NaN for a NaN `tau`.
pub fn smooth_step(tau: f64) -> [f64; ORDERS] {
    if tau.is_nan() {
        return [f64::NAN; ORDERS];
    }
    if !(tau > FLAT && tau < 1.0 - FLAT) {
        return [if tau >= 0.5 { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0, 0.0];
    }
    let (u, w) = (tau, 1.0 - tau);
    // d^k x / d tau^k = k! (1 / w^(k+1) - (-1)^k / u^(k+1))
    let mut x = [0.0; ORDERS];
    let mut factorial = 1.0;
    for (k, x) in x.iter_mut().enumerate() {
        if k > 0 {
            factorial *= k as f64;
        }
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        *x = factorial * (1.0 / w.powi(k as i32 + 1) - sign / u.powi(k as i32 + 1));
    }
    let level = 1.0 / (1.0 + (-x[0]).exp()); // the logistic L(x)
    let q = level / (1.0 + x[0].exp()); // L (1 - L) = L'
    let logistic = [q, q * (1.0 - 2.0 * level), q * (1.0 - 6.0 * q), q * (1.0 - 2.0 * level) * (1.0 - 12.0 * q)];
    let [d1, d2, d3, d4] = chain(logistic, [x[1], x[2], x[3], x[4]]);
    [level, d1, d2, d3, d4]
}

/// The solution of the tridiagonal system `sub[j] y[j-1] + diag[j] y[j] + sup[j] y[j+1] = rhs[j]`
/// (the Thomas algorithm; every system here is diagonally dominant).
fn tridiagonal(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[f64]) -> Vec<f64> {
    let n = diag.len();
    let (mut c, mut d) = (vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        let (below_c, below_d) = if j == 0 { (0.0, 0.0) } else { (c[j - 1], d[j - 1]) };
        let pivot = diag[j] - sub[j] * below_c;
        c[j] = sup[j] / pivot;
        d[j] = (rhs[j] - sub[j] * below_d) / pivot;
    }
    for j in (0..n.saturating_sub(1)).rev() {
        d[j] -= c[j] * d[j + 1];
    }
    d
}

/// The unknowns `y[j]` at the inner knots of an equation per inner knot between pieces `j - 1`
/// and `j`, `(sub, diag, sup, rhs)` of `(T_a, L_a, T_b, L_b)`; 0 at both ends.
fn at_inner_knots(spans: &[f64], lengths: &[f64], equation: impl Fn(f64, f64, f64, f64) -> [f64; 4]) -> Vec<f64> {
    let inner: Vec<[f64; 4]> = (1..spans.len()).map(|j| equation(spans[j - 1], lengths[j - 1], spans[j], lengths[j])).collect();
    let column = |k: usize| inner.iter().map(|e| e[k]).collect::<Vec<f64>>();
    let mut y = vec![0.0];
    y.extend(tridiagonal(&column(0), &column(1), &column(2), &column(3)));
    y.push(0.0);
    y
}

impl TimeLaw {
    /// A law from its parts, checked: at least one piece, `knots` finite and strictly increasing,
    /// one value per knot, one polynomial per piece.
    pub fn new(knots: Vec<f64>, values: Vec<f64>, pieces: Pieces) -> Result<Self, InvalidLaw> {
        if knots.len() < 2 || !knots.iter().all(|k| k.is_finite()) || knots.windows(2).any(|k| k[1] <= k[0]) {
            return Err(invalid("knots", "must be at least two finite times, strictly increasing"));
        }
        if values.len() != knots.len() {
            return Err(invalid("values", format!("must have the length of knots, {}, not {}", knots.len(), values.len())));
        }
        if let Pieces::Polynomials(c) = &pieces {
            if c.len() + 1 != knots.len() {
                return Err(invalid(
                    "coefficients",
                    format!("must have one row per piece, {}, not {}", knots.len() - 1, c.len()),
                ));
            }
        }
        Ok(Self { knots, values, pieces })
    }

    /// The law `timing` over pieces of `lengths` (of the law's variable) in `duration`.
    ///
    /// The duration is shared in proportion to the lengths, except by `Rest`, which gives each
    /// piece a share in proportion to the cube root of its length: a minimum-jerk piece of length
    /// `L` and duration `T` starts and ends with jerk `60 L / T^3`, so equal `L / T^3` make the
    /// jerk continuous.
    pub fn of(timing: Timing, lengths: &[f64], duration: f64) -> Result<Self, InvalidLaw> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(invalid("duration", format!("must be finite and > 0, not {duration}")));
        }
        if lengths.is_empty() || !lengths.iter().all(|l| l.is_finite() && *l > 0.0) {
            return Err(invalid("lengths", "must be one or more finite lengths > 0"));
        }
        let share: Vec<f64> = lengths.iter().map(|&l| if timing == Timing::Rest { l.cbrt() } else { l }).collect();
        let total: f64 = share.iter().sum();
        let mut knots = vec![0.0];
        let mut values = vec![0.0];
        let (mut shared, mut length) = (0.0, 0.0);
        for (s, l) in share.iter().zip(lengths) {
            shared += s;
            length += l;
            knots.push(shared * (duration / total));
            values.push(length);
        }
        *knots.last_mut().expect("a knot per piece") = duration;
        if knots.windows(2).any(|k| k[1] <= k[0]) || !values.iter().all(|v| v.is_finite()) {
            return Err(invalid("lengths", "are too unequal to share the duration in floating point"));
        }
        let spans: Vec<f64> = knots.windows(2).map(|k| k[1] - k[0]).collect();
        let pieces = match timing {
            Timing::Smooth => Pieces::SmoothSteps,
            // Velocities V at the knots, 0 at both ends; the second derivative continuous (24)-(25).
            Timing::Cubic => {
                let v = at_inner_knots(&spans, lengths, |ta, la, tb, lb| {
                    [1.0 / ta, 2.0 * (1.0 / ta + 1.0 / tb), 1.0 / tb, 3.0 * (la / (ta * ta) + lb / (tb * tb))]
                });
                let coefficients = (0..spans.len())
                    .map(|i| {
                        // (T V first: T^2 or 2 T may overflow where T V does not.)
                        let (l, tv0, tv1) = (lengths[i], spans[i] * v[i], spans[i] * v[i + 1]);
                        [values[i], tv0, 3.0 * l - 2.0 * tv0 - tv1, -2.0 * l + tv0 + tv1, 0.0, 0.0]
                    })
                    .collect();
                Pieces::Polynomials(coefficients)
            }
            // At rest at every knot with accelerations A there, 0 at both ends: a piece is
            // L p(tau) + T^2 (A_0 q_0(tau) + A_1 q_1(tau)), with p minimum jerk and q_0, q_1 the
            // quintics that vanish with their first derivatives at both ends and have second
            // derivative 1 at one end, 0 at the other. The jerk continuous (29): the third
            // derivatives of p, q_0, q_1 at (0, 1) are (60, 60), (-9, -3), (3, 9).
            Timing::Quintic | Timing::Rest => {
                let a = if timing == Timing::Rest {
                    vec![0.0; spans.len() + 1]
                } else {
                    at_inner_knots(&spans, lengths, |ta, la, tb, lb| {
                        [-3.0 / ta, 9.0 * (1.0 / ta + 1.0 / tb), -3.0 / tb, 60.0 * (lb / tb.powi(3) - la / ta.powi(3))]
                    })
                };
                let coefficients = (0..spans.len())
                    .map(|i| {
                        let (l, a0, a1) = (lengths[i], spans[i] * a[i] * spans[i], spans[i] * a[i + 1] * spans[i]);
                        [
                            values[i],
                            0.0,
                            0.5 * a0,
                            10.0 * l - 1.5 * a0 + 0.5 * a1,
                            -15.0 * l + 1.5 * a0 - a1,
                            6.0 * l - 0.5 * a0 + 0.5 * a1,
                        ]
                    })
                    .collect();
                Pieces::Polynomials(coefficients)
            }
        };
        if let Pieces::Polynomials(c) = &pieces {
            if !c.iter().flatten().all(|c| c.is_finite()) {
                return Err(invalid("duration", format!("{duration} and these lengths give no law in floating point")));
            }
        }
        Ok(Self { knots, values, pieces })
    }

    /// The number of pieces.
    pub fn len(&self) -> usize {
        self.knots.len() - 1
    }

    /// Whether the law has no piece (never: [`TimeLaw::new`] and [`TimeLaw::of`] refuse one).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The piece `t` lies in: a knot begins a piece, the last piece holds the end (and any time
    /// after it, the first any time before the start).
    pub fn piece(&self, t: f64) -> usize {
        self.knots.partition_point(|&k| k <= t).saturating_sub(1).min(self.len() - 1)
    }

    /// `x` and `d^k x / dt^k`, `k = 1..4`, at `t` on `piece` (which may be evaluated beyond its
    /// ends: a polynomial continues, the smooth step is flat).
    pub fn derivatives(&self, t: f64, piece: usize) -> [f64; ORDERS] {
        let span = self.knots[piece + 1] - self.knots[piece];
        let tau = (t - self.knots[piece]) / span;
        let mut out = match &self.pieces {
            Pieces::Polynomials(c) => std::array::from_fn(|k| polynomial(&c[piece], tau, k)),
            Pieces::SmoothSteps => {
                let rise = self.values[piece + 1] - self.values[piece];
                let mut out = smooth_step(tau).map(|d| rise * d);
                out[0] += self.values[piece];
                out
            }
        };
        let mut scale = 1.0;
        for d in &mut out[1..] {
            scale *= span;
            *d /= scale;
        }
        out
    }

    /// When a non-decreasing law reaches `value`: bisection to the last bit (the start below the
    /// first value, the end above the last; NaN for NaN).
    pub fn time_of(&self, value: f64) -> f64 {
        if value.is_nan() {
            return f64::NAN;
        }
        let (mut low, mut high) = (self.knots[0], self.knots[self.len()]);
        for _ in 0..64 {
            let middle = low + 0.5 * (high - low);
            if self.derivatives(middle, self.piece(middle))[0] < value {
                low = middle;
            } else {
                high = middle;
            }
        }
        low + 0.5 * (high - low)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LENGTHS: [f64; 5] = [0.3, 1.1, 0.05, 2.0, 0.7];

    /// The derivatives on both sides of knot `j`: the end of piece `j - 1` and the start of `j`.
    fn sides(law: &TimeLaw, j: usize) -> ([f64; ORDERS], [f64; ORDERS]) {
        (law.derivatives(law.knots[j], j - 1), law.derivatives(law.knots[j], j))
    }

    /// The conditions that define each law, checked at its knots: through the values, at rest at
    /// both ends, and each law's own continuity and rests inside.
    #[test]
    fn every_law_meets_its_defining_conditions_at_its_knots() {
        for timing in Timing::ALL {
            let law = TimeLaw::of(timing, &LENGTHS, 7.0).unwrap();
            let scale = [1.0, 1.0, 1.0, 10.0, 100.0];
            let close = |a: f64, b: f64, k: usize| (a - b).abs() <= 1e-12 * scale[k] * 100.0;
            assert_eq!(law.knots[0], 0.0);
            assert_eq!(*law.knots.last().unwrap(), 7.0);
            let end = law.len();
            assert!(law.derivatives(0.0, 0)[1].abs() < 1e-14 && law.derivatives(7.0, end - 1)[1].abs() < 1e-14);
            for j in 0..=end {
                let on = law.derivatives(law.knots[j], j.min(end - 1))[0];
                assert!((on - law.values[j]).abs() < 1e-12, "{timing:?} knot {j}: {on}");
            }
            for j in 1..end {
                let (before, after) = sides(&law, j);
                let (continuous, zero): (&[usize], &[usize]) = match timing {
                    Timing::Cubic => (&[0, 1, 2], &[]),
                    Timing::Quintic => (&[0, 2, 3], &[1]),
                    Timing::Rest => (&[0, 3], &[1, 2]),
                    Timing::Smooth => (&[0, 1, 2, 3, 4], &[1, 2, 3, 4]),
                };
                for &k in continuous {
                    assert!(close(before[k], after[k], k), "{timing:?} knot {j} order {k}: {} {}", before[k], after[k]);
                }
                for &k in zero {
                    assert!(before[k].abs() < 1e-12 && after[k].abs() < 1e-12, "{timing:?} knot {j} order {k}");
                }
            }
            if timing == Timing::Quintic {
                assert!(law.derivatives(0.0, 0)[2].abs() < 1e-12 && law.derivatives(7.0, end - 1)[2].abs() < 1e-12);
            }
            if timing == Timing::Cubic {
                // Moving through the inner knots.
                assert!((1..end).all(|j| sides(&law, j).0[1] > 0.0));
            }
        }
    }

    /// Each law's derivatives are those of its value: central differences inside every piece.
    #[test]
    fn the_derivatives_are_finite_differences_of_the_law() {
        for timing in Timing::ALL {
            let law = TimeLaw::of(timing, &LENGTHS, 7.0).unwrap();
            for piece in 0..law.len() {
                let (t0, t1) = (law.knots[piece], law.knots[piece + 1]);
                for f in [0.2, 0.5, 0.8] {
                    let t = t0 + f * (t1 - t0);
                    let h = 1e-5 * (t1 - t0);
                    let (at, ahead, behind) =
                        (law.derivatives(t, piece), law.derivatives(t + h, piece), law.derivatives(t - h, piece));
                    for k in 0..ORDERS - 1 {
                        let difference = (ahead[k] - behind[k]) / (2.0 * h);
                        let bar = 1e-6 * (1.0 + at[k + 1].abs()) + 1e-9 * ahead[k].abs().max(at[k].abs()) / h;
                        assert!((difference - at[k + 1]).abs() <= bar, "{timing:?} {piece} {f} {k}: {difference} {}", at[k + 1]);
                    }
                }
            }
        }
    }

    /// One piece: the laws are the paper's closed forms in `tau = t / T`.
    #[test]
    fn one_piece_is_the_closed_form() {
        let tau: f64 = 0.3;
        let cases = [
            (Timing::Cubic, 3.0 * tau.powi(2) - 2.0 * tau.powi(3)),
            (Timing::Quintic, 10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5)),
            (Timing::Rest, 10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5)),
            (Timing::Smooth, 1.0 / (1.0 + (1.0 / tau - 1.0 / (1.0 - tau)).exp())),
        ];
        for (timing, expected) in cases {
            let law = TimeLaw::of(timing, &[2.0], 4.0).unwrap();
            assert!((law.derivatives(1.2, 0)[0] - 2.0 * expected).abs() < 1e-15, "{timing:?}");
        }
    }

    /// The rest law's shares make its jerk continuous: `L / T^3` equal on every piece.
    #[test]
    fn the_rest_law_shares_the_duration_by_cube_roots() {
        let law = TimeLaw::of(Timing::Rest, &LENGTHS, 7.0).unwrap();
        let ratio: Vec<f64> = (0..law.len()).map(|i| LENGTHS[i] / (law.knots[i + 1] - law.knots[i]).powi(3)).collect();
        assert!(ratio.iter().all(|r| (r / ratio[0] - 1.0).abs() < 1e-12), "{ratio:?}");
    }

    #[test]
    fn times_of_values_invert_the_law() {
        // (The laws that never run backward: the quintic may, past a knot and back.)
        for timing in [Timing::Cubic, Timing::Rest, Timing::Smooth] {
            let law = TimeLaw::of(timing, &LENGTHS, 7.0).unwrap();
            let x = |t: f64| law.derivatives(t, law.piece(t))[0];
            for t in [0.01, 1.3, 2.9, 4.4, 6.95] {
                assert!((x(law.time_of(x(t))) - x(t)).abs() < 1e-14, "{timing:?} {t}");
            }
        }
        assert!(TimeLaw::of(Timing::Cubic, &LENGTHS, 7.0).unwrap().time_of(f64::NAN).is_nan());
    }

    #[test]
    fn bad_arguments_are_named() {
        let name = |r: Result<TimeLaw, InvalidLaw>| r.unwrap_err().name;
        assert_eq!(name(TimeLaw::of(Timing::Cubic, &[1.0], 0.0)), "duration");
        assert_eq!(name(TimeLaw::of(Timing::Cubic, &[1.0], f64::NAN)), "duration");
        assert_eq!(name(TimeLaw::of(Timing::Cubic, &[], 1.0)), "lengths");
        assert_eq!(name(TimeLaw::of(Timing::Cubic, &[1.0, -1.0], 1.0)), "lengths");
        assert_eq!(name(TimeLaw::of(Timing::Cubic, &[1.0, 1e-300], 1.0)), "lengths");
        assert_eq!(name(TimeLaw::of(Timing::Cubic, &[0.82, 5.2e222], 0.2)), "duration");
        // A long law that floating point holds: T V is formed before 2 T.
        assert!(TimeLaw::of(Timing::Cubic, &[0.44], f64::MAX).is_ok());
        assert_eq!(name(TimeLaw::new(vec![0.0, 0.0], vec![0.0, 1.0], Pieces::SmoothSteps)), "knots");
        assert_eq!(name(TimeLaw::new(vec![0.0, 1.0], vec![0.0], Pieces::SmoothSteps)), "values");
        assert_eq!(name(TimeLaw::new(vec![0.0, 1.0], vec![0.0, 1.0], Pieces::Polynomials(vec![]))), "coefficients");
        assert!(smooth_step(f64::NAN).iter().all(|d| d.is_nan()));
    }
}
