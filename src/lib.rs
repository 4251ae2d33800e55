//! ballplate: motion planning for a hemisphere rolling on a plane without slipping, after
//! Svinin and Hosoe, "On Motion Planning for Ball-Plate Systems With Limited Contact Area".
//! Equation numbers in comments are the paper's.
//!
//! The science lives in pure-Rust modules that know nothing of Python; `bindings` (feature
//! `python`) wraps them for the `ballplate._core` extension.

pub mod circles;
pub mod curves;
pub mod dual;
pub mod kinematics;
pub mod maps;
pub mod planner;
pub mod viviani;

#[cfg(feature = "python")]
mod bindings;

#[cfg(test)]
mod perf_tests;
