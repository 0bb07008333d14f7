//! The continuation engine: a generic pseudo-arclength driver
//! ([`driver::trace_branch`]) and the problems that plug into it —
//! equilibria ([`equilibrium`]) and periodic orbits by shooting
//! ([`periodic`]) — with Floquet multipliers ([`floquet`]).

pub mod branch_switch;
pub mod critical;
pub mod driver;
pub mod equilibrium;
pub mod floquet;
pub mod fold_curve;
pub mod hopf_curve;
pub mod hopf_end;
pub mod hopf_normal_form;
pub mod mode_shares;
pub mod newton_picard;
pub mod orbit_start;
pub mod periodic;
pub mod sensitivity;

pub use driver::{
    solve_at_fixed_parameter, trace_branch, BranchEvent, BranchPoint, BranchSummary, BranchTracer,
    ContError, ContinuationObserver, ContinuationParams, ContinuationProblem, CurveMeasures,
    PointAnalysis, ResumeState, RunEnd, SpecialData, SpecialKind, SpecialPoint, StopReason,
    TestValue, Unlocated,
};
