//! ballplate: motion planning for a hemisphere rolling on a plane without slipping, after
//! Svinin and Hosoe, "On Motion Planning for Ball-Plate Systems With Limited Contact Area".
//! Equation numbers in comments are the paper's.
//!
//! The science lives in pure-Rust modules that know nothing of Python; `bindings` (feature
//! `python`) wraps them for the `ballplate._core` extension.
//!
//! The modules are layers, each importing only from the ones above it:
//!
//! 0. [`budget`]: memory budgets, checked before large outputs are allocated (no science);
//! 1. [`numbers`]: the number types the kernel runs on (`Real`, `Lanes`, `Dual2`);
//! 2. [`kinematics`]: the science, (2)-(5) written along a body curve as (40)-(42);
//! 3. [`integration`]: RK4 of (40)-(42) on a `phi` grid, step tables, Richardson/Romberg, `Scheme`,
//!    and the SIMD dispatch;
//! 4. [`curves`]: what every body curve shares: the heading, smooth pieces and their segments of
//!    `phi`, and their step tables on SIMD lanes;
//! 5. [`geodesic`]: contact states anywhere on the body, and the great-circle stages between a
//!    body point and the south pole with their closed forms;
//! 6. [`feasibility`]: the image of an admissible region and its verdicts, which decide (12) and
//!    (18) before any solve;
//! 7. [`family`]: the [`family::StepFamily`] trait that a step family implements: its body curve,
//!    admissible region, polar extent, solve for `(a, b)`, image and map;
//! 8. the step families, one module each: [`circles`] and [`viviani`]; the geodesic polygons
//!    [`triangle`] and [`rectangle`] (on [`polygon`]), their closed forms and solves;
//! 9. [`families`]: the registry, the one place that names the families (`Method`, and the
//!    `MovementStep` of any family);
//! 10. [`planner`]: the n-step composition (12)-(19), branches and verification, the choice of
//!     `n`, reachable sets, many plans at once, and plans between two contact states (geodesic,
//!     parking, geodesic), written once against the registry;
//! 11. [`maps`], [`time_law`] and [`trajectory`]: steps over arrays of shapes, the time laws
//!     (24)-(29), and plans in time;
//! 12. [`body`], [`dynamics`] and [`feedforward`]: the physical hemisphere and its load (the model
//!     and its statics), the equations of motion and their RK4 integration with the inverse
//!     dynamics at an instant, and the load path that makes the dynamics follow a trajectory
//!     (stable inversion);
//! 13. [`topp`]: the fastest execution of a path under limits (TOPP-RA over the plan's jets);
//! 14. [`execution`]: plans executed under disturbances, open loop and with replanning from the
//!     measured state, and Monte Carlo over many runs;
//! 15. `bindings`: the Python extension.
//!
//! ```
//! use ballplate::families::Method;
//! use ballplate::planner::{plan, Request};
//!
//! // The paper's example (Section III-B.3): R = 0.2, target (0.2, 0.3), psi_des = pi/6, n = 4.
//! let request = Request::new(Method::parse("viviani").unwrap(), 0.2, 4, [0.2, 0.3], std::f64::consts::PI / 6.0);
//! let plan = plan(&request).unwrap();
//! assert!((plan.step.a - 0.1495).abs() < 5e-5 && (plan.step.b - 0.0072).abs() < 5e-5);
//! assert!((plan.step.theta + 0.1491).abs() < 5e-5);
//! assert!(plan.residual < 1e-9);
//! ```

#![warn(missing_docs)]

pub mod budget;
pub mod numbers;

pub mod kinematics;

pub mod integration;

pub mod curves;

pub mod geodesic;

pub mod feasibility;

pub mod family;

pub mod circles;
pub mod polygon;
pub mod rectangle;
pub mod triangle;
pub mod viviani;

pub mod families;

pub mod planner;

pub mod maps;
pub mod time_law;
pub mod trajectory;

pub mod body;
pub mod dynamics;
pub mod feedforward;

pub mod topp;

pub mod execution;

#[cfg(feature = "python")]
mod bindings;

#[cfg(test)]
mod fuzz_tests;
#[cfg(test)]
mod perf_tests;
#[cfg(test)]
mod pinned_tests;
