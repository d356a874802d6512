//! Control Playground core: the plants and controllers of five control papers, the numerical
//! kernels they need, a deterministic simulation runner and the metrics the papers report.
//!
//! Data flows one way: [`config::RunConfig`] (ids + `key=value` overrides) → validated
//! [`sim::Simulation`] → [`sim::Trace`] → [`metrics`] → [`report`] (CLI JSON/CSV) or the page.
//! Above a single run: [`experiments`] (the papers' comparisons as data: variants, summary
//! columns, the paper's values) and [`tune`] (PSO and Nelder–Mead over closed-loop runs);
//! both hand out run configurations and take results back in order, so the CLI's threads
//! ([`parallel`], native only) and the page's workers give the same numbers.
//! A plant never sees the controller; a controller sees only its own nominal model through
//! the [`plant::Plant`] trait; metrics see only the trace.
//!
//! | paper | plant | module |
//! |---|---|---|
//! | 1 PAM + motor forearm, iLQG MPC | `hybrid-pam` | [`plant::hybrid_pam`] |
//! | 2 Triple inverted pendulum, H∞/SMC + PSO | `triple-pendulum` | [`plant::triple_pendulum`] |
//! | 3 SCARA, predictive computed torque | `scara` | [`plant::scara`] |
//! | 4 Soft pneumatic joint and arm, MPC | `soft-joint`, `soft-arm` | [`plant::soft_joint`], [`plant::soft_arm`] |
//! | 5 Direct-drive arm, NMPC vs ZN PI | `direct-drive` | [`plant::direct_drive`] |
//!
//! The core is pure Rust: no threads, no `std::time::Instant` (the one clock is
//! [`sim::clock`], web-time), no browser types.

// Numerical kernels index several arrays in step; iterator chains would hide the maths.
#![allow(
    clippy::needless_range_loop,
    clippy::too_many_arguments,
    clippy::type_complexity
)]
// `!(x <= tol)` is deliberate: it is also true when x is NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::nonminimal_bool)]

pub mod chart;
#[cfg(test)]
mod closed_loop;
pub mod config;
pub mod control;
pub mod experiments;
pub mod export;
#[cfg(feature = "test-support")]
pub mod fuzz;
pub mod identify;
pub mod jet;
pub mod jet2;
pub mod math;
pub mod metrics;
#[cfg(not(target_arch = "wasm32"))]
pub mod parallel;
pub mod params;
pub mod plant;
pub mod reference;
pub mod report;
pub mod schema;
pub mod selector;
pub mod sim;
pub mod solve;
pub mod tune;
#[cfg(target_arch = "wasm32")]
pub mod web;
