use ballplate::families::Method;
use ballplate::planner::{plan, Request};
use std::time::Instant;
fn main() {
    let methods = if std::env::var("ONLY").is_ok() { vec![Method::Viviani] } else { vec![Method::Viviani, Method::Circles] };
    for method in methods {
        let req = Request::new(method, 0.2, 4, [0.2, 0.3], std::f64::consts::PI / 6.0);
        let t = Instant::now();
        let p = plan(&req).unwrap();
        let first = t.elapsed();
        let mut ts = vec![];
        for _ in 0..std::env::var("REPS").map(|v| v.parse().unwrap()).unwrap_or(200) {
            let t = Instant::now();
            std::hint::black_box(plan(&req).unwrap());
            ts.push(t.elapsed().as_secs_f64());
        }
        ts.sort_by(f64::total_cmp);
        println!(
            "{:?} first {:?} median {:.1} us residual {:.2e} a {:.12} b {:.12} theta {:.12}",
            method,
            first,
            ts[ts.len() / 2] * 1e6,
            p.residual,
            p.step.a,
            p.step.b,
            p.step.theta
        );
    }
    let g = ballplate::viviani::step_grid(ballplate::planner::SOLVE_STEPS);
    let s = ballplate::viviani::solve_shape(0.45557, 0.1309, &g, std::f64::consts::FRAC_PI_2);
    println!("{:?}", s.map(|s| s.iterations));
}
#[allow(dead_code)]
fn unused() {}
