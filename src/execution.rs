//! Executing plans under disturbances: the true system rolled through (3)-(5) while the rolling
//! is a little off, the state measured with noise, and plans between two contact states
//! ([`plan_between`]) made again from the measured state (closed-loop replanning), over many
//! runs in parallel.
//!
//! # Time, units and ticks
//!
//! A plan is executed unit by unit: a geodesic stage is one unit, and each repetition of the
//! parking step is one (both called movement steps here, measured after, and counted by
//! `max_steps`). A measured contact point within the resolution (`tolerance`, or three standard
//! deviations of the measurement) of the pole is planned from the pole, so that the geodesics
//! that correct a speed gain's overshoot at the end of a parking step (each ends 5 % of its
//! length beyond the pole, at a gain of 5 %) stop chasing it there. A unit runs its commanded
//! body curve at the constant rate [`PHI_RATE`] of its parameter `phi`: a movement step (`phi`
//! in `[0, 4 pi]`) lasts one second, a geodesic stage its arc angle over `4 pi` seconds. Control
//! ticks of `1 / rate` seconds start afresh with every unit (its last tick is cut at the unit's
//! end).
//!
//! # Corrections, and when to stop them
//!
//! After the first plan's steps, the feedback modes correct the measured miss with one parking
//! step at a time (the last step of any correction corrects what the steps before it left, so
//! more and smaller steps would not leave less). Under disturbances proportional to the motion a
//! correction cannot remove a small miss: a step that moves the plane by `e` has a polar extent
//! of about `e^(1/3)`, a speed gain ends it off the pole by a fraction of that, and the slip and
//! heading of the geodesic back leave a miss that falls only as the cube root of `e`
//! (`predicted_miss`; with the 5 %, 2 % and 2 %, about 1e-3 R from a miss of 1e-3 R).
//! Correcting on regardless, the miss wanders about that floor. So a correction is made only
//! where the measured miss exceeds the expected final miss of stopping optimally with the
//! corrections the steps left allow (`stopping_threshold`): the execution keeps correcting for
//! the chance of a smaller miss while steps are left, never starts one it has no steps left to
//! finish, and stops ([`Stop::Settled`]) at a miss that going on is not expected to improve.
//!
//! # What a plan costs
//!
//! Every arrival at the pole under a speed gain or heading error misses it: a parking step ends
//! where its curve, continued or cut short by `4 pi g` in `phi`, has got to, and a geodesic from
//! polar angle `x` ends about `x |(g, delta)|` from the pole. The execution chases the pole with
//! geodesics until one ends within the resolution (about four after each parking step at the
//! issue's 5 % gain and 2 % heading, from 0.1 rad to 1e-6 rad), each a movement step. So the
//! budget counts what a plan is expected to take: its units and, after each arrival at the pole,
//! the expected length of the chase (the first passage of a random walk of `-ln |(g, delta)|`,
//! by Wald's identity and the renewal theorem). The default `max_steps` is that of the first plan
//! plus [`EXTRA_STEPS`], and the corrections left are the steps left over that of a correction.
//!
//! # The disturbance model
//!
//! Every kind is a standard deviation of zero-mean Gaussian draws; the draws are standard normals
//! from one ChaCha8 stream per run (seed and run), taken in a fixed order whatever the standard
//! deviations, so that runs with the same seed see the same draws scaled.
//! Per unit (movement step):
//! - `speed_gain`: `g`; the contact point runs the commanded curve at `(1 + g)` times the
//!   commanded rate, so the unit ends at `phi = (1 + g) L` of its curve (continued beyond its end,
//!   a movement step periodically) instead of `L`;
//! - `heading`: `delta`; the commanded curve is turned by `delta` about the contact normal at its
//!   start (counterclockwise seen from the plane, so a movement step from the pole has `theta +
//!   delta` and its plane displacement turns by `delta`);
//! - `slip`: `s`; the plane velocity (3)-(4) is `(1 - s)` times the rolling one, so the contact
//!   point on the plane loses the fraction `s` of its displacement while `psi` (5) rolls on.
//!
//! Per control tick:
//! - `noise`: the body velocity of the contact point gets the random walk `w`, which takes a step
//!   of standard deviation `noise R` (per second) on each body axis at every tick; the true contact
//!   point is `R (c + q) / |c + q|` with `q` the integral of `w` (and of any offset between where
//!   the unit's curve starts and where the contact point truly is).
//!
//! Per measurement (at every unit's end, and at every tick with `Feedback::Rate`):
//! - `measurement`: each of the five coordinates gets noise of this standard deviation (times `R`
//!   for `u_a, v_a`).

use crate::families::{MovementStep, Piece};
use crate::geodesic::{ContactState, Geodesic, GeodesicCurve, Way};
use crate::integration::Rk4;
use crate::kinematics::{chart_coordinates, contact_rates, BodyCurve, CurvePoint, HalfAngle, PlaneState};
use crate::planner::{between_residual, plan_between, wrap_angle, BetweenRequest, CompositePlan, Motion, Plan, PlanError, Steps};
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI, SQRT_2};
use std::time::Instant;

/// The rate of a unit's curve parameter `phi`, per second: a movement step lasts a second.
pub const PHI_RATE: f64 = 4.0 * PI;
/// The largest standard deviation of the speed gain: beyond it a step would run its curve
/// backwards about as often as forwards, and a huge gain would run it for ages.
pub const MAX_SPEED_GAIN: f64 = 1.0;
/// The largest control rate, ticks per second: every tick keeps a sample (and with rate feedback
/// makes a plan), so the rate bounds an execution's time and memory.
pub const MAX_RATE: f64 = 1e4;
/// The RK4 steps of the true system per movement step (at least one per tick).
pub const STEPS_PER_STEP: usize = 512;
/// Movement steps that the feedback modes may run beyond the ones the first plan is expected to
/// take (its units and the geodesics that chase the pole after each arrival there, module doc)
/// when `max_steps` is not given.
pub const EXTRA_STEPS: usize = 48;

/// The standard deviations of the disturbances and the seed of their draws (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disturbance {
    /// Relative error of how far along its curve a movement step runs, per step.
    pub speed_gain: f64,
    /// Turn of a step's body curve about the contact normal, in radians, per step.
    pub heading: f64,
    /// Fraction of the plane displacement lost, per step.
    pub slip: f64,
    /// Random walk of the contact point's body velocity, per control tick.
    pub noise: f64,
    /// Noise on each coordinate of the measured state, per measurement.
    pub measurement: f64,
    /// The seed of the draws; run `k` draws from stream `k`.
    pub seed: u64,
}

impl Disturbance {
    /// No disturbance at all.
    pub fn none() -> Self {
        Self { speed_gain: 0.0, heading: 0.0, slip: 0.0, noise: 0.0, measurement: 0.0, seed: 0 }
    }
}

/// How the execution uses the measured state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feedback {
    /// Follow the first plan open loop.
    None,
    /// Replan from the measured state after every movement step.
    Step,
    /// Replan at every control tick, from the state predicted at the current unit's end.
    Rate,
}

impl Feedback {
    /// The mode of its Python name ("none", "step" or "rate").
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "none" => Some(Feedback::None),
            "step" => Some(Feedback::Step),
            "rate" => Some(Feedback::Rate),
            _ => None,
        }
    }
}

/// What to execute.
#[derive(Clone, Copy, Debug)]
pub struct ExecutionRequest {
    /// The plans' method, radius, start and goal (its `n` is ignored: every plan takes the
    /// remaining parking steps, or the fewest that work).
    pub plan: BetweenRequest,
    /// What disturbs the true system.
    pub disturbance: Disturbance,
    /// How the measured state is used.
    pub feedback: Feedback,
    /// Control ticks per second.
    pub rate: f64,
    /// Stop once the measured state is within this of the goal ([`between_residual`]).
    pub tolerance: f64,
    /// Stop after this many movement steps; `None`: the ones the first plan is expected to take
    /// (module doc) and [`EXTRA_STEPS`] more.
    pub max_steps: Option<usize>,
}

/// Why an execution stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum Stop {
    /// The measured state came within `tolerance` of the goal.
    Tolerance,
    /// `max_steps` movement steps ran.
    MaxSteps,
    /// The feedback modes: no correction is worth making (`without_needless_parking`): the
    /// measured miss is within the resolution (three standard deviations of the measurement), or
    /// below what going on with the movement steps left is expected to end with.
    Settled,
    /// Open loop: the first plan ran to its end.
    PlanDone,
    /// No plan from the measured state: the planner's reason.
    ReplanFailed(String),
}

impl Stop {
    /// The reason's Python name.
    pub fn name(&self) -> &'static str {
        match self {
            Stop::Tolerance => "tolerance",
            Stop::MaxSteps => "max_steps",
            Stop::Settled => "settled",
            Stop::PlanDone => "plan_done",
            Stop::ReplanFailed(_) => "replan_failed",
        }
    }
}

/// One recorded state of the true system, at the end of a control tick (and at time 0).
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Seconds since the start.
    pub time: f64,
    /// The unit being run (index into [`Execution::units`]; 0 at time 0).
    pub unit: usize,
    /// The true `phi` of the unit's curve.
    pub phi: f64,
    /// The true contact state.
    pub state: ContactState,
    /// The random walk `w` of the body velocity in the tick.
    pub noise: [f64; 3],
}

/// A unit as it ran: where it came from and what was drawn for it.
#[derive(Clone, Copy, Debug)]
pub struct UnitRecord {
    /// The plan (index into [`Execution::plans`]), its stage, and the repetition of the parking
    /// step (0 for a geodesic).
    pub plan: usize,
    /// The stage of that plan.
    pub stage: usize,
    /// The repetition of the parking step (0 for a geodesic).
    pub repetition: usize,
    /// Seconds since the start when the unit began.
    pub start_time: f64,
    /// The speed gain drawn for the unit.
    pub speed_gain: f64,
    /// The heading error drawn for the unit, in radians.
    pub heading: f64,
    /// The slip drawn for the unit.
    pub slip: f64,
}

/// A plan made during the execution.
#[derive(Clone, Copy, Debug)]
pub struct PlanRecord {
    /// Seconds since the start when the plan was made.
    pub time: f64,
    /// Planned from `plan.request.start`: the measured state, or (`Feedback::Rate` inside a
    /// unit) the state predicted at the current unit's end.
    pub plan: CompositePlan,
    /// The wall-clock time the planner took, seconds.
    pub seconds: f64,
}

/// An execution: the true states at every tick, the measured states, the plans and the units.
#[derive(Clone, Debug)]
pub struct Execution {
    /// The true system at every tick.
    pub samples: Vec<Sample>,
    /// The measured states, with their times.
    pub measurements: Vec<(f64, ContactState)>,
    /// Every plan made, the first first.
    pub plans: Vec<PlanRecord>,
    /// Every unit that ran.
    pub units: Vec<UnitRecord>,
    /// Movement steps run (module doc).
    pub steps: usize,
    /// The true state minus the goal at the end (`psi` wrapped to `(-pi, pi]`).
    pub final_error: [f64; 5],
    /// Why it stopped.
    pub stop: Stop,
}

/// Invalid execution arguments, named.
fn invalid(name: &'static str, reason: String) -> PlanError {
    PlanError::InvalidArgument { name, reason }
}

fn validate(request: &ExecutionRequest) -> Result<(), PlanError> {
    let d = &request.disturbance;
    for (name, value) in [("speed_gain", d.speed_gain), ("heading", d.heading), ("slip", d.slip), ("noise", d.noise)]
        .into_iter()
        .chain([("measurement", d.measurement)])
    {
        if !(value.is_finite() && value >= 0.0) {
            return Err(invalid(name, format!("must be a finite number >= 0, not {value}")));
        }
    }
    if d.speed_gain > MAX_SPEED_GAIN {
        return Err(invalid("speed_gain", format!("must be at most {MAX_SPEED_GAIN}, not {}", d.speed_gain)));
    }
    if !(request.rate.is_finite() && request.rate > 0.0) {
        return Err(invalid("rate", format!("must be a finite number > 0, not {}", request.rate)));
    }
    if request.rate > MAX_RATE {
        return Err(invalid("rate", format!("must be at most {MAX_RATE:e} ticks per second, not {}", request.rate)));
    }
    if !(request.tolerance.is_finite() && request.tolerance > 0.0) {
        return Err(invalid("tolerance", format!("must be a finite number > 0, not {}", request.tolerance)));
    }
    if request.max_steps == Some(0) {
        return Err(invalid("max_steps", "must be an integer >= 1".into()));
    }
    Ok(())
}

/// A unit of a plan: a geodesic stage, or one repetition of the parking step.
#[derive(Clone, Copy, Debug)]
enum Unit {
    Geodesic(Geodesic),
    Step(MovementStep),
}

impl Unit {
    /// The commanded span of `phi`.
    fn length(&self) -> f64 {
        match self {
            Unit::Geodesic(g) => g.polar_angle(),
            Unit::Step(_) => 4.0 * PI,
        }
    }

    /// The smooth pieces of the curve continued over `phi` in `[from, to]`: `(curve, start of
    /// the piece's own parameter in the unit's phi, from, to)`; for `to <= from` the one piece
    /// holding `from`. A movement step repeats with period `4 pi`; a geodesic's great circle runs on.
    fn pieces(&self, from: f64, to: f64) -> Vec<(Curve, f64, f64, f64)> {
        match self {
            Unit::Geodesic(g) => vec![(Curve::Geodesic(g.curve()), 0.0, from, to.max(from))],
            Unit::Step(step) => {
                let period = 4.0 * PI;
                let mut out = Vec::new();
                let mut k = (from / period).floor().max(0.0);
                loop {
                    let base = period * k;
                    for seg in step.segments() {
                        let (lo, hi) = (base + seg.start, base + seg.start + seg.length);
                        let (a, b) = (lo.max(from), hi.min(to));
                        if b > a || (out.is_empty() && lo <= from && from < hi) {
                            out.push((Curve::Piece(seg.piece), lo, a, b.max(a)));
                        }
                    }
                    k += 1.0;
                    if period * k >= to {
                        break out;
                    }
                }
            }
        }
    }

    /// The commanded body point at the unit's `phi` (the curve continued, as [`Unit::pieces`]).
    fn point(&self, phi: f64) -> [f64; 3] {
        match self {
            Unit::Geodesic(g) => g.curve().at(&HalfAngle::new(phi)).point,
            Unit::Step(step) => step.point(phi.rem_euclid(4.0 * PI)),
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum Curve {
    Piece(Piece),
    Geodesic(GeodesicCurve),
}

impl Curve {
    fn at(&self, phi: f64) -> CurvePoint<f64> {
        let angle = HalfAngle::new(phi);
        match self {
            Curve::Piece(p) => p.at(&angle),
            Curve::Geodesic(g) => g.at(&angle),
        }
    }
}

/// What the disturbance does to one unit: its draws, and the random walk `w` of the true contact
/// point's body velocity in the current tick (module doc).
#[derive(Clone, Copy, Debug)]
struct Deviation {
    gain: f64,
    /// The rotation by the heading error, `None` for none.
    turn: Option<[[f64; 3]; 3]>,
    slip: f64,
    walk: [f64; 3],
}

/// The rotation by `angle` about the unit vector `axis` (Rodrigues).
fn rotation(axis: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
    let (s, c) = angle.sin_cos();
    let [x, y, z] = axis;
    let t = 1.0 - c;
    [
        [c + x * x * t, x * y * t - z * s, x * z * t + y * s],
        [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
        [z * x * t - y * s, z * y * t + x * s, c + z * z * t],
    ]
}

fn apply(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    a.map(|x| x * k)
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The true motion of the contact point during one tick of a unit: `phi` runs from `phi0` at the
/// rate `phi_rate`, the offset is `offset0 + w (t - t0)`.
struct TickMotion<'a> {
    curve: &'a Curve,
    /// The start of the piece's own parameter in the unit's `phi`.
    base: f64,
    phi0: f64,
    phi_rate: f64,
    offset0: [f64; 3],
    deviation: &'a Deviation,
    radius: f64,
}

impl TickMotion<'_> {
    /// The true body point and its time derivative at `t` seconds into the tick.
    fn at(&self, t: f64) -> CurvePoint<f64> {
        let d = self.deviation;
        let c = self.curve.at(self.phi0 + self.phi_rate * t - self.base);
        let (mut point, mut tangent) = (c.point, scale(c.tangent, self.phi_rate));
        if let Some(m) = &d.turn {
            point = apply(m, point);
            tangent = apply(m, tangent);
        }
        if self.offset0 == [0.0; 3] && d.walk == [0.0; 3] {
            return CurvePoint { point, tangent };
        }
        // R (c + q) / |c + q| and its derivative.
        let u = add(point, add(self.offset0, scale(d.walk, t)));
        let du = add(tangent, d.walk);
        let norm = dot(u, u).sqrt();
        let radial = dot(u, du) / (norm * norm);
        let k = self.radius / norm;
        CurvePoint { point: scale(u, k), tangent: scale(add(du, scale(u, -radial)), k) }
    }

    /// (3)-(5) at `t`, the plane velocity lessened by the slip.
    fn rates(&self, t: f64) -> crate::kinematics::ContactRates<f64> {
        let mut r = contact_rates(&self.at(t), self.radius);
        let keep = 1.0 - self.deviation.slip;
        r.plane = [r.plane[0] * keep, r.plane[1] * keep];
        r
    }

    /// RK4 over `[0, duration]` in `steps` steps from `state`.
    fn roll(&self, duration: f64, steps: usize, state: PlaneState<f64>) -> PlaneState<f64> {
        let h = duration / steps as f64;
        let mut rk = Rk4::new(state);
        let mut k_start = self.rates(0.0);
        for i in 0..steps {
            let k_mid = self.rates(h * (i as f64 + 0.5));
            let k_end = self.rates(h * (i + 1) as f64);
            rk.advance(&k_start, &k_mid, &k_end, h);
            k_start = k_end;
        }
        rk.state
    }
}

/// The true system over `[t0, t1]` seconds of a unit whose true `phi` runs at `phi_rate` from 0 at
/// its start, from `state` with offset `offset` at `t0`: the new state, its `phi` and offset.
fn advance(
    unit: &Unit,
    deviation: &Deviation,
    radius: f64,
    (t0, t1): (f64, f64),
    state: PlaneState<f64>,
    offset: [f64; 3],
) -> (PlaneState<f64>, [f64; 3]) {
    let phi_rate = PHI_RATE * (1.0 + deviation.gain).max(0.0);
    let (phi0, phi1) = (phi_rate * t0, phi_rate * t1);
    let mut state = state;
    let pieces = unit.pieces(phi0, phi1);
    let mut time = t0;
    let h_max = 4.0 * PI / STEPS_PER_STEP as f64;
    let count = pieces.len();
    for (k, (curve, base, from, to)) in pieces.iter().enumerate() {
        let end = if k + 1 == count {
            t1
        } else if phi_rate > 0.0 {
            to / phi_rate
        } else {
            t1
        };
        let duration = end - time;
        if duration <= 0.0 {
            continue;
        }
        let offset0 = add(offset, scale(deviation.walk, time - t0));
        let motion = TickMotion { curve, base: *base, phi0: *from, phi_rate, offset0, deviation, radius };
        let steps = ((to - from) / h_max).ceil().max(1.0) as usize;
        state = motion.roll(duration, steps, state);
        time = end;
    }
    (state, add(offset, scale(deviation.walk, t1 - t0)))
}

/// The true body point at `phi` of a unit under `deviation` with the offset `offset`.
fn true_point(unit: &Unit, deviation: &Deviation, phi: f64, offset: [f64; 3], radius: f64) -> [f64; 3] {
    let mut point = unit.point(phi);
    if let Some(m) = &deviation.turn {
        point = apply(m, point);
    }
    if offset == [0.0; 3] {
        return point;
    }
    let u = add(point, offset);
    scale(u, radius / dot(u, u).sqrt())
}

/// The true contact state at `phi` of a unit under `deviation` with the offset `offset`, the plane
/// coordinates `plane`.
fn true_state(
    unit: &Unit,
    deviation: &Deviation,
    phi: f64,
    offset: [f64; 3],
    plane: PlaneState<f64>,
    radius: f64,
) -> ContactState {
    let (u_o, v_o) = chart_coordinates(&true_point(unit, deviation, phi, offset, radius), radius);
    ContactState { u_o, v_o, u_a: plane.u_a, v_a: plane.v_a, psi: plane.psi }
}

/// The offset between the true contact point of `truth` and where a unit's commanded curve
/// (under `deviation`) starts.
fn start_offset(unit: &Unit, deviation: &Deviation, truth: &ContactState, radius: f64) -> [f64; 3] {
    let point = truth.body(radius);
    let commanded = true_point(unit, deviation, 0.0, [0.0; 3], radius);
    [0, 1, 2].map(|i| point[i] - commanded[i])
}

impl Deviation {
    /// The unit's draws (speed gain, heading, slip, in this order) with the random walk `walk`,
    /// and the heading drawn.
    fn drawn(unit: &Unit, d: &Disturbance, radius: f64, walk: [f64; 3], draws: &mut Draws) -> (Self, f64) {
        let gain = d.speed_gain * draws.normal();
        let heading = d.heading * draws.normal();
        let slip = d.slip * draws.normal();
        let normal = scale(unit.point(0.0), -1.0 / radius);
        let turn = (heading != 0.0).then(|| rotation(normal, heading));
        (Deviation { gain, turn, slip, walk }, heading)
    }
}

/// The standard normals of one run, in the fixed order the execution takes them.
struct Draws {
    rng: ChaCha8Rng,
}

impl Draws {
    fn new(seed: u64, run: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(run);
        Self { rng }
    }

    fn normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }
}

/// The measured state: the true one with the measurement noise.
fn measure(true_state: &ContactState, sigma: f64, radius: f64, draws: &mut Draws) -> ContactState {
    let mut e = [0.0; 5];
    for x in e.iter_mut() {
        *x = sigma * draws.normal();
    }
    ContactState {
        u_o: true_state.u_o + e[0],
        v_o: true_state.v_o + e[1],
        u_a: true_state.u_a + radius * e[2],
        v_a: true_state.v_a + radius * e[3],
        psi: true_state.psi + e[4],
    }
}

/// The units of a plan, with the stage and repetition of each.
fn units_of(plan: &CompositePlan) -> Vec<(Unit, usize, usize)> {
    let mut out = Vec::new();
    for (stage, motion) in plan.motions().iter().enumerate() {
        match motion {
            Motion::Geodesic(g) => out.push((Unit::Geodesic(*g), stage, 0)),
            Motion::Steps(step, n) => out.extend((0..*n).map(|k| (Unit::Step(*step), stage, k))),
        }
    }
    out
}

/// The units queued: `(unit, plan index, stage, repetition)`.
type Queue = std::collections::VecDeque<(Unit, usize, usize, usize)>;

/// The planner from `from` to the goal, timed: keeping the parking steps that remain where it can
/// (`remaining > 0`). A correction maneuver (after the first plan's steps, with `budget`, the
/// movement steps left) takes one parking step where one works: the last step of a correction
/// corrects the error the steps before it left, so more and smaller steps would not make it
/// smaller (its size goes as the cube root of that error, [`predicted_miss`]), only spend the
/// budget; and it keeps its parking stage only where it is worth making
/// ([`without_needless_parking`]). Otherwise (the first plan, or no single step works): the
/// fewest steps that work and the smallest curves: the parking stage's polar limit starts at the
/// contact points' polar angles plus twice the square root of the residual (a closed curve of
/// polar extent `g` turns `psi` by about `g^2`, its solid angle) and doubles up to `pi / 2`.
fn replan(
    request: &ExecutionRequest,
    from: ContactState,
    remaining: usize,
    budget: Option<usize>,
) -> (Result<CompositePlan, PlanError>, f64) {
    let clock = Instant::now();
    let ask = |n, max_polar_angle| plan_between(&BetweenRequest { start: from, n, max_polar_angle, ..request.plan });
    if remaining > 0 {
        if let Ok(p) = ask(Steps::Given(remaining), FRAC_PI_2) {
            return (Ok(p), clock.elapsed().as_secs_f64());
        }
    }
    let goal = request.plan.goal;
    let floor = from.polar_angle().max(goal.polar_angle());
    // At least 1e-6 rad, so that the doubling below reaches pi / 2 from a start and goal at the pole.
    let mut limit = (floor + 2.0 * between_residual(&from, &goal, request.plan.radius).sqrt()).clamp(1e-6, FRAC_PI_2);
    let one_step = budget.and_then(|_| ask(Steps::Given(1), FRAC_PI_2).ok());
    let found = one_step.map_or_else(
        || loop {
            let found = ask(Steps::Auto, limit);
            if found.is_ok() || limit >= FRAC_PI_2 {
                break found;
            }
            limit = (2.0 * limit).min(FRAC_PI_2);
        },
        Ok,
    );
    let found = match found {
        Err(PlanError::Infeasible { .. }) if budget.is_some() => geodesics_only(request, from),
        found => found,
    };
    (found.map(|p| without_needless_parking(p, request, budget)), clock.elapsed().as_secs_f64())
}

/// What the execution does not chase: differences within the tolerance, or within three standard
/// deviations of the measurement.
fn resolution(request: &ExecutionRequest) -> f64 {
    request.tolerance.max(3.0 * request.disturbance.measurement)
}

/// A correction that no parking stage makes (a turn too large for the little displacement with
/// it, which no step of the method has): the plan of the geodesics alone, from `from` to the pole
/// and on to the goal's contact point, the miss left as it is (its residual).
fn geodesics_only(request: &ExecutionRequest, from: ContactState) -> Result<CompositePlan, PlanError> {
    let (radius, goal) = (request.plan.radius, request.plan.goal);
    let at_pole = Geodesic::new(from.u_o, from.v_o, Way::ToPole, radius).map_or(from.plane(), |g| g.end(from.plane()).plane());
    let reached =
        Geodesic::new(goal.u_o, goal.v_o, Way::FromPole, radius).map_or(ContactState::at_pole(at_pole), |g| g.end(at_pole));
    let mut plan = plan_between(&BetweenRequest { start: from, goal: reached, max_polar_angle: FRAC_PI_2, ..request.plan })?;
    plan.request.goal = goal;
    plan.residual = between_residual(&reached, &goal, radius);
    Ok(plan)
}

/// Where a speed gain of standard deviation `speed_gain` ends a parking step, over the gain's
/// normal distribution: its curve continued beyond the pole, or cut short of it, by `4 pi |g|` in
/// `phi` (the midpoint rule on `|g| / sigma` in `[0, 6]`): `(weight, polar angles of the two
/// ends)` (a heading error turns the step about the pole, where it starts, so its end stays put).
fn step_ends(step: MovementStep, speed_gain: f64, radius: f64) -> impl Iterator<Item = (f64, [f64; 2])> {
    let pole = step.point(0.0);
    // The polar angle of the step's point at `phi`: the arc angle of its chord.
    let polar = move |phi: f64| {
        let p = step.point(phi);
        let chord = (0..3).map(|i| (p[i] - pole[i]).powi(2)).sum::<f64>().sqrt() / radius;
        2.0 * (0.5 * chord).min(1.0).asin()
    };
    const NODES: usize = 48;
    let width = 6.0 / NODES as f64;
    (0..NODES).map(move |k| {
        let t = width * (k as f64 + 0.5);
        let reach = 4.0 * PI * speed_gain * t;
        // Twice the standard normal density: |g| / sigma is half-normal.
        let weight = 2.0 * (-0.5 * t * t).exp() / (2.0 * PI).sqrt() * width;
        (weight, [polar(reach), polar(4.0 * PI - reach)])
    })
}

/// The mean miss a correction by the parking stage `parking` is predicted to leave (positions over
/// `R`): the slip and heading errors (both proportional to the motion, the plane error of a roll
/// of length `l` has independent components of standard deviations `slip l` and `heading l`, so
/// a mean length of `sqrt(slip^2 + heading^2) l / sqrt 2`) of its last step's own displacement
/// and of the geodesics back to the pole from where the speed gain ends that step
/// ([`step_ends`]; a geodesic rolls the plane by `R` times its arc angle). Near the goal the
/// second dominates: a step that moves the plane by `e` has a polar extent of about `e^(1/3)`,
/// so the miss left falls only as the cube root of the miss corrected, and below some miss a
/// correction leaves more than it removes.
fn predicted_miss(parking: &Plan, disturbance: &Disturbance, radius: f64) -> f64 {
    if parking.n == 0 {
        return 0.0;
    }
    let back: f64 = step_ends(parking.step, disturbance.speed_gain, radius).map(|(w, [a, b])| w * 0.5 * (a + b)).sum();
    let own = parking.request.target[0].hypot(parking.request.target[1]) / radius / parking.n as f64;
    disturbance.slip.hypot(disturbance.heading) / SQRT_2 * (own + back)
}

/// The moments `(E[Y], E[Y^2])` of `Y = -ln rho`, `rho` the factor by which a geodesic to the pole
/// shrinks the contact point's polar angle, or `None` without speed gain and heading error (every
/// geodesic ends at the pole). A geodesic from polar angle `x` (small) runs `(1 + g) x` in a
/// direction turned by `delta` and ends at `x |1 - (1 + g) e^(i delta)|`, about `x |(g, delta)|`
/// from the pole: with `g = sigma_g r cos t`, `delta = sigma_delta r sin t`, `r` Rayleigh and `t`
/// uniform, independent, `ln rho = ln r + A(t)`, `A = ln(sigma_g^2 cos^2 t + sigma_delta^2 sin^2
/// t) / 2`: `E[ln r] = (ln 2 - gamma) / 2`, `Var[ln r] = pi^2 / 24`, `E[A] = ln((sigma_g +
/// sigma_delta) / 2)`, and `E[A^2]` by the midpoint rule over `t` in `[0, pi / 2]`.
fn chase_moments(disturbance: &Disturbance) -> Option<(f64, f64)> {
    let (sg, sd) = (disturbance.speed_gain, disturbance.heading);
    if sg == 0.0 && sd == 0.0 {
        return None;
    }
    const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;
    let log_r = 0.5 * (2.0f64.ln() - EULER_GAMMA);
    let mean_a = (0.5 * (sg + sd)).ln();
    const NODES: usize = 512;
    let second_a = (0..NODES)
        .map(|k| {
            let t = FRAC_PI_2 * (k as f64 + 0.5) / NODES as f64;
            (0.5 * (sg * t.cos()).hypot(sd * t.sin()).powi(2).ln()).powi(2)
        })
        .sum::<f64>()
        / NODES as f64;
    let mean = -(log_r + mean_a);
    Some((mean, PI * PI / 24.0 + log_r * log_r + 2.0 * log_r * mean_a + second_a))
}

/// The expected number of geodesics to the pole that the execution runs from a contact point at
/// polar angle `polar` until one ends within the [`resolution`] of the pole (from where it plans
/// from the pole): each shrinks the polar angle by a factor `rho` ([`chase_moments`]), so the
/// count is the first passage of the random walk of `Y = -ln rho` over `L = ln(polar /
/// resolution)`, whose mean is `(L + E[overshoot]) / E[Y]` (Wald), the overshoot's mean `E[Y^2] /
/// (2 E[Y])` (the renewal theorem); at least one from beyond the resolution, none from within.
fn chase(polar: f64, request: &ExecutionRequest) -> f64 {
    let resolution = resolution(request);
    if polar <= resolution {
        return 0.0;
    }
    chase_moments(&request.disturbance)
        .map_or(1.0, |(mean, second)| ((polar / resolution).ln() / mean + second / (2.0 * mean * mean)).max(1.0))
}

/// The movement steps a plan is expected to take under the request's disturbance: each
/// repetition of its parking step and the geodesics that chase the pole from where the speed gain
/// ends it ([`step_ends`], [`chase`]), its geodesic to the pole with the ones that chase the pole
/// after it, and its geodesic from the pole.
fn expected_steps(plan: &CompositePlan, request: &ExecutionRequest) -> f64 {
    let radius = request.plan.radius;
    plan.motions()
        .iter()
        .map(|motion| match motion {
            Motion::Geodesic(g) if g.way == Way::ToPole => chase(g.polar_angle(), request).max(1.0),
            Motion::Geodesic(_) => 1.0,
            Motion::Steps(step, n) => {
                let after: f64 = step_ends(*step, request.disturbance.speed_gain, radius)
                    .map(|(w, [a, b])| w * 0.5 * (chase(a, request) + chase(b, request)))
                    .sum();
                *n as f64 * (1.0 + after)
            }
        })
        .sum()
}

/// Optimal stopping of the corrections: the expected final miss of going on optimally when each
/// correction leaves a miss of mean `miss`, modelled as the length of a plane error with
/// independent Gaussian components (Rayleigh distributed, of scale `s = miss / sqrt(pi / 2)`),
/// and `corrections` more may be made. A correction is worth making only where the current miss
/// exceeds it. With `C_0 = infinity`, `C_k = E[min(X, C_(k-1))] = s sqrt(pi / 2) erf(C_(k-1) /
/// (s sqrt 2))` for `X` of that distribution (the house-selling recursion): `C_1` is the mean,
/// and `C_k` falls as `s sqrt(3 / k)` for large `k`, so that the execution keeps correcting
/// while many steps are left, for the chance of a smaller miss, and stops at a good one as they
/// run out. Infinite for `corrections = 0` (no room); 0 for a miss of 0.
fn stopping_threshold(miss: f64, corrections: usize) -> f64 {
    if corrections == 0 {
        return f64::INFINITY;
    }
    if miss <= 0.0 {
        return 0.0;
    }
    let mean = FRAC_PI_2.sqrt();
    let scale = miss / mean;
    // Beyond 10^4 corrections C_k is below 2 % of the scale and changes by less than 1e-6 of it.
    (0..corrections.min(10_000)).fold(f64::INFINITY, |c, _| scale * mean * libm::erf(c / (scale * SQRT_2)))
}

/// The plan without its parking stage where the correction it makes is not worth making: its
/// target (over `R`) and `psi_des` within the execution's resolution, or, for a correction with
/// `budget` movement steps left, within the [`stopping_threshold`] of its [`predicted_miss`] with
/// as many corrections left as the budget holds of what this plan is expected to take
/// ([`expected_steps`]: its units and the geodesics that chase the pole after its parking step):
/// none, and it is not made. The residual then bounds the miss by them.
fn without_needless_parking(mut plan: CompositePlan, request: &ExecutionRequest, budget: Option<usize>) -> CompositePlan {
    if let Some(p) = plan.parking {
        let radius = request.plan.radius;
        let size = (p.request.target[0].hypot(p.request.target[1]) / radius).max(wrap_angle(p.request.psi).abs());
        let mut threshold = resolution(request);
        if let Some(budget) = budget {
            let corrections = (budget as f64 / expected_steps(&plan, request)).floor() as usize;
            threshold = threshold.max(stopping_threshold(predicted_miss(&p, &request.disturbance, radius), corrections));
        }
        if size <= threshold {
            plan.parking = None;
            plan.residual = plan.residual.max(size);
        }
    }
    plan
}

fn steps_left(queue: &Queue, skip: usize) -> usize {
    queue.iter().skip(skip).filter(|(u, ..)| matches!(u, Unit::Step(_))).count()
}

/// Executes `request` as the run `run` of its seed's streams. The first plan is made from the
/// (measured) start; its failure is the error returned.
pub fn execute(request: &ExecutionRequest, run: u64) -> Result<Execution, PlanError> {
    validate(request)?;
    let (radius, goal) = (request.plan.radius, request.plan.goal);
    let d = request.disturbance;
    let mut draws = Draws::new(d.seed, run);
    let start = request.plan.start;
    let mut truth = start;
    let mut time = 0.0;
    let mut out = Execution {
        samples: vec![Sample { time, unit: 0, phi: 0.0, state: truth, noise: [0.0; 3] }],
        measurements: Vec::new(),
        plans: Vec::new(),
        units: Vec::new(),
        steps: 0,
        final_error: [0.0; 5],
        stop: Stop::PlanDone,
    };
    let measured = measure(&truth, d.measurement, radius, &mut draws);
    out.measurements.push((time, measured));
    let (first, seconds) = replan(request, measured, 0, None);
    let first = first?;
    out.plans.push(PlanRecord { time, plan: first, seconds });
    let mut queue: Queue = units_of(&first).into_iter().map(|(u, s, k)| (u, 0, s, k)).collect();
    let max_steps = request.max_steps.unwrap_or(expected_steps(&first, request).ceil() as usize + EXTRA_STEPS);
    let dt = 1.0 / request.rate;
    let mut walk = [0.0; 3];
    // Where the commanded curve of the next unit starts differs from the true contact point by
    // the measurement's error (and, open loop, by what the disturbances did).
    let mut believed = measured;
    let stop = loop {
        if request.feedback != Feedback::None && between_residual(&believed, &goal, radius) <= request.tolerance {
            break Stop::Tolerance;
        }
        let Some((unit, plan, stage, repetition)) = queue.pop_front() else {
            if request.feedback == Feedback::None {
                break Stop::PlanDone;
            }
            break Stop::Settled; // a plan of no stages: no correction worth making
        };
        let (deviation, heading) = Deviation::drawn(&unit, &d, radius, walk, &mut draws);
        let (gain, slip) = (deviation.gain, deviation.slip);
        let mut offset = start_offset(&unit, &deviation, &truth, radius);
        let index = out.units.len();
        out.units.push(UnitRecord { plan, stage, repetition, start_time: time, speed_gain: gain, heading, slip });
        let duration = unit.length() / PHI_RATE;
        let ticks = (duration / dt - 1e-9).ceil().max(1.0) as usize;
        let mut plane = truth.plane();
        for k in 0..ticks {
            let (t0, t1) = (k as f64 * dt, if k + 1 == ticks { duration } else { (k + 1) as f64 * dt });
            for w in walk.iter_mut() {
                *w += d.noise * radius * draws.normal();
            }
            let deviation = Deviation { walk, ..deviation };
            let (next, moved) = advance(&unit, &deviation, radius, (t0, t1), plane, offset);
            plane = next;
            offset = moved;
            let phi = PHI_RATE * (1.0 + gain).max(0.0) * t1;
            truth = true_state(&unit, &deviation, phi, offset, plane, radius);
            out.samples.push(Sample { time: time + t1, unit: index, phi, state: truth, noise: walk });
            if request.feedback == Feedback::Rate && k + 1 < ticks {
                // Replan from the state predicted at the unit's end: the commanded rest of the
                // unit from the measured state (the measured contact point's offset kept).
                let seen = measure(&truth, d.measurement, radius, &mut draws);
                out.measurements.push((time + t1, seen));
                let still = Deviation { gain: 0.0, turn: None, slip: 0.0, walk: [0.0; 3] };
                let phi_cmd = PHI_RATE * t1;
                let on_curve = unit.point(phi_cmd);
                let seen_point = seen.body(radius);
                let gap = [0, 1, 2].map(|i| seen_point[i] - on_curve[i]);
                let (end_plane, end_gap) = advance(&unit, &still, radius, (t1, duration), seen.plane(), gap);
                let predicted = true_state(&unit, &still, unit.length(), end_gap, end_plane, radius);
                if between_residual(&predicted, &goal, radius) <= request.tolerance {
                    queue.clear(); // the unit's end is the goal: nothing after it
                    continue;
                }
                let budget = max_steps.saturating_sub(out.steps + 1);
                let (found, seconds) = replan(request, predicted, steps_left(&queue, 0), Some(budget));
                if let Ok(p) = found {
                    let index = out.plans.len();
                    out.plans.push(PlanRecord { time: time + t1, plan: p, seconds });
                    queue = units_of(&p).into_iter().map(|(u, s, k)| (u, index, s, k)).collect();
                }
            }
        }
        time += duration;
        out.steps += 1;
        believed = measure(&truth, d.measurement, radius, &mut draws);
        out.measurements.push((time, believed));
        // Work left: open loop, units of its plan; the feedback modes, a miss beyond the tolerance.
        let closed = request.feedback != Feedback::None;
        let unfinished = if closed { between_residual(&believed, &goal, radius) > request.tolerance } else { !queue.is_empty() };
        if unfinished && out.steps == max_steps {
            break Stop::MaxSteps;
        }
        if unfinished && closed {
            let mut from = believed;
            if from.polar_angle() <= resolution(request) {
                (from.u_o, from.v_o) = (0.0, 0.0);
            }
            let (found, seconds) = replan(request, from, steps_left(&queue, 0), Some(max_steps - out.steps));
            match found {
                Ok(p) => {
                    let index = out.plans.len();
                    out.plans.push(PlanRecord { time, plan: p, seconds });
                    queue = units_of(&p).into_iter().map(|(u, s, k)| (u, index, s, k)).collect();
                }
                Err(e) => break Stop::ReplanFailed(e.to_string()),
            }
        }
    };
    out.stop = stop;
    let e = [truth.u_o - goal.u_o, truth.v_o - goal.v_o, truth.u_a - goal.u_a, truth.v_a - goal.v_a, truth.psi - goal.psi];
    out.final_error = [e[0], e[1], e[2], e[3], wrap_angle(e[4])];
    Ok(out)
}

/// What a Monte Carlo run keeps of its execution.
#[derive(Clone, Debug)]
pub struct RunSummary {
    /// The true state minus the goal at the end.
    pub final_error: [f64; 5],
    /// Why it stopped.
    pub stop: Stop,
    /// Movement steps run.
    pub steps: usize,
    /// Plans made.
    pub plans: usize,
    /// The wall-clock time of all its planning, seconds.
    pub planning_seconds: f64,
    /// The simulated time.
    pub duration: f64,
}

/// `runs` executions of `request`, run `k` on stream `k` of the seed, in parallel; the first
/// plan's failure (the same in every run without measurement noise) is each run's own error.
pub fn monte_carlo(request: &ExecutionRequest, runs: usize) -> Vec<Result<RunSummary, PlanError>> {
    (0..runs as u64)
        .into_par_iter()
        .map(|run| {
            execute(request, run).map(|e| RunSummary {
                final_error: e.final_error,
                stop: e.stop.clone(),
                steps: e.steps,
                plans: e.plans.len(),
                planning_seconds: e.plans.iter().map(|p| p.seconds).sum(),
                duration: e.samples.last().map_or(0.0, |s| s.time),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::families::Method;

    fn request(start: ContactState, disturbance: Disturbance, feedback: Feedback) -> ExecutionRequest {
        let goal = ContactState { u_o: 0.0, v_o: 0.0, u_a: 0.2, v_a: 0.3, psi: PI / 6.0 };
        ExecutionRequest {
            plan: BetweenRequest { method: Method::Viviani, radius: 0.2, n: Steps::Auto, start, goal, max_polar_angle: PI / 2.0 },
            disturbance,
            feedback,
            rate: 100.0,
            tolerance: 1e-6,
            max_steps: None,
        }
    }

    fn off_pole() -> ContactState {
        ContactState { u_o: 0.3, v_o: -0.2, u_a: -0.1, v_a: 0.05, psi: 0.4 }
    }

    fn miss(e: &[f64; 5]) -> f64 {
        e.iter().fold(0.0, |m, x| m.max(x.abs()))
    }

    #[test]
    fn without_disturbance_every_mode_reaches_the_goal() {
        for feedback in [Feedback::None, Feedback::Step, Feedback::Rate] {
            let run = execute(&request(off_pole(), Disturbance::none(), feedback), 0).unwrap();
            assert!(miss(&run.final_error) < 1e-8, "{feedback:?}: {:?} ({:?})", run.final_error, run.stop);
            assert_eq!(run.units.len(), units_of(&run.plans[0].plan).len(), "{feedback:?}");
            assert_eq!(run.steps, run.units.len(), "{feedback:?}");
        }
    }

    #[test]
    fn the_draws_come_from_the_seed_and_the_run() {
        let d = Disturbance { speed_gain: 0.05, heading: 0.02, slip: 0.02, noise: 0.01, measurement: 1e-4, seed: 7 };
        let r = request(off_pole(), d, Feedback::Step);
        let (a, b) = (execute(&r, 3).unwrap(), execute(&r, 3).unwrap());
        assert_eq!(a.final_error, b.final_error);
        assert_ne!(a.final_error, execute(&r, 4).unwrap().final_error);
        let other = ExecutionRequest { disturbance: Disturbance { seed: 8, ..d }, ..r };
        assert_ne!(a.final_error, execute(&other, 3).unwrap().final_error);
        let many = monte_carlo(&r, 5);
        assert_eq!(many[3].as_ref().unwrap().final_error, a.final_error);
    }

    #[test]
    fn a_heading_error_turns_a_step_from_the_pole_by_the_drawn_angle() {
        let pole = ContactState { u_o: 0.0, v_o: 0.0, u_a: 0.0, v_a: 0.0, psi: 0.2 };
        let plain = execute(&request(pole, Disturbance::none(), Feedback::None), 0).unwrap();
        let heading = Disturbance { heading: 0.05, seed: 11, ..Disturbance::none() };
        let turned = execute(&request(pole, heading, Feedback::None), 0).unwrap();
        let end = |e: &Execution| e.samples.iter().rev().find(|s| s.unit == 0).unwrap().state;
        let delta = turned.units[0].heading;
        assert!(delta != 0.0);
        let (p, q) = (end(&plain), end(&turned));
        let (s, c) = delta.sin_cos();
        let rotated = [c * p.u_a - s * p.v_a, s * p.u_a + c * p.v_a];
        assert!((rotated[0] - q.u_a).abs() < 1e-12 && (rotated[1] - q.v_a).abs() < 1e-12, "{rotated:?} vs {q:?}");
        assert!((p.psi - q.psi).abs() < 1e-12);
    }

    /// One unit rolled under drawn disturbances from the true state `from` (no noise, so in one
    /// go), as `execute` rolls it: the true state at its end.
    fn rolled(unit: &Unit, from: &ContactState, draws: &mut Draws, d: &Disturbance) -> ContactState {
        let (deviation, _) = Deviation::drawn(unit, d, 0.2, [0.0; 3], draws);
        let duration = unit.length() / PHI_RATE;
        let offset = start_offset(unit, &deviation, from, 0.2);
        let (plane, offset) = advance(unit, &deviation, 0.2, (0.0, duration), from.plane(), offset);
        true_state(unit, &deviation, PHI_RATE * (1.0 + deviation.gain).max(0.0) * duration, offset, plane, 0.2)
    }

    #[test]
    fn a_correction_leaves_about_the_predicted_miss() {
        // One parking step that corrects a miss, then the geodesics back to the pole from where
        // the step truly ended; the mean miss left over 400 draws against the predicted mean.
        let goal = ContactState { u_o: 0.0, v_o: 0.0, u_a: 0.2, v_a: 0.3, psi: PI / 6.0 };
        let d = Disturbance { speed_gain: 0.05, heading: 0.02, slip: 0.02, noise: 0.0, measurement: 0.0, seed: 5 };
        for miss in [3e-4, 3e-3, 3e-2] {
            let start =
                ContactState { u_a: goal.u_a + 0.2 * miss * 0.6, v_a: goal.v_a - 0.2 * miss * 0.8, psi: goal.psi - miss, ..goal };
            let between = BetweenRequest { start, n: Steps::Given(1), ..request(start, d, Feedback::Step).plan };
            let parking = plan_between(&between).unwrap().parking.unwrap();
            let predicted = predicted_miss(&parking, &d, 0.2);
            let runs = 400;
            let mut draws = Draws::new(d.seed, 0);
            let mut sum = 0.0;
            for _ in 0..runs {
                let stepped = rolled(&Unit::Step(parking.step), &start, &mut draws, &d);
                // Back to the pole, and again from where the speed gain ends each geodesic.
                let mut end = stepped;
                while let Some(back) = plan_between(&BetweenRequest { start: end, ..between }).unwrap().first {
                    end = rolled(&Unit::Geodesic(back), &end, &mut draws, &d);
                }
                sum += (end.u_a - goal.u_a).hypot(end.v_a - goal.v_a) / 0.2;
            }
            let mean = sum / runs as f64;
            assert!((mean / predicted - 1.0).abs() < 0.15, "miss {miss:e}: predicted {predicted:e}, observed {mean:e}");
        }
    }

    #[test]
    fn the_chase_moments_are_the_closed_forms_of_a_half_normal_and_a_rayleigh_factor() {
        // A gain alone: rho = |g|, E[-ln |Z|] = (gamma + ln 2) / 2, Var[ln |Z|] = pi^2 / 8; equal
        // deviations: rho = sigma r, E[-ln r] = (gamma - ln 2) / 2, Var[ln r] = pi^2 / 24.
        let gamma = 0.577_215_664_901_532_9;
        let d = |speed_gain, heading| Disturbance { speed_gain, heading, ..Disturbance::none() };
        assert_eq!(chase_moments(&Disturbance::none()), None);
        for (disturbance, mean, variance) in [
            (d(0.05, 0.0), -(0.05f64).ln() + 0.5 * (gamma + 2.0f64.ln()), PI * PI / 8.0),
            (d(0.0, 0.02), -(0.02f64).ln() + 0.5 * (gamma + 2.0f64.ln()), PI * PI / 8.0),
            (d(0.03, 0.03), -(0.03f64).ln() + 0.5 * (gamma - 2.0f64.ln()), PI * PI / 24.0),
        ] {
            let (m, second) = chase_moments(&disturbance).unwrap();
            assert!((m - mean).abs() < 1e-9, "{disturbance:?}: {m} against {mean}");
            // The midpoint rule meets a logarithmic singularity of A where one deviation is 0: 1e-3
            // of a step in the chase's mean (second / (2 mean^2)) at most.
            let bound = if disturbance.speed_gain == disturbance.heading { 1e-9 } else { 2e-2 };
            assert!((second - m * m - variance).abs() < bound, "{disturbance:?}: {} against {variance}", second - m * m);
        }
    }

    #[test]
    fn a_parking_step_and_its_chase_of_the_pole_take_the_expected_steps() {
        // One parking step from the pole, then geodesics to the pole from where each arrival ended,
        // until one ends within the resolution: the mean count over 300 draws of the true system
        // against the expected steps of the plan of that step.
        let goal = ContactState { u_o: 0.0, v_o: 0.0, u_a: 0.2, v_a: 0.3, psi: PI / 6.0 };
        let d = Disturbance { speed_gain: 0.05, heading: 0.02, slip: 0.02, noise: 0.0, measurement: 0.0, seed: 9 };
        for miss in [1e-3, 3e-2, 0.5] {
            let start = ContactState { u_a: goal.u_a - 0.2 * miss, psi: goal.psi + miss, ..goal };
            let r = request(start, d, Feedback::Step);
            let plan = plan_between(&BetweenRequest { start, n: Steps::Given(1), ..r.plan }).unwrap();
            let step = plan.parking.unwrap().step;
            assert!(plan.first.is_none() && plan.last.is_none());
            let quiet = request(start, Disturbance::none(), Feedback::Step);
            assert_eq!(expected_steps(&plan, &quiet), 1.0, "without disturbance a plan takes its units");
            let expected = expected_steps(&plan, &r);
            let runs = 300;
            let mut draws = Draws::new(d.seed, 0);
            let mut count = 0;
            for _ in 0..runs {
                let mut end = rolled(&Unit::Step(step), &start, &mut draws, &d);
                count += 1;
                while end.polar_angle() > resolution(&r) {
                    let back = Geodesic::new(end.u_o, end.v_o, Way::ToPole, 0.2).unwrap();
                    end = rolled(&Unit::Geodesic(back), &end, &mut draws, &d);
                    count += 1;
                }
            }
            let mean = count as f64 / runs as f64;
            assert!(expected > 3.0, "{expected}");
            assert!((mean - expected).abs() < 0.25, "miss {miss:e}: expected {expected}, observed {mean}");
        }
    }

    #[test]
    fn the_stopping_threshold_is_the_expected_final_miss_of_stopping_optimally() {
        // By quadrature of the Rayleigh density of mean 1: C_k = integral of min(x, C_(k-1)) f(x).
        let scale = 1.0 / FRAC_PI_2.sqrt();
        let expected_min = |c: f64| {
            let (nodes, top) = (200_000, 12.0 * scale);
            let h = top / nodes as f64;
            (0..nodes)
                .map(|k| {
                    let x = h * (k as f64 + 0.5);
                    x.min(c) * x / (scale * scale) * (-0.5 * (x / scale).powi(2)).exp() * h
                })
                .sum::<f64>()
        };
        assert_eq!(stopping_threshold(1.0, 0), f64::INFINITY);
        assert_eq!(stopping_threshold(0.0, 3), 0.0);
        let mut c = f64::INFINITY;
        for k in 1..=6 {
            c = expected_min(c);
            let got = stopping_threshold(1.0, k);
            assert!((got - c).abs() < 1e-6, "k = {k}: {got} against {c}");
            assert!((stopping_threshold(3e-4, k) - 3e-4 * got).abs() < 1e-15, "it scales with the miss");
        }
        assert!((stopping_threshold(1.0, 1) - 1.0).abs() < 1e-12, "C_1 is the mean");
        let far = stopping_threshold(1.0, 10_000);
        assert!((far / (scale * (3.0f64 / 10_000.0).sqrt()) - 1.0).abs() < 0.05, "{far}");
    }

    #[test]
    fn a_correction_no_parking_stage_makes_rolls_back_to_the_pole() {
        // Met in a run: after a step's overshoot, a miss of 1.9e-4 rad in psi with 7e-6 R of
        // displacement, which no Viviani step (up to n = 256) makes.
        let from = ContactState {
            u_o: 0.1776120919107599,
            v_o: -0.03861593054631317,
            u_a: 0.1653719566957644,
            v_a: 0.3110336428927122,
            psi: 0.5203513220083243,
        };
        let d = Disturbance { speed_gain: 0.05, heading: 0.02, slip: 0.02, noise: 0.0, measurement: 0.0, seed: 1 };
        let r = request(from, d, Feedback::Step);
        assert!(matches!(plan_between(&r.plan), Err(PlanError::Infeasible { .. })));
        assert!(matches!(replan(&r, from, 0, None).0, Err(PlanError::Infeasible { .. })), "the first plan fails as asked");
        let plan = replan(&r, from, 0, Some(40)).0.unwrap();
        assert!(plan.parking.is_none() && plan.last.is_none());
        let back = plan.first.unwrap();
        assert!((back.polar_angle() - from.polar_angle()).abs() < 1e-15);
        // The miss left: the geodesic's end (closed form) against the goal.
        let end = back.end(from.plane());
        assert_eq!(plan.residual, between_residual(&end, &r.plan.goal, 0.2));
        assert!(plan.residual < 2e-4, "{}", plan.residual);
        assert_eq!(plan.request.goal.psi, r.plan.goal.psi);
    }

    #[test]
    fn invalid_arguments_are_named() {
        let base = request(off_pole(), Disturbance::none(), Feedback::Step);
        for (r, name) in [
            (ExecutionRequest { rate: 0.0, ..base }, "rate"),
            (ExecutionRequest { rate: MAX_RATE * 1.5, ..base }, "rate"),
            (ExecutionRequest { tolerance: f64::NAN, ..base }, "tolerance"),
            (ExecutionRequest { max_steps: Some(0), ..base }, "max_steps"),
            (ExecutionRequest { disturbance: Disturbance { slip: -1.0, ..Disturbance::none() }, ..base }, "slip"),
        ] {
            match execute(&r, 0) {
                Err(PlanError::InvalidArgument { name: got, .. }) => assert_eq!(got, name),
                other => panic!("{other:?}"),
            }
        }
    }
}
