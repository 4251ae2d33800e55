//! Results pinned bit for bit: the paper's two plans and a fixed 64 x 64 Viviani map, as the core
//! computed them before its modules were split into layers. A refactoring that moves code must not
//! change a single bit; a change of the numerics must update these pins on purpose, saying why.

use crate::families::Method;
use crate::integration::Scheme;
use crate::maps;
use crate::planner::{plan, Request};
use std::f64::consts::PI;

/// FNV-1a over the bits of every value, NaN included.
fn fingerprint(values: &[f64]) -> u64 {
    values.iter().fold(0xcbf2_9ce4_8422_2325, |hash, v| {
        v.to_bits().to_le_bytes().iter().fold(hash, |h, &byte| (h ^ byte as u64).wrapping_mul(0x0100_0000_01b3))
    })
}

/// The fixed 64 x 64 grid over `a/R` in `[0.5, 1]`, `b/R` in `[-0.25, 0.25]`, `R = 0.2`.
fn grid() -> (Vec<f64>, Vec<f64>) {
    let radius = 0.2;
    let side = |i: usize, lo: f64, hi: f64| radius * (lo + (hi - lo) * i as f64 / 63.0);
    (0..64 * 64).map(|k| (side(k / 64, 0.5, 1.0), side(k % 64, -0.25, 0.25))).unzip()
}

fn paper_plan_bits(method: Method) -> [u64; 6] {
    let p = plan(&Request::new(method, 0.2, 4, [0.2, 0.3], PI / 6.0)).unwrap();
    [p.step.a, p.step.b, p.step.theta, p.h_step, p.eta_step, p.residual].map(f64::to_bits)
}

#[test]
fn paper_plans_are_bit_identical() {
    // a, b, theta, h_step, eta_step, residual.
    let viviani =
        [0x3fc322c7e40afd15, 0x3f7d5d259c280cd4, 0xbfc316697769cdc0, 0x3fb753180ca3a67e, 0x3fc0c152382d735a, 0x3d96329c51b23e48];
    let circles =
        [0x3fb5a978592ea6bc, 0x3fb3367fb6175bd9, 0xbffa4164d5774100, 0x3fb753180ca3a678, 0x3fc0c152382d7360, 0x3d41d701024c5142];
    assert_eq!(paper_plan_bits(Method::Viviani), viviani);
    assert_eq!(paper_plan_bits(Method::Circles), circles);
}

#[test]
fn map_is_bit_identical() {
    let (a, b) = grid();
    let pinned =
        [(Scheme::Rk4, 0xdf64f15be582cfbd, 0x898992671e307330), (Scheme::Extrapolated, 0x345216a43985e3b5, 0x51093821ff188a89)];
    for (scheme, h_pin, eta_pin) in pinned {
        let (h, eta) = maps::steps(Method::Viviani, &a, &b, 0.2, 128, scheme).unwrap();
        assert_eq!(h.iter().filter(|v| v.is_finite()).count(), 1610, "admissible cells");
        assert_eq!((fingerprint(&h), fingerprint(&eta)), (h_pin, eta_pin), "{scheme:?} map");
    }
    let (h, eta) = maps::steps(Method::Circles, &a, &b, 0.2, 128, Scheme::Rk4).unwrap();
    assert_eq!((fingerprint(&h), fingerprint(&eta)), (0x1d120edb3c6dd7ff, 0x609ea58efef9fac7), "circle map");
}
