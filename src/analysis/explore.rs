//! The attractors of a system over a parameter range, found by simulation
//! from many initial states (issue 19's `explore`; thesis §4.2: the
//! nonlinear critical value "can be determined by a saddle-node of another
//! solution than the one created by the Hopf bifurcation", so a branch from
//! the Hopf point alone may miss it).
//!
//! Each cell (a parameter value and a start) is integrated until it settles
//! ([`settle`]); periodic attractors are measured (period, size of the
//! observed state, symmetry) and told apart per parameter value. Which of
//! them seed continuations, and how the branches are written, is the
//! caller's.

use crate::analysis::lyapunov::{lyapunov_exponents, LyapunovSettings};
use crate::cont::orbit_start::{classify_symmetry, settle, Settled};
use crate::cont::periodic::{orbit_profile, OrbitSymmetry};
use crate::ode::IntegratorParams;
use crate::system::System;
use rayon::prelude::*;

/// What one cell settled on.
#[derive(Clone, Debug, PartialEq)]
pub enum Attractor {
    /// The motion decays towards an equilibrium.
    Equilibrium,
    /// A periodic orbit.
    Periodic(PeriodicAttractor),
    /// The motion does not close within 50 returns and its largest
    /// Lyapunov exponent is near zero: a torus (or an orbit that closes
    /// only after several returns).
    QuasiPeriodic(IrregularMotion),
    /// The motion does not close and its largest Lyapunov exponent is
    /// positive: chaos.
    Chaotic(IrregularMotion),
    /// The motion does not close within 50 returns, and its exponent was
    /// not computed (no return to measure it by, or not asked for).
    NotClosed,
    /// The integration or the measurement failed (the message says why).
    Failed(String),
}

/// A periodic attractor found by simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicAttractor {
    /// A state on the orbit.
    pub state: Vec<f64>,
    /// Its period [time units of the system].
    pub period: f64,
    /// The largest |value| of the observed state over the period.
    pub size: f64,
    /// How the orbit lies to the system's symmetry.
    pub symmetry: OrbitSymmetry,
}

/// A motion that does not close on itself, measured.
#[derive(Clone, Debug, PartialEq)]
pub struct IrregularMotion {
    /// Its largest Lyapunov exponent [1/time unit].
    pub largest_exponent: f64,
    /// The mean time between its returns to a Poincaré section [time
    /// units].
    pub mean_return: f64,
}

/// The largest finite-time Lyapunov exponent, per mean return time, of a
/// regular motion followed over `returns` returns: its tangent vectors
/// grow at most polynomially (the shear along a torus), so the estimate
/// is about ln(N)/N per return (0.012 over the default 500 returns). A
/// motion that does not close is chaotic above 4 ln(N)/N per return
/// (0.05 for 500; the thesis's chaotic KERF motion, λ ≈ 0.43 1/s at
/// 2–5 Hz, §5.3, grows by 9–20 % per return) and still decaying below
/// −2 ln(N)/N (a regular motion's estimate does not fall below zero by
/// more than its noise; the KERF half car at 20 m/s decays at −0.043 per
/// return, λ = −0.46 1/s). Chaos growing by less than the bound is classed
/// quasi-periodic (documented).
pub fn regular_growth_per_return(returns: usize) -> f64 {
    let n = returns.max(2) as f64;
    n.ln() / n
}

/// One cell of the exploration.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The parameter value.
    pub parameter: f64,
    /// Index of the start (into the starts given).
    pub start: usize,
    /// What the motion settled on.
    pub attractor: Attractor,
}

/// What to explore: parameter `index` at `values`, from each of `starts`,
/// integrating `transient` before looking for returns, measuring the size
/// of state `observed`.
pub struct ExploreSettings<'a> {
    /// Index of the explored parameter.
    pub index: usize,
    /// Its values.
    pub values: &'a [f64],
    /// Initial states.
    pub starts: &'a [Vec<f64>],
    /// Time integrated before the motion is examined.
    pub transient: f64,
    /// Integrator of the simulations.
    pub integrator: &'a IntegratorParams,
    /// State whose largest |value| measures an orbit.
    pub observed: usize,
    /// Returns over which the largest Lyapunov exponent of a motion that
    /// does not close is averaged (0: not computed, the cell stays
    /// [`Attractor::NotClosed`]).
    pub lyapunov_returns: usize,
}

/// The cells (value × start) whose position `i` in grid order (values
/// outer, starts inner) is `selected` (every one, or a shard's), computed
/// in parallel and returned in grid order, so a run is the same on any
/// number of threads.
pub fn explore_cells<S: System + ?Sized + Sync>(
    system: &S,
    parameters: &[f64],
    settings: &ExploreSettings,
    selected: &(dyn Fn(usize) -> bool + Sync),
) -> Vec<Cell> {
    let grid: Vec<(f64, usize)> = settings
        .values
        .iter()
        .flat_map(|&v| (0..settings.starts.len()).map(move |k| (v, k)))
        .enumerate()
        .filter(|(i, _)| selected(*i))
        .map(|(_, cell)| cell)
        .collect();
    grid.par_iter()
        .map(|&(value, start)| {
            let mut p = parameters.to_vec();
            p[settings.index] = value;
            // An interrupted run leaves its remaining cells out, said so.
            let attractor = if crate::util::interrupted() {
                Attractor::Failed("not computed: the run was interrupted".into())
            } else {
                attractor(system, &p, &settings.starts[start], settings)
            };
            Cell {
                parameter: value,
                start,
                attractor,
            }
        })
        .collect()
}

/// Where one start settles at parameters `p`.
fn attractor<S: System + ?Sized>(
    system: &S,
    p: &[f64],
    start: &[f64],
    settings: &ExploreSettings,
) -> Attractor {
    if let Err(message) = system.check_parameters(p) {
        return Attractor::Failed(message);
    }
    let settled = match settle(system, p, start, settings.transient, settings.integrator) {
        Ok(settled) => settled,
        Err(e) => return Attractor::Failed(e.to_string()),
    };
    match settled {
        Settled::Equilibrium { .. } => Attractor::Equilibrium,
        Settled::NotClosed {
            state,
            mean_return: Some(mean_return),
            ..
        } if settings.lyapunov_returns > 0 => irregular(system, p, &state, mean_return, settings),
        Settled::NotClosed { .. } => Attractor::NotClosed,
        Settled::Orbit { state, period } => {
            match orbit_profile(system, p, &state, period, settings.integrator) {
                Ok(profile) => Attractor::Periodic(PeriodicAttractor {
                    size: profile.max[settings.observed]
                        .abs()
                        .max(profile.min[settings.observed].abs()),
                    symmetry: classify_symmetry(system, p, &state, period, settings.integrator),
                    state,
                    period,
                }),
                Err(e) => Attractor::Failed(e.to_string()),
            }
        }
    }
}

/// A motion that does not close, classified by its largest Lyapunov
/// exponent over `settings.lyapunov_returns` mean return times from
/// `state` (renormalised once per return).
fn irregular<S: System + ?Sized>(
    system: &S,
    p: &[f64],
    state: &[f64],
    mean_return: f64,
    settings: &ExploreSettings,
) -> Attractor {
    let lyapunov = LyapunovSettings {
        exponents: 1,
        duration: settings.lyapunov_returns as f64 * mean_return,
        transient: 0.0,
        interval: mean_return,
        integrator: settings.integrator.clone(),
    };
    let result = match lyapunov_exponents(system, p, state, &lyapunov, &mut |_| {}) {
        Ok(result) => result,
        Err(e) => return Attractor::Failed(e.describe(system.state_names())),
    };
    let motion = IrregularMotion {
        largest_exponent: result.exponents[0],
        mean_return,
    };
    let growth = motion.largest_exponent * mean_return;
    let regular = regular_growth_per_return(settings.lyapunov_returns);
    if growth > 4.0 * regular {
        Attractor::Chaotic(motion)
    } else if growth < -2.0 * regular {
        // Still decaying: a slow approach to an equilibrium.
        Attractor::Equilibrium
    } else {
        Attractor::QuasiPeriodic(motion)
    }
}

/// Relative tolerance within which two periodic attractors at one
/// parameter value are the same orbit (period and size): simulation
/// settles to about the integrator's tolerance, far below this.
pub const SAME_ATTRACTOR: f64 = 1e-3;

/// The periodic cells that are distinct attractors: per parameter value,
/// the first cell of each orbit (same symmetry, period and size within
/// [`SAME_ATTRACTOR`]); in grid order.
pub fn distinct_orbits(cells: &[Cell]) -> Vec<&Cell> {
    let mut kept: Vec<&Cell> = Vec::new();
    for cell in cells {
        let Attractor::Periodic(orbit) = &cell.attractor else {
            continue;
        };
        let seen = kept.iter().any(|other| {
            let Attractor::Periodic(known) = &other.attractor else {
                return false;
            };
            other.parameter == cell.parameter && same_orbit(known, orbit)
        });
        if !seen {
            kept.push(cell);
        }
    }
    kept
}

/// Same symmetry, period and size within [`SAME_ATTRACTOR`].
fn same_orbit(a: &PeriodicAttractor, b: &PeriodicAttractor) -> bool {
    let close = |x: f64, y: f64| (x - y).abs() <= SAME_ATTRACTOR * x.abs().max(y.abs());
    a.symmetry == b.symmetry && close(a.period, b.period) && close(a.size, b.size)
}

/// Whether a branch, given as `(parameter, period, size)` of its orbits in
/// order, passes through `orbit` at `parameter`: some pair of consecutive
/// orbits brackets the parameter and, interpolated there, matches the
/// period and the size within `tolerance` (relative).
pub fn on_branch(
    branch: &[(f64, f64, f64)],
    parameter: f64,
    orbit: &PeriodicAttractor,
    tolerance: f64,
) -> bool {
    branch.windows(2).any(|w| {
        let ((p0, t0, s0), (p1, t1, s1)) = (w[0], w[1]);
        let (low, high) = (p0.min(p1), p0.max(p1));
        if parameter < low || parameter > high {
            return false;
        }
        let f = if p1 == p0 {
            0.0
        } else {
            (parameter - p0) / (p1 - p0)
        };
        let (t, s) = (t0 + f * (t1 - t0), s0 + f * (s1 - s0));
        (t - orbit.period).abs() <= tolerance * orbit.period
            && (s - orbit.size).abs() <= tolerance * orbit.size.max(s)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn orbit(period: f64, size: f64) -> PeriodicAttractor {
        PeriodicAttractor {
            state: vec![size, 0.0],
            period,
            size,
            symmetry: OrbitSymmetry::HalfPeriod,
        }
    }

    #[test]
    fn attractors_are_told_apart_per_parameter_value_and_found_on_branches() {
        let cell = |parameter: f64, start: usize, o: PeriodicAttractor| Cell {
            parameter,
            start,
            attractor: Attractor::Periodic(o),
        };
        let cells = vec![
            cell(0.1, 0, orbit(5.0, 0.33)),
            cell(0.1, 1, orbit(5.0, 1.61)),
            cell(0.1, 2, orbit(5.0001, 0.3300001)),
            Cell {
                parameter: 0.2,
                start: 0,
                attractor: Attractor::Equilibrium,
            },
            cell(0.2, 1, orbit(5.0, 1.65)),
        ];
        let distinct = distinct_orbits(&cells);
        // 0.33 and 1.61 at 0.1 (the third is the first again), 1.65 at 0.2.
        assert_eq!(distinct.len(), 3);
        assert_eq!(distinct[2].parameter, 0.2);
        // A branch through (0.1, 1.61) and (0.2, 1.65): the orbit at 0.15
        // with size 1.63 lies on it, one of size 1.7 does not.
        let branch = [(0.1, 5.0, 1.61), (0.2, 5.0, 1.65)];
        assert!(on_branch(&branch, 0.15, &orbit(5.0, 1.63), 1e-2));
        assert!(!on_branch(&branch, 0.15, &orbit(5.0, 1.7), 1e-2));
        assert!(!on_branch(&branch, 0.25, &orbit(5.0, 1.65), 1e-2));
    }
}
