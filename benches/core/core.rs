//! Criterion benches of the core: the Viviani map, the planner, the kernels they are made of, and
//! the fastest execution with what it cannot do without (the plan's maneuver and its exact jets at
//! the grid points). `cd benches/core && cargo bench` (add `-- NAME` to run some). Numbers for the
//! README come from `benches/peers.py` and `benches/fastest.py`, which time the peers on the same
//! work in the same process.

use ballplate::curves::{Heading, SmoothPiece};
use ballplate::families::{Method, Piece};
use ballplate::integration::{roll_pair_table, RollPair, Scheme};
use ballplate::kinematics::PlaneState;
use ballplate::numbers::Dual2;
use ballplate::planner::{plan, Request, SOLVE_STEPS};
use ballplate::topp::{fastest_under, Limits, Norm, Path, TurnedManeuver};
use ballplate::trajectory::Maneuver;
use ballplate::viviani::{integrate_step, solve_shape, step_grid, viviani_admissible, viviani_steps, Viviani};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;

const R: f64 = 0.2;

/// The admissible cells of the 256 x 256 grid of Fig. 9 at `R = 0.2`.
fn admissible_cells() -> (Vec<f64>, Vec<f64>) {
    let n = 256;
    let centre = |i: usize| (i as f64 + 0.5) / n as f64;
    let (mut a, mut b) = (vec![], vec![]);
    for i in 0..n {
        for j in 0..n {
            let (x, y) = ((0.5 + 0.5 * centre(i)) * R, (-0.25 + 0.5 * centre(j)) * R);
            if viviani_admissible(x, y, R) {
                a.push(x);
                b.push(y);
            }
        }
    }
    (a, b)
}

fn paper(method: Method) -> Request {
    Request::new(method, R, 4, [0.2, 0.3], std::f64::consts::PI / 6.0)
}

fn benches(c: &mut Criterion) {
    let (a, b) = admissible_cells();
    let mut g = c.benchmark_group("map");
    g.sample_size(10);
    g.bench_function("viviani_256x256_extrapolated_128", |bench| {
        bench.iter(|| viviani_steps(black_box(&a), black_box(&b), R, 128, Scheme::Extrapolated).unwrap())
    });
    g.bench_function("viviani_256x256_rk4_400", |bench| {
        bench.iter(|| viviani_steps(black_box(&a), black_box(&b), R, 400, Scheme::Rk4).unwrap())
    });
    g.finish();

    let mut g = c.benchmark_group("plan");
    plan(&paper(Method::Viviani)).unwrap(); // builds the start table
    g.bench_function("viviani_paper", |bench| bench.iter(|| plan(black_box(&paper(Method::Viviani))).unwrap()));
    g.bench_function("circles_paper", |bench| bench.iter(|| plan(black_box(&paper(Method::Circles))).unwrap()));
    g.finish();

    let mut g = c.benchmark_group("kernel");
    let (alpha, beta) = (0.7475, 0.0358);
    let solve = step_grid(SOLVE_STEPS);
    let approach = step_grid(64);
    g.bench_function("step_f64_rk4_256", |bench| {
        bench.iter(|| integrate_step(black_box(alpha), black_box(beta), &solve, Scheme::Rk4))
    });
    g.bench_function("step_f64_extrapolated_256", |bench| {
        bench.iter(|| integrate_step(black_box(alpha), black_box(beta), &solve, Scheme::Extrapolated))
    });
    let piece = Piece::Viviani(Viviani { a: alpha, b: beta, radius: 1.0, heading: Heading::new(0.0) });
    g.bench_function("step_table_256", |bench| bench.iter(|| black_box(&piece).step_table(&solve, 1.0, 2)));
    let table = piece.step_table(&solve, 1.0, 2);
    g.bench_function("take_table_256", |bench| {
        bench.iter(|| roll_pair_table(black_box(&table), RollPair::new(PlaneState::origin())))
    });
    g.bench_function("step_dual_extrapolated_64", |bench| {
        bench.iter(|| {
            integrate_step(Dual2::variable(black_box(alpha), 0), Dual2::variable(beta, 1), &approach, Scheme::Extrapolated)
        })
    });
    g.bench_function("solve_shape_paper", |bench| {
        bench.iter(|| solve_shape(black_box(0.455_57), black_box(0.130_90), &solve, std::f64::consts::FRAC_PI_2).unwrap())
    });
    g.finish();

    // benches/fastest.py's work (the paper's plans, box limits, 1000 intervals), and the two parts
    // of it that come before any solve: the plan's maneuver, and its exact jets at the 1001 grid
    // points (250 intervals a step, every step a piece of the path).
    let mut g = c.benchmark_group("fastest");
    let limits = Limits::new(Some(0.05), Some(0.2), None, Norm::Box).unwrap().constraints();
    for method in [Method::Circles, Method::Viviani] {
        let name = format!("{method:?}").to_lowercase();
        let step = plan(&paper(method)).unwrap().step;
        let maneuver = Maneuver::new(&step, 4).unwrap();
        let path = TurnedManeuver { maneuver: &maneuver, psi: 0.0 };
        g.bench_function(format!("{name}_paper_1000"), |bench| {
            bench.iter(|| fastest_under(black_box(&path), &limits, 1000).unwrap())
        });
        g.bench_function(format!("{name}_maneuver"), |bench| bench.iter(|| Maneuver::new(black_box(&step), 4).unwrap()));
        let phi: Vec<Vec<f64>> =
            (0..path.pieces()).map(|p| (0..=250).map(|j| path.length(p) * j as f64 / 250.0).collect()).collect();
        g.bench_function(format!("{name}_grid_jets_1001"), |bench| {
            bench.iter(|| phi.iter().enumerate().map(|(p, phi)| path.jets(p, black_box(phi)).len()).sum::<usize>())
        });
    }
    g.finish();
}

criterion_group! {
    name = core;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = benches
}
criterion_main!(core);
