//! Fixed-step RK4 integration of (40)-(42) along a body curve: the `phi` grid, the RK4 step taken
//! as an increment from `psi = 0`, Richardson and Romberg extrapolation over coarser subsets of the
//! grid, step tables of increments computed on SIMD lanes, and the one run-time dispatch that picks
//! the lane code the processor runs best.

use crate::kinematics::{contact_rates, BodyCurve, ContactRates, HalfAngle, PlaneState, Turn};
use crate::numbers::{each_lane, Lanes, Real};
use std::sync::OnceLock;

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
    /// The grid of `steps >= 1` equal steps over `[start, start + length]`.
    pub fn new(start: f64, length: f64, steps: usize) -> Self {
        assert!(steps >= 1, "an RK4 grid needs at least one step");
        let step = length / steps as f64;
        let angles = (0..=2 * steps).map(|i| HalfAngle::new(start + 0.5 * step * i as f64)).collect();
        Self { start, step, angles }
    }

    /// The number of RK4 steps.
    pub fn steps(&self) -> usize {
        (self.angles.len() - 1) / 2
    }

    /// The length of one step in `phi`.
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

/// The state of one RK4 integration: the plane state and the rotation by its `psi`.
#[derive(Clone, Copy, Debug)]
pub struct Rk4<T> {
    /// The plane state reached so far.
    pub state: PlaneState<T>,
    turn: Turn<T>,
}

/// What one RK4 step does from `psi = 0`. Since (40)-(42)'s right-hand side depends on the state
/// only through the rotation `R_z(-psi)`, and `psi`'s own rate not at all, the same step from any
/// state moves the contact point by `R_z(-psi)` times this displacement and turns `psi` by `dpsi`.
#[derive(Clone, Copy, Debug)]
pub struct Increment<T> {
    /// The step's plane displacement, seen from `psi = 0`.
    pub displacement: [T; 2],
    /// The step's change of `psi`.
    pub dpsi: T,
    /// The rotation by `dpsi`.
    pub turn: Turn<T>,
}

impl<T: Real> Increment<T> {
    /// The classical RK4 step of length `h` from the rates at its start, midpoint and end, taken
    /// from `psi = 0`. Stages 2 and 3 share the midpoint's rates; their rotations are small turns,
    /// `psi_2 = k_1 h/2`, `psi_3 = k_2 h/2`, `psi_4 = k_2 h` (twice `psi_3`'s turn).
    #[inline(always)]
    pub fn rk4(start: &ContactRates<T>, mid: &ContactRates<T>, end: &ContactRates<T>, h: f64) -> Self {
        let half = 0.5 * h;
        let t2 = Turn::small(start.psi * half);
        let t3 = Turn::small(mid.psi * half);
        let v2 = t2.apply(&mid.plane);
        let v3 = t3.apply(&mid.plane);
        let v4 = t3.apply(&t3.apply(&end.plane));
        let v1 = start.plane;
        let sixth = h / 6.0;
        let dpsi = (start.psi + mid.psi * 4.0 + end.psi) * sixth;
        Self {
            displacement: [(v1[0] + (v2[0] + v3[0]) * 2.0 + v4[0]) * sixth, (v1[1] + (v2[1] + v3[1]) * 2.0 + v4[1]) * sixth],
            dpsi,
            turn: Turn::small(dpsi),
        }
    }
}

impl<T: Real> Rk4<T> {
    /// An integration that starts at `state`.
    pub fn new(state: PlaneState<T>) -> Self {
        Self { state, turn: Turn::of(state.psi) }
    }

    /// Takes a step given by its increment from `psi = 0`.
    #[inline(always)]
    pub fn take(&mut self, step: &Increment<T>) {
        let [du, dv] = self.turn.apply(&step.displacement);
        self.state.u_a += du;
        self.state.v_a += dv;
        self.state.psi += step.dpsi;
        self.turn = self.turn.then(step.turn);
    }

    /// One classical RK4 step of length `h` from the rates at its start, midpoint and end.
    #[inline(always)]
    pub fn advance(&mut self, start: &ContactRates<T>, mid: &ContactRates<T>, end: &ContactRates<T>, h: f64) {
        self.take(&Increment::rk4(start, mid, end, h));
    }
}

/// Integrates (40)-(42) along `curve` over `grid` by classical RK4, starting from `start`.
///
/// `observe(i, state)` is called at every node `i` from 0 to `grid.steps()`. Each step evaluates
/// the curve at its midpoint and its end only (see [`Rk4::advance`]).
#[inline(always)]
pub fn roll<T: Real, C: BodyCurve<T>>(
    curve: &C,
    grid: &PhiGrid,
    radius: f64,
    start: PlaneState<T>,
    mut observe: impl FnMut(usize, &PlaneState<T>),
) -> PlaneState<T> {
    let h = grid.step;
    let rates = CurveRates { curve, grid, radius };
    let rates_at = |j: usize| rates.at(j);
    let mut rk = Rk4::new(start);
    let mut k_start = rates_at(0);
    observe(0, &rk.state);
    for i in 0..grid.steps() {
        let k_mid = rates_at(2 * i + 1);
        let k_end = rates_at(2 * i + 2);
        rk.advance(&k_start, &k_mid, &k_end, h);
        k_start = k_end;
        observe(i + 1, &rk.state);
    }
    rk.state
}

/// Two RK4 integrations of the same curve, one with the grid's steps and one with half as many,
/// for Richardson extrapolation: RK4's error is `C h^4 + O(h^5)`, so
/// `(16 fine - coarse) / 15` cancels the `h^4` term. The coarse integration's nodes and midpoints
/// are nodes of the fine one, so it costs no curve evaluations of its own.
#[derive(Clone, Copy, Debug)]
pub struct RollPair<T> {
    /// The integration with the grid's steps.
    pub fine: Rk4<T>,
    /// The integration with half as many steps.
    pub coarse: Rk4<T>,
}

impl<T: Real> RollPair<T> {
    /// Both integrations at `start`.
    pub fn new(start: PlaneState<T>) -> Self {
        let rk = Rk4::new(start);
        Self { fine: rk, coarse: rk }
    }

    /// The extrapolated state `(16 fine - coarse) / 15`.
    pub fn extrapolate(&self) -> PlaneState<T> {
        let (f, c) = (self.fine.state, self.coarse.state);
        let x = |f: T, c: T| f + (f - c) * (1.0 / 15.0);
        PlaneState { u_a: x(f.u_a, c.u_a), v_a: x(f.v_a, c.v_a), psi: x(f.psi, c.psi) }
    }
}

/// The rates (40)-(42) along a curve at the half-step points of a grid (node `j / 2`, or a
/// midpoint for odd `j`). A struct with an always-inlined method rather than a closure, so that
/// it is compiled with the target features of the kernel that calls it.
struct CurveRates<'a, C> {
    curve: &'a C,
    grid: &'a PhiGrid,
    radius: f64,
}

impl<C> CurveRates<'_, C> {
    #[inline(always)]
    fn at<T: Real>(&self, j: usize) -> ContactRates<T>
    where
        C: BodyCurve<T>,
    {
        contact_rates(&self.curve.at(&self.grid.angles[j].lift()), self.radius)
    }
}

/// The fine and coarse RK4 steps of a [`RollPair`] over the grid's steps along the curve.
#[inline(always)]
fn advance_pair<T: Real, C: BodyCurve<T>>(rates: &CurveRates<'_, C>, pair: RollPair<T>) -> RollPair<T> {
    let (steps, h) = (rates.grid.steps(), rates.grid.step);
    assert!(steps % 2 == 0, "Richardson extrapolation needs an even number of RK4 steps");
    let mut pair = pair;
    let mut k_start = rates.at(0);
    for i in (0..steps).step_by(2) {
        let k_mid1 = rates.at(2 * i + 1);
        let k_node = rates.at(2 * i + 2);
        let k_mid2 = rates.at(2 * i + 3);
        let k_end = rates.at(2 * i + 4);
        pair.fine.advance(&k_start, &k_mid1, &k_node, h);
        pair.fine.advance(&k_node, &k_mid2, &k_end, h);
        pair.coarse.advance(&k_start, &k_node, &k_end, 2.0 * h);
        k_start = k_end;
    }
    pair
}

/// [`roll`] on `grid` and on a grid of half as many steps at once, continuing `pair`. The grid's
/// step count must be even.
#[inline(always)]
pub fn roll_pair<T: Real, C: BodyCurve<T>>(curve: &C, grid: &PhiGrid, radius: f64, pair: RollPair<T>) -> RollPair<T> {
    advance_pair(&CurveRates { curve, grid, radius }, pair)
}

/// The RK4 steps of a [`RollPair`] along one curve, for a curve that is integrated more than once
/// (the `n` steps of a maneuver trace one curve): the increments from `psi = 0` of every fine step
/// and of every coarse step. The rates (40)-(42) at the grid's points are independent of each
/// other, so they are evaluated `L` at a time on [`Lanes`] (see `SmoothPiece::step_table` in
/// `curves` for the lane count the processor runs best).
///
/// `levels` integrations are tabled: RK4 with the grid's steps, half as many, and so on (2 for a
/// [`RollPair`]); all of their points are points of the grid.
#[inline(always)]
pub fn step_table<const L: usize, C: BodyCurve<Lanes<L>>>(curve: &C, grid: &PhiGrid, radius: f64, levels: usize) -> StepTable {
    let points = grid.angles.len();
    let steps = grid.steps();
    assert!(levels >= 1 && steps.is_multiple_of(1 << (levels - 1)), "each level needs a whole number of RK4 steps");
    // Written into a vector sized up front: a `push` per lane (a possible reallocation) would
    // make the compiler compute the rates lane by lane instead of on the whole vector.
    let blank = ContactRates { plane: [0.0; 2], psi: 0.0 };
    let mut rates = vec![blank; points.div_ceil(L) * L];
    for (block, out) in rates.chunks_exact_mut(L).enumerate() {
        let first = block * L;
        let angle = |k: usize| grid.angles[(first + k).min(points - 1)];
        let lanes = HalfAngle { sin: Lanes::from_fn(|k| angle(k).sin), cos: Lanes::from_fn(|k| angle(k).cos) };
        let r = contact_rates(&curve.at(&lanes), radius);
        each_lane::<L>(|k| out[k] = ContactRates { plane: [r.plane[0].0[k], r.plane[1].0[k]], psi: r.psi.0[k] });
    }
    let h = grid.step;
    // The steps are independent of each other too: their increments are computed L at a time.
    let mut tabled = Vec::with_capacity(levels);
    for k in 0..levels {
        // (A loop, not `map`: a closure would not inherit the caller's target features.)
        tabled.push(increments::<L>(&rates, steps >> k, 2 << k, h * (1 << k) as f64));
    }
    StepTable { levels: tabled }
}

/// The increments of `count` RK4 steps of length `h` whose start, midpoint and end rates are
/// `rates[stride i]`, `rates[stride i + stride / 2]`, `rates[stride (i + 1)]`, `L` steps at a time.
/// (A function rather than a closure: a closure would not inherit the caller's target features.)
#[inline(always)]
fn increments<const L: usize>(rates: &[ContactRates<f64>], count: usize, stride: usize, h: f64) -> Vec<Increment<f64>> {
    let blank = Increment { displacement: [0.0; 2], dpsi: 0.0, turn: Turn { cos: 1.0, sin: 0.0 } };
    let mut out = vec![blank; count.div_ceil(L) * L];
    for (block, out) in out.chunks_exact_mut(L).enumerate() {
        let first = block * L;
        let start = gather::<L>(rates, first, count, stride, 0);
        let mid = gather::<L>(rates, first, count, stride, stride / 2);
        let end = gather::<L>(rates, first, count, stride, stride);
        let inc = Increment::rk4(&start, &mid, &end, h);
        each_lane::<L>(|k| {
            out[k] = Increment {
                displacement: [inc.displacement[0].0[k], inc.displacement[1].0[k]],
                dpsi: inc.dpsi.0[k],
                turn: Turn { cos: inc.turn.cos.0[k], sin: inc.turn.sin.0[k] },
            }
        });
    }
    out.truncate(count);
    out
}

/// `rates[stride step + offset]` for the `L` steps from `first` (the last repeated past `count`).
#[inline(always)]
fn gather<const L: usize>(
    rates: &[ContactRates<f64>],
    first: usize,
    count: usize,
    stride: usize,
    offset: usize,
) -> ContactRates<Lanes<L>> {
    let rate = |k: usize| &rates[stride * (first + k).min(count - 1) + offset];
    ContactRates {
        plane: [Lanes::from_fn(|k| rate(k).plane[0]), Lanes::from_fn(|k| rate(k).plane[1])],
        psi: Lanes::from_fn(|k| rate(k).psi),
    }
}

/// The fine and coarse RK4 steps along one curve; see [`step_table`].
#[derive(Clone, Debug)]
pub struct StepTable {
    /// `levels[k]`: the increments of RK4 with `steps / 2^k` steps.
    levels: Vec<Vec<Increment<f64>>>,
}

impl StepTable {
    /// The number of steps of the finest level.
    pub fn len(&self) -> usize {
        self.levels[0].len()
    }

    /// Whether the table has no steps.
    pub fn is_empty(&self) -> bool {
        self.levels[0].is_empty()
    }

    /// The integrations of `levels` levels at the origin, for [`roll_levels_table`].
    pub fn start(levels: usize) -> Vec<Rk4<f64>> {
        vec![Rk4::new(PlaneState::origin()); levels]
    }
}

/// [`roll_pair`] by the steps of a [`StepTable`]: every RK4 step of both integrations, taken from
/// the state it starts at.
pub fn roll_pair_table(table: &StepTable, pair: RollPair<f64>) -> RollPair<f64> {
    let mut pair = pair;
    // Two fine steps and the coarse step over the same interval, interleaved: the two
    // integrations are independent chains of rotations, which the processor then overlaps.
    for (fine, coarse) in table.levels[0].chunks_exact(2).zip(&table.levels[1]) {
        pair.fine.take(&fine[0]);
        pair.coarse.take(coarse);
        pair.fine.take(&fine[1]);
    }
    pair
}

/// Every RK4 step of every level of `table`, each integration continuing from its state in
/// `states` (one per level, finest first); the levels are interleaved as in [`roll_pair_table`].
pub fn roll_levels_table(table: &StepTable, states: Vec<Rk4<f64>>) -> Vec<Rk4<f64>> {
    let mut states = states;
    let levels = states.len().min(table.levels.len());
    let span = 1 << (levels - 1); // finest steps per coarsest step
    for j in 0..table.levels[levels - 1].len() {
        for (k, state) in states.iter_mut().enumerate().take(levels) {
            let count = span >> k;
            table.levels[k][j * count..(j + 1) * count].iter().for_each(|step| state.take(step));
        }
    }
    states
}

/// Two Richardson extrapolations combined once more: RK4 with `N`, `N / 2` and `N / 4` steps give
/// `E(N) = (16 RK4(N) - RK4(N / 2)) / 15` and `E(N / 2)`, whose leading error is `C h^5` here (the
/// RK4 error of (40)-(42) along these curves has a non-vanishing `h^5` term, measured), so
/// `(32 E(N) - E(N / 2)) / 31` cancels it too. `fine`, `mid`, `coarse` are the three RK4 ends.
pub fn romberg<T: Real>(fine: PlaneState<T>, mid: PlaneState<T>, coarse: PlaneState<T>) -> PlaneState<T> {
    let level = |f: T, c: T| f + (f - c) * (1.0 / 15.0);
    let combine = |f: T, m: T, c: T| {
        let (e1, e2) = (level(f, m), level(m, c));
        e1 + (e1 - e2) * (1.0 / 31.0)
    };
    PlaneState {
        u_a: combine(fine.u_a, mid.u_a, coarse.u_a),
        v_a: combine(fine.v_a, mid.v_a, coarse.v_a),
        psi: combine(fine.psi, mid.psi, coarse.psi),
    }
}

/// RK4 on `grid` (a multiple of 4 steps), on half and on a quarter as many steps at once, from
/// `start`, combined by [`romberg`]. The coarser integrations' points are points of the grid.
#[inline(always)]
pub fn roll_romberg<T: Real, C: BodyCurve<T>>(curve: &C, grid: &PhiGrid, radius: f64, start: PlaneState<T>) -> PlaneState<T> {
    let (steps, h) = (grid.steps(), grid.step);
    assert!(steps % 4 == 0, "three levels need a multiple of 4 RK4 steps");
    let rates = CurveRates { curve, grid, radius };
    let [mut fine, mut mid, mut coarse] = [Rk4::new(start); 3];
    let mut k = [rates.at(0); 9];
    for i in (0..steps).step_by(4) {
        for (j, slot) in k.iter_mut().enumerate().skip(1) {
            *slot = rates.at(2 * i + j);
        }
        for q in 0..4 {
            fine.advance(&k[2 * q], &k[2 * q + 1], &k[2 * q + 2], h);
        }
        mid.advance(&k[0], &k[2], &k[4], 2.0 * h);
        mid.advance(&k[4], &k[6], &k[8], 2.0 * h);
        coarse.advance(&k[0], &k[4], &k[8], 4.0 * h);
        k[0] = k[8];
    }
    romberg(fine.state, mid.state, coarse.state)
}

/// How a body curve is integrated over a grid: all three are RK4 of (40)-(42), on the grid's
/// steps and, for the extrapolated schemes, on coarser subsets of its points as well.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scheme {
    /// Classical RK4 on the grid ([`roll`]).
    Rk4,
    /// RK4 on the grid (an even number of steps) and on half as many, Richardson-extrapolated
    /// ([`roll_extrapolated`]).
    Extrapolated,
    /// RK4 on the grid (a multiple of 4 steps), on half and on a quarter as many, combined by
    /// [`romberg`] ([`roll_romberg`]).
    Romberg,
}

/// The end of integrating `curve` over `grid` from `start` by `scheme`.
#[inline(always)]
pub fn roll_to_end<T: Real, C: BodyCurve<T>>(
    curve: &C,
    grid: &PhiGrid,
    radius: f64,
    start: PlaneState<T>,
    scheme: Scheme,
) -> PlaneState<T> {
    match scheme {
        Scheme::Rk4 => roll(curve, grid, radius, start, |_, _| {}),
        Scheme::Extrapolated => roll_extrapolated(curve, grid, radius, start),
        Scheme::Romberg => roll_romberg(curve, grid, radius, start),
    }
}

/// RK4 on `grid` from `start`, Richardson-extrapolated with RK4 on half as many steps.
#[inline(always)]
pub fn roll_extrapolated<T: Real, C: BodyCurve<T>>(
    curve: &C,
    grid: &PhiGrid,
    radius: f64,
    start: PlaneState<T>,
) -> PlaneState<T> {
    roll_pair(curve, grid, radius, RollPair::new(start)).extrapolate()
}

/// The lane count of every SIMD path: four `f64` cells, in one AVX2 register where the processor
/// has AVX2 (AVX-512's eight lanes measured no faster here), else in two SSE2 registers.
pub const LANES: usize = 4;

/// Work on [`Lanes`] of [`LANES`] cells that [`on_best_lanes`] compiles for the processor's widest
/// vector unit. `run` must be `#[inline(always)]`, and so must everything it calls, so that it is
/// compiled with the target features of the dispatching function (a closure would not inherit them).
pub trait LaneWork {
    /// What the work gives.
    type Output;
    /// Does the work, on the lanes of the dispatching function's target features.
    fn run(self) -> Self::Output;
}

/// Whether [`on_best_lanes`] takes AVX2 (with FMA): where the processor has it, unless the
/// environment variable `BALLPLATE_SIMD=baseline` forces the SSE2 baseline, so that a test can
/// compare the two paths. Read once.
pub fn avx2() -> bool {
    static AVX2: OnceLock<bool> = OnceLock::new();
    *AVX2.get_or_init(|| {
        let forced = std::env::var("BALLPLATE_SIMD").is_ok_and(|v| v == "baseline");
        #[cfg(target_arch = "x86_64")]
        let has = std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma");
        #[cfg(not(target_arch = "x86_64"))]
        let has = false;
        has && !forced
    })
}

/// The lanes [`on_best_lanes`] runs on: "avx2" or "baseline".
pub fn lane_path() -> &'static str {
    if avx2() {
        "avx2"
    } else {
        "baseline"
    }
}

/// Runs `work` compiled for AVX2 where [`avx2`] says so, else for the SSE2 baseline. Every lane is
/// computed as plain `f64` would be (no FMA contraction), so both paths give the same bits.
pub fn on_best_lanes<W: LaneWork>(work: W) -> W::Output {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2,fma")]
        fn avx2_lanes<W: LaneWork>(work: W) -> W::Output {
            work.run()
        }
        if avx2() {
            // SAFETY: the processor has AVX2 and FMA (avx2() checks).
            return unsafe { avx2_lanes(work) };
        }
    }
    work.run()
}

/// [`step_table`] on [`LANES`] lanes, compiled for the processor by [`on_best_lanes`].
pub fn best_step_table<C: BodyCurve<Lanes<LANES>>>(curve: &C, grid: &PhiGrid, radius: f64, levels: usize) -> StepTable {
    struct Table<'a, C> {
        curve: &'a C,
        grid: &'a PhiGrid,
        radius: f64,
        levels: usize,
    }
    impl<C: BodyCurve<Lanes<LANES>>> LaneWork for Table<'_, C> {
        type Output = StepTable;
        #[inline(always)]
        fn run(self) -> StepTable {
            step_table::<LANES, C>(self.curve, self.grid, self.radius, self.levels)
        }
    }
    on_best_lanes(Table { curve, grid, radius, levels })
}
