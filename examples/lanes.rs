use ballplate::curves::{Heading, Piece, Viviani};
use ballplate::kinematics::step_table;
use ballplate::viviani::step_grid;
use std::hint::black_box;
use std::time::Instant;
#[target_feature(enable = "avx512f")]
fn t8(p: &Piece, g: &ballplate::kinematics::PhiGrid) -> usize { step_table::<8, _>(p, g, 1.0).len() }
#[target_feature(enable = "avx2,fma")]
fn t4(p: &Piece, g: &ballplate::kinematics::PhiGrid) -> usize { step_table::<4, _>(p, g, 1.0).len() }
fn t1(p: &Piece, g: &ballplate::kinematics::PhiGrid) -> usize { step_table::<1, _>(p, g, 1.0).len() }
fn t2(p: &Piece, g: &ballplate::kinematics::PhiGrid) -> usize { step_table::<2, _>(p, g, 1.0).len() }
fn main() {
    let g = step_grid(256);
    let p = Piece::Viviani(Viviani { a: 0.7475, b: 0.0358, radius: 1.0, heading: Heading::new(0.0) });
    for _ in 0..2 {
        for (name, f) in [("L1", t1 as fn(&Piece, &_) -> usize), ("L2", t2), ("L4avx2", |p: &Piece, g: &_| unsafe { t4(p, g) }), ("L8avx512", |p: &Piece, g: &_| unsafe { t8(p, g) })] {
            let t = Instant::now();
            let mut s = 0;
            for _ in 0..20000 { s += f(black_box(&p), &g); }
            println!("{name} {:.2} us {s}", t.elapsed().as_secs_f64() / 20000.0 * 1e6);
        }
    }
}
