//! A callgrind workload: 12 plans (per family: the paper's example with n given and auto, under a
//! polar limit, two other targets, an infeasible n) after a warm-up that builds the start tables,
//! edges and grids; only `measured` is counted, whose instruction count is reliable where the
//! machine's timings are not. `FAMILY=viviani` keeps one family. Before and after a change:
//!
//!     cargo build --release --example callgrind_plans
//!     valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*measured*' \
//!         target/release/examples/callgrind_plans
use ballplate::families::Method;
use ballplate::planner::{plan, Request, Steps};
use std::f64::consts::PI;

fn requests() -> Vec<Request> {
    let mut out = Vec::new();
    let only = std::env::var("FAMILY").ok();
    for name in ["circles", "viviani"] {
        if only.as_deref().is_some_and(|o| !o.is_empty() && o != name) {
            continue;
        }
        let method = Method::parse(name).unwrap();
        let base = Request::new(method, 0.2, 4, [0.2, 0.3], PI / 6.0);
        out.push(base);
        out.push(Request { n: Steps::Auto, ..base });
        out.push(Request { n: Steps::Auto, max_polar_angle: 0.9, ..base });
        out.push(Request { n: Steps::Auto, target: [-0.35, 0.1], psi: -1.0, ..base });
        out.push(Request { n: Steps::Given(7), target: [0.05, -0.6], psi: 2.0, ..base });
        out.push(Request { n: Steps::Given(1), target: [1.0, 0.5], ..base }); // infeasible, smallest n
    }
    out
}

#[inline(never)]
fn measured(requests: &[Request], reps: usize) -> f64 {
    run(requests, reps)
}

#[inline(never)]
fn warm_up(requests: &[Request]) -> f64 {
    run(requests, 1)
}

#[inline(never)]
fn run(requests: &[Request], reps: usize) -> f64 {
    let mut sum = 0.0;
    for _ in 0..reps {
        for r in requests {
            if let Ok(p) = plan(std::hint::black_box(r)) {
                sum += p.step.a + p.step.b + p.step.theta + p.residual;
            }
        }
    }
    sum
}

fn main() {
    let requests = requests();
    let warm = warm_up(&requests);
    let reps = std::env::var("REPS").map(|v| v.parse().unwrap()).unwrap_or(3);
    let sum = measured(&requests, reps);
    for r in &requests {
        match plan(r) {
            Ok(p) => println!(
                "{} n={} a={:e} b={:e} theta={:e} res={:e}",
                r.method.name(),
                p.n,
                p.step.a,
                p.step.b,
                p.step.theta,
                p.residual
            ),
            Err(e) => println!("{} err {}", r.method.name(), e),
        }
    }
    println!("{warm:e} {sum:e}");
}
