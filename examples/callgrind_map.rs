//! A callgrind workload: the maps of both families on a 64 x 64 grid. The work runs on rayon's
//! threads, so the whole program is counted: `RAYON_NUM_THREADS=1 valgrind --tool=callgrind
//! target/release/examples/callgrind_map`.
use ballplate::integration::Scheme;

#[inline(never)]
fn measured(a: &[f64], b: &[f64]) -> f64 {
    let (h, eta) =
        ballplate::maps::steps(ballplate::families::Method::parse("viviani").unwrap(), a, b, 0.2, 128, Scheme::Extrapolated)
            .unwrap();
    let (hc, ec) =
        ballplate::maps::steps(ballplate::families::Method::parse("circles").unwrap(), a, b, 0.2, 128, Scheme::Rk4).unwrap();
    h.iter().chain(&eta).chain(&hc).chain(&ec).filter(|v| v.is_finite()).sum()
}

fn main() {
    let side = 64;
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for i in 0..side {
        for j in 0..side {
            a.push(0.2 * (0.5 + 0.5 * i as f64 / side as f64));
            b.push(0.2 * (-0.25 + 0.5 * j as f64 / side as f64));
        }
    }
    println!("{:e}", measured(&a, &b));
}
