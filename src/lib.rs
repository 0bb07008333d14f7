//! bifur: continuation and bifurcation analysis for railway vehicle dynamics.
//!
//! The generic engine knows nothing of railways:
//! - [`system`]: the [`system::System`] trait (named states and parameters,
//!   right-hand side, Jacobian, Z2 symmetry).
//! - [`ode`]: adaptive Runge–Kutta integration, dense output, events,
//!   monodromy matrices.
//! - [`expr`]: expressions from problem files compiled to fast tapes with exact
//!   Jacobians.
//! - [`problem`]: problem files (`bifur.problem/1`).
//! - [`io`]: result files (`bifur.series/1`, ...), written as the run goes.
//!
//! The library never prints: progress and output are observers the CLI plugs in.

// Numerical kernels index several arrays with one loop counter; iterator
// chains would hide the mathematics.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod cont;
pub mod dual;
pub mod expr;
pub mod field;
pub mod io;
pub mod linalg;
pub mod models;
pub mod numeric;
pub mod ode;
pub mod plot;
pub mod problem;
pub mod rail;
pub mod system;
pub mod util;

/// The crate version, recorded in every result file.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
