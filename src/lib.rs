//! ballplate: motion planning for a hemisphere rolling on a plane without slipping, after
//! Svinin and Hosoe, "On Motion Planning for Ball-Plate Systems With Limited Contact Area".
//! Equation numbers in comments are the paper's.
//!
//! The science lives in pure-Rust modules that know nothing of Python; `bindings` (feature
//! `python`) wraps them for the `ballplate._core` extension.
//!
//! ```
//! use ballplate::curves::Method;
//! use ballplate::planner::{plan, Request};
//!
//! // The paper's example (Section III-B.3): R = 0.2, target (0.2, 0.3), psi_des = pi/6, n = 4.
//! let request = Request {
//!     method: Method::Viviani,
//!     radius: 0.2,
//!     n: 4,
//!     target: [0.2, 0.3],
//!     psi: std::f64::consts::PI / 6.0,
//! };
//! let plan = plan(&request).unwrap();
//! assert!((plan.step.a - 0.1495).abs() < 5e-5 && (plan.step.b - 0.0072).abs() < 5e-5);
//! assert!((plan.step.theta + 0.1491).abs() < 5e-5);
//! assert!(plan.residual < 1e-9);
//! ```

pub mod circles;
pub mod curves;
pub mod dual;
pub mod kinematics;
pub mod maps;
pub mod planner;
pub mod trajectory;
pub mod viviani;

#[cfg(feature = "python")]
mod bindings;

#[cfg(test)]
mod perf_tests;
