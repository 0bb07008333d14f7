//! bifur: continuation and bifurcation analysis for railway vehicle dynamics.
//!
//! The crate is layered; each layer imports only from the layers above it
//! in this list (`tests/suite/architecture.rs` enforces it, docs/design.md
//! explains it):
//! - foundations: [`util`], [`numeric`] (finite differences, scalar roots),
//!   [`dual`] (forward-mode derivatives), [`field`] (field-path errors),
//!   [`linalg`] (dense LU and eigenvalues over faer);
//! - [`system`]: the [`System`] trait every model implements (named states
//!   and parameters, right-hand side, Jacobian, Z2 symmetry) and
//!   [`BoundSystem`], a system with its parameters bound once;
//! - the engine, which knows nothing of railways: [`ode`] (Runge–Kutta
//!   integration, events, monodromy matrices), [`cont`] (pseudo-arclength
//!   continuation, shooting for periodic orbits, Floquet multipliers,
//!   special points, two-parameter curves), [`analysis`] (sweeps, Poincaré
//!   sections, Lyapunov exponents, parameter maps);
//! - models: [`expr`] and [`problem`] (ODEs written as text in problem
//!   files, `bifur.problem/1`), [`rail`] (the railway vehicle: profiles,
//!   contact geometry, creep, suspension, track);
//! - [`io`]: typed result records, written as the run goes;
//! - [`models`]: loads a problem file of either kind;
//! - [`plot`]: figures from result files.
//!
//! The library never prints: progress and output are observers the CLI
//! plugs in. The items re-exported below are the ones a script needs to
//! load a problem, trace a branch and write it.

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

pub use cont::equilibrium::EquilibriumProblem;
pub use cont::periodic::{PeriodicOrbitProblem, ShootingSettings};
pub use cont::{
    BranchEvent, BranchPoint, BranchTracer, ContError, ContinuationParams, SpecialKind,
};
pub use models::load_problem;
pub use ode::{Integrator, IntegratorParams, Method};
pub use problem::{Problem, ProblemError};
pub use rail::vehicle::RailwayVehicle;
pub use system::{BoundSystem, System};

/// The crate version, recorded in every result file.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
