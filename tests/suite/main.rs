//! The integration tests, one module per subject, built as one test binary.
//!
//! Why one binary: each file under `tests/` is linked on its own against the
//! whole library (about 45 MB each with the release profile's debug lines),
//! and libtest runs the binaries one after another, so a binary holding one
//! long test left the second core idle. As one binary the suite links once
//! and its long tests run side by side. Run a subject alone with
//! `cargo test --release --test suite vehicle::`.

mod common;

mod analysis;
mod architecture;
mod beam_track;
mod brute_cli;
mod cli;
mod conicity;
mod contact;
mod curves;
mod equilibrium;
mod explore;
mod fold2;
mod fuzz;
mod geometry;
mod main_job;
mod newton_picard;
mod ode;
mod periodic;
mod plot;
mod problem;
mod ride;
mod sensitivity;
mod shard;
mod stiff;
mod trustworthy;
mod two_car;
mod vehicle;
